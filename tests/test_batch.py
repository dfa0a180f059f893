"""plan_many: many queries on one grid across threads (python/rmbcore/batch.py).

The reference is one-by-one ``rmbcore.plan`` calls: every field but time_s
must be identical, expansion counts included, whatever the thread count.
"""

from __future__ import annotations

import numpy as np
import pytest

import rmbcore
from oracle import random_free_cell, random_grid


def fields(r: rmbcore.PlanResult):
    return (r.status, r.path.tolist(), r.cost, r.expanded, r.generated, r.checked, r.algorithm, r.options)


@pytest.fixture(scope="module")
def queries():
    rng = np.random.default_rng(21)
    grid = random_grid(rng, (90, 110), 0.22)
    starts = [random_free_cell(rng, grid) for _ in range(60)]
    goals = [random_free_cell(rng, grid) for _ in range(60)]
    goals[5] = starts[5]  # start == goal
    return grid, starts, goals


@pytest.mark.parametrize("threads", [1, 2, 0, 7])
@pytest.mark.parametrize(
    "options",
    [
        {"algorithm": "astar"},
        {"algorithm": "jps"},
        {"algorithm": "rmb", "n": 4},
        {"algorithm": "rmb", "n": 3, "complete": False},
        {"algorithm": "dijkstra", "diagonal": "never"},
        {"algorithm": "bfs"},
        {"algorithm": "astar", "weight": 2.0, "heuristic": "octile", "record_expanded": True},
    ],
)
def test_identical_to_one_by_one(queries, threads: int, options: dict) -> None:
    grid, starts, goals = queries
    batch = rmbcore.plan_many(grid, starts, goals, threads=threads, **options)
    assert len(batch) == len(starts)
    for i, (s, g, r) in enumerate(zip(starts, goals, batch)):
        one = rmbcore.plan(grid, s, g, **options)
        assert fields(r) == fields(one), i
        if options.get("record_expanded"):
            assert np.array_equal(r.expanded_cells, one.expanded_cells)
        else:
            assert r.expanded_cells is None


def test_some_queries_have_no_path() -> None:
    grid = np.zeros((10, 10), bool)
    grid[:, 5] = True
    results = rmbcore.plan_many(grid, [(0, 0), (0, 0), (9, 9)], [(9, 4), (0, 9), (0, 6)], algorithm="astar",
                                threads=2)
    assert [r.status for r in results] == ["found", "no_path", "found"]


def test_accepts_arrays_and_empty_batches() -> None:
    grid = np.zeros((8, 8), np.uint8)
    starts = np.array([[0, 0], [7, 7]], dtype=np.int16)
    goals = np.array([[7, 7], [0, 0]], dtype=float)
    results = rmbcore.plan_many(grid, starts, goals, algorithm="jps")
    assert [r.path.tolist() for r in results] == [[[0, 0], [7, 7]], [[7, 7], [0, 0]]]
    assert rmbcore.plan_many(grid, [], [], algorithm="astar") == []
    assert rmbcore.plan_many(grid, np.zeros((0, 2), int), np.zeros((0, 2), int)) == []


def test_start_outside_names_the_query_index() -> None:
    grid = np.zeros((10, 10))
    starts = [(0, 0), (1, 1), (2, 2), (10, 3), (-1, 0)]
    goals = [(9, 9)] * 5
    with pytest.raises(rmbcore.OutOfGridError, match=r"query 3: start \(10, 3\) is outside the grid"):
        rmbcore.plan_many(grid, starts, goals)


def test_blocked_goal_names_the_query_index() -> None:
    grid = np.zeros((10, 10), bool)
    grid[4, 4] = True
    with pytest.raises(rmbcore.BlockedCellError, match=r"query 2: goal \(4, 4\) is an obstacle"):
        rmbcore.plan_many(grid, [(0, 0)] * 4, [(9, 9), (1, 1), (4, 4), (4, 4)])


def test_non_integer_cell_names_the_query_index() -> None:
    with pytest.raises(TypeError, match=r"query 1: start \(0.5, 1.0\)"):
        rmbcore.plan_many(np.zeros((4, 4)), [(0, 0), (0.5, 1)], [(3, 3), (3, 3)])


