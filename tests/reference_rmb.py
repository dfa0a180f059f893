"""A small, readable pure-Python reference of RMB A* (and so of A* and Dijkstra).

It follows SPEC section 3 line by line and shares no code with the C++ core:
the supercover line is computed from exact rational crossing points
(``fractions.Fraction``) rather than the core's integer walk. The test suite
checks that the core agrees with it on status, cost and expansions.

Order of OPEN: smallest f, then largest g, then earliest push — the tie rule
the core documents. Floating-point expressions are written in the same order
as the core's so that ties break identically.
"""

from __future__ import annotations

import heapq
import math
from fractions import Fraction

import numpy as np

MOTION_MODEL = [(1, 0), (0, 1), (-1, 0), (0, -1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
SQRT2 = math.sqrt(2.0)


def free(grid: np.ndarray, r: int, c: int) -> bool:
    return 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1] and not grid[r, c]


def step_allowed(grid: np.ndarray, r: int, c: int, dr: int, dc: int, rule: str) -> bool:
    if not free(grid, r + dr, c + dc):
        return False
    if dr and dc:
        if rule == "never":
            return False
        if rule == "no_corner_cut" and not (free(grid, r + dr, c) and free(grid, r, c + dc)):
            return False
    return True


def supercover_steps(a: tuple[int, int], b: tuple[int, int]) -> list[tuple[int, int, int, int]]:
    """The moves (r, c, dr, dc) a segment between cell centres makes, from exact crossing times.

    The segment crosses a row boundary at t = (k + 1/2) / |drow| and a column
    boundary at t = (k + 1/2) / |dcol|; simultaneous crossings are corners.
    """
    (r0, c0), (r1, c1) = a, b
    nr, nc = abs(r1 - r0), abs(c1 - c0)
    sr, sc = (1 if r1 > r0 else -1), (1 if c1 > c0 else -1)
    events: dict[Fraction, list[str]] = {}
    for k in range(nr):
        events.setdefault(Fraction(2 * k + 1, 2 * nr), []).append("r")
    for k in range(nc):
        events.setdefault(Fraction(2 * k + 1, 2 * nc), []).append("c")
    steps = []
    r, c = r0, c0
    for t in sorted(events):
        dr = sr if "r" in events[t] else 0
        dc = sc if "c" in events[t] else 0
        steps.append((r, c, dr, dc))
        r, c = r + dr, c + dc
    return steps


def segment_free(grid: np.ndarray, a, b, rule: str) -> tuple[bool, int]:
    checked = 0
    for r, c, dr, dc in supercover_steps(a, b):
        checked += 1
        if not step_allowed(grid, r, c, dr, dc, rule):
            return False, checked
    return True, checked


def euclid(a, b) -> float:
    dr = float(a[0] - b[0])
    dc = float(a[1] - b[1])
    return math.sqrt(dr * dr + dc * dc)


def octile(a, b) -> float:
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return (SQRT2 - 1.0) * min(dr, dc) + max(dr, dc)


def reachable(grid: np.ndarray, start, goal, rule: str) -> bool:
    seen = {start}
    stack = [start]
    ndir = 4 if rule == "never" else 8
    while stack:
        r, c = stack.pop()
        if (r, c) == goal:
            return True
        for dr, dc in MOTION_MODEL[:ndir]:
            q = (r + dr, c + dc)
            if q not in seen and step_allowed(grid, r, c, dr, dc, rule):
                seen.add(q)
                stack.append(q)
    return False


def rmb_astar(
    grid: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    n: int = 3,
    alpha: float = 0.007,
    heuristic: str = "euclidean",
    diagonal: str = "no_corner_cut",
    complete: bool = True,
    weight: float = 1.0,
) -> dict:
    """Run RMB A*; returns status, waypoints, cost (polyline length), expanded, generated, checked."""
    grid = np.asarray(grid) != 0
    hfun = octile if heuristic == "octile" else euclid

    def h(q):
        return 0.0 if weight == 0.0 else weight * hfun(q, goal)

    ndir = 4 if diagonal == "never" else 8
    g = {start: 0.0}
    parent = {start: None}
    closed: set = set()
    expanded_order: list = []
    heap: list = []
    seq = 0
    stats = {"expanded": 0, "generated": 0, "checked": 0}

    def push(q, gq):
        nonlocal seq
        heapq.heappush(heap, (gq + h(q), -gq, seq, q))
        seq += 1
        stats["generated"] += 1

    elbow_of_goal = [None]

    def relax(cn, q, g_cn, step, elbow=None):
        if q in closed:
            return
        gq = g_cn + step + alpha * euclid(q, goal)
        if gq < g.get(q, math.inf):
            g[q] = gq
            parent[q] = cn
            push(q, gq)
            if q == goal:
                elbow_of_goal[0] = elbow

    def run_free(p, d, k):
        # k single steps of direction d from p, each legal under the rule
        for i in range(k):
            stats["checked"] += 1
            r, c = p[0] + i * d[0], p[1] + i * d[1]
            if not step_allowed(grid, r, c, d[0], d[1], diagonal):
                return False
        return True

    push(start, 0.0)
    dense = False
    while True:
        if not heap:
            if not complete or n == 1 or dense or not expanded_order:
                break
            dense = True
            for q in list(expanded_order):
                closed.discard(q)
                push(q, g[q])
            continue
        f, neg_g, _, cn = heapq.heappop(heap)
        g_cn = -neg_g
        if cn in closed or g_cn != g[cn]:
            continue
        if cn == goal:
            path = [cn]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])
            path.reverse()
            if elbow_of_goal[0] is not None:
                path.insert(len(path) - 1, elbow_of_goal[0])
            cost = sum(euclid(path[i - 1], path[i]) for i in range(1, len(path)))
            return {"status": "found", "path": path, "cost": cost, **stats}
        closed.add(cn)
        expanded_order.append(cn)
        stats["expanded"] += 1
        for dr, dc in MOTION_MODEL[:ndir]:
            r, c = cn
            for k in range(1, n + 1):
                if not (0 <= r + dr < grid.shape[0] and 0 <= c + dc < grid.shape[1]):
                    break
                stats["checked"] += 1
                if not step_allowed(grid, r, c, dr, dc, diagonal):
                    break
                r, c = r + dr, c + dc
                is_goal = (r, c) == goal
                if is_goal or k == n or dense:
                    relax(cn, (r, c), g_cn, euclid(cn, (r, c)))
                if is_goal:
                    break
        if n > 1 and diagonal != "never":
            # Goal capture by an octile elbow: a diagonal run and a cardinal run.
            dr, dc = goal[0] - cn[0], goal[1] - cn[1]
            if dr != 0 and dc != 0 and abs(dr) != abs(dc) and max(abs(dr), abs(dc)) <= n:
                diag = (1 if dr > 0 else -1, 1 if dc > 0 else -1)
                nd = min(abs(dr), abs(dc))
                ns = max(abs(dr), abs(dc)) - nd
                card = (diag[0], 0) if abs(dr) > abs(dc) else (0, diag[1])
                step = SQRT2 * nd + ns
                corner1 = (cn[0] + nd * diag[0], cn[1] + nd * diag[1])
                corner2 = (cn[0] + ns * card[0], cn[1] + ns * card[1])
                if run_free(cn, diag, nd) and run_free(corner1, card, ns):
                    relax(cn, goal, g_cn, step, corner1)
                elif run_free(cn, card, ns) and run_free(corner2, diag, nd):
                    relax(cn, goal, g_cn, step, corner2)
    exhaustive = complete or n == 1
    status = "no_path" if exhaustive or not reachable(grid, start, goal, diagonal) else "not_found"
    return {"status": status, "path": [], "cost": math.inf, **stats}


def astar(grid, start, goal, *, heuristic="euclidean", diagonal="no_corner_cut", weight=1.0) -> dict:
    return rmb_astar(grid, start, goal, n=1, alpha=0.0, heuristic=heuristic, diagonal=diagonal,
                     complete=False, weight=weight)


def dijkstra(grid, start, goal, *, diagonal="no_corner_cut") -> dict:
    return rmb_astar(grid, start, goal, n=1, alpha=0.0, diagonal=diagonal, complete=False, weight=0.0)
