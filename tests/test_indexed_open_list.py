"""The indexed OPEN list (``open_list="indexed"``, astar and dijkstra's default): a binary heap with
decrease-key that must take the nodes in the lazy heap's order.

Checked against the lazy heap (``open_list="heap"``: the same path cell for cell and the same
counters, on grids, float costs and costmaps, every diagonal rule, weighted A* included) and against
the scipy.sparse.csgraph oracle of tests/oracle.py (optimal costs); ``rmbcore reproduce`` keeps the
paper's heap.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, optimal_costs, random_costs, random_free_cell, random_grid
from rmbcore.paper.experiment import CONFIGS

pytest.importorskip("scipy.sparse.csgraph")

DIAGONALS = ("no_corner_cut", "allow", "never")


def same_search(a, b, where) -> None:
    assert a.status == b.status, where
    assert np.array_equal(a.path, b.path), where
    assert (a.expanded, a.generated, a.checked) == (b.expanded, b.generated, b.checked), where
    assert a.cost == b.cost and a.weighted_cost == b.weighted_cost, where


def test_auto_is_the_default_and_reproduce_pins_the_heap() -> None:
    # auto runs indexed without costs (tests/test_jps_cost.py: what it runs over costs).
    assert rmbcore.OPEN_LISTS == ("heap", "radix", "indexed", "auto")
    assert rmbcore.plan(np.zeros((3, 3)), (0, 0), (2, 2), algorithm="astar").options["open_list"] == "auto"
    for config in CONFIGS:
        assert config.options("no_corner_cut")["open_list"] == "heap", config


def test_indexed_takes_the_heap_order_and_is_optimal() -> None:
    rng = np.random.default_rng(1807)
    for trial in range(80):
        shape = tuple(int(v) for v in rng.integers(2, 45, size=2))
        grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.45)))
        if grid.all():
            continue
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        for diagonal in DIAGONALS:
            best = float(optimal_costs(grid, start, diagonal)[goal])
            for algorithm, heuristic, weight in (("astar", "octile", 1.0), ("astar", "euclidean", 1.0),
                                                 ("astar", "octile", 2.5), ("dijkstra", "euclidean", 1.0)):
                kw = dict(algorithm=algorithm, diagonal=diagonal, heuristic=heuristic, weight=weight)
                where = (trial, shape, start, goal, kw)
                indexed = rmbcore.plan(grid, start, goal, open_list="indexed", **kw)
                same_search(indexed, rmbcore.plan(grid, start, goal, open_list="heap", **kw), where)
                if math.isinf(best):
                    assert indexed.status == "no_path", where
                    continue
                assert indexed.found, where
                assert_legal_path(grid, indexed.cells(), start, goal, diagonal)
                if weight == 1.0:
                    assert indexed.cost == pytest.approx(best, rel=1e-9), where
                else:
                    assert best - 1e-9 <= indexed.cost <= weight * best + 1e-9, where


def test_indexed_over_costs_and_costmaps_matches_the_heap() -> None:
    rng = np.random.default_rng(4242)
    for trial in range(40):
        shape = tuple(int(v) for v in rng.integers(3, 30, size=2))
        grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.3)))
        if grid.all():
            continue
        costs = random_costs(rng, shape)
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        codes = rmbcore.costmap(grid, inscribed_radius=0.5, inflation_radius=3.0, cost_scaling_factor=0.8).values
        coded = rmbcore.Planner.from_costmap(codes)
        weighted = rmbcore.Planner(grid, costs=costs)
        for diagonal in DIAGONALS:
            best = float(optimal_costs(grid, start, diagonal, costs)[goal])
            for algorithm in ("astar", "dijkstra"):
                where = (trial, shape, start, goal, diagonal, algorithm)
                a = weighted.plan(start, goal, algorithm=algorithm, diagonal=diagonal, open_list="indexed")
                same_search(a, weighted.plan(start, goal, algorithm=algorithm, diagonal=diagonal, open_list="heap"),
                            where)
                if math.isinf(best):
                    assert a.status == "no_path", where
                else:
                    assert a.weighted_cost == pytest.approx(best, rel=1e-5), where
                if codes[start] < 253 and codes[goal] < 253:
                    same_search(coded.plan(start, goal, algorithm=algorithm, diagonal=diagonal, open_list="indexed"),
                                coded.plan(start, goal, algorithm=algorithm, diagonal=diagonal, open_list="heap"),
                                where)


def test_indexed_after_bounded_searches_and_for_other_planners() -> None:
    # A search stopped by a bound leaves cells in OPEN; the next query starts clean.
    rng = np.random.default_rng(77)
    grid = random_grid(rng, (60, 60), 0.2)
    planner = rmbcore.Planner(grid)
    pairs = [(random_free_cell(rng, grid), random_free_cell(rng, grid)) for _ in range(30)]
    for start, goal in pairs:
        stopped = planner.plan(start, goal, algorithm="astar", max_expansions=7)
        assert stopped.status in ("expansion_limit", "found", "no_path")
        same_search(planner.plan(start, goal, algorithm="astar", open_list="indexed"),
                    planner.plan(start, goal, algorithm="astar", open_list="heap"), (start, goal))
    # Planners that do not read open_list ignore "indexed" (the heap's order) and refuse "radix".
    start, goal = pairs[0]
    for algorithm in ("rmb", "jps", "bfs"):
        same_search(planner.plan(start, goal, algorithm=algorithm, open_list="indexed"),
                    planner.plan(start, goal, algorithm=algorithm, open_list="heap"), algorithm)


def test_astar_runs_indexed_above_the_dijkstra_limit() -> None:
    """On a grid of more than 2^19 cells astar's default (auto: indexed) still takes the heap's order
    and the optimum, and runs the indexed list (its heap positions are allocated); dijkstra runs the
    heap there."""
    rng = np.random.default_rng(519)
    grid = random_grid(rng, (520, 1040), 0.25)  # 540,800 cells > 2^19
    start = random_free_cell(rng, grid)
    oracle = optimal_costs(grid, start, "no_corner_cut")
    for _ in range(3):
        goal = random_free_cell(rng, grid)
        where = (start, goal)
        bytes_used = {}
        for open_list in ("auto", "indexed", "heap"):
            planner = rmbcore.Planner(grid)
            result = planner.plan(start, goal, algorithm="astar", open_list=open_list)
            bytes_used[open_list] = planner._native.state_allocated_bytes
            if open_list == "auto":
                auto = result
            else:
                same_search(auto, result, (where, open_list))
        if math.isfinite(oracle[goal]):
            assert auto.found and math.isclose(auto.cost, oracle[goal], rel_tol=1e-9), where
            assert_legal_path(grid, auto.path, start, goal, "no_corner_cut")
            # The heap positions: 4 bytes for each cell of a tile astar pushed.
            assert bytes_used["auto"] == bytes_used["indexed"] > bytes_used["heap"], (where, bytes_used)
        else:
            assert not auto.found, where
    planner = rmbcore.Planner(grid)
    planner.plan(start, goal, algorithm="dijkstra", open_list="indexed")
    indexed_dijkstra = planner._native.state_allocated_bytes
    planner = rmbcore.Planner(grid)
    planner.plan(start, goal, algorithm="dijkstra", open_list="heap")
    assert indexed_dijkstra == planner._native.state_allocated_bytes
