"""How much line-of-sight smoothing shortens RMB A* paths on the paper's maps.

Maps are the paper's 261 x 261 maps (Section IV-A: 201 x 201 image, threshold 128,
a 15-cell free border inside a 15-cell obstacle border, start and goal on the free
border's centre line, direction k mod 4), made by ``rmbcore.paper.datasets.prepared_maps``
from ``../shared/datasets/motion_planning_datasets`` (or from the procedural
generators with ``--procedural``). For every map and n = 1..6, RMB A* (alpha =
0.007, complete) plans, :func:`rmbcore.smooth` shortcuts the path, and A* gives the
optimal 8-connected cost for reference. Costs are polyline lengths in cells.

    python bench/smoothing.py --per-family 20            # 5 families x 20 maps
    python bench/smoothing.py --per-family 5 --procedural

Prints one Markdown table (per n, over all maps) and one of the mean shortening
per family and n; ``--csv FILE`` also writes every (map, n) row.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import rmbcore
from rmbcore.paper import datasets

DEFAULT_DATASET = Path(__file__).resolve().parent.parent.parent / "shared" / "datasets" / "motion_planning_datasets"


def measure(source: Path | None, per_family: int, sizes: str = "261x261") -> list[dict]:
    rows = []
    for family in datasets.FAMILIES:
        for m in datasets.prepared_maps(source, family, sizes, indices=range(per_family)):
            planner = rmbcore.Planner(m.grid)
            optimal = planner.plan(m.start, m.goal, algorithm="astar")
            for n in range(1, 7):
                r = planner.plan(m.start, m.goal, algorithm="rmb", n=n, alpha=0.007)
                if not r.found:
                    rows.append({"map_id": m.map_id, "family": family, "n": n, "status": r.status})
                    continue
                t0 = time.perf_counter()
                s = rmbcore.smooth(r, m.grid)
                smooth_s = time.perf_counter() - t0
                rows.append({
                    "map_id": m.map_id, "family": family, "n": n, "status": r.status,
                    "optimal": optimal.cost, "cost": r.cost, "smoothed": s.cost,
                    "waypoints": len(r.path), "smoothed_waypoints": len(s.path),
                    "plan_s": r.time_s, "smooth_s": smooth_s,
                })
    return rows


def pct(a: float, b: float) -> float:
    return 100.0 * (a - b) / a


def report(rows: list[dict]) -> str:
    found = [r for r in rows if r["status"] == "found"]
    out = [
        "| n | paths | RMB cost | smoothed | shortened by | RMB over A* | smoothed over A* | waypoints | "
        "smoothed waypoints | smoothing time |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for n in range(1, 7):
        g = [r for r in found if r["n"] == n]
        if not g:
            continue
        out.append(
            f"| {n} | {len(g)} | {statistics.mean(r['cost'] for r in g):.2f} "
            f"| {statistics.mean(r['smoothed'] for r in g):.2f} "
            f"| {statistics.mean(pct(r['cost'], r['smoothed']) for r in g):.2f} % "
            f"| {statistics.mean(100 * (r['cost'] / r['optimal'] - 1) for r in g):+.2f} % "
            f"| {statistics.mean(100 * (r['smoothed'] / r['optimal'] - 1) for r in g):+.2f} % "
            f"| {statistics.mean(r['waypoints'] for r in g):.1f} "
            f"| {statistics.mean(r['smoothed_waypoints'] for r in g):.1f} "
            f"| {1e3 * statistics.median(r['smooth_s'] for r in g):.2f} ms |"
        )
    out += ["", "Mean shortening by family and n:", "",
            "| family | " + " | ".join(f"n={n}" for n in range(1, 7)) + " |",
            "|---|" + "---|" * 6]
    for family in datasets.FAMILIES:
        cells = []
        for n in range(1, 7):
            g = [pct(r["cost"], r["smoothed"]) for r in found if r["n"] == n and r["family"] == family]
            cells.append(f"{statistics.mean(g):.2f} %" if g else "-")
        out.append(f"| {family} | " + " | ".join(cells) + " |")
    missing = len(rows) - len(found)
    longer = sum(r["smoothed"] > r["cost"] + 1e-9 for r in found)
    out += ["", f"{len(found)} paths smoothed, {missing} queries without a path; "
            f"smoothed paths longer than their input: {longer}."]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dataset", type=Path, default=DEFAULT_DATASET, help="motion_planning_datasets folder")
    parser.add_argument("--procedural", action="store_true", help="use the procedural generators instead")
    parser.add_argument("--per-family", type=int, default=20, help="maps per family (indices 0..K-1)")
    parser.add_argument("--csv", type=Path, help="also write every row here")
    args = parser.parse_args(argv)
    source = None if args.procedural else args.dataset
    if source is not None and not (source / "forest").is_dir():
        print(f"dataset not found in {source}; use --dataset or --procedural", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    rows = measure(source, args.per_family)
    print(f"# Path smoothing: {args.per_family} maps x {len(datasets.FAMILIES)} families, 261x261, "
          f"{'procedural' if source is None else source.name}; {time.perf_counter() - t0:.1f} s\n")
    print(report(rows))
    if args.csv:
        keys = sorted({k for r in rows for k in r})
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
    assert all(r["smoothed"] <= r["cost"] + 1e-9 for r in rows if r["status"] == "found")
    return 0


if __name__ == "__main__":
    np.seterr(all="raise")
    sys.exit(main())
