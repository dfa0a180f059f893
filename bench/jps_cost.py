"""jps_cost (jump point search over costs) against astar's cost search and indexed OPEN list, over costmaps.

One process, the searches alternating per query (the order rotating from query to query), each run
``--repeat`` times, the fastest counting; pin it to one core (``taskset -c 1``). The time is the wall
time of ``Planner.plan()`` in Python, one ``Planner.from_costmap`` per map built (and its jps_cost
flags) before the queries. Searches: ``jps_cost``; astar ``open_list="radix"`` (the cost search of
docs/design.md §6 up to 2^22 cells, the radix heap beyond); astar ``open_list="indexed"`` (the heap's
order); astar with no option (``"auto"``, the default: jps_cost or
the cost search, docs/design.md §6). Every path's weighted cost is compared with the radix search's.

Maps (``--small``): the large MovingAI maps of ``../shared/datasets/movingai`` (their scenarios, the
longest buckets) and the paper's maps (261 x 261 and 462 x 462 tiles of
``../shared/datasets/motion_planning_datasets``, ``--per-family`` per family and size, seeded queries
in the largest component), with a 1-cell lethal border, inflated as
``rmbcore.costmap(inscribed_radius=0.5, inflation_radius=6, cost_scaling_factor=0.7)`` in cells,
``cost_travel_multiplier=4.032`` (bench/navfn.py's costmaps). ``--big S``: MovingAI's Berlin_0_256
scaled up to S x S cells of 0.05 m and inflated with nav2's bringup defaults (robot radius 0.22 m,
inflation radius 0.55 m, cost scaling 3.0 per metre), long queries (Manhattan distance > S) between
free cells of the largest component; ``--big-only jps_cost`` runs jps_cost alone there (8000^2).

    taskset -c 1 python bench/jps_cost.py --small --big 4096
    taskset -c 1 python bench/jps_cost.py --big 8000 --big-only jps_cost --big-queries 3
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import rmbcore
from rmbcore.maps import movingai
from rmbcore.paper import datasets

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "datasets"
if not SHARED.is_dir():
    SHARED = Path("/work/shared/datasets")
MOVINGAI = ("32room_000", "AR0011SR", "brc202d", "den312d", "lak303d", "maze512-32-9", "random512-10-0",
            "Berlin_0_256", "arena")
INFLATION = {"inscribed_radius": 0.5, "inflation_radius": 6.0, "cost_scaling_factor": 0.7}
MULTIPLIER = 4.032
SEARCHES = {
    "jps_cost": {"algorithm": "jps_cost"},
    "astar radix": {"algorithm": "astar", "open_list": "radix"},
    "astar indexed": {"algorithm": "astar", "open_list": "indexed"},
    "astar (default)": {"algorithm": "astar"},
}


def largest_component_pairs(blocked: np.ndarray, count: int, seed: int, min_manhattan: int = 0) -> list:
    from scipy import ndimage

    labels, n = ndimage.label(~blocked, structure=np.ones((3, 3)))
    if n == 0:
        return []
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    cells = np.argwhere(labels == int(np.argmax(sizes)))
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(200 * count):
        a, b = cells[rng.integers(len(cells))], cells[rng.integers(len(cells))]
        if abs(int(a[0]) - int(b[0])) + abs(int(a[1]) - int(b[1])) > min_manhattan:
            pairs.append((tuple(map(int, a)), tuple(map(int, b))))
            if len(pairs) == count:
                break
    return pairs


def bordered(grid: np.ndarray) -> np.ndarray:
    grid = np.asarray(grid, bool).copy()
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
    return grid


def small_maps(args) -> list:
    maps = []
    for name in MOVINGAI:
        path = SHARED / "movingai" / f"{name}.map"
        if not path.exists():
            continue
        grid, scenarios = movingai.read_map_and_scen(path)
        ordered = sorted(scenarios, key=lambda s: (-s.bucket, s.line))[: 10 * args.per_map]
        queries = [(tuple(s.start), tuple(s.goal)) for s in ordered[:: 10]][: args.per_map]
        maps.append((name, "movingai", bordered(grid), queries))
    paper = SHARED / "motion_planning_datasets"
    if (paper / "forest").is_dir():
        for size, stride in (("261x261", 101), ("462x462", 25)):
            for family in datasets.FAMILIES:
                for m in datasets.prepared_maps(paper, family, size,
                                                indices=[k * stride for k in range(args.per_family)]):
                    maps.append((m.map_id, f"paper {size}", bordered(m.grid), None))
    return maps


def codes_of(grid, **inflation) -> np.ndarray:
    return rmbcore.costmap(grid, **inflation).values


def run_map(name, kind, codes, queries, args, searches) -> dict:
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=MULTIPLIER)
    blocked = planner.costmap_codes() >= 253
    if queries is None:
        queries = largest_component_pairs(blocked, args.per_map, seed=len(name))
    queries = [(s, g) for s, g in queries if not blocked[s] and not blocked[g]]
    planner.plan(*queries[0], algorithm="jps_cost")  # builds the flags
    names = list(searches)
    times = {n: [] for n in names}
    stats = {n: {"expanded": 0, "checked": 0, "worst_ratio": 1.0} for n in names}
    for q, (s, g) in enumerate(queries):
        order = names[q % len(names):] + names[: q % len(names)]
        costs = {}
        for n in order:
            best = math.inf
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                r = planner.plan(s, g, **searches[n])
                best = min(best, time.perf_counter() - t0)
            times[n].append(best)
            stats[n]["expanded"] += r.expanded
            stats[n]["checked"] += r.checked
            costs[n] = r.weighted_cost
        reference = costs.get("astar radix", costs[names[0]])
        for n in names:
            if math.isfinite(reference) and reference > 0:
                stats[n]["worst_ratio"] = max(stats[n]["worst_ratio"], costs[n] / reference)
    pass_share = pass_through_share(codes)
    return {"name": name, "kind": kind, "queries": len(queries), "times": times, "stats": stats,
            "free0": pass_share, "state_bytes": planner._native.state_allocated_bytes}


def pass_through_share(codes: np.ndarray) -> float:
    """The share of cells whose 3 x 3 block is inside, free and of one code (jps_cost.hpp's flags)."""
    c = codes.astype(np.int16)
    c[c >= 253] = -1
    mid = c[1:-1, 1:-1]
    ok = mid >= 0
    for dr in range(3):
        for dc in range(3):
            ok &= c[dr : dr + mid.shape[0], dc : dc + mid.shape[1]] == mid
    return float(ok.sum() / c.size)


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def fmt_ms(seconds: float) -> str:
    return f"{seconds * 1e3:.3g}" if seconds < 1 else f"{seconds * 1e3:.0f}"


def report(rows, names, title) -> list[str]:
    out = [f"### {title}", "",
           "| map | kind | pass-through | queries | " + " | ".join(f"{n} ms" for n in names)
           + " | jps_cost / radix | default / radix | worst cost / radix's |",
           "|---|---|--:|--:|" + "--:|" * len(names) + "--:|--:|--:|"]
    ratios_j, ratios_d = [], []
    for row in rows:
        med = {n: statistics.median(row["times"][n]) for n in names}
        rj = med["jps_cost"] / med["astar radix"] if "astar radix" in med else math.nan
        rd = med["astar (default)"] / med["astar radix"] if "astar (default)" in med else math.nan
        ratios_j.append(rj)
        ratios_d.append(rd)
        worst = max(row["stats"][n]["worst_ratio"] for n in names)
        out.append(f"| {row['name']} | {row['kind']} | {row['free0']:.2f} | {row['queries']} | "
                   + " | ".join(fmt_ms(med[n]) for n in names)
                   + f" | {rj:.2f} | {rd:.2f} | {worst:.12f} |")
    if len(rows) > 1 and all(math.isfinite(v) for v in ratios_j + ratios_d):
        gj = math.exp(sum(map(math.log, ratios_j)) / len(ratios_j))
        gd = math.exp(sum(map(math.log, ratios_d)) / len(ratios_d))
        out.append("| geomean | | | | " + " | ".join("" for _ in names) + f" | {gj:.2f} | {gd:.2f} | |")
    out.append("")
    def per_expansion(n):
        seconds = sum(sum(r["times"][n]) for r in rows)
        return 1e9 * seconds / max(1, sum(r["stats"][n]["expanded"] for r in rows))

    stepped = sum(r["stats"]["jps_cost"]["checked"] for r in rows) / max(
        1, sum(r["stats"]["jps_cost"]["expanded"] for r in rows)) if "jps_cost" in names else math.nan
    out.append("Per expansion (total time / total expansions, ns): "
               + ", ".join(f"{n} {per_expansion(n):.0f}" for n in names)
               + f"; jps_cost's cells stepped over by rays per expansion: {stepped:.0f}.")
    out.append("")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--small", action="store_true", help="the MovingAI and paper maps")
    parser.add_argument("--per-family", type=int, default=2)
    parser.add_argument("--per-map", type=int, default=10)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--big", type=int, nargs="*", default=[], help="sides of the scaled city costmap")
    parser.add_argument("--big-queries", type=int, default=4)
    parser.add_argument("--big-only", default="", help="comma-separated searches to run on the big maps")
    args = parser.parse_args(argv)
    load = os.getloadavg()
    lines = [f"`{' '.join(['python', 'bench/jps_cost.py'] + (argv if argv is not None else sys.argv[1:]))}`, "
             f"load average at start {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}", ""]
    if args.small:
        rows = []
        for name, kind, grid, queries in small_maps(args):
            rows.append(run_map(name, kind, codes_of(grid, **INFLATION), queries, args, SEARCHES))
            print(f"  {name}", file=sys.stderr, flush=True)
        lines += report(rows, list(SEARCHES), "Costmaps of bench/navfn.py (1-cell border, inflation 0.5 / 6 / 0.7 "
                        "cells, multiplier 4.032)")
    for side in args.big:
        grid, _ = movingai.read_map_and_scen(SHARED / "movingai" / "Berlin_0_256.map")
        factor = -(-side // 256)
        big = np.kron(np.asarray(grid, bool), np.ones((factor, factor), bool))[:side, :side]
        res = 0.05
        codes = codes_of(bordered(big), inscribed_radius=0.22 / res, inflation_radius=0.55 / res,
                         cost_scaling_factor=3.0 * res)
        searches = {n: SEARCHES[n] for n in (args.big_only.split(",") if args.big_only else SEARCHES)}
        blocked = codes >= 253
        big_args = argparse.Namespace(**{**vars(args), "per_map": args.big_queries, "repeat": 1})
        queries = largest_component_pairs(blocked, args.big_queries, seed=side, min_manhattan=side)
        row = run_map(f"Berlin_0_256 x{factor}", f"{side}^2, 0.05 m", codes, queries, big_args, searches)
        lines += report([row], list(searches), f"{side} x {side} city costmap (nav2 bringup inflation)")
        lines.append(f"Search state allocated after the queries: {row['state_bytes'] / 2**20:.0f} MiB; "
                     f"peak RSS of the process so far {peak_mib():.0f} MiB "
                     f"(the codes: {codes.nbytes / 2**20:.0f} MiB, the caller's and the Planner's copy).")
        lines.append("")
        print(f"  {side}^2", file=sys.stderr, flush=True)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
