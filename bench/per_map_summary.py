"""Per-map medians of A* against RMB A* from a bench_rmb CSV.

Usage: python bench/per_map_summary.py rows.csv [--rmb-n 3]
Prints a Markdown table: median time and expansions per query, their ratios,
and RMB's path cost over the scenario's optimal length (median and worst).
"""

from __future__ import annotations

import argparse
import csv
import statistics
from collections import defaultdict


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", help="rows written by bench_rmb --out")
    parser.add_argument("--rmb-n", type=int, default=3)
    args = parser.parse_args()
    rows: dict[tuple[str, str], dict[str, dict[str, str]]] = defaultdict(dict)
    with open(args.csv, newline="") as f:
        for row in csv.DictReader(f):
            if row["algorithm"] == "astar" or (row["algorithm"] == "rmb" and int(row["n"]) == args.rmb_n):
                rows[(row["map"], row["algorithm"])][row["id"]] = row
    n = args.rmb_n
    print(f"| map | queries | A* median time | A* median expanded | RMB n={n} median time | "
          f"RMB n={n} median expanded | time A*/RMB | expanded A*/RMB | RMB cost / optimal (median, max) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in sorted({m for m, _ in rows}):
        astar, rmb = rows[(name, "astar")], rows[(name, "rmb")]
        ids = sorted(set(astar) & set(rmb), key=int)
        t_a = statistics.median(int(astar[i]["time_ns"]) for i in ids) / 1e3
        t_r = statistics.median(int(rmb[i]["time_ns"]) for i in ids) / 1e3
        e_a = statistics.median(int(astar[i]["expanded"]) for i in ids)
        e_r = statistics.median(int(rmb[i]["expanded"]) for i in ids)
        ratios = [float(rmb[i]["cost"]) / float(rmb[i]["ref_cost"]) for i in ids if float(rmb[i]["ref_cost"]) > 0]
        print(f"| {name} | {len(ids)} | {t_a:.0f} µs | {e_a:.0f} | {t_r:.0f} µs | {e_r:.0f} | {t_a / t_r:.1f} | "
              f"{e_a / max(e_r, 1):.1f} | {statistics.median(ratios):.4f}, {max(ratios):.4f} |")


if __name__ == "__main__":
    main()
