"""Weighted A* (``weight >= 1``: f = g + weight * h) for astar and rmb.

The bound checked is the textbook one: with a consistent heuristic, weighted
A* returns a path no longer than ``weight`` times the optimum. The optimum
comes from the scipy.sparse.csgraph oracle, not from rmbcore.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, optimal_costs, random_free_cell, random_grid

WEIGHTS = (1.0, 1.2, 1.5, 2.0, 3.0, 8.0)


@pytest.mark.parametrize("diagonal", ["no_corner_cut", "allow", "never"])
def test_astar_cost_within_weight_times_optimal(diagonal: str) -> None:
    rng = np.random.default_rng({"no_corner_cut": 1, "allow": 2, "never": 3}[diagonal])
    checked = 0
    for trial in range(70):
        shape = tuple(int(v) for v in rng.integers(5, 50, size=2))
        grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.4)))
        if grid.all():
            continue
        start = random_free_cell(rng, grid)
        costs = optimal_costs(grid, start, diagonal)
        planner = rmbcore.Planner(grid)
        for _ in range(2):
            goal = random_free_cell(rng, grid)
            heuristic = ("euclidean", "octile")[trial % 2]
            for weight in WEIGHTS:
                r = planner.plan(start, goal, algorithm="astar", weight=weight, heuristic=heuristic,
                                 diagonal=diagonal)
                where = (trial, shape, start, goal, weight, heuristic)
                if math.isinf(costs[goal]):
                    assert r.status == "no_path", where
                    continue
                assert r.found, where
                assert r.cost >= costs[goal] - 1e-9, where  # never shorter than the optimum
                assert r.cost <= weight * costs[goal] + 1e-9, where
                if weight == 1.0:
                    assert r.cost == pytest.approx(costs[goal], abs=1e-9), where
                assert_legal_path(grid, r.cells(), start, goal, diagonal)
                checked += 1
    assert checked > 300


def test_weight_one_is_plain_astar() -> None:
    rng = np.random.default_rng(4)
    for _ in range(40):
        grid = random_grid(rng, (30, 40), 0.25)
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        for algorithm in ("astar", "rmb"):
            default = rmbcore.plan(grid, start, goal, algorithm=algorithm)
            one = rmbcore.plan(grid, start, goal, algorithm=algorithm, weight=1.0)
            assert (one.status, one.path.tolist(), one.expanded, one.generated, one.checked) == (
                default.status, default.path.tolist(), default.expanded, default.generated, default.checked)


def test_weight_cuts_expansions_on_open_maps() -> None:
    # Not per query (weighted A* may expand more on some), but over many queries
    # on maps of scattered single obstacles a large weight searches far less.
    rng = np.random.default_rng(9)
    totals = {1.0: 0, 3.0: 0}
    for _ in range(30):
        grid = rng.random((80, 80)) < 0.1
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        for weight in totals:
            totals[weight] += rmbcore.plan(grid, start, goal, algorithm="astar", weight=weight).expanded
    assert totals[3.0] < 0.5 * totals[1.0], totals


def test_rmb_accepts_weight_and_stays_legal() -> None:
    rng = np.random.default_rng(12)
    for _ in range(40):
        grid = random_grid(rng, (40, 40), 0.2)
        start = random_free_cell(rng, grid)
        costs = optimal_costs(grid, start, "no_corner_cut")
        goal = random_free_cell(rng, grid)
        r = rmbcore.plan(grid, start, goal, algorithm="rmb", n=3, weight=2.0)
        assert r.options["weight"] == 2.0
        if math.isinf(costs[goal]):
            assert r.status == "no_path"
        else:
            assert r.found and r.cost >= costs[goal] - 1e-9  # complete RMB finds a path, never below optimum
            assert_legal_path(grid, r.cells(), start, goal, "no_corner_cut")


@pytest.mark.parametrize("weight", [0.5, 0.999, -1.0, math.inf, math.nan])
def test_bad_weights_are_refused_naming_the_value(weight: float) -> None:
    with pytest.raises(rmbcore.InvalidOptionError, match="weight"):
        rmbcore.plan(np.zeros((3, 3)), (0, 0), (2, 2), algorithm="astar", weight=weight)


def test_non_numeric_weight_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="weight"):
        rmbcore.plan(np.zeros((3, 3)), (0, 0), (2, 2), algorithm="astar", weight="2")
