"""Planning over nav2 costmap codes (``Planner.from_costmap``), the radix OPEN list, and costs a Planner owns.

Every queue (``open_list`` heap and radix) and cost representation (float32 costs, uint8 codes) is
checked against a scipy.sparse.csgraph oracle on the weighted graph of ``traversal_costs`` (which the
oracle builds itself, tests/oracle.py); uint8 codes must give exactly the results of the equivalent
float costs; an updated costmap or window exactly those of a fresh Planner; and costs changed in
place behind a Planner must not change its answers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, optimal_costs, random_free_cell, random_grid, weighted_path_cost
from rmbcore.errors import BlockedCellError, InvalidOptionError, OutOfGridError

pytest.importorskip("scipy.sparse.csgraph")

DIAGONALS = ("no_corner_cut", "allow", "never")
REL = 1e-5  # float32 costs summed in the search's order against a float64 oracle


def random_codes(rng: np.random.Generator, shape) -> np.ndarray:
    """nav2 codes: an inflated costmap of random obstacles, plus noise codes, inscribed and unknown cells."""
    grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.3)))
    codes = rmbcore.costmap(grid, inscribed_radius=float(rng.uniform(0, 1.2)), inflation_radius=4.0,
                            cost_scaling_factor=float(rng.uniform(0.2, 1.5))).values.copy()
    noise = rng.random(shape) < 0.15
    codes[noise & (codes < 253)] = rng.integers(0, 253, size=int((noise & (codes < 253)).sum()))
    codes[rng.random(shape) < 0.03] = 255
    return codes


def _free_pair(rng, blocked):
    if blocked.all():
        return None
    return random_free_cell(rng, blocked), random_free_cell(rng, blocked)


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_every_queue_and_cost_representation_is_optimal(diagonal: str) -> None:
    rng = np.random.default_rng(170 + DIAGONALS.index(diagonal))
    checked = 0
    for trial in range(110):
        shape = tuple(int(v) for v in rng.integers(4, 36, size=2))
        codes = random_codes(rng, shape)
        multiplier = float(rng.choice([0.0, 2.0, 4.032, 30.0]))
        unknown = ["blocked", "free", int(rng.integers(0, 253))][trial % 3]
        blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=multiplier, unknown=unknown)
        pair = _free_pair(rng, blocked)
        if pair is None:
            continue
        start, goal = pair
        best = float(optimal_costs(blocked, start, diagonal, costs)[goal])
        planners = {"floats": rmbcore.Planner(blocked, costs),
                    "codes": rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier, unknown=unknown)}
        for name, planner in planners.items():
            for algorithm in ("astar", "dijkstra"):
                for open_list in rmbcore.OPEN_LISTS:
                    r = planner.plan(start, goal, algorithm=algorithm, diagonal=diagonal, open_list=open_list)
                    where = (trial, name, algorithm, open_list, start, goal)
                    if math.isinf(best):
                        assert r.status == "no_path", where
                        continue
                    assert r.found, where
                    assert r.weighted_cost == pytest.approx(best, rel=REL), where
                    cells = r.cells()
                    assert_legal_path(blocked, cells, start, goal, diagonal)
                    assert weighted_path_cost(cells, costs) == pytest.approx(r.weighted_cost, rel=REL), where
                    checked += 1
    assert checked > 600


def test_codes_give_exactly_the_results_of_the_equivalent_float_costs() -> None:
    rng = np.random.default_rng(171)
    compared = 0
    for trial in range(60):
        codes = random_codes(rng, tuple(int(v) for v in rng.integers(5, 40, size=2)))
        multiplier = float(rng.choice([1.0, 2.0, 4.032]))
        unknown = ["blocked", "free", 100][trial % 3]
        blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=multiplier, unknown=unknown)
        pair = _free_pair(rng, blocked)
        if pair is None:
            continue
        floats = rmbcore.Planner(blocked, costs)
        coded = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier, unknown=unknown)
        for diagonal in DIAGONALS:
            for options in ({"algorithm": "astar"}, {"algorithm": "dijkstra"}, {"algorithm": "rmb", "n": 1},
                            {"algorithm": "rmb", "n": 3}, {"algorithm": "rmb", "n": 4, "successors": "paper"},
                            {"algorithm": "astar", "open_list": "radix"},
                            {"algorithm": "dijkstra", "open_list": "radix"},
                            {"algorithm": "astar", "weight": 1.5}):
                a = floats.plan(*pair, diagonal=diagonal, **options)
                b = coded.plan(*pair, diagonal=diagonal, **options)
                where = (trial, diagonal, options)
                assert a.status == b.status, where
                assert np.array_equal(a.path, b.path), where
                assert (a.expanded, a.generated, a.checked) == (b.expanded, b.generated, b.checked), where
                assert a.weighted_cost == b.weighted_cost or (math.isinf(a.weighted_cost) and not b.found), where
                compared += 1
    assert compared > 1000


def _same(a, b) -> bool:
    return (a.status == b.status and np.array_equal(a.path, b.path) and a.expanded == b.expanded
            and (a.weighted_cost == b.weighted_cost or not a.found))


def test_an_updated_costmap_or_window_plans_as_a_fresh_planner() -> None:
    rng = np.random.default_rng(172)
    for trial in range(40):
        shape = tuple(int(v) for v in rng.integers(6, 40, size=2))
        codes = random_codes(rng, shape)
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
        for step in range(4):
            changed = codes.copy()
            if step % 2 == 0:
                changed = random_codes(rng, shape)
                planner.update_costmap(changed)
            else:
                r0, c0 = (int(rng.integers(0, s)) for s in shape)
                h, w = int(rng.integers(1, shape[0] - r0 + 1)), int(rng.integers(1, shape[1] - c0 + 1))
                window = random_codes(rng, (h, w))
                changed[r0:r0 + h, c0:c0 + w] = window
                planner.update_costmap(window, origin=(r0, c0))
            codes = changed
            fresh = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
            blocked = rmbcore.traversal_costs(codes).grid
            assert np.array_equal(planner.costmap_codes(), fresh.costmap_codes())
            for _ in range(3):
                pair = _free_pair(rng, blocked)
                if pair is None:
                    break
                for options in ({"algorithm": "astar"}, {"algorithm": "dijkstra", "open_list": "radix"},
                                {"algorithm": "rmb", "n": 3}):
                    assert _same(planner.plan(*pair, **options), fresh.plan(*pair, **options)), (trial, step)


def test_a_costmap_planner_owns_its_codes() -> None:
    codes = np.zeros((7, 9), np.uint8)
    codes[1:6, 4] = 254
    planner = rmbcore.Planner.from_costmap(codes)
    before = planner.plan((3, 0), (3, 8), algorithm="astar")
    codes[:, 4] = 254                      # a full wall, in the caller's array only
    after = planner.plan((3, 0), (3, 8), algorithm="astar")
    assert after.found and _same(before, after)
    planner.update_costmap(codes)          # handed over: now the wall is there
    assert planner.plan((3, 0), (3, 8), algorithm="astar").status == "no_path"
    planner.update_costmap(np.zeros((1, 1), np.uint8), origin=(0, 4))
    r = planner.plan((3, 0), (3, 8), algorithm="astar")
    assert r.found and [0, 4] in r.cells().tolist()


@pytest.mark.parametrize("bad", [-1.0, 0.0, -np.inf, np.nan, 0.5])
def test_costs_changed_in_place_behind_a_planner_change_nothing(bad: float) -> None:
    rng = np.random.default_rng(173)
    grid = random_grid(rng, (30, 40), 0.2)
    costs = (1 + 3 * rng.random(grid.shape)).astype(np.float32)
    planner = rmbcore.Planner(grid, costs)
    start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
    best = float(optimal_costs(grid, start, "no_corner_cut", costs)[goal])
    before = {a: planner.plan(start, goal, algorithm=a) for a in ("astar", "dijkstra", "rmb")}
    costs[...] = bad
    for algorithm, r0 in before.items():
        r = planner.plan(start, goal, algorithm=algorithm)
        assert _same(r0, r), algorithm
        if r.found:
            assert r.weighted_cost >= best * (1 - REL) and r.weighted_cost > 0, algorithm
            if algorithm != "rmb":
                assert r.weighted_cost == pytest.approx(best, rel=REL)
    # New costs go in explicitly, validated.
    with pytest.raises(InvalidOptionError, match="costs"):
        planner.update_costs(costs)
    planner.update_costs(np.full(grid.shape, 2.0, np.float32))
    r = planner.plan(start, goal, algorithm="astar")
    assert r.weighted_cost == pytest.approx(2 * optimal_costs(grid, start, "no_corner_cut")[goal], rel=REL)


def test_costmap_planner_errors() -> None:
    codes = np.zeros((5, 6), np.uint8)
    codes[2, 2] = 254
    codes[0, 5] = 253
    planner = rmbcore.Planner.from_costmap(codes)
    with pytest.raises(BlockedCellError, match=r"start \(2, 2\)"):
        planner.plan((2, 2), (0, 0))
    with pytest.raises(BlockedCellError, match=r"goal \(0, 5\)"):
        planner.plan((0, 0), (0, 5))
    with pytest.raises(OutOfGridError, match=r"\(5, 0\)"):
        planner.plan((5, 0), (0, 0))
    with pytest.raises(InvalidOptionError, match=r"does not fit"):
        planner.update_costmap(np.zeros((2, 2), np.uint8), origin=(4, 0))
    with pytest.raises(OutOfGridError, match=r"origin \(-1, 0\) is outside the costmap"):
        planner.update_costmap(np.zeros((1, 1), np.uint8), origin=(-1, 0))
    with pytest.raises(InvalidOptionError, match=r"shape \(4, 6\)"):
        planner.update_costmap(np.zeros((4, 6), np.uint8))
    with pytest.raises(InvalidOptionError, match="not a code"):
        planner.update_costmap(np.full((5, 6), 300))
    with pytest.raises(TypeError, match="uint8"):
        rmbcore.Planner.from_costmap(np.zeros((3, 3), np.float32))
    with pytest.raises(InvalidOptionError, match="cost_travel_multiplier"):
        rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=-1)
    with pytest.raises(InvalidOptionError, match="unknown"):
        rmbcore.Planner.from_costmap(codes, unknown=253)
    with pytest.raises(InvalidOptionError, match="update_costmap needs"):
        rmbcore.Planner(np.zeros((3, 3))).update_costmap(np.zeros((3, 3), np.uint8))
    with pytest.raises(InvalidOptionError, match="jps"):
        planner.plan((0, 0), (4, 5), algorithm="jps")
    with pytest.raises(InvalidOptionError, match="radix"):
        planner.plan((0, 0), (4, 5), algorithm="rmb", open_list="radix")
    with pytest.raises(InvalidOptionError, match="weight"):
        planner.plan((0, 0), (4, 5), algorithm="astar", weight=2.0, open_list="radix")
    with pytest.raises(InvalidOptionError, match="open list"):
        planner.plan((0, 0), (4, 5), algorithm="astar", open_list="fibonacci")


def test_radix_open_list_without_costs_is_optimal() -> None:
    rng = np.random.default_rng(174)
    for _ in range(60):
        grid = random_grid(rng, tuple(int(v) for v in rng.integers(4, 40, size=2)), 0.25)
        if grid.all():
            continue
        start, goal = random_free_cell(rng, grid), random_free_cell(rng, grid)
        for diagonal in DIAGONALS:
            best = float(optimal_costs(grid, start, diagonal)[goal])
            for algorithm in ("astar", "dijkstra"):
                r = rmbcore.plan(grid, start, goal, algorithm=algorithm, diagonal=diagonal, open_list="radix")
                if math.isinf(best):
                    assert r.status == "no_path"
                else:
                    assert r.found and r.cost == pytest.approx(best, rel=1e-9)
