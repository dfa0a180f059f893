"""Python call overhead of rmbcore.plan for a trivial query (the goal next to the start).

A query that expands one node measures what a call costs beyond the search:
argument checks, option validation, the native call and building the
PlanResult. Planner.plan is shown beside it, and the search alone (time_s,
timed in C++). Best of ``--reps`` batches of ``--batch`` calls.

    python bench/overhead.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import rmbcore


def best_per_call(call, batch: int, reps: int) -> float:
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(batch):
            call()
        best = min(best, (time.perf_counter() - t0) / batch)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 512, 2048])
    parser.add_argument("--batch", type=int, default=200)
    parser.add_argument("--reps", type=int, default=80)
    args = parser.parse_args()
    print("| grid | plan astar µs | plan rmb µs | plan dijkstra µs | Planner.plan astar µs | search alone µs |")
    print("|---|--:|--:|--:|--:|--:|")
    start, goal = (10, 10), (10, 11)
    for n in args.sizes:
        grid = np.zeros((n, n), bool)
        cells = [best_per_call(lambda a=a, g=grid: rmbcore.plan(g, start, goal, algorithm=a), args.batch, args.reps)
                 for a in ("astar", "rmb", "dijkstra")]
        planner = rmbcore.Planner(grid)
        cells.append(best_per_call(lambda p=planner: p.plan(start, goal, algorithm="astar"), args.batch, args.reps))
        search = min(rmbcore.plan(grid, start, goal, algorithm="astar").time_s for _ in range(100))
        print(f"| {n}² | " + " | ".join(f"{1e6 * c:.1f}" for c in cells) + f" | {1e6 * search:.1f} |")


if __name__ == "__main__":
    main()
