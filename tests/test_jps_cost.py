"""jps_cost, jump point search over cell costs (docs/design.md §6, "Jump point search over costs").

Checked against the weighted scipy.sparse.csgraph oracle (tests/oracle.py) on seeded maps: nav2
inflation (``rmbcore.costmap`` then ``Planner.from_costmap``) of random, room, maze and open maps;
float costs with runs of equal values; every diagonal rule. The weighted cost equals the optimum
within 1e-9 relative (the search steps by exact lengths, as the oracle does). Also: unreachable goals,
start == goal, ``update_costmap`` windows against a fresh Planner, bounds, and ``open_list="auto"``
(the default), which runs jps_cost or the cost search over costs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, optimal_costs, random_costs, random_free_cell, random_grid, weighted_path_cost
from rmbcore import generators

pytest.importorskip("scipy.sparse.csgraph")

DIAGONALS = ("no_corner_cut", "allow", "never")
REL = 1e-9
INFLATION = {"inscribed_radius": 0.5, "inflation_radius": 6.0, "cost_scaling_factor": 0.7}


def room_map(rng: np.random.Generator, shape) -> np.ndarray:
    """Rooms: a lattice of walls with a door or two in each wall segment."""
    h, w = shape
    grid = np.zeros(shape, bool)
    step = int(rng.integers(8, 16))
    for r in range(step, h, step):
        grid[r, :] = True
        for c0 in range(0, w, step):
            grid[r, c0 + int(rng.integers(0, max(1, min(step, w - c0) - 2))):][:2] = False
    for c in range(step, w, step):
        grid[:, c] = True
        for r0 in range(0, h, step):
            grid[r0 + int(rng.integers(0, max(1, min(step, h - r0) - 2))):, c][:2] = False
    return grid


def seeded_map(rng: np.random.Generator, kind: str, shape) -> np.ndarray:
    if kind == "random":
        return random_grid(rng, shape, float(rng.uniform(0.05, 0.3)))
    if kind == "room":
        return room_map(rng, shape)
    if kind == "maze":
        return generators.generate("mazes", shape, seed=int(rng.integers(0, 1 << 30))).astype(bool)
    grid = np.zeros(shape, bool)  # open: a few blocks in free space
    for _ in range(int(rng.integers(0, 6))):
        r, c = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
        grid[r : r + int(rng.integers(1, 8)), c : c + int(rng.integers(1, 8))] = True
    return grid


def check_against_oracle(planner, blocked, costs, start, goals, diagonal, where, **options) -> int:
    oracle = optimal_costs(blocked, start, diagonal, costs)
    checked = 0
    for goal in goals:
        r = planner.plan(start, goal, diagonal=diagonal, **options)
        best = float(oracle[goal])
        at = (*where, diagonal, start, goal)
        if math.isinf(best):
            assert r.status == "no_path" and not r.found, at
            continue
        assert r.found, at
        assert r.weighted_cost == pytest.approx(best, rel=REL), at
        cells = r.cells()
        assert_legal_path(blocked, cells, start, goal, diagonal)
        assert weighted_path_cost(cells, costs) == pytest.approx(best, rel=REL), at
        checked += 1
    return checked


@pytest.mark.parametrize("kind", ["random", "room", "maze", "open"])
def test_jps_cost_over_inflated_costmaps_is_optimal(kind: str) -> None:
    rng = np.random.default_rng(2600 + ["random", "room", "maze", "open"].index(kind))
    checked = 0
    for trial in range(30):
        shape = tuple(int(v) for v in rng.integers(32, 80, size=2))
        grid = seeded_map(rng, kind, shape)
        parameters = dict(INFLATION) if trial % 2 == 0 else {
            "inscribed_radius": float(rng.uniform(0, 1.5)), "inflation_radius": float(rng.uniform(1, 8)),
            "cost_scaling_factor": float(rng.uniform(0.2, 2.0))}
        codes = rmbcore.costmap(grid, **parameters).values
        multiplier = float(rng.choice([4.032, 0.0, 1.0, 50.0]))
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier)
        blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=multiplier)
        if blocked.all():
            continue
        start = random_free_cell(rng, blocked)
        goals = [random_free_cell(rng, blocked) for _ in range(4)]
        diagonal = DIAGONALS[trial % 3]
        checked += check_against_oracle(planner, blocked, costs, start, goals, diagonal, (kind, trial),
                                        algorithm="jps_cost")
    assert checked > 50


@pytest.mark.parametrize("diagonal", DIAGONALS)
def test_jps_cost_over_float_costs_with_runs_is_optimal(diagonal: str) -> None:
    rng = np.random.default_rng(2610 + DIAGONALS.index(diagonal))
    checked = 0
    for trial in range(30):
        shape = tuple(int(v) for v in rng.integers(20, 70, size=2))
        grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.25)))
        kind = ("levels", "plateaus", "rows", "hills")[trial % 4]
        if kind == "plateaus":  # large blocks of one cost
            block = int(rng.integers(3, 12))
            small = rng.choice(np.array([1.0, 1.25, 2.0, 7.5]), size=(shape[0] // block + 1, shape[1] // block + 1))
            costs = np.kron(small, np.ones((block, block)))[: shape[0], : shape[1]].astype(np.float32)
        elif kind == "rows":  # runs along rows, as beside a straight wall
            costs = np.repeat(rng.choice(np.array([1.0, 1.5, 3.0]), size=(shape[0], 1)), shape[1], 1)
            costs = costs.astype(np.float32)
        else:
            costs = random_costs(rng, shape, kind)
        planner = rmbcore.Planner(grid, costs)
        if grid.all():
            continue
        start = random_free_cell(rng, grid)
        goals = [random_free_cell(rng, grid) for _ in range(4)]
        checked += check_against_oracle(planner, grid, costs, start, goals, diagonal, (kind, trial),
                                        algorithm="jps_cost")
    assert checked > 70


def test_jps_cost_unreachable_start_equals_goal_and_no_costs() -> None:
    grid = np.zeros((30, 40), bool)
    grid[:, 20] = True  # a wall: the right half is unreachable
    codes = rmbcore.costmap(grid, **INFLATION).values
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
    blocked = planner.costmap_codes() >= 253
    for diagonal in DIAGONALS:
        r = planner.plan((15, 3), (15, 35), algorithm="jps_cost", diagonal=diagonal)
        assert r.status == "no_path" and not r.found and math.isinf(r.weighted_cost)
        same = planner.plan((15, 3), (15, 3), algorithm="jps_cost", diagonal=diagonal)
        assert same.found and same.path.tolist() == [[15, 3]] and same.weighted_cost == 0.0
    with pytest.raises(rmbcore.BlockedCellError):
        planner.plan((15, 20), (15, 3), algorithm="jps_cost")
    assert blocked[15, 20]
    # Without costs every cell costs 1: the optimum of the unweighted grid, as jps finds it.
    rng = np.random.default_rng(2620)
    for _ in range(10):
        g = random_grid(rng, (40, 40), 0.2)
        s, t = random_free_cell(rng, g), random_free_cell(rng, g)
        a = rmbcore.plan(g, s, t, algorithm="jps_cost")
        b = rmbcore.plan(g, s, t, algorithm="jps")
        assert a.status == b.status
        if a.found:
            assert a.cost == pytest.approx(b.cost, rel=1e-6)


def test_update_costmap_windows_give_a_fresh_planners_results() -> None:
    rng = np.random.default_rng(2630)
    for trial in range(12):
        shape = tuple(int(v) for v in rng.integers(40, 90, size=2))
        codes = rmbcore.costmap(seeded_map(rng, ("random", "room", "open")[trial % 3], shape), **INFLATION).values
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
        blocked = planner.costmap_codes() >= 253
        if blocked.all():
            continue
        pairs = [(random_free_cell(rng, blocked), random_free_cell(rng, blocked)) for _ in range(3)]
        for s, t in pairs:
            planner.plan(s, t, algorithm="jps_cost")  # the flags are built before the updates
        for _ in range(4):
            h, w = int(rng.integers(1, shape[0] // 2)), int(rng.integers(1, shape[1] // 2))
            r0, c0 = int(rng.integers(0, shape[0] - h + 1)), int(rng.integers(0, shape[1] - w + 1))
            window = rng.choice(np.array([0, 0, 0, 40, 120, 254, 255], np.uint8), size=(h, w))
            if rng.random() < 0.5:
                window[:] = window[0, 0]  # a uniform window: new pass-through cells
            codes = codes.copy()
            codes[r0 : r0 + h, c0 : c0 + w] = window
            planner.update_costmap(window, (r0, c0))
        fresh = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
        blocked = fresh.costmap_codes() >= 253
        assert np.array_equal(planner.costmap_codes(), fresh.costmap_codes())
        for diagonal in DIAGONALS:
            for s, t in pairs:
                if blocked[s] or blocked[t]:
                    continue
                a = planner.plan(s, t, algorithm="jps_cost", diagonal=diagonal)
                b = fresh.plan(s, t, algorithm="jps_cost", diagonal=diagonal)
                assert a.status == b.status and np.array_equal(a.path, b.path), (trial, diagonal, s, t)
                assert (a.expanded, a.generated, a.checked) == (b.expanded, b.generated, b.checked)
                assert a.weighted_cost == b.weighted_cost
        # The whole costmap replaced: the same again.
        codes2 = rmbcore.costmap(seeded_map(rng, "random", shape), **INFLATION).values
        planner.update_costmap(codes2)
        fresh = rmbcore.Planner.from_costmap(codes2, cost_travel_multiplier=4.032)
        blocked = fresh.costmap_codes() >= 253
        if not blocked.all():
            s, t = random_free_cell(rng, blocked), random_free_cell(rng, blocked)
            a, b = planner.plan(s, t, algorithm="jps_cost"), fresh.plan(s, t, algorithm="jps_cost")
            assert np.array_equal(a.path, b.path) and a.expanded == b.expanded


def test_jps_cost_bounds_record_and_registry_row() -> None:
    rng = np.random.default_rng(2640)
    codes = rmbcore.costmap(random_grid(rng, (80, 80), 0.15), **INFLATION).values
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
    blocked = planner.costmap_codes() >= 253
    full = None
    while full is None or full.expanded < 20:
        s, t = random_free_cell(rng, blocked), random_free_cell(rng, blocked)
        full = planner.plan(s, t, algorithm="jps_cost", record_expanded=True)
    assert len(full.expanded_cells) == full.expanded
    assert not blocked[tuple(np.asarray(full.expanded_cells).T)].any()
    bounded = planner.plan(s, t, algorithm="jps_cost", max_expansions=full.expanded // 2)
    assert bounded.status == "expansion_limit" and bounded.expanded == full.expanded // 2 and not bounded.found
    spec = {name: spec for name, spec in rmbcore.registry.planners().items()}["jps_cost"]
    assert spec.optimal and spec.costs == "minimised" and set(spec.diagonal) == set(DIAGONALS)
    with pytest.raises(rmbcore.InvalidOptionError, match="'sideways'"):
        planner.plan(s, t, algorithm="jps_cost", diagonal="sideways")


def test_auto_over_costs_runs_an_exact_search_and_heap_keeps_its_order() -> None:
    rng = np.random.default_rng(2650)
    seen_jps = seen_cost_search = 0
    for trial in range(16):
        shape = tuple(int(v) for v in rng.integers(40, 90, size=2))
        kind = ("open", "random", "room", "maze")[trial % 4]
        codes = rmbcore.costmap(seeded_map(rng, kind, shape), **INFLATION).values
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=4.032)
        blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=4.032)
        if blocked.all():
            continue
        floats = rmbcore.Planner(blocked, costs)
        start = random_free_cell(rng, blocked)
        oracle = optimal_costs(blocked, start, "no_corner_cut", costs)
        for _ in range(3):
            goal = random_free_cell(rng, blocked)
            default = planner.plan(start, goal, algorithm="astar")
            assert default.options["open_list"] == "auto"
            jps = planner.plan(start, goal, algorithm="jps_cost")
            cost_search = planner.plan(start, goal, algorithm="astar", open_list="radix")
            # auto runs one of the two, exactly (the same path and counters).
            same_as_jps = np.array_equal(default.path, jps.path) and default.expanded == jps.expanded
            same_as_cost = np.array_equal(default.path, cost_search.path) and default.expanded == cost_search.expanded
            assert same_as_jps or same_as_cost, (trial, start, goal)
            seen_jps += same_as_jps and not same_as_cost
            seen_cost_search += same_as_cost and not same_as_jps
            on_floats = floats.plan(start, goal, algorithm="astar")
            assert on_floats.status == default.status
            best = float(oracle[goal])
            if math.isinf(best):
                assert default.status == "no_path"
                continue
            assert default.weighted_cost == pytest.approx(best, rel=1e-6)  # the cost search's float steps
            assert on_floats.weighted_cost == pytest.approx(best, rel=1e-6)
            # The heap's order on request: the indexed list's results exactly.
            heap = planner.plan(start, goal, algorithm="astar", open_list="heap")
            indexed = planner.plan(start, goal, algorithm="astar", open_list="indexed")
            assert np.array_equal(heap.path, indexed.path) and heap.expanded == indexed.expanded
            assert dijkstra_ok(planner, start, goal, best)
    assert seen_jps > 0 and seen_cost_search > 0


def dijkstra_ok(planner, start, goal, best) -> bool:
    r = planner.plan(start, goal, algorithm="dijkstra")
    radix = planner.plan(start, goal, algorithm="dijkstra", open_list="radix")
    return r.found and np.array_equal(r.path, radix.path) and r.weighted_cost == pytest.approx(best, rel=1e-6)


def test_auto_without_costs_is_the_indexed_search() -> None:
    rng = np.random.default_rng(2660)
    grid = random_grid(rng, (50, 60), 0.2)
    for _ in range(5):
        s, t = random_free_cell(rng, grid), random_free_cell(rng, grid)
        for algorithm in ("astar", "dijkstra"):
            a = rmbcore.plan(grid, s, t, algorithm=algorithm)
            b = rmbcore.plan(grid, s, t, algorithm=algorithm, open_list="indexed")
            assert a.status == b.status and np.array_equal(a.path, b.path)
            assert (a.expanded, a.generated, a.checked) == (b.expanded, b.generated, b.checked)
