"""Memory and time of a short query over a large nav2 costmap, with ``Planner.from_costmap``.

A ``side`` x ``side`` costmap of uint8 codes (a lethal wall with an inflated
band around it, free elsewhere) is handed to ``Planner.from_costmap``, which
copies it (one byte per cell); then a short astar query (radix OPEN list), a
changed 100 x 100 window (``update_costmap``) and the query again. Memory is
the growth of the process's peak RSS beyond the caller's codes; one process
per run, so the peak is this run's.

    python bench/costmap_memory.py            # 20000 x 20000
    python bench/costmap_memory.py --side 4096
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import rmbcore
from rmbcore.costmaps.codes import COST_TRAVEL_MULTIPLIER, LETHAL_OBSTACLE


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--side", type=int, default=20000)
    side = parser.parse_args().side
    codes = np.zeros((side, side), np.uint8)
    codes[side // 2 - 6 : side // 2 + 6, : side - 10] = 120
    codes[side // 2, : side - 10] = LETHAL_OBSTACLE
    before = peak_mb()
    t0 = time.perf_counter()
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=COST_TRAVEL_MULTIPLIER)
    t1 = time.perf_counter()
    start, goal = (side // 2 - 20, 100), (side // 2 - 20, 160)
    first = planner.plan(start, goal, algorithm="astar", open_list="radix")
    t2 = time.perf_counter()
    codes[:100, :100] = 200
    planner.update_costmap(codes[:100, :100], origin=(0, 0))
    t3 = time.perf_counter()
    again = planner.plan(start, goal, algorithm="astar", open_list="radix")
    t4 = time.perf_counter()
    grown = peak_mb() - before
    cells = side * side
    print(f"{side} x {side} costmap ({cells / 2**20:.0f} MiB of codes): from_costmap {1e3 * (t1 - t0):.0f} ms; "
          f"first query {1e3 * (t2 - t1):.2f} ms ({first.expanded} expanded, {first.status}); 100 x 100 window "
          f"update {1e3 * (t3 - t2):.3f} ms; the query again {1e3 * (t4 - t3):.3f} ms ({again.status}); peak RSS "
          f"beyond the codes {grown:.0f} MiB = {grown * 2**20 / cells:.3f} bytes per cell")


if __name__ == "__main__":
    main()
