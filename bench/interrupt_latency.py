"""How soon Ctrl-C (SIGINT) stops one long ``Planner.plan`` / ``rmbcore.plan``: signal to KeyboardInterrupt.

Each round starts a fresh interpreter that plans dijkstra corner to corner on a random N x N grid
(10 % obstacles), sends it SIGINT once it has spent ``--after`` seconds of CPU time in the search,
and reads the time (CLOCK_MONOTONIC, shared by the two processes) at which the child caught
KeyboardInterrupt. One uninterrupted search is timed first, for scale. Linux (reads /proc).

Usage::

    python bench/interrupt_latency.py --size 3000 --rounds 5
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import time

CHILD = """
import signal, sys, time
import numpy as np, rmbcore
signal.signal(signal.SIGINT, signal.default_int_handler)
how, n = sys.argv[1], int(sys.argv[2])
grid = np.random.default_rng(1).random((n, n)) < 0.1
grid[0, 0] = grid[-1, -1] = False
planner = rmbcore.Planner(grid)
run = ((lambda: planner.plan((0, 0), (n - 1, n - 1), algorithm="dijkstra")) if how != "plan" else
       (lambda: rmbcore.plan(grid, (0, 0), (n - 1, n - 1), algorithm="dijkstra")))
if how == "full":
    t = time.monotonic(); r = run(); print("full", time.monotonic() - t, r.status, flush=True); sys.exit()
try:
    print("started", flush=True)
    run()
    print("finished", time.monotonic(), flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
"""


def cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=3000)
    parser.add_argument("--rounds", type=int, default=5, help="interrupts of each entry point")
    parser.add_argument("--after", type=float, default=0.5, help="CPU seconds into the search before SIGINT")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    full = subprocess.run([sys.executable, "-c", CHILD, "full", str(args.size)], capture_output=True, text=True,
                          check=True).stdout.split()
    print(f"uninterrupted dijkstra on {args.size}^2: {float(full[1]):.1f} s ({full[2]})")
    latencies: dict[str, list[float]] = {"Planner.plan": [], "plan": []}
    for _ in range(args.rounds):
        for how, seen in latencies.items():
            child = subprocess.Popen([sys.executable, "-c", CHILD, how, str(args.size)], stdout=subprocess.PIPE,
                                     text=True)
            assert child.stdout.readline().split() == ["started"]
            begun = cpu_seconds(child.pid)
            while cpu_seconds(child.pid) < begun + args.after:
                time.sleep(0.005)
            sent = time.monotonic()
            child.send_signal(signal.SIGINT)
            line = child.stdout.readline().split()
            child.wait()
            if line[0] != "interrupted":
                print(f"{how}: {line}")
                return 1
            seen.append((float(line[1]) - sent) * 1e3)
    for how, seen in latencies.items():
        print(f"{how}: SIGINT to KeyboardInterrupt, median {statistics.median(seen):.1f} ms, "
              f"largest {max(seen):.1f} ms of {len(seen)}")
    print(f"load average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
