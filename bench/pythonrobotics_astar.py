"""Is tie-breaking why the paper's A* expands more than ours? An A* with PythonRobotics' semantics, side by side.

The paper's A* numbers (Table IV) are 1.9-3.4 times ours. If its A* is the
PythonRobotics one (``PathPlanning/AStar/a_star.py``), the difference could lie in
that implementation's details. This script re-implements those details, in
pure Python, and counts its expansions on the paper's prepared maps against
``rmbcore.plan(..., algorithm="astar")``:

* OPEN is a dict keyed by cell; each step takes ``min(open_set, key=cost + h)``,
  i.e. the *first* minimum in the dict's insertion order, and a cheaper path to
  a cell already in OPEN replaces the value under its key (so the key keeps its
  original place in that order);
* h is the Euclidean distance (weight 1.0), moves cost 1 and sqrt(2) in the
  motion order (+1,0) (0,+1) (-1,0) (0,-1) (-1,-1) (-1,+1) (+1,-1) (+1,+1), and a
  diagonal move checks only its destination cell (corner cutting: rmbcore's
  ``diagonal="allow"``);
* the search stops when the goal is taken from OPEN; expansions are the cells
  moved to the closed set (the goal is not one, as in rmbcore).

The default runs an exact equivalent of that rule with a heap ordered by
(f, the cell's first insertion into OPEN); ``--literal`` runs the dict scan
itself (slow: a scan of OPEN per expansion), and ``--check K`` runs both on K
maps and asserts they expand the same cells.

Usage: python bench/pythonrobotics_astar.py [--dataset DIR] [--size 261x261] [--maps-per-family 12]
Prints per-family means and the overall mean of expansions: PythonRobotics semantics,
rmbcore astar with the experiment's rule (no_corner_cut) and with corner cutting (allow),
and on how many maps the PythonRobotics count is within 1 % of ours.
"""

from __future__ import annotations

import argparse
import heapq
import math
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

import rmbcore
from rmbcore.paper import datasets

MOTION = ((1, 0, 1.0), (0, 1, 1.0), (-1, 0, 1.0), (0, -1, 1.0),
          (-1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (1, 1, math.sqrt(2)))
DEFAULT_DATASET = Path(__file__).resolve().parent.parent.parent / "shared" / "datasets" / "motion_planning_datasets"


def _h(goal: tuple[int, int], x: int, y: int) -> float:
    return 1.0 * math.hypot(goal[0] - x, goal[1] - y)


def _successors(current: tuple[int, int], blocked: list[list[bool]],
                closed: set[tuple[int, int]]) -> Iterator[tuple[tuple[int, int], float]]:
    """The neighbours in the motion order: inside the grid, free (only the destination is checked), not closed."""
    for dx, dy, step in MOTION:
        x, y = current[0] + dx, current[1] + dy
        if 0 <= x < len(blocked) and 0 <= y < len(blocked[0]) and not blocked[x][y] and (x, y) not in closed:
            yield (x, y), step


def pythonrobotics_literal(grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> tuple[int, float]:
    """The dict-OPEN loop as written there; returns (cells expanded, path cost), cost inf when none."""
    blocked = grid.tolist()
    open_set: dict[tuple[int, int], float] = {start: 0.0}
    closed: set[tuple[int, int]] = set()
    while open_set:
        current = min(open_set, key=lambda o: open_set[o] + _h(goal, o[0], o[1]))
        cost = open_set[current]
        if current == goal:
            return len(closed), cost
        del open_set[current]
        closed.add(current)
        for node, step in _successors(current, blocked, closed):
            if node not in open_set or open_set[node] > cost + step:
                open_set[node] = cost + step
    return len(closed), math.inf


def pythonrobotics_heap(grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> tuple[int, float]:
    """The same rule with a heap: the least (f, first insertion into OPEN) is the dict scan's first minimum."""
    blocked = grid.tolist()
    best: dict[tuple[int, int], float] = {start: 0.0}
    order: dict[tuple[int, int], int] = {start: 0}
    heap = [(_h(goal, *start), 0, start)]
    closed: set[tuple[int, int]] = set()
    while heap:
        f, seq, current = heapq.heappop(heap)
        if current in closed or f != best[current] + _h(goal, *current):
            continue  # stale: the cell was closed, or a cheaper value replaced this one
        cost = best[current]
        if current == goal:
            return len(closed), cost
        closed.add(current)
        for node, step in _successors(current, blocked, closed):
            new = cost + step
            if node not in best or best[node] > new:
                best[node] = new
                order.setdefault(node, len(order))  # a replaced value keeps the key's place
                heapq.heappush(heap, (new + _h(goal, *node), order[node], node))
    return len(closed), math.inf


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default=str(DEFAULT_DATASET), help="motion_planning_datasets folder")
    parser.add_argument("--size", default="261x261", choices=datasets.SIZES)
    parser.add_argument("--maps-per-family", type=int, default=12, help="first K maps of each family (12)")
    parser.add_argument("--literal", action="store_true", help="run the dict scan itself (slow)")
    parser.add_argument("--check", type=int, default=0, metavar="K",
                        help="also run the literal loop on the first K maps and require equal counts")
    args = parser.parse_args()
    if not Path(args.dataset).is_dir():
        raise SystemExit(f"no dataset at {args.dataset} (give --dataset DIR)")
    search = pythonrobotics_literal if args.literal else pythonrobotics_heap
    began = time.perf_counter()
    rows = []
    checked = 0
    for family in datasets.FAMILIES:
        for m in datasets.prepared_maps(args.dataset, family, args.size, range(args.maps_per_family)):
            start, goal = tuple(m.start), tuple(m.goal)
            expanded, cost = search(m.grid, start, goal)
            if checked < args.check:
                assert pythonrobotics_literal(m.grid, start, goal) == (expanded, cost), m.map_id
                checked += 1
            ours = rmbcore.plan(m.grid, start, goal, algorithm="astar")
            allow = rmbcore.plan(m.grid, start, goal, algorithm="astar", diagonal="allow")
            assert math.isclose(cost, allow.cost, rel_tol=1e-9), (m.map_id, cost, allow.cost)  # both optimal
            rows.append((family, expanded, ours.expanded, allow.expanded))
    wall = time.perf_counter() - began
    print(f"{len(rows)} maps of {args.size} ({args.maps_per_family} per family), {args.dataset}; "
          f"{'literal dict scan' if args.literal else 'heap equivalent'}"
          + (f", checked against the literal loop on {checked} maps" if checked else "") + f"; {wall:.0f} s")
    print()
    print("| family | maps | PythonRobotics A* | rmbcore astar (no_corner_cut) | rmbcore astar (allow) "
          "| PythonRobotics / rmbcore |")
    print("|---|---:|---:|---:|---:|---:|")
    for family in (*datasets.FAMILIES, "all"):
        chosen = [r for r in rows if family in ("all", r[0])]
        pr, ours, allow = (float(np.mean([r[k] for r in chosen])) for k in (1, 2, 3))
        print(f"| {family} | {len(chosen)} | {pr:.1f} | {ours:.1f} | {allow:.1f} | {pr / ours:.4f} |")
    within = sum(abs(r[1] - r[2]) <= 0.01 * r[2] for r in rows)
    print()
    print(f"PythonRobotics semantics within 1 % of rmbcore astar (no_corner_cut) on {within} of {len(rows)} maps; "
          f"median per-map ratio {np.median([r[1] / r[2] for r in rows]):.4f}.")


if __name__ == "__main__":
    main()
