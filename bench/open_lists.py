"""The OPEN lists of astar and dijkstra on large plain grids: heap against indexed.

One query per map and planner (corner to corner), both OPEN lists on the same
query in one process, alternating (the order reversed from one round to the
next); a query's time is its fastest of the rounds. Maps: an open square and
a seeded 30 % random map per size. dijkstra's `indexed` on grids of more than
2^19 cells runs the heap itself (types.hpp); astar's runs indexed on every
grid. Both through `rmb::Planner`'s options as Python passes them.

    taskset -c 0 python bench/open_lists.py --sizes 512 724 1024 1448 2000 --rounds 3
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import rmbcore


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 724, 1024, 1448, 2000])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; sizes {args.sizes}; {args.rounds} rounds")
    print("| map | planner | heap ms | indexed ms | indexed / heap | expanded |")
    print("|---|---|--:|--:|--:|--:|")
    rng = np.random.default_rng(0)
    for n in args.sizes:
        random = rng.random((n, n)) < 0.3
        random[0, 0] = random[-1, -1] = False
        for name, grid in ((f"open {n}x{n}", np.zeros((n, n), bool)), (f"random 30 % {n}x{n}", random)):
            for algorithm in ("dijkstra", "astar"):
                planners = {ol: rmbcore.Planner(grid) for ol in ("heap", "indexed")}
                times: dict[str, list[float]] = {"heap": [], "indexed": []}
                for k in range(args.rounds):
                    for ol in ("heap", "indexed") if k % 2 == 0 else ("indexed", "heap"):
                        t0 = time.perf_counter()
                        r = planners[ol].plan((0, 0), (n - 1, n - 1), algorithm=algorithm, open_list=ol)
                        times[ol].append(time.perf_counter() - t0)
                if not r.found or r.expanded < 1000:
                    continue  # walled in, or a straight line: nothing to compare
                h, i = min(times["heap"]), min(times["indexed"])
                row = f"| {name} | {algorithm} | {h * 1e3:.1f} | {i * 1e3:.1f} | {i / h:.2f} | {r.expanded} |"
                print(row, flush=True)


if __name__ == "__main__":
    main()
