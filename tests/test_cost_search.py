"""The cost search (docs/design.md §6): astar and dijkstra over costs with ``open_list="radix"``.

Checked against the weighted scipy.sparse.csgraph oracle (tests/oracle.py) on seeded maps larger than
test_costmap_planner.py's, both heuristics, the three diagonal rules and multipliers whose keys fit the
bucket queue or do not (the radix heap then plans); codes and the equivalent float costs give the same
results, counters included; bounds stop it as they stop the other searches.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, optimal_costs, random_free_cell, weighted_path_cost
from test_costmap_planner import DIAGONALS, REL, random_codes

pytest.importorskip("scipy.sparse.csgraph")


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_cost_search_is_optimal_and_codes_equal_floats(diagonal: str) -> None:
    rng = np.random.default_rng(1700 + DIAGONALS.index(diagonal))
    checked = 0
    for trial in range(40):
        shape = tuple(int(v) for v in rng.integers(30, 90, size=2))
        codes = random_codes(rng, shape)
        # 1e4 and 1e6: more buckets than the queue takes, the radix heap plans instead.
        multiplier = float(rng.choice([0.0, 1.0, 4.032, 50.0, 1e4, 1e6]))
        blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=multiplier)
        if blocked.all():
            continue
        start = random_free_cell(rng, blocked)
        oracle = optimal_costs(blocked, start, diagonal, costs)
        coded = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier)
        floats = rmbcore.Planner(blocked, costs)
        for _ in range(3):
            goal = random_free_cell(rng, blocked)
            best = float(oracle[goal])
            for algorithm, heuristic in (("astar", "euclidean"), ("astar", "octile"), ("dijkstra", "euclidean")):
                options = {"algorithm": algorithm, "heuristic": heuristic, "diagonal": diagonal, "open_list": "radix"}
                a = coded.plan(start, goal, **options)
                b = floats.plan(start, goal, **options)
                where = (trial, multiplier, algorithm, heuristic, start, goal)
                assert a.status == b.status, where
                assert np.array_equal(a.path, b.path), where
                assert (a.expanded, a.generated, a.checked) == (b.expanded, b.generated, b.checked), where
                if math.isinf(best):
                    assert a.status == "no_path", where
                    continue
                assert a.found and a.weighted_cost == pytest.approx(best, rel=REL), where
                cells = a.cells()
                assert_legal_path(blocked, cells, start, goal, diagonal)
                assert weighted_path_cost(cells, costs) == pytest.approx(best, rel=REL), where
                checked += 1
    assert checked > 150


def test_cost_search_bounds_and_recorded_cells() -> None:
    rng = np.random.default_rng(1710)
    codes = random_codes(rng, (60, 70))
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
    blocked = planner.costmap_codes() >= 253
    pairs = ((random_free_cell(rng, blocked), random_free_cell(rng, blocked)) for _ in range(100))
    start, goal = next(p for p in pairs if (r := planner.plan(*p, algorithm="dijkstra", open_list="radix")).found
                       and r.expanded > 200)
    for algorithm in ("astar", "dijkstra"):
        full = planner.plan(start, goal, algorithm=algorithm, open_list="radix", record_expanded=True)
        assert full.found and full.expanded >= 10
        assert len(full.expanded_cells) == full.expanded
        assert not blocked[tuple(np.asarray(full.expanded_cells).T)].any()
        bounded = planner.plan(start, goal, algorithm=algorithm, open_list="radix", max_expansions=full.expanded // 2)
        assert bounded.status == "expansion_limit" and not bounded.found
        assert bounded.expanded == full.expanded // 2
        again = planner.plan(start, goal, algorithm=algorithm, open_list="radix")
        assert np.array_equal(again.path, full.path) and again.expanded == full.expanded


def test_a_costmap_over_the_flat_limit_plans_with_the_radix_heap() -> None:
    # One row of 2^22 + 1 cells: more than the flat state takes; the same query on a short row, the cost search.
    costs = np.array([0, 100, 200, 0, 50, 252, 7, 0], np.uint8)
    long_row = np.zeros((1, (1 << 22) + 1), np.uint8)
    long_row[0, :costs.size] = costs
    big = rmbcore.Planner.from_costmap(long_row, cost_travel_multiplier=4.032)
    small = rmbcore.Planner.from_costmap(costs[None, :].copy(), cost_travel_multiplier=4.032)
    for algorithm in ("astar", "dijkstra"):
        a = big.plan((0, 0), (0, 7), algorithm=algorithm, open_list="radix")
        b = small.plan((0, 0), (0, 7), algorithm=algorithm, open_list="radix")
        assert a.found and b.found and a.weighted_cost == b.weighted_cost
        expected = sum(float(np.float32(1 + 4.032 * c / 252)) for c in costs[1:])
        assert b.weighted_cost == pytest.approx(expected, rel=1e-12)


def test_an_updated_window_gives_the_cost_search_of_a_fresh_planner() -> None:
    rng = np.random.default_rng(1720)
    shape = (40, 50)
    codes = random_codes(rng, shape)
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
    for step in range(6):
        r0, c0 = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
        window = random_codes(rng, (int(rng.integers(1, shape[0] - r0 + 1)), int(rng.integers(1, shape[1] - c0 + 1))))
        codes = codes.copy()
        codes[r0:r0 + window.shape[0], c0:c0 + window.shape[1]] = window
        planner.update_costmap(window, origin=(r0, c0))
        fresh = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
        blocked = codes >= 253
        if blocked.all():
            continue
        for _ in range(3):
            start, goal = random_free_cell(rng, blocked), random_free_cell(rng, blocked)
            for algorithm in ("astar", "dijkstra"):
                a = planner.plan(start, goal, algorithm=algorithm, open_list="radix")
                b = fresh.plan(start, goal, algorithm=algorithm, open_list="radix")
                assert a.status == b.status and np.array_equal(a.path, b.path), (step, algorithm)
                assert a.expanded == b.expanded and (a.weighted_cost == b.weighted_cost or not a.found)


def _same_plan(a, b) -> bool:
    return (a.status == b.status and np.array_equal(a.path, b.path) and (a.expanded, a.generated, a.checked)
            == (b.expanded, b.generated, b.checked) and (a.weighted_cost == b.weighted_cost or not a.found))


@pytest.mark.parametrize("multiplier", [2894.0, 2895.0, 3000.0, 1e4, 1e5])
def test_large_multipliers_plan_over_codes_as_over_their_float_costs(multiplier: float) -> None:
    # Whether the bucket queue takes a map's keys depends on the costs its free cells can be entered at
    # (docs/design.md §6): the same rule for codes and floats, so the same engine, path and counters.
    # Codes capped at `top`: at these multipliers some caps fit the buckets and some do not; a window
    # update can raise the largest code or take it away.
    rng = np.random.default_rng(1730 + int(multiplier) % 97)
    compared = 0
    for trial in range(24):
        shape = tuple(int(v) for v in rng.integers(20, 60, size=2))
        top = int(rng.choice([0, 1, 20, 73, 200, 252]))
        codes = rng.integers(0, top + 1, size=shape).astype(np.uint8)
        codes[rng.random(shape) < 0.2] = 254
        codes[rng.random(shape) < 0.03] = 253
        coded = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier)
        for step in range(2):
            blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=multiplier)
            if blocked.all():
                break
            floats = rmbcore.Planner(blocked, costs)
            for _ in range(3):
                start, goal = random_free_cell(rng, blocked), random_free_cell(rng, blocked)
                for algorithm in ("astar", "dijkstra"):
                    a = coded.plan(start, goal, algorithm=algorithm, open_list="radix")
                    b = floats.plan(start, goal, algorithm=algorithm, open_list="radix")
                    assert _same_plan(a, b), (trial, step, top, algorithm, start, goal)
                    compared += 1
            # A window of other codes: the largest code may rise or vanish.
            r0, c0 = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
            h, w = int(rng.integers(1, shape[0] - r0 + 1)), int(rng.integers(1, shape[1] - c0 + 1))
            window = rng.integers(0, int(rng.choice([1, 73, 253])), size=(h, w)).astype(np.uint8)
            codes = codes.copy()
            codes[r0:r0 + h, c0:c0 + w] = window
            coded.update_costmap(window, origin=(r0, c0))
    assert compared > 150


def test_the_flat_limit_counts_the_cells_of_the_map_for_codes_and_floats() -> None:
    # A map of exactly cost_search_flat_max_cells (2^22) cells: codes and floats plan with one engine.
    codes = np.zeros((2048, 2048), np.uint8)
    rng = np.random.default_rng(1740)
    codes[:64, :64] = rng.integers(0, 253, size=(64, 64))
    codes[10:50, 30] = 254
    blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=4.032)
    coded = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
    floats = rmbcore.Planner(blocked, costs)
    for algorithm in ("astar", "dijkstra"):
        a = coded.plan((30, 2), (30, 60), algorithm=algorithm, open_list="radix")
        b = floats.plan((30, 2), (30, 60), algorithm=algorithm, open_list="radix")
        assert a.found and _same_plan(a, b), algorithm
