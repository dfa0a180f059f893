"""Tiny hand-drawn grids with exact expected waypoints, costs and counts
(tier 1). Every number below was worked out by hand from the rules in docs/design.md
sections 3–5 (see the comments); none was copied from a run.

Counting rules: `expanded` = nodes taken from OPEN and expanded (the goal,
once taken, is not counted); `generated` = pushes (the start included);
`checked` = in-grid cells examined by sweeps and neighbour scans.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore

SQRT2 = math.sqrt(2.0)


def grid_of(*rows: str) -> np.ndarray:
    return np.array([[ch == "#" for ch in row.replace(" ", "")] for row in rows], dtype=bool)


CORRIDOR = grid_of(".....")
ONE_CORNER = grid_of(". #", ". .")
TWO_CORNERS = grid_of(". #", "# .")
OPEN_3X3 = grid_of("...", "...", "...")
L_TURN = grid_of("...#", "##.#", "##.#")


def expect(result, status, path, cost, expanded, generated, checked):
    assert result.status == status
    assert result.path.tolist() == [list(p) for p in path]
    if math.isinf(cost):
        assert math.isinf(result.cost)
    else:
        assert result.cost == pytest.approx(cost, abs=1e-12)
    assert (result.expanded, result.generated, result.checked) == (expanded, generated, checked)


# A 1 x 5 corridor, (0, 0) -> (0, 4). Every 8-neighbour planner expands the
# four cells before the goal; the first scan sees 1 in-grid cell, the others 2.
@pytest.mark.parametrize("algorithm", ["astar", "dijkstra", "bfs", "dfs"])
def test_corridor_neighbour_planners(algorithm):
    r = rmbcore.plan(CORRIDOR, (0, 0), (0, 4), algorithm=algorithm)
    expect(r, "found", [(0, c) for c in range(5)], 4.0, expanded=4, generated=5, checked=7)


@pytest.mark.parametrize(
    "n, path, expanded, generated, checked",
    [
        # n=2: (0,0) sweeps (0,1),(0,2) -> (0,2); (0,2) sweeps (0,3),(0,4)=goal and back (0,1),(0,0).
        (2, [(0, 0), (0, 2), (0, 4)], 2, 3, 2 + 4),
        # n=3: (0,0) -> (0,3); (0,3) reaches the goal at k=1, and sweeps back 3 cells.
        (3, [(0, 0), (0, 3), (0, 4)], 2, 3, 3 + 1 + 3),
        # n=4 and n=6: the goal lies on the first ray at k=4 and is captured there.
        (4, [(0, 0), (0, 4)], 1, 2, 4),
        (6, [(0, 0), (0, 4)], 1, 2, 4),
    ],
)
def test_corridor_motion_block(n, path, expanded, generated, checked):
    r = rmbcore.plan(CORRIDOR, (0, 0), (0, 4), algorithm="rmb", n=n)
    expect(r, "found", path, 4.0, expanded, generated, checked)


# ". #" / ". ." from (0,0) to (1,1): the diagonal passes the obstacle's corner.
@pytest.mark.parametrize(
    "diagonal, path, cost, expanded, generated, checked",
    [
        # scans of (0,0): (1,0), (0,1)#, (1,1) refused; of (1,0): (1,1), (0,0), (0,1)#.
        ("no_corner_cut", [(0, 0), (1, 0), (1, 1)], 2.0, 2, 3, 6),
        # the diagonal is allowed: f(goal) = sqrt(2) < f((1,0)) = 2, taken at once.
        ("allow", [(0, 0), (1, 1)], SQRT2, 1, 3, 3),
        # 4-connected: scans see 2 in-grid cells each.
        ("never", [(0, 0), (1, 0), (1, 1)], 2.0, 2, 3, 4),
    ],
)
def test_one_corner(diagonal, path, cost, expanded, generated, checked):
    for algorithm in ("astar", "rmb"):
        extra = {"n": 1, "alpha": 0.0} if algorithm == "rmb" else {}
        r = rmbcore.plan(ONE_CORNER, (0, 0), (1, 1), algorithm=algorithm, diagonal=diagonal, **extra)
        expect(r, "found", path, cost, expanded, generated, checked)


@pytest.mark.parametrize(
    "diagonal, status, path, cost, generated, checked",
    [
        ("no_corner_cut", "no_path", [], math.inf, 1, 3),
        ("allow", "found", [(0, 0), (1, 1)], SQRT2, 2, 3),
        ("never", "no_path", [], math.inf, 1, 2),
    ],
)
@pytest.mark.parametrize("algorithm", ["astar", "dijkstra", "bfs", "dfs", "rmb"])
def test_two_corners(algorithm, diagonal, status, path, cost, generated, checked):
    r = rmbcore.plan(TWO_CORNERS, (0, 0), (1, 1), algorithm=algorithm, diagonal=diagonal)
    if algorithm == "rmb" and status == "no_path":
        # n = 3 runs dry at once; the openings rule walks (0,0)'s sweeps again
        # and finds no opening; the completeness fallback reopens (0,0) and
        # scans it a third time before it can say no_path.
        expect(r, status, path, cost, 2, 2 * generated, 3 * checked)
        assert r.fallbacks == 1
    else:
        expect(r, status, path, cost, 1, generated, checked)


def test_dfs_order():
    # (1,1) pushes its 8 neighbours in motion-model order; LIFO pops (2,2), (2,0),
    # (0,2) (nothing new: 3 in-grid scans each), then the goal (0,0).
    r = rmbcore.plan(OPEN_3X3, (1, 1), (0, 0), algorithm="dfs")
    expect(r, "found", [(1, 1), (0, 0)], SQRT2, expanded=4, generated=9, checked=8 + 3 * 3)


def test_bfs_order():
    # FIFO pops (1,1), then (2,1), (1,2), (0,1), (1,0) (5 in-grid scans each), then (0,0).
    r = rmbcore.plan(OPEN_3X3, (1, 1), (0, 0), algorithm="bfs")
    expect(r, "found", [(1, 1), (0, 0)], SQRT2, expanded=5, generated=9, checked=8 + 4 * 5)


def test_goal_capture_by_octile_elbow():
    # 5 x 5 open grid, n = 4, (0,0) -> (1,3): the goal is on no ray of (0,0). The
    # sweeps push (4,0), (0,4), (4,4) (12 checks); the elbow (0,0)->(1,1)->(1,3)
    # is free (3 checks) and the goal, at f = 2 + sqrt(2), is taken next.
    r = rmbcore.plan(np.zeros((5, 5)), (0, 0), (1, 3), algorithm="rmb", n=4)
    expect(r, "found", [(0, 0), (1, 1), (1, 3)], 2 + SQRT2, expanded=1, generated=5, checked=15)


def test_strict_rmb_gives_up_where_complete_rmb_does_not():
    # "...#" / "##.#" / "##.#", n = 3, (0,0) -> (2,2). The only ray of (0,0) is
    # blocked at k = 3 and the goal is on its diagonal ray (blocked at (1,1)).
    strict = rmbcore.plan(L_TURN, (0, 0), (2, 2), algorithm="rmb", n=3, complete=False, successors="paper")
    expect(strict, "not_found", [], math.inf, expanded=1, generated=1, checked=5)
    # The fallback reopens (0,0) and takes every swept cell: (0,1), (0,2); (0,1)
    # finds nothing new; (0,2) sweeps down to the goal. 5 + 5 + 8 + 7 checks.
    full = rmbcore.plan(L_TURN, (0, 0), (2, 2), algorithm="rmb", n=3, successors="paper")
    expect(full, "found", [(0, 0), (0, 2), (2, 2)], 4.0, expanded=4, generated=6, checked=25)
    assert full.fallbacks == 1
    assert full.cells().tolist() == [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2]]


def test_openings_turn_the_corner_without_the_fallback():
    # The same L turn under the openings rule. Phase 1 is the paper's search:
    # 1 expansion, 5 checks, 1 push, then OPEN runs dry. Phase 2 walks (0,0)'s
    # sweeps again (5 more checks): on the east sweep a side opens at (0,2) --
    # (1,2) below it is free, (1,1) below (0,1) is blocked -- so (0,2) enters
    # OPEN (push 2) as an opening node. Reached eastward and blocked there, it
    # follows the wall both ways: down (1,2), (2,2) = the goal (push 3, 2
    # checks); up is off the grid (0 checks). 2 expansions, no fallback.
    for complete in (True, False):
        r = rmbcore.plan(L_TURN, (0, 0), (2, 2), algorithm="rmb", n=3, complete=complete, successors="openings")
        expect(r, "found", [(0, 0), (0, 2), (2, 2)], 4.0, expanded=2, generated=3, checked=12)
        assert r.fallbacks == 0


def test_start_is_goal():
    for algorithm in rmbcore.ALGORITHMS:
        r = rmbcore.plan(OPEN_3X3, (1, 1), (1, 1), algorithm=algorithm)
        expect(r, "found", [(1, 1)], 0.0, expanded=0, generated=1, checked=0)


def test_unreachable_is_a_result_not_an_error():
    grid = grid_of("..#..", "..#..")
    for algorithm in rmbcore.ALGORITHMS:
        r = rmbcore.plan(grid, (0, 0), (1, 4), algorithm=algorithm)
        assert r.status == "no_path" and not r and r.path.shape == (0, 2) and math.isinf(r.cost)
