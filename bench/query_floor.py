"""Per-query costs of reuse and bounds, against a baseline build, alternating.

What a query pays for what the core does around the search (rmb/reuse.hpp,
rmb/limits.hpp) and what a Planner pays up front (its own copy of the grid):

* ``Planner.plan`` jps, goal next to the start (the per-query floor, shared
  planner and its workspace pool included);
* ``rmbcore.plan`` jps, the same query (the pooled planner and the check that
  the jump tables still hold: shape and a memcmp of the cells);
* ``Planner.plan`` dijkstra across the grid, search time per expansion
  (``time_s / expanded``: the bound check is one compare per expansion),
  without a bound and with a ``time_limit`` never reached (the clock read
  every 1024 expansions);
* ``Planner(grid)`` construction (the copy of the grid);
* ``plan_many`` of trivial queries on 2 threads, per query.

Each round runs the measurements in a fresh interpreter, once with the
installed rmbcore and once with ``--baseline DIR`` first on ``sys.path`` (a
``pip install --target DIR`` of another commit), alternating; the table
gives the median over rounds of each and their ratio.

    git worktree add --detach /tmp/rmb_base <commit>
    pip install --no-build-isolation --no-deps --target /tmp/rmb_base_site /tmp/rmb_base
    taskset -c 1 python bench/query_floor.py --baseline /tmp/rmb_base_site
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

MEASURE = r"""
import json, sys, time
import numpy as np
import rmbcore

size = int(sys.argv[1])
grid = np.zeros((size, size), bool)
grid[size // 2, 1:-1] = True

def best(call, batch, reps):
    out = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(batch):
            call()
        out = min(out, (time.perf_counter() - t0) / batch)
    return out

planner = rmbcore.Planner(grid)
planner.plan((10, 10), (10, 11), algorithm="jps")
rmbcore.plan(grid, (10, 10), (10, 11), algorithm="jps")
far = (size - 1, size - 1)
runs = [planner.plan((0, 0), far, algorithm="dijkstra") for _ in range(5)]
try:  # a bound that is checked at every checkpoint but never reached (not in builds before bounds)
    bounded = [planner.plan((0, 0), far, algorithm="dijkstra", time_limit=3600.0) for _ in range(5)]
    per_bounded = 1e9 * min(r.time_s / r.expanded for r in bounded)
except TypeError:
    per_bounded = float("nan")
starts = np.array([(10, 10)] * 2000)
goals = np.array([(10, 11)] * 2000)
rmbcore.plan_many(grid, starts, goals, algorithm="astar", threads=2)
print(json.dumps({
    "Planner.plan jps, trivial (us)": 1e6 * best(lambda: planner.plan((10, 10), (10, 11), algorithm="jps"), 200, 40),
    "plan jps, trivial (us)": 1e6 * best(lambda: rmbcore.plan(grid, (10, 10), (10, 11), algorithm="jps"), 200, 40),
    "dijkstra search per expansion (ns)": 1e9 * min(r.time_s / r.expanded for r in runs),
    "dijkstra per expansion, time_limit set (ns)": per_bounded,
    "Planner(grid) (us)": 1e6 * best(lambda: rmbcore.Planner(grid), 20, 20),
    "plan_many trivial, per query (us)": 1e6 * best(
        lambda: rmbcore.plan_many(grid, starts, goals, algorithm="astar", threads=2), 1, 10) / len(starts),
}))
"""


def run(baseline: str | None, size: int) -> dict[str, float]:
    env = dict(os.environ)
    if baseline:
        env["PYTHONPATH"] = baseline + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", MEASURE, str(size)], env=env, capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout)


BOUNDS = r"""
import json, statistics, sys
import numpy as np
import rmbcore

size = int(sys.argv[1])
grid = np.zeros((size, size), bool)
grid[size // 2, 1:-1] = True
planner = rmbcore.Planner(grid)
kinds = {"no bound": {}, "time_limit=3600": {"time_limit": 3600.0}, "max_expansions=1e9": {"max_expansions": 10**9}}
per = {k: [] for k in kinds}
for _ in range(15):
    for kind, bound in kinds.items():
        r = planner.plan((0, 0), (size - 1, size - 1), algorithm="dijkstra", **bound)
        per[kind].append(1e9 * r.time_s / r.expanded)
print(json.dumps({k: [statistics.median(v), min(v)] for k, v in per.items()}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", required=True, help="site directory of the baseline build (pip --target)")
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    new: list[dict[str, float]] = []
    old: list[dict[str, float]] = []
    for _ in range(args.rounds):
        old.append(run(args.baseline, args.size))
        new.append(run(None, args.size))
    print(f"grid {args.size}x{args.size}, {args.rounds} rounds, load average {os.getloadavg()[0]:.2f}")
    print("| measure | baseline | this build | ratio |")
    print("|---|--:|--:|--:|")
    for key in new[0]:
        a = statistics.median(r[key] for r in old)
        b = statistics.median(r[key] for r in new)
        print(f"| {key} | {a:.3f} | {b:.3f} | {b / a:.2f} |" if a == a else f"| {key} | - | {b:.3f} | - |")
    out = subprocess.run([sys.executable, "-c", BOUNDS, str(args.size)], capture_output=True, text=True, check=True)
    print("\nthis build, dijkstra ns per expansion, bounds alternating in one interpreter (15 runs each)")
    print("| bound | median | best |")
    print("|---|--:|--:|")
    for kind, (median, best) in json.loads(out.stdout).items():
        print(f"| {kind} | {median:.1f} | {best:.1f} |")


if __name__ == "__main__":
    main()
