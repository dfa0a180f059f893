"""Planning over per-cell traversal costs (``costs=``): astar and dijkstra against a scipy.sparse.csgraph
oracle on the same weighted graph, weighted A* within its bound, RMB never below the optimum and found
iff reachable, uniform costs equal to the unweighted search, and bad cost arrays.

The cost model (``rmbcore.plan`` docs): a move costs its length (1 or sqrt 2) times the cost of the
cell it enters. The oracle builds that graph itself (tests/oracle.py); nothing here uses rmbcore's
search to get an expected value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import (
    assert_legal_path,
    optimal_costs,
    random_costs,
    random_free_cell,
    random_grid,
    weighted_path_cost,
)
from rmbcore.errors import BlockedCellError, InvalidOptionError

pytest.importorskip("scipy.sparse.csgraph")

DIAGONALS = ("no_corner_cut", "allow", "never")
# float32 costs summed in the search's own order against a float64 oracle.
REL = 1e-5


def _case(rng: np.random.Generator, max_side: int = 40):
    shape = tuple(int(v) for v in rng.integers(4, max_side, size=2))
    grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.35)))
    if grid.all():
        grid[0, 0] = False
    costs = random_costs(rng, shape)
    return grid, costs


def _queries(seed: int, maps: int, goals_per_map: int, diagonal: str):
    """``(trial, grid, costs, planner, start, goal, optimum)`` on seeded random maps and cost grids."""
    rng = np.random.default_rng(seed)
    for trial in range(maps):
        grid, costs = _case(rng)
        start = random_free_cell(rng, grid)
        best = optimal_costs(grid, start, diagonal, costs)
        planner = rmbcore.Planner(grid, costs=costs)
        for _ in range(goals_per_map):
            goal = random_free_cell(rng, grid)
            yield trial, grid, costs, planner, start, goal, float(best[goal])


@pytest.mark.parametrize("diagonal", DIAGONALS)
@pytest.mark.parametrize("algorithm", ["astar", "dijkstra"])
def test_optimal_planners_match_the_weighted_oracle(algorithm: str, diagonal: str) -> None:
    seed = {"astar": 10, "dijkstra": 20}[algorithm] + DIAGONALS.index(diagonal)
    checked = unreachable = 0
    for trial, grid, costs, planner, start, goal, best in _queries(seed, 110, 2, diagonal):
        heuristic = ("euclidean", "octile")[trial % 2]
        r = planner.plan(start, goal, algorithm=algorithm, diagonal=diagonal, heuristic=heuristic)
        where = (trial, grid.shape, start, goal)
        if math.isinf(best):
            assert r.status == "no_path" and math.isinf(r.weighted_cost), where
            unreachable += 1
            continue
        assert r.found, where
        assert r.weighted_cost == pytest.approx(best, rel=REL), where
        cells = r.cells()
        assert_legal_path(grid, cells, start, goal, diagonal)
        # The path's own weighted cost, recomputed from its cells, is the reported one.
        assert weighted_path_cost(cells, costs) == pytest.approx(r.weighted_cost, rel=REL), where
        assert r.cost == pytest.approx(rmbcore.path_cost(r.path)), where  # cost stays the length
        checked += 1
    assert checked > 150 and unreachable > 0


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_weighted_astar_within_its_bound(diagonal: str) -> None:
    checked = 0
    for _, _, _, planner, start, goal, best in _queries(30 + DIAGONALS.index(diagonal), 60, 1, diagonal):
        for weight in (1.0, 1.5, 2.0, 5.0):
            r = planner.plan(start, goal, algorithm="astar", weight=weight, diagonal=diagonal)
            if math.isinf(best):
                assert r.status == "no_path"
                continue
            assert r.found
            assert best * (1 - REL) <= r.weighted_cost <= weight * best * (1 + REL)
            checked += 1
    assert checked > 150


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_rmb_over_costs_never_below_the_optimum_and_found_iff_reachable(diagonal: str) -> None:
    checked = 0
    for trial, grid, costs, planner, start, goal, best in _queries(40 + DIAGONALS.index(diagonal), 70, 1, diagonal):
        for n in (1, 2, 3, 4, 6):
            r = planner.plan(start, goal, algorithm="rmb", n=n, diagonal=diagonal)
            where = (trial, grid.shape, start, goal, n)
            if math.isinf(best):
                assert r.status == "no_path", where
                continue
            assert r.found, where
            cells = r.cells()
            assert_legal_path(grid, cells, start, goal, diagonal)
            assert r.weighted_cost >= best * (1 - REL), where
            # Any chain of legal moves costs at least the optimum, so this checks the path too.
            assert weighted_path_cost(cells, costs) >= best * (1 - REL), where
            checked += 1
    assert checked > 200


def test_rmb_weighted_cost_is_what_its_sweeps_pass() -> None:
    # A straight corridor: RMB n = 3 moves three cells per step, and pays every cell it enters.
    grid = np.zeros((1, 10), bool)
    costs = np.arange(1, 11, dtype=np.float32).reshape(1, 10)
    r = rmbcore.plan(grid, (0, 0), (0, 9), algorithm="rmb", n=3, costs=costs)
    assert r.found and r.weighted_cost == pytest.approx(sum(range(2, 11)))
    assert r.cost == pytest.approx(9.0)


def test_costs_steer_the_path_around_an_expensive_band() -> None:
    grid = np.zeros((11, 11), bool)
    costs = np.ones((11, 11), np.float32)
    costs[1:10, 5] = 50.0  # an expensive wall with cheap cells at both ends
    plain = rmbcore.plan(grid, (5, 0), (5, 10), algorithm="astar")
    weighted = rmbcore.plan(grid, (5, 0), (5, 10), algorithm="astar", costs=costs)
    assert plain.cost == pytest.approx(10.0)
    assert weighted.cost > plain.cost  # a detour in length ...
    assert weighted.weighted_cost < weighted_path_cost(plain.cells(), costs)  # ... that is cheaper
    assert not (costs[tuple(weighted.cells().T)] > 1).any()


def test_uniform_costs_of_one_give_exactly_the_unweighted_results() -> None:
    rng = np.random.default_rng(50)
    for _ in range(40):
        grid = random_grid(rng, (30, 35), 0.25)
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        ones = np.ones(grid.shape, np.float32)
        for algorithm, n in (("astar", 1), ("dijkstra", 1), ("rmb", 1), ("rmb", 3), ("rmb", 5), ("bfs", 1),
                             ("dfs", 1)):
            for diagonal in DIAGONALS:
                # The indexed OPEN list: the default (auto) runs another exact search over costs.
                a = rmbcore.plan(grid, start, goal, algorithm=algorithm, n=n, diagonal=diagonal, open_list="indexed")
                b = rmbcore.plan(grid, start, goal, algorithm=algorithm, n=n, diagonal=diagonal, costs=ones,
                                 open_list="indexed")
                where = (algorithm, n, diagonal, start, goal)
                assert a.status == b.status, where
                assert np.array_equal(a.path, b.path), where
                assert (a.expanded, a.generated, a.checked) == (b.expanded, b.generated, b.checked), where
                if a.found:
                    assert a.cost == b.cost, where
                    assert b.weighted_cost == pytest.approx(a.cost, rel=1e-6), where


def test_bfs_and_dfs_ignore_costs() -> None:
    rng = np.random.default_rng(60)
    grid = random_grid(rng, (25, 25), 0.2)
    start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
    costs = random_costs(rng, grid.shape, "noise")
    for algorithm in ("bfs", "dfs"):
        a = rmbcore.plan(grid, start, goal, algorithm=algorithm)
        b = rmbcore.plan(grid, start, goal, algorithm=algorithm, costs=costs)
        assert a.status == b.status and np.array_equal(a.path, b.path) and a.expanded == b.expanded


def test_jps_refuses_costs() -> None:
    grid = np.zeros((5, 5), bool)
    with pytest.raises(InvalidOptionError, match="jps"):
        rmbcore.plan(grid, (0, 0), (4, 4), algorithm="jps", costs=np.ones((5, 5), np.float32))


def test_dtypes_views_and_copies() -> None:
    rng = np.random.default_rng(70)
    grid = random_grid(rng, (20, 30), 0.2)
    start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
    levels = rng.integers(1, 6, size=grid.shape)
    reference = rmbcore.plan(grid, start, goal, algorithm="astar", costs=levels.astype(np.float32))
    for costs in (levels.astype(np.uint8), levels.astype(np.int64), levels.astype(np.float64),
                  np.asfortranarray(levels.astype(np.float32)), levels.astype(np.float32)[:, ::1].tolist()):
        r = rmbcore.plan(grid, start, goal, algorithm="astar", costs=costs)
        assert r.status == reference.status and r.weighted_cost == reference.weighted_cost
    f32 = levels.astype(np.float32)
    assert rmbcore.Planner(grid, costs=f32).costs is f32  # viewed, not copied
    assert rmbcore.Planner(grid, costs=levels).costs.dtype == np.float32


def test_planner_and_plan_many_agree_with_plan() -> None:
    rng = np.random.default_rng(80)
    grid = random_grid(rng, (40, 40), 0.2)
    costs = random_costs(rng, grid.shape)
    starts = [random_free_cell(rng, grid) for _ in range(12)]
    goals = [random_free_cell(rng, grid) for _ in range(12)]
    planner = rmbcore.Planner(grid, costs=costs)
    many = rmbcore.plan_many(grid, starts, goals, algorithm="rmb", n=3, threads=2, costs=costs)
    for s, g, m in zip(starts, goals, many):
        one = rmbcore.plan(grid, s, g, algorithm="rmb", n=3, costs=costs)
        again = planner.plan(s, g, algorithm="rmb", n=3)
        for r in (m, again):
            assert r.status == one.status and np.array_equal(r.path, one.path)
            assert r.weighted_cost == one.weighted_cost and r.expanded == one.expanded


def test_costs_with_a_robot_radius_and_a_costmap() -> None:
    grid = np.zeros((30, 30), bool)
    grid[10:20, 14:16] = True
    cm = rmbcore.costmap(grid, inscribed_radius=1.5, inflation_radius=6, cost_scaling_factor=0.5)
    blocked, costs = rmbcore.traversal_costs(cm, cost_travel_multiplier=4.0)
    r = rmbcore.plan(blocked, (15, 2), (15, 27), algorithm="astar", costs=costs)
    plain = rmbcore.plan(grid, (15, 2), (15, 27), algorithm="astar", robot_radius=1.5)
    assert r.found and plain.found
    clearance = rmbcore.costmaps.inflation.distance_transform(grid)
    on_r, on_plain = r.cells(), plain.cells()
    # Over the costmap the path keeps farther from the wall than the occupancy-only one.
    assert clearance[tuple(on_r.T)].mean() > clearance[tuple(on_plain.T)].mean()
    # robot_radius and costs together: inflate first, costs at the inflated cells are ignored.
    both = rmbcore.plan(grid, (15, 2), (15, 27), algorithm="astar", robot_radius=1.5, costs=costs)
    assert both.found and clearance[tuple(both.cells().T)].min() > 1.5


def test_bad_cost_arrays_are_typed_errors_naming_the_value() -> None:
    grid = np.zeros((4, 5), bool)
    grid[0, 4] = True
    ok = np.ones((4, 5), np.float32)

    def plan(costs):
        return rmbcore.plan(grid, (3, 0), (0, 0), algorithm="astar", costs=costs)

    with pytest.raises(InvalidOptionError, match=r"costs has shape \(5, 4\), the grid has shape \(4, 5\)"):
        plan(ok.T.copy())
    with pytest.raises(InvalidOptionError, match=r"costs has shape \(20,\)"):
        plan(ok.ravel())
    for value, text in ((math.nan, "NaN"), (-2.0, r"-2\.0, below 1"), (0.5, r"0\.5, below 1"),
                        (0.0, r"0\.0, below 1"), (math.inf, "inf, not finite"),
                        (1e39, r"1e\+39, not finite in float32")):
        bad = ok.astype(np.float64)
        bad[2, 3] = value
        with pytest.raises(InvalidOptionError, match=r"costs\[2, 3\] is " + text):
            plan(bad)
    with pytest.raises(InvalidOptionError, match=r"costs\[1, 1\] is 0, below 1.*traversal_costs"):
        u8 = np.ones((4, 5), np.uint8)
        u8[1, 1] = 0
        plan(u8)
    for bad in (np.ones((4, 5), bool), np.full((4, 5), "a"), np.ones((4, 5), complex), [[object()] * 5] * 4):
        with pytest.raises(TypeError, match="costs must be"):
            plan(bad)
    # Values at obstacle cells are ignored, inf and NaN included (pyastar2d marks obstacles with inf).
    at_obstacle = ok.copy()
    at_obstacle[0, 4] = np.inf
    assert plan(at_obstacle).found
    at_obstacle[0, 4] = np.nan
    assert plan(at_obstacle).found
    with pytest.raises(InvalidOptionError, match=r"costs\[2, 3\]"):
        rmbcore.Planner(grid, costs=np.where(np.arange(20).reshape(4, 5) == 13, 0.0, 1.0))
    with pytest.raises(InvalidOptionError, match=r"costs\[2, 3\]"):
        rmbcore.plan_many(grid, [(3, 0)], [(0, 0)], costs=np.where(np.arange(20).reshape(4, 5) == 13, 0.0, 1.0))


def test_start_or_goal_on_a_lethal_cell() -> None:
    grid = np.zeros((9, 9), bool)
    grid[4, 4] = True
    cm = rmbcore.costmap(grid, inscribed_radius=1, inflation_radius=3, cost_scaling_factor=1)
    blocked, costs = rmbcore.traversal_costs(cm)
    with pytest.raises(BlockedCellError, match=r"goal \(4, 4\) is an obstacle"):
        rmbcore.plan(blocked, (0, 0), (4, 4), costs=costs)
    with pytest.raises(BlockedCellError, match=r"start \(4, 5\) is an obstacle"):  # inscribed
        rmbcore.plan(blocked, (4, 5), (0, 0), costs=costs)
    with pytest.raises(BlockedCellError, match=r"query 1: start \(3, 4\)"):
        rmbcore.plan_many(blocked, [(0, 0), (3, 4)], [(8, 8), (0, 0)], costs=costs)
