"""RMB A* under the openings successor rule (``successors="openings"``).

Checked against the scipy oracle of ``oracle.py`` (never against rmbcore's own
output), on seeded random maps and on adversarial ones built to defeat a
lattice of motion blocks: 1-wide spirals, rooms joined by 1-to-3-wide doors,
gaps that only a diagonal step crosses, long 1-wide corridors, combs of
dead-end teeth. Under all three diagonal rules:

* a path is found iff the goal is reachable (complete search);
* every path is a chain of legal moves over free cells (the goal-capture elbow
  included: ``cells()`` densifies it) and never cheaper than the optimum;
* strict search (``complete=False``) never claims a missing path, and never
  says ``not_found`` when the goal is unreachable;
* n = 1 is conventional A* (status, expansions, path);
* the paper's rule is what the pure-Python reference computes with
  ``successors="paper"``, and whenever the paper's lattice reaches the goal by
  itself the openings rule gives exactly the paper's result (its phase 1 is
  the paper's search);
* the C++ core agrees with the pure-Python reference of the openings rule on
  status, path, cost and every counter, on the adversarial maps too;
* on the MovingAI room and 1-wide maze maps (skipped when absent): found,
  legal, never below the scenario's optimal length.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import reference_rmb as ref
import rmbcore
from oracle import assert_legal_path, optimal_costs, random_free_cell, random_grid

RULES = ("no_corner_cut", "allow", "never")


# --------------------------------------------------------------------------- adversarial maps


def spiral(size: int) -> np.ndarray:
    """A square spiral corridor, 1 cell wide, walls 1 cell thick, from the corner to the centre."""
    grid = np.ones((size, size), bool)
    r, c = 0, 0
    grid[r, c] = False
    moves = [(0, 1), (1, 0), (0, -1), (-1, 0)]
    lengths = [size - 1] * 3
    k = size - 3
    while k > 0:
        lengths += [k, k]
        k -= 2
    for i, length in enumerate(lengths):
        dr, dc = moves[i % 4]
        for _ in range(length):
            r, c = r + dr, c + dc
            grid[r, c] = False
    return grid


def rooms(rng: np.random.Generator, rows: int, cols: int, room: int) -> np.ndarray:
    """Rooms of ``room`` x ``room`` cells behind 1-thick walls, doors 1..3 wide; some walls have none."""
    pitch = room + 1
    h, w = rows * pitch + 1, cols * pitch + 1
    grid = np.zeros((h, w), bool)
    grid[::pitch, :] = True
    grid[:, ::pitch] = True
    for i in range(rows):
        for j in range(cols):
            top, left = i * pitch, j * pitch
            if j + 1 < cols and rng.random() < 0.8:  # a door in the east wall
                width = int(rng.integers(1, 4))
                at = int(rng.integers(0, room - width + 1))
                grid[top + 1 + at : top + 1 + at + width, left + pitch] = False
            if i + 1 < rows and rng.random() < 0.8:  # a door in the south wall
                width = int(rng.integers(1, 4))
                at = int(rng.integers(0, room - width + 1))
                grid[top + pitch, left + 1 + at : left + 1 + at + width] = False
    return grid[1:-1, 1:-1]  # the outer wall is the grid edge


def diagonal_gaps(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """A 2-thick wall across the map crossed only by diagonal steps between corner-touching cells."""
    grid = random_grid(rng, (h, w), 0.08)
    c = w // 2
    grid[:, c : c + 2] = True
    for r0 in rng.choice(np.arange(0, h - 1, 3), size=int(rng.integers(1, 3)), replace=False):  # 3 apart
        if rng.random() < 0.5:
            grid[r0, c] = grid[r0 + 1, c + 1] = False
        else:
            grid[r0 + 1, c] = grid[r0, c + 1] = False
    return grid


def snake(h: int, w: int) -> np.ndarray:
    """A boustrophedon corridor, 1 cell wide: one long corridor with a U turn at every end."""
    grid = np.zeros((h, w), bool)
    for i, r in enumerate(range(1, h, 2)):
        grid[r, :] = True
        grid[r, -1 if i % 2 == 0 else 0] = False
    return grid


def comb(rng: np.random.Generator, teeth: int, depth: int) -> np.ndarray:
    """A 1-wide spine with 1-wide dead-end teeth on both sides, joined at random gaps."""
    w = 2 * teeth + 1
    h = 2 * depth + 1
    grid = np.ones((h, w), bool)
    grid[depth, :] = False  # the spine
    for t in range(teeth):
        col = 2 * t + 1
        grid[:depth, col] = False
        grid[depth + 1 :, col] = False
    # Close some teeth off the spine, open a few side links between neighbouring teeth.
    for t in range(teeth):
        col = 2 * t + 1
        if rng.random() < 0.2:
            grid[depth - 1, col] = True
        if t + 1 < teeth and rng.random() < 0.3:
            grid[int(rng.integers(0, depth - 1)), col + 1] = False
    return grid


def adversarial_maps(seed: int = 0):
    rng = np.random.default_rng(seed)
    maps = [("spiral 15", spiral(15)), ("spiral 22", spiral(22)), ("snake 17x23", snake(17, 23)),
            ("snake 30x9", snake(30, 9))]
    for i in range(6):
        maps.append((f"rooms {i}", rooms(rng, int(rng.integers(2, 5)), int(rng.integers(2, 5)),
                                         int(rng.integers(3, 8)))))
    for i in range(5):
        maps.append((f"diagonal gaps {i}", diagonal_gaps(rng, int(rng.integers(8, 25)), int(rng.integers(8, 25)))))
    for i in range(4):
        maps.append((f"comb {i}", comb(rng, int(rng.integers(4, 12)), int(rng.integers(3, 8)))))
    return maps


def adversarial_cases(queries: int = 6, seed: int = 0):
    """(where, grid, start, goal, diagonal): corner-to-corner-ish and random free pairs on every map."""
    rng = np.random.default_rng(seed + 1)
    for name, grid in adversarial_maps(seed):
        free = np.argwhere(~grid)
        pairs = [(tuple(int(v) for v in free[0]), tuple(int(v) for v in free[-1]))]
        pairs += [(random_free_cell(rng, grid), random_free_cell(rng, grid)) for _ in range(queries - 1)]
        for q, (start, goal) in enumerate(pairs):
            yield f"{name} q{q}", grid, start, goal, RULES[q % 3]


def random_cases(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for i in range(count):
        h, w = int(rng.integers(3, 45)), int(rng.integers(3, 45))
        density = float(rng.choice([0.0, 0.1, 0.2, 0.3, 0.4, 0.5]))
        grid = random_grid(rng, (h, w), density)
        if (~grid).sum() < 2:
            continue
        yield f"random {i} {grid.shape} d={density}", grid, random_free_cell(rng, grid), \
            random_free_cell(rng, grid), RULES[i % 3]


def all_cases():
    yield from adversarial_cases()
    yield from random_cases(300, seed=2024)


# --------------------------------------------------------------------------- the maps themselves


def test_the_adversarial_maps_are_what_they_claim() -> None:
    # The spiral is one corridor: every free cell has at most 2 free 4-neighbours, and
    # the centre is reachable from the corner only the long way.
    g = spiral(15)
    free = ~g
    padded = np.pad(free, 1)
    degree = padded[:-2, 1:-1].astype(int) + padded[2:, 1:-1] + padded[1:-1, :-2] + padded[1:-1, 2:]
    assert degree[free].max() == 2 and (degree[free] == 1).sum() == 2
    ends = [tuple(int(v) for v in e) for e in np.argwhere(free & (degree == 1))]
    assert (0, 0) in ends
    length = optimal_costs(g, ends[0], "never")[ends[1]]
    assert length == free.sum() - 1  # the path visits every free cell
    assert optimal_costs(g, ends[0], "no_corner_cut")[ends[1]] == length  # no diagonal shortcut either
    # A diagonal gap map is crossable with corner cutting only.
    rng = np.random.default_rng(3)
    crossed = {rule: 0 for rule in RULES}
    for _ in range(20):
        g = diagonal_gaps(rng, 12, 12)
        left, right = (0, 0), (11, 11)
        g[left] = g[right] = False
        for rule in RULES:
            crossed[rule] += math.isfinite(optimal_costs(g, left, rule)[right])
    assert crossed["no_corner_cut"] == crossed["never"] == 0 and crossed["allow"] > 10


# --------------------------------------------------------------------------- against the oracle


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_found_iff_reachable_legal_and_never_below_optimum(n: int) -> None:
    found = unreachable = lattice_failed = 0
    for where, grid, start, goal, diagonal in all_cases():
        best = optimal_costs(grid, start, diagonal)[goal]
        r = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, successors="openings")
        what = f"{where} n={n} {diagonal} {start}->{goal}"
        if math.isinf(best):
            assert r.status == "no_path" and len(r.path) == 0 and math.isinf(r.cost), what
            unreachable += 1
            continue
        assert r.status == "found", what
        assert_legal_path(grid, r.cells(), start, goal, diagonal)
        assert r.cost == pytest.approx(rmbcore.path_cost(r.path), abs=1e-9), what
        assert r.cost >= best - 1e-9, what
        found += 1
        strict = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, successors="paper", complete=False)
        lattice_failed += strict.status == "not_found"
    assert found > 200 and unreachable > 20
    # The maps do defeat the paper's lattice, so the openings rule is exercised.
    assert lattice_failed > 30


@pytest.mark.parametrize("n", [2, 3, 5])
def test_strict_openings_never_claim_a_missing_path(n: int) -> None:
    seen = {"found": 0, "not_found": 0, "no_path": 0}
    for where, grid, start, goal, diagonal in all_cases():
        reachable = math.isfinite(optimal_costs(grid, start, diagonal)[goal])
        r = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, successors="openings", complete=False)
        seen[r.status] += 1
        what = f"{where} n={n} {diagonal} {start}->{goal}"
        assert r.fallbacks == 0, what
        if r.status == "found":
            assert reachable, what
            assert_legal_path(grid, r.cells(), start, goal, diagonal)
        else:
            assert r.status == ("not_found" if reachable else "no_path"), what
            assert len(r.path) == 0 and math.isinf(r.cost), what
        # Strict and complete searches are the same search until the global fallback.
        full = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, successors="openings")
        if r.status == "found":
            assert (full.status, full.expanded, full.generated, full.checked, full.fallbacks) == (
                "found", r.expanded, r.generated, r.checked, 0), what
            assert np.array_equal(full.path, r.path), what
        elif reachable:
            assert full.fallbacks == 1, what
    assert seen["found"] > 200 and seen["no_path"] > 20


def test_n1_is_astar() -> None:
    for where, grid, start, goal, diagonal in all_cases():
        a = rmbcore.plan(grid, start, goal, algorithm="astar", diagonal=diagonal)
        r = rmbcore.plan(grid, start, goal, n=1, alpha=0.0, diagonal=diagonal, successors="openings")
        assert (r.status, r.expanded, r.generated, r.fallbacks) == (a.status, a.expanded, a.generated, 0), where
        assert np.array_equal(r.path, a.path), where
        # With the paper's alpha too, n = 1 has no openings: the same search as the paper's rule.
        o = rmbcore.plan(grid, start, goal, n=1, diagonal=diagonal, successors="openings")
        p = rmbcore.plan(grid, start, goal, n=1, diagonal=diagonal, successors="paper")
        assert (o.status, o.expanded, o.generated, o.checked, o.cost) == (
            p.status, p.expanded, p.generated, p.checked, p.cost), where


# --------------------------------------------------------------------------- the paper's rule is untouched


def test_paper_rule_is_the_reference_paper_rule_on_adversarial_maps() -> None:
    compared = 0
    for where, grid, start, goal, diagonal in adversarial_cases(queries=3, seed=5):
        for n in (2, 3, 5):
            for complete in (True, False):
                got = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, complete=complete, successors="paper")
                want = ref.rmb_astar(grid, start, goal, n=n, diagonal=diagonal, complete=complete,
                                     successors="paper")
                what = f"{where} n={n} {diagonal} complete={complete}"
                ref.assert_agrees(got, want, what)
                compared += 1
    assert compared > 300


def test_openings_is_the_paper_rule_where_the_lattice_reaches_the_goal() -> None:
    same = 0
    for where, grid, start, goal, diagonal in all_cases():
        for n in (2, 3, 4, 6):
            p = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, successors="paper")
            if p.fallbacks:
                continue
            o = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, successors="openings")
            what = f"{where} n={n} {diagonal}"
            assert (o.status, o.expanded, o.generated, o.checked, o.fallbacks, o.cost) == (
                p.status, p.expanded, p.generated, p.checked, 0, p.cost), what
            assert np.array_equal(o.path, p.path), what
            same += 1
    assert same > 500


# --------------------------------------------------------------------------- core = pure-Python reference


@pytest.mark.parametrize("n", range(1, 7))
def test_core_agrees_with_reference_on_adversarial_maps(n: int) -> None:
    agreed = fell_back = used_openings = 0
    for i, (where, grid, start, goal, diagonal) in enumerate(adversarial_cases(queries=4, seed=n)):
        alpha, complete = ((0.007, True), (0.0, True), (0.007, False))[i % 3]
        heuristic = "octile" if i % 4 == 1 else "euclidean"
        got = rmbcore.plan(grid, start, goal, n=n, alpha=alpha, complete=complete, diagonal=diagonal,
                           heuristic=heuristic, successors="openings")
        want = ref.rmb_astar(grid, start, goal, n=n, alpha=alpha, complete=complete, diagonal=diagonal,
                             heuristic=heuristic, successors="openings")
        what = f"{where} n={n} alpha={alpha} complete={complete} {diagonal} {heuristic} {start}->{goal}"
        ref.assert_agrees(got, want, what)
        fell_back += got.fallbacks > 0
        paper = rmbcore.plan(grid, start, goal, n=n, alpha=alpha, complete=complete, diagonal=diagonal,
                             heuristic=heuristic, successors="paper")
        used_openings += (paper.expanded, paper.generated) != (got.expanded, got.generated)
        agreed += 1
    assert agreed >= 60
    if n > 1:
        assert used_openings > 10  # phase 2 ran on many of these queries
        assert fell_back > 0  # and the global fallback after it on some (unreachable goals, parity, corner cuts)


# --------------------------------------------------------------------------- real maps


@pytest.mark.parametrize("name", ["32room_000", "maze512-1-0"])
def test_doors_and_corridors_of_movingai_maps(movingai_dir, name: str) -> None:
    """Where the paper's lattice cannot pass (rooms joined by doors, 1-wide corridors): found, legal moves,
    never shorter than the scenario's optimal length."""
    from oracle import movingai_tolerance, spread
    from rmbcore import movingai

    path = movingai_dir / f"{name}.map"
    if not path.exists():
        pytest.skip(f"{path} not found")
    grid, scenarios = movingai.read_map_and_scen(path)
    planner = rmbcore.Planner(grid)
    lattice_failed = 0
    for s in spread(scenarios, 12, offset=0.5):
        r = planner.plan(s.start, s.goal, n=3, successors="openings")
        assert r.found, s
        assert_legal_path(grid, r.cells(), s.start, s.goal, "no_corner_cut")
        assert r.cost >= s.optimal_length - movingai_tolerance(s.optimal_length), s
        strict = planner.plan(s.start, s.goal, n=3, successors="paper", complete=False)
        lattice_failed += strict.status == "not_found"
    assert lattice_failed >= 6  # these maps do defeat the paper's lattice