@pytest.mark.parametrize("cell", [(True, 3), (np.bool_(False), 3), (3.0, True)])
def test_bool_coordinates_are_refused_as_plan_refuses_them(cell) -> None:
    grid = np.zeros((10, 10), bool)
    with pytest.raises(TypeError):
        rmbcore.plan(grid, cell, (5, 5))
    with pytest.raises(TypeError, match=r"query 1: start \("):
        rmbcore.plan_many(grid, [(0, 0), cell], [(5, 5), (5, 5)])
    with pytest.raises(TypeError, match=r"query 0: goal \("):
        rmbcore.plan_many(grid, [(0, 0)], [cell])


def test_bad_shapes_and_lengths() -> None:
    grid = np.zeros((5, 5))
    with pytest.raises(rmbcore.InvalidOptionError, match="differ in length: 2 and 1"):
        rmbcore.plan_many(grid, [(0, 0), (1, 1)], [(4, 4)])
    with pytest.raises(rmbcore.InvalidOptionError, match=r"starts must be a \(K, 2\) array"):
        rmbcore.plan_many(grid, [(0, 0, 0)], [(4, 4)])
    with pytest.raises(TypeError, match="goals must hold integer"):
        rmbcore.plan_many(grid, [(0, 0)], [("a", "b")])


@pytest.mark.parametrize("threads, error", [(-1, rmbcore.InvalidOptionError), ("2", TypeError),
                                            (1.5, TypeError), (True, TypeError)])
def test_bad_thread_counts(threads, error) -> None:
    with pytest.raises(error, match="threads"):
        rmbcore.plan_many(np.zeros((3, 3)), [(0, 0)], [(2, 2)], threads=threads)


def test_bad_options_are_refused_before_running() -> None:
    with pytest.raises(rmbcore.InvalidOptionError, match="unknown algorithm 'nope'"):
        rmbcore.plan_many(np.zeros((3, 3)), [(0, 0)], [(2, 2)], algorithm="nope")
    with pytest.raises(rmbcore.InvalidOptionError, match="jps supports diagonal='no_corner_cut' only"):
        rmbcore.plan_many(np.zeros((3, 3)), [(0, 0)], [(2, 2)], algorithm="jps", diagonal="allow", threads=2)


def test_views_and_non_native_dtypes_plan_like_plan() -> None:
    rng = np.random.default_rng(3)
    big = random_grid(rng, (80, 90), 0.2)
    for grid in (big[10:60, 5:70], big[::2, ::3], big.astype(np.float32) * 7):
        starts = [random_free_cell(rng, np.asarray(grid) != 0) for _ in range(8)]
        goals = [random_free_cell(rng, np.asarray(grid) != 0) for _ in range(8)]
        batch = rmbcore.plan_many(grid, starts, goals, algorithm="jps", threads=2)
        assert [fields(r) for r in batch] == [fields(rmbcore.plan(grid, s, g, algorithm="jps"))
                                              for s, g in zip(starts, goals)]


def test_robot_radius_is_applied_once_and_checked_per_query() -> None:
    grid = np.zeros((30, 30), bool)
    grid[10:20, 15] = True
    starts, goals = [(0, 0), (29, 0), (15, 5)], [(29, 29), (0, 29), (15, 25)]
    batch = rmbcore.plan_many(grid, starts, goals, algorithm="astar", robot_radius=2.5, threads=2)
    for r, s, g in zip(batch, starts, goals):
        one = rmbcore.plan(grid, s, g, algorithm="astar", robot_radius=2.5)
        assert (r.status, r.expanded, r.path.tolist()) == (one.status, one.expanded, one.path.tolist())
    # (15, 13) is free but 2 cells from the wall: inside a 2.5-cell radius
    with pytest.raises(rmbcore.BlockedCellError, match=r"query 1: goal \(15, 13\) is free, but within the robot"):
        rmbcore.plan_many(grid, [(0, 0), (1, 1)], [(2, 2), (15, 13)], robot_radius=2.5)
    with pytest.raises(rmbcore.OutOfGridError, match=r"query 0: start \(40, 0\) is outside"):
        rmbcore.plan_many(grid, [(40, 0)], [(2, 2)], robot_radius=2.5)
