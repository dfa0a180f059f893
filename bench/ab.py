"""Two bench_rmb builds against each other: the same queries, runs alternating, ratios new / old.

Usage::

    taskset -c 1 python bench/ab.py --old OLD/bench_rmb --new NEW/bench_rmb \\
        --maps ../shared/datasets/movingai --map AR0011SR.map --map maze512-32-9.map \\
        --rounds 3 -- --algorithms astar,rmb,jps --n 3 --limit 300

Runs old, new, old, new, ... (``--rounds`` pairs) on the named maps with the
bench_rmb arguments after ``--``, checks that both builds give the same rows
(every column but ``time_ns``), and prints per (map, algorithm) the median
search time of each build over all its runs and the ratio new / old, then the
geometric mean of the ratios per algorithm. The load average is printed
before and after: ratios from a loaded machine spread more.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path


def run(binary: str, maps: Path, extra: list[str], out: Path) -> list[dict[str, str]]:
    subprocess.run([binary, "--maps", str(maps), *extra, "--out", str(out)], check=True,
                   stderr=subprocess.DEVNULL)
    with open(out, newline="") as f:
        return list(csv.DictReader(f))


def main(argv: list[str]) -> int:
    split = argv.index("--") if "--" in argv else len(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", required=True, help="the baseline bench_rmb")
    parser.add_argument("--new", required=True, help="the bench_rmb to compare")
    parser.add_argument("--maps", required=True, type=Path, help="folder of MovingAI .map + .map.scen")
    parser.add_argument("--map", action="append", required=True, help="a map of that folder (repeatable)")
    parser.add_argument("--rounds", type=int, default=3, help="old/new pairs (default 3)")
    args = parser.parse_args(argv[:split])
    extra = argv[split + 1:]
    print(f"load average {os.getloadavg()[0]:.2f}; affinity {sorted(os.sched_getaffinity(0))}")
    times: dict[str, dict[tuple[str, str], list[float]]] = {"old": defaultdict(list), "new": defaultdict(list)}
    reference: list[tuple] | None = None
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "maps"
        folder.mkdir()
        for name in args.map:
            for suffix in ("", ".scen"):
                (folder / (name + suffix)).symlink_to((args.maps / (name + suffix)).resolve())
        for _ in range(args.rounds):
            for label, binary in (("old", args.old), ("new", args.new)):
                rows = run(binary, folder, extra, Path(tmp) / f"{label}.csv")
                same = [tuple(v for k, v in r.items() if k != "time_ns") for r in rows]
                if reference is None:
                    reference = same
                elif same != reference:
                    print(f"different rows from {label} ({binary})", file=sys.stderr)
                    return 1
                for r in rows:
                    label_key = r["algorithm"] + (f" n={r['n']}" if r["algorithm"] == "rmb" else "")
                    times[label][(r["map"], label_key)].append(float(r["time_ns"]))
    print(f"rows identical in all {2 * args.rounds} runs: {len(reference or [])} rows")
    print("| map | algorithm | old median µs | new median µs | new / old |")
    print("|---|---|---:|---:|---:|")
    ratios: dict[str, list[float]] = defaultdict(list)
    for key in sorted(times["old"]):
        old, new = statistics.median(times["old"][key]) / 1e3, statistics.median(times["new"][key]) / 1e3
        ratio = new / old if old > 0 else math.nan
        ratios[key[1]].append(ratio)
        print(f"| {key[0]} | {key[1]} | {old:.1f} | {new:.1f} | {ratio:.3f} |")
    for algorithm, values in sorted(ratios.items()):
        print(f"geometric mean new / old, {algorithm}: {math.exp(statistics.mean(map(math.log, values))):.3f}")
    print(f"load average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
