"""Big nav2 costmaps: rmbcore's optimal costmap search against NavFn on 4096² maps at 0.05 m, and one 8000² plan.

Maps: the MovingAI street maps (``<City>_<n>_<size>.map``) of ``--movingai-dir``
and every ``.map`` of the ``--maps`` folders, scaled up to ``--side`` cells a
side (nearest cell) with their outermost cells made lethal (NavFn never enters
them), read as 0.05 m cells and inflated with nav2's bringup defaults
(``robot_radius`` 0.22 m, ``inflation_radius`` 0.55 m, ``cost_scaling_factor``
3.0): ``rmbcore.costmap(grid, inscribed_radius=4.4, inflation_radius=11,
cost_scaling_factor=0.15)`` in cells. Queries: the longest scenarios of the
map's ``.scen`` (``--queries``), their cells scaled to the centre of their
block; without a ``.scen``, seeded pairs of free cells of the largest
component at least half the side apart.

Planners: NavFn's request (``bench/navfn.py``'s build and driver; Dijkstra
mode, nav2's default; no time limit) against ``Planner.from_costmap(codes,
cost_travel_multiplier=4.032).plan(..)`` with ``algorithm="astar"`` and the
default options, with ``open_list="radix"``, and every planner of
``rmbcore.ALGORITHMS`` with "jps" and "cost" in its name. Timing as in
``bench/navfn.py``: one process, alternating per query, ``--repeat`` runs,
the fastest counting, ``taskset -c 1``. Touched cells: rmbcore's expanded and
generated counts, NavFn's cells given a potential.

Memory: for the longest query of each map, each planner runs once more in a
child process of its own (``--child``), which loads the codes, resets its
peak RSS (``/proc/self/clear_refs``) and reports the peak (VmHWM) over the
Planner (or NavFn) and the plan beyond its RSS before them, and tracemalloc's
peak of Python's allocations. Then one plan across an ``--huge`` (default
8000) map, each planner in a child.

    taskset -c 1 python bench/big_maps.py --quick     # 2048², 3 queries, no 8000² plan
    taskset -c 1 python bench/big_maps.py             # bench/results/big_maps.md
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from rmbcore.experiment import machine_description

import rmbcore
from rmbcore import movingai

sys.path.insert(0, str(Path(__file__).resolve().parent))
import navfn  # noqa: E402
from nav2_peers import line_cost, rmbcore_source, with_border  # noqa: E402
from navfn import MULTIPLIER, NAV2, SHARED, NavFn, free_pairs, geomean  # noqa: E402

RESOLUTION = 0.05
#: nav2_bringup's nav2_params.yaml (global costmap): robot_radius, inflation_radius (m), cost_scaling_factor (1/m).
BRINGUP = {"robot_radius": 0.22, "inflation_radius": 0.55, "cost_scaling_factor": 3.0}
INFLATION = {"inscribed_radius": BRINGUP["robot_radius"] / RESOLUTION,
             "inflation_radius": BRINGUP["inflation_radius"] / RESOLUTION,
             "cost_scaling_factor": BRINGUP["cost_scaling_factor"] * RESOLUTION}
STREET = re.compile(r"^[A-Z][A-Za-z]+_\d+_\d+$")
CACHE = Path("/work/peers/big_maps")


def rmbcore_planners() -> dict[str, dict]:
    planners = {"rmbcore astar": {"algorithm": "astar"},
                "rmbcore astar radix": {"algorithm": "astar", "open_list": "radix"}}
    for name in rmbcore.ALGORITHMS:
        if "jps" in name and "cost" in name:
            planners[f"rmbcore {name}"] = {"algorithm": name}
    return planners


def rss_mib(field: str) -> float:
    """VmRSS (now) or VmHWM (the peak since the last reset_peak) of this process, MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def reset_peak() -> None:
    """Start VmHWM afresh from the current RSS (Linux: 5 to /proc/self/clear_refs)."""
    Path("/proc/self/clear_refs").write_text("5")


def memory_limits(repeat: int = 5) -> dict:
    """This machine's memory limits, fastest of ``repeat``: streaming copy bandwidth (GB/s, bytes read + written)
    over 512 MiB, and the time of one random 4-byte read from a 1 GiB array (ns; numpy gather of 2^24 indices)."""
    src = np.ones(2**29, np.uint8)
    dst = np.empty_like(src)
    big = np.ones(2**28, np.float32)
    idx = np.random.default_rng(0).integers(0, big.size, 2**24)
    copy = gather = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        np.copyto(dst, src)
        copy = min(copy, time.perf_counter() - t)
        t = time.perf_counter()
        big[idx].sum()
        gather = min(gather, time.perf_counter() - t)
    return {"copy_gb_s": 2 * src.nbytes / copy / 1e9, "random_read_ns": 1e9 * gather / idx.size}


