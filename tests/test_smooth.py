"""Smoothing never lengthens a path and never makes it collide, on many random maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rmbcore._core import densify

import rmbcore
from rmbcore import smooth
from rmbcore.errors import InvalidOptionError


def legal_step(blocked: np.ndarray, a, b, diagonal: str) -> bool:
    """One move between neighbouring free cells under the diagonal rule (written out independently)."""
    (r0, c0), (r1, c1) = a, b
    dr, dc = r1 - r0, c1 - c0
    if max(abs(dr), abs(dc)) != 1 or blocked[r0, c0] or blocked[r1, c1]:
        return False
    if dr and dc:
        if diagonal == "never":
            return False
        if diagonal == "no_corner_cut" and (blocked[r0 + dr, c0] or blocked[r0, c0 + dc]):
            return False
    return True


def chain_is_legal(blocked: np.ndarray, cells: np.ndarray, diagonal: str) -> bool:
    return all(legal_step(blocked, tuple(cells[k]), tuple(cells[k + 1]), diagonal) for k in range(len(cells) - 1))


def random_grid(rng: np.random.Generator) -> np.ndarray:
    h, w = (int(v) for v in rng.integers(8, 48, size=2))
    blocked = rng.random((h, w)) < rng.uniform(0.05, 0.35)
    # Some maps get wall segments, which make long detours worth smoothing.
    for _ in range(int(rng.integers(0, 4))):
        r, c = int(rng.integers(0, h)), int(rng.integers(0, w))
        if rng.random() < 0.5:
            blocked[r, c : c + int(rng.integers(3, w))] = True
        else:
            blocked[r : r + int(rng.integers(3, h)), c] = True
    return blocked


@pytest.mark.parametrize("diagonal", ["no_corner_cut", "allow", "never"])
def test_smoothing_never_lengthens_and_never_collides(diagonal: str) -> None:
    rng = np.random.default_rng({"no_corner_cut": 1, "allow": 2, "never": 3}[diagonal])
    smoothed_some = 0
    checked = 0
    for _ in range(150):
        blocked = random_grid(rng)
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        start, goal = (tuple(int(v) for v in free[k]) for k in rng.choice(len(free), 2, replace=False))
        for algorithm, n in (("astar", 1), ("rmb", int(rng.integers(1, 7))), ("dfs", 1)):
            r = rmbcore.plan(blocked, start, goal, algorithm=algorithm, n=n, diagonal=diagonal)
            if not r.found:
                continue
            assert chain_is_legal(blocked, r.cells(), diagonal)  # the input is valid ...
            s = smooth(r.path, blocked, diagonal)
            checked += 1
            assert s.dtype == np.int32 and s.shape[1] == 2
            assert tuple(s[0]) == start and tuple(s[-1]) == goal
            assert len(s) <= len(r.path)
            # ... the output is a subsequence of the waypoints, ...
            positions = [int(np.flatnonzero((r.path == p).all(axis=1))[0]) for p in s]
            assert positions == sorted(positions)
            # ... never longer, and densifies to a chain of legal moves over free cells.
            assert rmbcore.path_cost(s) <= r.cost + 1e-9
            assert chain_is_legal(blocked, densify(s), diagonal)
            smoothed_some += rmbcore.path_cost(s) < r.cost - 1e-9
    assert checked > 200
    assert smoothed_some > checked // 4  # it does shorten paths, not only keep them


def test_hand_drawn_staircase() -> None:
    blocked = np.zeros((6, 6), bool)
    blocked[2:4, 2:4] = True
    out = smooth([(0, 0), (1, 1), (1, 4), (4, 4), (5, 5)], blocked)
    assert out.tolist() == [[0, 0], [1, 4], [5, 5]]
    assert rmbcore.path_cost(out) == pytest.approx(math.hypot(1, 4) + math.hypot(4, 1))


def test_corner_touching_shortcut_follows_the_diagonal_rule() -> None:
    # The segment (0,0) -> (2,2) passes exactly through the corner (0,0) shares with the blocked
    # (0,1): a corner cut, which only diagonal="allow" permits.
    blocked = np.zeros((3, 3), bool)
    blocked[0, 1] = True
    path = [(0, 0), (1, 0), (1, 1), (2, 2)]
    assert smooth(path, blocked, "no_corner_cut").tolist() == [[0, 0], [1, 0], [2, 2]]
    assert smooth(path, blocked, "allow").tolist() == [[0, 0], [2, 2]]


def test_smooth_plan_result_uses_its_diagonal_rule() -> None:
    blocked = np.zeros((30, 30), bool)
    blocked[5:25, 12] = True
    r = rmbcore.plan(blocked, (15, 2), (15, 28), algorithm="rmb", n=5, diagonal="allow")
    s = smooth(r, blocked)
    assert isinstance(s, rmbcore.PlanResult) and s.found
    assert s.cost == pytest.approx(rmbcore.path_cost(s.path)) and s.cost <= r.cost
    assert s.expanded == r.expanded and s.options["diagonal"] == "allow"
    assert chain_is_legal(blocked, s.cells(), "allow")


def test_trivial_and_bad_inputs() -> None:
    blocked = np.zeros((4, 4), bool)
    assert smooth([(1, 1)], blocked).tolist() == [[1, 1]]
    assert smooth(np.zeros((0, 2), int), blocked).shape == (0, 2)
    with pytest.raises(InvalidOptionError, match="outside the grid"):
        smooth([(0, 0), (9, 9)], blocked)
    with pytest.raises(TypeError, match="integer"):
        smooth([(0.5, 0.0), (1.0, 1.0)], blocked)
    with pytest.raises(InvalidOptionError, match="sideways"):
        smooth([(0, 0), (1, 1)], blocked, "sideways")
    no_path = rmbcore.plan(np.array([[0, 1, 0]] * 3), (0, 0), (0, 2))
    assert smooth(no_path, blocked) is no_path
