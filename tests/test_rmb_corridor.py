"""RMB with its corridor search (``corridor=r``, docs/design.md §4): against the weighted scipy
oracle (tests/oracle.py) on seeded grids and the three diagonal rules — never below the optimum,
found iff reachable, never worse than RMB's own path, the optimum itself once the corridor covers
the grid — and the option's typed errors naming the value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, optimal_costs, random_costs, random_free_cell, random_grid, weighted_path_cost
from rmbcore.errors import InvalidOptionError

pytest.importorskip("scipy.sparse.csgraph")

DIAGONALS = ("no_corner_cut", "allow", "never")
REL = 1e-5  # float32 costs summed in the search's order against a float64 oracle


def _queries(seed: int, maps: int, diagonal: str, uniform: bool = False):
    rng = np.random.default_rng(seed)
    for trial in range(maps):
        shape = tuple(int(v) for v in rng.integers(4, 40, size=2))
        grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.4)))
        if grid.all():
            grid[0, 0] = False
        costs = None if uniform else random_costs(rng, shape)
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        best = float(optimal_costs(grid, start, diagonal, costs)[goal])
        planner = rmbcore.Planner(grid) if uniform else rmbcore.Planner(grid, costs=costs)
        yield trial, grid, costs, planner, start, goal, best


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_corridor_never_below_the_optimum_never_worse_than_rmb_found_iff_reachable(diagonal: str) -> None:
    checked = unreachable = improved = 0
    for trial, grid, costs, planner, start, goal, best in _queries(70 + DIAGONALS.index(diagonal), 120, diagonal):
        for n, successors in ((3, "openings"), (2, "paper"), (5, "openings")):
            alone = planner.plan(start, goal, algorithm="rmb", n=n, diagonal=diagonal, successors=successors)
            for radius in (1, 2, 4):
                r = planner.plan(start, goal, algorithm="rmb", n=n, diagonal=diagonal, successors=successors,
                                 corridor=radius)
                where = (trial, grid.shape, start, goal, n, successors, radius)
                if math.isinf(best):
                    assert r.status == "no_path" and math.isinf(r.weighted_cost), where
                    unreachable += 1
                    continue
                assert r.found, where
                cells = r.cells()
                assert_legal_path(grid, cells, start, goal, diagonal)
                assert weighted_path_cost(cells, costs) == pytest.approx(r.weighted_cost, rel=REL), where
                assert r.weighted_cost >= best * (1 - REL), where
                assert r.weighted_cost <= alone.weighted_cost * (1 + REL), where
                improved += r.weighted_cost < alone.weighted_cost * (1 - 1e-4)
                checked += 1
    assert checked > 900 and unreachable > 0 and improved > 50


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_a_corridor_covering_the_grid_gives_the_optimum(diagonal: str) -> None:
    checked = 0
    for uniform in (False, True):
        seed = 80 + DIAGONALS.index(diagonal) + 10 * uniform
        for trial, grid, _, planner, start, goal, best in _queries(seed, 80, diagonal, uniform):
            r = planner.plan(start, goal, algorithm="rmb", diagonal=diagonal, corridor=max(grid.shape))
            where = (trial, grid.shape, start, goal, uniform)
            if math.isinf(best):
                assert r.status == "no_path", where
                continue
            assert r.found, where
            assert r.weighted_cost == pytest.approx(best, rel=REL), where
            assert_legal_path(grid, r.cells(), start, goal, diagonal)
            checked += 1
    assert checked > 100


def test_corridor_over_a_costmap_planner_matches_the_oracle() -> None:
    rng = np.random.default_rng(91)
    checked = 0
    for trial in range(25):
        shape = tuple(int(v) for v in rng.integers(20, 60, size=2))
        occupancy = random_grid(rng, shape, float(rng.uniform(0.05, 0.35)))
        codes = rmbcore.costmap(occupancy, inscribed_radius=0.5, inflation_radius=4, cost_scaling_factor=0.7).values
        blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=4.0)
        if blocked.all():
            continue
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.0)
        start, goal = random_free_cell(rng, blocked), random_free_cell(rng, blocked)
        best = float(optimal_costs(blocked, start, "no_corner_cut", costs)[goal])
        alone = planner.plan(start, goal, algorithm="rmb")
        for radius in (1, 3, max(shape)):
            r = planner.plan(start, goal, algorithm="rmb", corridor=radius)
            where = (trial, shape, start, goal, radius)
            if math.isinf(best):
                assert r.status == "no_path", where
                continue
            assert r.found, where
            assert_legal_path(blocked, r.cells(), start, goal, "no_corner_cut")
            assert best * (1 - REL) <= r.weighted_cost <= alone.weighted_cost * (1 + REL), where
            if radius == max(shape):
                assert r.weighted_cost == pytest.approx(best, rel=REL), where
            checked += 1
    assert checked > 40


def test_corridor_zero_is_rmb_alone_and_the_default() -> None:
    rng = np.random.default_rng(5)
    grid = random_grid(rng, (30, 30), 0.25)
    costs = random_costs(rng, (30, 30))
    planner = rmbcore.Planner(grid, costs=costs)
    assert rmbcore.registry.OPTIONS["corridor"].default == 0
    for _ in range(20):
        s, g = random_free_cell(rng, grid), random_free_cell(rng, grid)
        a, b = planner.plan(s, g, algorithm="rmb"), planner.plan(s, g, algorithm="rmb", corridor=0)
        assert a.status == b.status and a.expanded == b.expanded
        assert np.array_equal(a.path, b.path)


def test_corridor_with_bounds_keeps_rmbs_path_or_stops() -> None:
    rng = np.random.default_rng(6)
    grid = random_grid(rng, (40, 40), 0.1)
    grid[0, :] = grid[:, 0] = grid[-1, :] = False
    costs = random_costs(rng, (40, 40))
    planner = rmbcore.Planner(grid, costs=costs)
    s, g = (0, 0), (39, 39)
    alone = planner.plan(s, g, algorithm="rmb")
    assert alone.found
    # A bound RMB's search stays within but the two searches together exceed: RMB's path stands.
    r = planner.plan(s, g, algorithm="rmb", corridor=2, max_expansions=alone.expanded + 1)
    assert r.found and r.weighted_cost == pytest.approx(alone.weighted_cost)
    r = planner.plan(s, g, algorithm="rmb", corridor=2, max_expansions=1)
    assert r.status == "expansion_limit" and not r.found


@pytest.mark.parametrize(
    ("value", "error", "text"),
    [(-1, InvalidOptionError, "-1"), (10**7, InvalidOptionError, "10000000"), (1.5, TypeError, "1.5"),
     (True, TypeError, "True"), ("2", TypeError, "2")],
)
def test_corridor_errors_are_typed_and_name_the_value(value, error, text) -> None:
    grid = np.zeros((5, 5), bool)
    with pytest.raises(error, match="corridor") as raised:
        rmbcore.plan(grid, (0, 0), (4, 4), corridor=value)
    assert text in str(raised.value)
    with pytest.raises(error, match="corridor"):
        rmbcore.Planner(grid).plan((0, 0), (4, 4), corridor=value)


def test_corridor_is_in_the_registry() -> None:
    row = rmbcore.registry.OPTIONS["corridor"]
    assert (row.kind, row.default, row.min) == ("integer", 0, 0) and row.max >= 1000
    assert rmbcore.planners()["rmb"].uses("corridor")
    assert not rmbcore.planners()["astar"].uses("corridor")


def test_corridor_never_reports_more_than_rmbs_own_path_on_the_empty_5_by_20_grid() -> None:
    # The README's `assert near.weighted_cost <= r.weighted_cost`, exactly (no tolerance), for every goal.
    grid = np.zeros((5, 20), bool)
    planner = rmbcore.Planner(grid)
    for goal in np.ndindex(grid.shape):
        for radius in (1, 2, 3):
            alone = planner.plan((0, 0), goal, algorithm="rmb", n=3)
            near = planner.plan((0, 0), goal, algorithm="rmb", n=3, corridor=radius)
            assert near.found and near.weighted_cost <= alone.weighted_cost, (goal, radius)


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_corridor_never_reports_more_than_rmbs_own_path_on_random_queries(diagonal: str) -> None:
    # Exactly: the corridor's optimum is searched over the search's sums, the result reports another sum of
    # the same moves; the path returned is whichever reports less (docs/design.md §4).
    checked = 0
    for uniform in (True, False):
        seed = 90 + DIAGONALS.index(diagonal) + 10 * uniform
        for trial, _, _, planner, start, goal, best in _queries(seed, 150, diagonal, uniform):
            if math.isinf(best):
                continue
            for n in (2, 3, 5):
                alone = planner.plan(start, goal, algorithm="rmb", n=n, diagonal=diagonal)
                for radius in (1, 2):
                    near = planner.plan(start, goal, algorithm="rmb", n=n, diagonal=diagonal, corridor=radius)
                    assert near.weighted_cost <= alone.weighted_cost, (trial, uniform, start, goal, n, radius)
                    checked += 1
    assert checked > 1200