# ---------------------------------------------------------------------------------------------- maps


def map_files(args) -> list[Path]:
    files = sorted(p for p in args.movingai_dir.glob("*.map") if STREET.match(p.stem))
    for folder in args.maps:
        files += sorted(Path(folder).glob("*.map"))
    return files


def scaled(grid: np.ndarray, side: int) -> np.ndarray:
    h, w = grid.shape
    rows, cols = (np.arange(side) * h) // side, (np.arange(side) * w) // side
    return with_border(grid[np.ix_(rows, cols)])


def big_costmap(path: Path, side: int) -> tuple[np.ndarray, list]:
    """The inflated codes of the map scaled to ``side`` (cached under CACHE) and its long queries (scaled)."""
    grid, scenarios = movingai.read_map_and_scen(path) if path.with_suffix(".map.scen").exists() else (
        movingai.read_map(path), [])
    grid = np.asarray(grid, bool)
    cache = CACHE / f"{path.stem}-{side}.npy"
    if cache.exists():
        codes = np.load(cache)
    else:
        CACHE.mkdir(parents=True, exist_ok=True)
        codes = rmbcore.costmap(scaled(grid, side), **INFLATION).values
        np.save(cache, codes)
    h, w = grid.shape
    queries = []
    for s in sorted(scenarios, key=lambda s: -s.optimal_length):
        a = (int((s.start[0] + 0.5) * side / h), int((s.start[1] + 0.5) * side / w))
        b = (int((s.goal[0] + 0.5) * side / h), int((s.goal[1] + 0.5) * side / w))
        if codes[a] < 253 and codes[b] < 253:
            queries.append((a, b))
    if not scenarios:
        pairs = free_pairs(codes >= 253, 200, 1)
        queries = [(a, b) for a, b in pairs if math.dist(a, b) >= side / 2]
    return codes, queries


# ---------------------------------------------------------------------------------------------- child


def child(args) -> int:
    """One plan in this process: the peak RSS growth over the planner and the plan (JSON on stdout)."""
    codes = np.load(args.codes)
    codes.sum()  # every page resident before the baseline
    start, goal = tuple(args.start), tuple(args.goal)
    if args.child == "NavFn dijkstra":
        lib = navfn.build_navfn(NAV2, args.navfn_build)
    reset_peak()
    before = rss_mib("VmRSS")
    tracemalloc.start()
    t0 = time.perf_counter()
    out = {"planner": args.child}
    if args.child == "NavFn dijkstra":
        nav = NavFn(lib, codes, False)
        t1 = time.perf_counter()
        points, status, seconds = nav.request(start, goal)
        out.update(found=points is not None, seconds=seconds, touched=lib.navfn_reached_cells(nav.handle))
    else:
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=MULTIPLIER)
        t1 = time.perf_counter()
        r = planner.plan(start, goal, **rmbcore_planners()[args.child])
        out.update(found=r.found, seconds=time.perf_counter() - t1, expanded=r.expanded, generated=r.generated,
                   weighted=r.weighted_cost)
    out["prepare_s"] = t1 - t0
    out["python_peak_mib"] = tracemalloc.get_traced_memory()[1] / 2**20
    out["rss_growth_mib"] = rss_mib("VmHWM") - before
    out["codes_mib"] = codes.nbytes / 2**20
    print(json.dumps(out))
    return 0


