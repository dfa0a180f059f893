"""Bounded search: ``max_expansions`` and ``time_limit`` on every planner.

A bound too small for the query stops the search with its own status and no
path; a bound large enough changes nothing (the optimal planners still match
the scipy oracle). The grid is large enough that every planner needs more
than the core's 1024-expansion checkpoint interval.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import optimal_costs
from rmbcore import InvalidOptionError
from rmbcore.planning.options import make_options

ALGORITHMS = list(rmbcore.ALGORITHMS)
OPTIMAL = ("astar", "dijkstra", "jps", "jps_plus")
START, GOAL = (0, 0), (399, 399)


@pytest.fixture(scope="module")
def pillars() -> np.ndarray:
    grid = np.random.default_rng(7).random((400, 400)) < 0.12
    grid[START] = grid[GOAL] = False
    return grid


@pytest.fixture(scope="module")
def optimum(pillars) -> float:
    return float(optimal_costs(pillars, START, "no_corner_cut")[GOAL])


def assert_stopped(result, status: str) -> None:
    assert result.status == status
    assert not result and not result.found
    assert result.path.shape == (0, 2)
    assert math.isinf(result.cost) and math.isinf(result.weighted_cost)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_tiny_expansion_bound_stops_the_search(pillars, algorithm):
    r = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm, max_expansions=5)
    assert_stopped(r, "expansion_limit")
    assert r.expanded == 5


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_the_expansion_bound_is_exact(pillars, algorithm):
    full = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm)
    assert full.found and full.expanded > 1024
    # The goal is taken after `expanded` expansions: that bound suffices, one fewer does not.
    just = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm, max_expansions=full.expanded)
    assert just.found and just.cost == full.cost and just.path.tolist() == full.path.tolist()
    short = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm, max_expansions=full.expanded - 1)
    assert_stopped(short, "expansion_limit")
    assert short.expanded == full.expanded - 1


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_tiny_time_limit_stops_the_search(pillars, algorithm):
    # 1 ns has passed by the first checkpoint after 1024 expansions, whatever the machine.
    r = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm, time_limit=1e-9)
    assert_stopped(r, "time_limit")
    assert r.expanded <= 1024


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_generous_bounds_change_nothing(pillars, optimum, algorithm):
    full = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm)
    bounded = rmbcore.plan(pillars, START, GOAL, algorithm=algorithm, max_expansions=10**9, time_limit=3600.0)
    assert bounded.found
    assert bounded.path.tolist() == full.path.tolist() and bounded.expanded == full.expanded
    if algorithm in OPTIMAL:
        assert bounded.cost == pytest.approx(optimum, rel=1e-9)
    else:
        assert bounded.cost >= optimum - 1e-9
    assert bounded.options["max_expansions"] == 10**9 and bounded.options["time_limit"] == 3600.0
    assert full.options["max_expansions"] is None and full.options["time_limit"] is None


def test_planner_and_plan_many_take_the_bounds(pillars, optimum):
    planner = rmbcore.Planner(pillars)
    assert_stopped(planner.plan(START, GOAL, algorithm="jps", max_expansions=3), "expansion_limit")
    assert planner.plan(START, GOAL, algorithm="jps", max_expansions=10**6).cost == pytest.approx(optimum)
    assert_stopped(planner.plan(START, GOAL, algorithm="astar", time_limit=1e-9), "time_limit")
    starts, goals = [START, (0, 1), START], [GOAL, (0, 2), GOAL]
    results = rmbcore.plan_many(pillars, starts, goals, algorithm="astar", max_expansions=100, threads=2)
    assert [r.status for r in results] == ["expansion_limit", "found", "expansion_limit"]
    results = rmbcore.plan_many(pillars, starts, goals, algorithm="astar", time_limit=3600, threads=2)
    assert results[0].cost == pytest.approx(optimum) and results[1].cost == 1.0


@pytest.mark.parametrize("name, value", [
    ("max_expansions", "5"), ("max_expansions", 5.0), ("max_expansions", True), ("max_expansions", [5]),
    ("time_limit", "1"), ("time_limit", True), ("time_limit", 1j),
])
def test_a_bound_of_the_wrong_type_is_a_type_error(name, value):
    with pytest.raises(TypeError, match=name):
        rmbcore.plan(np.zeros((3, 3)), (0, 0), (2, 2), **{name: value})


@pytest.mark.parametrize("name, value", [
    ("max_expansions", 0), ("max_expansions", -1), ("max_expansions", 2**63), ("max_expansions", np.int64(-5)),
    ("time_limit", 0), ("time_limit", -1.0), ("time_limit", math.nan), ("time_limit", -math.inf),
])
def test_a_bad_bound_is_refused_by_name(name, value):
    with pytest.raises(InvalidOptionError, match=name):
        rmbcore.plan(np.zeros((3, 3)), (0, 0), (2, 2), **{name: value})
    with pytest.raises(InvalidOptionError, match=name):
        rmbcore.Planner(np.zeros((3, 3))).plan((0, 0), (2, 2), **{name: value})
    with pytest.raises(InvalidOptionError, match=name):
        rmbcore.plan_many(np.zeros((3, 3)), [(0, 0)], [(2, 2)], **{name: value})


def test_no_bound_in_python_is_no_bound_in_the_core():
    options = make_options(max_expansions=None, time_limit=math.inf)
    assert options.max_expansions == 0 and options.time_limit_s == math.inf
    r = rmbcore.plan(np.zeros((50, 50)), (0, 0), (49, 49), algorithm="dijkstra", time_limit=math.inf)
    assert r.found and r.expanded > 0


@pytest.mark.parametrize("algorithm", list(rmbcore.ALGORITHMS))
def test_a_token_cancelled_before_the_call_runs_no_search(algorithm):
    # Nothing is built or searched, not even for a start that is the goal.
    token = rmbcore.CancelToken()
    token.cancel()
    planner = rmbcore.Planner(np.zeros((300, 300), bool))
    for start, goal in (((0, 0), (299, 299)), ((5, 5), (5, 5))):
        r = planner.plan(start, goal, algorithm=algorithm, cancel=token)
        assert (r.status, r.found, r.expanded, r.generated) == ("cancelled", False, 0, 0)
    [r] = rmbcore.plan_many(np.zeros((50, 50), bool), [(0, 0)], [(0, 0)], algorithm=algorithm, cancel=token)
    assert r.status == "cancelled"
    # The bad-input contract comes first: a blocked start is still an error.
    with pytest.raises(rmbcore.BlockedCellError):
        rmbcore.plan(np.ones((3, 3), bool), (0, 0), (2, 2), algorithm=algorithm, cancel=token)
