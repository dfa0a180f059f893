"""A small, readable pure-Python reference of RMB A* (and so of A* and Dijkstra).

It follows docs/design.md §3 line by line and shares no code with the C++ core:
the supercover line is computed from exact rational crossing points
(``fractions.Fraction``) rather than the core's integer walk. The test suite
checks that the core agrees with it on status, cost and expansions.

Order of OPEN: smallest f, then largest g (rounded to float), then smallest
cell index — the tie rule the core documents. Floating-point expressions are written in the same order
as the core's so that ties break identically. A diagonal step counts
``SEARCH_SQRT2`` (sqrt 2 rounded to float precision, so sums of moves are
exact); a path's reported cost is its exact Euclidean length.

Both successor rules are here: ``"paper"`` (docs/design.md §3) and
``"openings"`` (the local rule beyond the paper, described at the top of
``include/rmb/motion_block.hpp``), written from that description.
"""

from __future__ import annotations

import heapq
import math
from fractions import Fraction

import numpy as np

MOTION_MODEL = [(1, 0), (0, 1), (-1, 0), (0, -1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
SQRT2 = math.sqrt(2.0)
SEARCH_SQRT2 = float(np.float32(SQRT2))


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
    return SEARCH_SQRT2 * min(dr, dc) + (max(dr, dc) - min(dr, dc))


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


def _sign(v: int) -> int:
    return (v > 0) - (v < 0)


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
    successors: str = "paper",
) -> dict:
    """Run RMB A*; returns status, waypoints, cost (polyline length), expanded, generated, checked, fallbacks."""
    grid = np.asarray(grid) != 0
    hfun = octile if heuristic == "octile" else euclid
    openings = successors == "openings"
    LATTICE, OPENING = 0, 1

    def h(q):
        return 0.0 if weight == 0.0 else weight * hfun(q, goal)

    def inside(r, c):
        return 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]

    ndir = 4 if diagonal == "never" else 8
    g = {start: 0.0}
    parent = {start: None}
    tag = {start: LATTICE}
    closed: set = set()
    expanded_order: list = []
    heap: list = []
    stats = {"expanded": 0, "generated": 0, "checked": 0, "fallbacks": 0}
    deferred: list = []  # (cell, parent, g): openings met while the lattice alone searches
    mode = {"dense": False, "openings_on": False, "gathering": False}

    width = grid.shape[1]

    def push(q, gq):
        # OPEN's order: least f, then greatest g rounded to float, then least cell index.
        heapq.heappush(heap, (gq + h(q), -float(np.float32(gq)), q[0] * width + q[1], q))
        stats["generated"] += 1

    elbow_of_goal = [None]

    def relax(cn, q, gq, q_tag=LATTICE, elbow=None):
        if q in closed or not gq < g.get(q, math.inf):
            return False
        g[q] = gq
        parent[q] = cn
        tag[q] = q_tag
        push(q, gq)
        if q == goal:
            elbow_of_goal[0] = elbow
        return True

    def g_of(g_cn, q, run):
        gq = g_cn + run
        if alpha != 0.0:
            gq += alpha * euclid(q, goal)
        return gq

    def unit(d):
        return SEARCH_SQRT2 if d[0] and d[1] else 1.0

    def run_free(p, d, k):
        # k single steps of direction d from p, each legal under the rule; returns (free, search length)
        length = 0.0
        for i in range(k):
            stats["checked"] += 1
            r, c = p[0] + i * d[0], p[1] + i * d[1]
            if not step_allowed(grid, r, c, d[0], d[1], diagonal):
                return False, length
            length += unit(d)
        return True, length

    def side_opens(r, c, dr, dc):
        sr, sc = (1 if dc else 0), (1 if dr else 0)
        return (free(grid, r + sr, c + sc) and not free(grid, r - dr + sr, c - dc + sc)) or (
            free(grid, r - sr, c - sc) and not free(grid, r - dr - sr, c - dc - sc))

    def open_at(cn, g_cn, q, run):
        gq = g_of(g_cn, q, run)
        if mode["gathering"]:
            deferred.append((q, cn, gq))
        else:
            relax(cn, q, gq, OPENING)

    def sweep(cn, g_cn, d, successor_tag):
        dr, dc = d
        cardinal = dr == 0 or dc == 0
        local = mode["openings_on"] and not mode["dense"]
        r, c = cn
        run = 0.0
        last_taken = False
        k = 1
        while k <= n:
            if not inside(r + dr, c + dc):
                break
            stats["checked"] += 1
            if not step_allowed(grid, r, c, dr, dc, diagonal):
                break
            r, c = r + dr, c + dc
            run += unit(d)
            is_goal = (r, c) == goal
            last_taken = True
            if is_goal or k == n or mode["dense"]:
                if not mode["gathering"]:
                    relax(cn, (r, c), g_of(g_cn, (r, c), run), LATTICE if is_goal else successor_tag)
                if is_goal:
                    return
            elif local and cardinal and side_opens(r, c, dr, dc):
                open_at(cn, g_cn, (r, c), run)
            else:
                last_taken = False
            k += 1
        if local and 1 < k <= n and not last_taken:  # stopped early: the last free cell
            open_at(cn, g_cn, (r, c), run)

    push(start, 0.0)
    while True:
        if not heap:
            if openings and n > 1 and not mode["openings_on"] and not mode["dense"]:
                # Phase 2: walk the sweeps of every expanded node again, gathering their openings.
                mode["openings_on"] = mode["gathering"] = True
                for q in expanded_order:
                    for d in MOTION_MODEL[:ndir]:
                        sweep(q, g[q], d, LATTICE)
                mode["gathering"] = False
                refilled = False
                for q, p, gq in deferred:
                    if q in closed or not gq < g.get(q, math.inf):
                        continue
                    g[q], parent[q], tag[q] = gq, p, OPENING
                    push(q, gq)
                    refilled = True
                deferred.clear()
                if refilled:
                    continue
            if not complete or n == 1 or mode["dense"] or not expanded_order:
                break
            mode["dense"] = True
            stats["fallbacks"] += 1
            for q in list(expanded_order):
                closed.discard(q)
                push(q, g[q])
            continue
        f, _, _, cn = heapq.heappop(heap)
        if cn in closed:  # stale: the cell's current entry (smaller f) popped first
            continue
        g_cn = g[cn]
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
        if tag[cn] == LATTICE or mode["dense"]:
            for d in MOTION_MODEL[:ndir]:
                sweep(cn, g_cn, d, LATTICE)
        else:
            # An opening node: on along its ray, into opened sides, or along the wall that stopped it.
            p = parent[cn]
            dr, dc = _sign(cn[0] - p[0]), _sign(cn[1] - p[1])
            cardinal = dr == 0 or dc == 0
            if step_allowed(grid, cn[0], cn[1], dr, dc, diagonal):
                sweep(cn, g_cn, (dr, dc), OPENING)
                if cardinal:
                    for side in (1, -1):
                        sr, sc = side * (dc != 0), side * (dr != 0)
                        if free(grid, cn[0] + sr, cn[1] + sc) and not free(grid, cn[0] - dr + sr, cn[1] - dc + sc):
                            sweep(cn, g_cn, (sr, sc), LATTICE)
            elif cardinal:
                sweep(cn, g_cn, (int(dc != 0), int(dr != 0)), OPENING)
                sweep(cn, g_cn, (-int(dc != 0), -int(dr != 0)), OPENING)
            else:
                sweep(cn, g_cn, (dr, 0), OPENING)
                sweep(cn, g_cn, (0, dc), OPENING)
        if n > 1 and diagonal != "never":
            # Goal capture by an octile elbow: a diagonal run and a cardinal run.
            dr, dc = goal[0] - cn[0], goal[1] - cn[1]
            if dr != 0 and dc != 0 and abs(dr) != abs(dc) and max(abs(dr), abs(dc)) <= n:
                diag = (1 if dr > 0 else -1, 1 if dc > 0 else -1)
                nd = min(abs(dr), abs(dc))
                ns = max(abs(dr), abs(dc)) - nd
                card = (diag[0], 0) if abs(dr) > abs(dc) else (0, diag[1])
                corner1 = (cn[0] + nd * diag[0], cn[1] + nd * diag[1])
                corner2 = (cn[0] + ns * card[0], cn[1] + ns * card[1])
                ok1, l1 = run_free(cn, diag, nd)
                ok2, l2 = run_free(corner1, card, ns) if ok1 else (False, 0.0)
                if ok1 and ok2:
                    relax(cn, goal, g_of(g_cn, goal, l1 + l2), LATTICE, corner1)
                else:
                    ok3, l3 = run_free(cn, card, ns)
                    ok4, l4 = run_free(corner2, diag, nd) if ok3 else (False, 0.0)
                    if ok3 and ok4:
                        relax(cn, goal, g_of(g_cn, goal, l3 + l4), LATTICE, corner2)
    exhaustive = complete or n == 1
    status = "no_path" if exhaustive or not reachable(grid, start, goal, diagonal) else "not_found"
    return {"status": status, "path": [], "cost": math.inf, **stats}


def astar(grid, start, goal, *, heuristic="euclidean", diagonal="no_corner_cut", weight=1.0) -> dict:
    return rmb_astar(grid, start, goal, n=1, alpha=0.0, heuristic=heuristic, diagonal=diagonal,
                     complete=False, weight=weight)


def dijkstra(grid, start, goal, *, diagonal="no_corner_cut") -> dict:
    return rmb_astar(grid, start, goal, n=1, alpha=0.0, diagonal=diagonal, complete=False, weight=0.0)


def assert_agrees(got, want: dict, what: str) -> None:
    """A core PlanResult equals this reference's answer: status, counters, fallbacks, and path and cost when found."""
    assert got.status == want["status"], what
    assert (got.expanded, got.generated, got.checked, got.fallbacks) == (
        want["expanded"], want["generated"], want["checked"], want["fallbacks"]), what
    if want["status"] == "found":
        assert got.path.tolist() == [list(p) for p in want["path"]], what
        assert got.cost == want["cost"], what