def in_child(args, planner: str, codes_file: Path, start, goal) -> dict:
    cmd = [sys.executable, __file__, "--child", planner, "--codes", str(codes_file), "--start", *map(str, start),
           "--goal", *map(str, goal), "--navfn-build", str(args.navfn_build)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


# ---------------------------------------------------------------------------------------------- run


def run_map(lib, codes: np.ndarray, queries: list, repeat: int) -> dict:
    blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=MULTIPLIER)
    costs = np.where(blocked, np.inf, costs)
    t0 = time.perf_counter()
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=MULTIPLIER)
    prepare = time.perf_counter() - t0
    nav = NavFn(lib, codes, False)
    ours = rmbcore_planners()
    names = ["NavFn dijkstra"] + list(ours)
    rows: dict[str, list[dict]] = {n: [] for n in names}
    for k, (start, goal) in enumerate(queries):
        order = names[k % len(names):] + names[: k % len(names)]
        best: dict[str, tuple] = {}
        for _ in range(repeat):
            for name in order:
                if name == "NavFn dijkstra":
                    points, status, seconds = nav.request(start, goal)
                    result = (points, lib.navfn_reached_cells(nav.handle))
                else:
                    t = time.perf_counter()
                    result = planner.plan(start, goal, **ours[name])
                    seconds = time.perf_counter() - t
                if name not in best or seconds < best[name][0]:
                    best[name] = (seconds, result)
        for name in names:
            seconds, result = best[name]
            if name == "NavFn dijkstra":
                points, reached = result
                line = line_cost(points, costs, blocked)[0] if points is not None else math.nan
                rows[name].append({"seconds": seconds, "found": points is not None, "touched": reached,
                                   "line": line})
            else:
                r = result
                line = line_cost(r.cells().astype(np.float64), costs, blocked)[0] if r.found else math.nan
                rows[name].append({"seconds": seconds, "found": r.found, "expanded": r.expanded,
                                   "generated": r.generated, "weighted": r.weighted_cost, "line": line})
        print(f"    query {k + 1}/{len(queries)}: " + ", ".join(
            f"{n.removeprefix('rmbcore ')} {best[n][0]:.2f} s" for n in names), file=sys.stderr, flush=True)
    nav.close()
    return {"rows": rows, "prepare_s": prepare}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--movingai-dir", type=Path, default=SHARED / "movingai")
    parser.add_argument("--maps", nargs="*", default=[], help="more folders of MovingAI .map files")
    parser.add_argument("--side", type=int, default=4096, help="cells a side of the scaled maps (default 4096)")
    parser.add_argument("--queries", type=int, default=10, help="long queries per map (default 10)")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--huge", type=int, default=8000, help="side of the one-plan map (0: none)")
    parser.add_argument("--navfn-build", type=Path, default=Path("/work/peers/navfn"))
    parser.add_argument("--quick", action="store_true", help="2048², 3 queries, no huge plan")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--limits", action="store_true",
                        help="only measure this machine's streaming bandwidth and random-read time")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--codes", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--start", type=int, nargs=2, help=argparse.SUPPRESS)
    parser.add_argument("--goal", type=int, nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    navfn.TIME_LIMIT_S = 1e9  # no cancellation: every NavFn request runs to its end
    if args.child:
        return child(args)
    if args.limits:
        load = os.getloadavg()
        limits = memory_limits()
        print(f"`python bench/big_maps.py --limits` — load average {load[0]:.2f}; affinity "
              f"{sorted(os.sched_getaffinity(0))}; {machine_description()}: streaming copy "
              f"{limits['copy_gb_s']:.1f} GB/s (read + write, 512 MiB); one random 4-byte read from a 1 GiB array "
              f"{limits['random_read_ns']:.1f} ns (a gather of 2^24 random indices); fastest of 5.")
        return 0
    if args.quick:
        args.side, args.queries, args.huge = 2048, 3, 0
    lib = navfn.build_navfn(NAV2, args.navfn_build)
    files = map_files(args)
    if not files:
        print("no street maps found: nothing to measure", file=sys.stderr)
        return 2
    load = os.getloadavg()
    t_all = time.perf_counter()
    results, memory = {}, {}
    for path in files:
        codes, queries = big_costmap(path, args.side)
        queries = queries[: args.queries]
        print(f"  {path.stem} {args.side}²: {len(queries)} queries", file=sys.stderr, flush=True)
        results[path.stem] = run_map(lib, codes, queries, args.repeat)
        results[path.stem]["codes"] = codes
        results[path.stem]["queries"] = queries
        cache = CACHE / f"{path.stem}-{args.side}.npy"
        memory[path.stem] = [in_child(args, p, cache, *queries[0]) for p in results[path.stem]["rows"]]
    huge = []
    if args.huge:
        codes, queries = big_costmap(files[0], args.huge)
        huge_file = CACHE / f"{files[0].stem}-{args.huge}.npy"
        for p in ["NavFn dijkstra", *rmbcore_planners()]:
            huge.append(in_child(args, p, huge_file, *queries[0]))
            print(f"  {args.huge}²: {huge[-1]}", file=sys.stderr, flush=True)
        huge_query = queries[0]
    elapsed = time.perf_counter() - t_all
    load_end = os.getloadavg()

    shown = " ".join(argv if argv is not None else sys.argv[1:])
    lines = [f"`python bench/big_maps.py{' ' + shown if shown else ''}` — {len(files)} map(s) at {args.side}², "
             f"{sum(len(r['queries']) for r in results.values())} queries, {elapsed:.0f} s; load average "
             f"{load[0]:.2f} at the start, {load_end[0]:.2f} at the end; affinity {sorted(os.sched_getaffinity(0))}; "
             f"NavFn at navigation2 {(args.navfn_build / 'commit').read_text()[:12]}; {rmbcore_source()}; "
             f"{machine_description()}.", ""]
    for name, res in results.items():
        codes = res["codes"]
        inflated = (codes > 0) & (codes < 253)
        lines += [f"**{name}** scaled to {args.side}² at {RESOLUTION} m ({codes.size / 1e6:.1f} M cells): "
                  f"{100 * (codes == 0).mean():.1f} % free (code 0), {100 * inflated.mean():.1f} % inflated "
                  f"({len(np.unique(codes[inflated]))} distinct codes), {100 * (codes >= 253).mean():.1f} % "
                  f"inscribed or lethal; `Planner.from_costmap` {1e3 * res['prepare_s']:.0f} ms. Queries "
                  f"{', '.join(f'{a}->{b}' for a, b in res['queries'][:3])}, ...", ""]
        rows = res["rows"]
        nav = rows["NavFn dijkstra"]
        lines += ["| planner | found | median s (min-max) | / NavFn request, median (min-max) | expanded, median | "
                  "generated, median | ns per touched cell | weighted / astar's | line cost / astar's |",
                  "|---|--:|--:|--:|--:|--:|--:|--:|--:|"]
        ref = rows["rmbcore astar"]
        for p, rs in rows.items():
            secs = [r["seconds"] for r in rs]
            ratio = [r["seconds"] / n["seconds"] for r, n in zip(rs, nav)]
            exp = [r.get("expanded", r.get("touched")) for r in rs]
            gen = [r.get("generated", math.nan) for r in rs]
            ns = [1e9 * r["seconds"] / r.get("expanded", r.get("touched")) for r in rs
                  if r.get("expanded", r.get("touched"))]
            w = [r["weighted"] / a["weighted"] for r, a in zip(rs, ref) if "weighted" in r and r["found"]]
            lc = [r["line"] / a["line"] for r, a in zip(rs, ref) if r["found"] and a["found"]]
            lines.append(
                f"| {p} | {sum(r['found'] for r in rs)}/{len(rs)} | {statistics.median(secs):.3f} "
                f"({min(secs):.3f}-{max(secs):.3f}) | "
                + (f"{statistics.median(ratio):.2f} ({min(ratio):.2f}-{max(ratio):.2f}) | " if p != "NavFn dijkstra"
                   else "1 | ")
                + f"{statistics.median(exp):,.0f}{' (potential set)' if p == 'NavFn dijkstra' else ''} | "
                + (f"{statistics.median(gen):,.0f} | " if p != "NavFn dijkstra" else "— | ")
                + (f"{statistics.median(ns):.0f} | " if ns else "— | ")
                + (f"{min(w):.6f}-{max(w):.6f} | " if w else "— | ")
                + f"{statistics.fmean(lc):.4f} |")
        lines += ["", "Geometric mean of the per-query ratios to NavFn's request: " + ", ".join(
            f"{p.removeprefix('rmbcore ')} {geomean([r['seconds'] / n['seconds'] for r, n in zip(rs, nav)]):.2f}"
            for p, rs in rows.items() if p != "NavFn dijkstra"), ""]
        q = res["queries"][0]
        lines += [f"Memory, the longest query ({q[0]}->{q[1]}), one child process per planner: peak RSS growth over "
                  "the planner and the plan, beyond the loaded codes; tracemalloc's peak of Python's allocations:", "",
                  "| planner | s | touched (expanded / potential set) | generated | peak RSS growth MiB | bytes per "
                  "map cell | bytes per touched cell | Python peak MiB |", "|---|--:|--:|--:|--:|--:|--:|--:|"]
        for m in memory[name]:
            touched = m.get("expanded", m.get("touched"))
            gen = f"{m['generated']:,}" if "generated" in m else "—"
            lines.append(f"| {m['planner']} | {m['seconds']:.3f} | {touched:,} | {gen} | "
                         f"{m['rss_growth_mib']:.0f} | {m['rss_growth_mib'] * 2**20 / codes.size:.2f} | "
                         f"{m['rss_growth_mib'] * 2**20 / max(1, touched):.1f} | {m['python_peak_mib']:.1f} |")
        lines.append("")
    if huge:
        lines += [f"One plan across {files[0].stem} scaled to {args.huge}² ({args.huge ** 2 / 1e6:.0f} M cells), "
                  f"{huge_query[0]}->{huge_query[1]}, each planner in a child process:", "",
                  "| planner | found | plan s | `Planner.from_costmap` s | touched (expanded / potential set) | "
                  "generated | peak RSS growth MiB | bytes per map cell |", "|---|--:|--:|--:|--:|--:|--:|--:|"]
        for m in huge:
            touched = m.get("expanded", m.get("touched"))
            gen = m.get("generated")
            prep = f"{m['prepare_s']:.2f}" if m["planner"] != "NavFn dijkstra" else "— (in its request)"
            lines.append(f"| {m['planner']} | {m['found']} | {m['seconds']:.2f} | {prep} | "
                         f"{touched:,} | {f'{gen:,}' if gen is not None else '—'} | {m['rss_growth_mib']:.0f} | "
                         f"{m['rss_growth_mib'] * 2**20 / args.huge ** 2:.2f} |")
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
