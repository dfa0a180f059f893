"""rmbcore over costmaps against nav2's NavFn, the default global planner of ROS 2 navigation.

NavFn (nav2_navfn_planner: navfn.cpp and navfn.hpp) is built from a fetched
navigation2 source at run time, outside this project (``--build``, default
/work/peers/navfn), together with ``bench/navfn_driver.cpp`` and the two
stand-in headers of ``bench/navfn_shims`` (rclcpp's log macros,
``nav2_core::PlannerCancelled``), into a shared library called through
ctypes. Nothing of navigation2 is part of rmbcore. A NavFn request is what
``NavfnPlanner::makePlan`` does (navfn_driver.cpp says exactly what):
setNavArr, setCostmap, start and goal swapped, ``calcNavFnDijkstra(.., true)``
(nav2's default) or ``calcNavFnAstar``, ``calcPath`` with max_cycles_factor 4.

Maps: the large MovingAI maps (``--movingai``; their scenarios, spread evenly
over the buckets), a seeded random map with 40 % of its cells blocked
(512 x 512), and paper maps (``--per-family`` per family and size; their
experiment query (docs/design.md §7) plus seeded random queries between free cells of the largest
4-connected component). Every map becomes the same nav2 codes
``rmbcore.costmap(grid, inscribed_radius=0.5, inflation_radius=6,
cost_scaling_factor=0.7)`` (cells); NavFn reads the codes as nav2 hands them
(its own cost 50 + 0.8 c), rmbcore plans over ``traversal_costs(codes,
cost_travel_multiplier=4.032)``, a cell cost 1 + 0.016 c: NavFn's costs scaled
by 1/50: a ``Planner.from_costmap(codes, cost_travel_multiplier=4.032)`` (astar
and dijkstra with ``open_list="radix"``), and for reference astar over the
float costs of ``traversal_costs`` with the binary heap. RMB n = 3 runs as it
is, with its corridor search (``corridor=2``, docs/design.md §4) and with
that and weight 1.5; a table gives RMB's time over rmbcore astar's per kind of map.

Timing: one process, the planners alternating per query (the order rotating
from query to query), each run ``--repeat`` times, the fastest counting;
pin it to one core (``taskset -c 1``). rmbcore's time is the wall time of
``Planner.plan()`` in Python, one ``Planner`` per map built before the
queries; NavFn's is its whole request measured in C++ (steady_clock). Ratios
rmbcore / NavFn of the per-map median times, their geometric mean over maps.
Preparing a changed costmap: ``traversal_costs`` + ``Planner(grid, costs)``
and ``Planner.update_costmap(codes)`` against NavFn's setNavArr +
setCostmap, fastest of at least 5 alternating runs per map.

Per path, for every planner: length (cells), clearance (distance from the
path's cells to the nearest lethal cell; NavFn's sub-cell points rounded to
their cell), whether it enters a blocked cell (inscribed or lethal; NavFn's
segments sampled every 1/8 cell) or cuts one's corner or edge (a NavFn
path that follows the grid near obstacles takes diagonal steps past blocked
corners), found or not, and for rmbcore the weighted
cost over astar's (astar is optimal over the costs: tests/test_weighted_costs.py).

    taskset -c 1 python bench/navfn.py                 # the sample of bench/README.md
    taskset -c 1 python bench/navfn.py --quick         # 3 maps, 6 queries each
"""

from __future__ import annotations

import argparse
import ctypes
import math
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import rmbcore
from rmbcore.costmaps.inflation import distance_transform
from rmbcore.maps import movingai
from rmbcore.paper import datasets
from rmbcore.paper.runner import machine_description

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("RMBCORE_SHARED_DATASETS", ROOT.parent / "shared" / "datasets"))
NAV2 = Path("/work/.mirror/ros-navigation+navigation2/repo")
NAVFN_FILES = ("nav2_navfn_planner/src/navfn.cpp", "nav2_navfn_planner/include/nav2_navfn_planner/navfn.hpp")
INFLATION = {"inscribed_radius": 0.5, "inflation_radius": 6.0, "cost_scaling_factor": 0.7}
MULTIPLIER = 4.032  # 1 + m c / 252 = (50 + 0.8 c) / 50
LARGE_MOVINGAI = ("32room_000", "AR0011SR", "brc202d", "maze512-32-9", "random512-10-0", "Berlin_0_256")
TIME_LIMIT_S = 5.0  # a NavFn propagation past this is cancelled (its cancel checker) and counted


# ---------------------------------------------------------------------------------------------- NavFn


def build_navfn(nav2: Path, build: Path) -> ctypes.CDLL:
    """Extract NavFn's two files from the navigation2 git directory into ``build`` and compile the driver."""
    build.mkdir(parents=True, exist_ok=True)
    library = build / "libnavfn_bench.so"
    driver = ROOT / "bench" / "navfn_driver.cpp"
    commit = subprocess.run(["git", "--git-dir", str(nav2), "rev-parse", "HEAD"], check=True, capture_output=True,
                            text=True).stdout.strip()
    stamp = build / "commit"
    fresh = (library.exists() and stamp.exists() and stamp.read_text() == commit
             and library.stat().st_mtime > driver.stat().st_mtime)
    if not fresh:
        archive = subprocess.run(["git", "--git-dir", str(nav2), "archive", "HEAD", *NAVFN_FILES], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(build)], input=archive, check=True)
        # -O2: the optimisation of ROS's release packages (RelWithDebInfo).
        subprocess.run(["g++", "-O2", "-std=c++17", "-fPIC", "-shared", "-w",
                        f"-I{ROOT / 'bench' / 'navfn_shims'}", f"-I{build / 'nav2_navfn_planner' / 'include'}",
                        str(build / NAVFN_FILES[0]), str(driver), "-o", str(library)], check=True)
        stamp.write_text(commit)
    lib = ctypes.CDLL(str(library))
    lib.navfn_create.restype = ctypes.c_void_p
    lib.navfn_destroy.argtypes = [ctypes.c_void_p]
    lib.navfn_request.restype = ctypes.c_int
    lib.navfn_request.argtypes = [ctypes.c_void_p, ctypes.c_void_p] + [ctypes.c_int] * 9 + [
        ctypes.c_double, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p]
    lib.navfn_set_costmap.restype = ctypes.c_double
    lib.navfn_set_costmap.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int]
    lib.navfn_reached_cells.restype = ctypes.c_int
    lib.navfn_reached_cells.argtypes = [ctypes.c_void_p]
    return lib


class NavFn:
    def __init__(self, lib: ctypes.CDLL, codes: np.ndarray, use_astar: bool):
        self.lib, self.use_astar = lib, use_astar
        self.codes = np.ascontiguousarray(codes, dtype=np.uint8).copy()
        self.handle = lib.navfn_create()
        h, w = codes.shape
        self.path = np.zeros(2 * 4 * max(h, w) + 2, np.float32)
        self.times = np.zeros(4, np.float64)

    def request(self, start, goal):
        """(points (N, 2) as (row, col) floats or None, status, request seconds)."""
        h, w = self.codes.shape
        status = self.lib.navfn_request(
            self.handle, self.codes.ctypes.data, w, h, start[1], start[0], goal[1], goal[0], int(self.use_astar),
            0, 4, TIME_LIMIT_S, self.path.ctypes.data, len(self.path) // 2, self.times.ctypes.data)
        points = self.path[: 2 * status].reshape(-1, 2)[:, ::-1].astype(np.float64) if status > 0 else None
        return points, status, float(self.times[0])

    def set_costmap_seconds(self, codes: np.ndarray) -> float:
        h, w = codes.shape
        return self.lib.navfn_set_costmap(self.handle, codes.ctypes.data, w, h, 0)

    def close(self):
        self.lib.navfn_destroy(self.handle)


# ---------------------------------------------------------------------------------------------- maps


@dataclass
class BenchMap:
    name: str
    kind: str
    occupancy: np.ndarray
    queries: list


def free_pairs(blocked: np.ndarray, count: int, seed: int) -> list:
    from scipy import ndimage

    labels, n = ndimage.label(~blocked)
    if n == 0:
        return []
    biggest = 1 + int(np.argmax(ndimage.sum_labels(np.ones_like(labels), labels, range(1, n + 1))))
    cells = np.argwhere(labels == biggest)
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(cells), size=(count, 2))
    return [(tuple(map(int, cells[a])), tuple(map(int, cells[b]))) for a, b in picks if a != b]


def bench_maps(args) -> list[BenchMap]:
    maps = []
    for name in args.movingai:
        path = args.movingai_dir / f"{name}.map"
        if not path.exists():
            print(f"{path} not found: skipped", file=sys.stderr)
            continue
        grid, scenarios = movingai.read_map_and_scen(path)
        ordered = sorted(scenarios, key=lambda s: (s.bucket, s.line))
        step = max(1, len(ordered) // args.per_map)
        queries = [(tuple(s.start), tuple(s.goal)) for s in ordered[step // 2 :: step][: args.per_map]]
        kind = {"32room_000": "room", "Berlin_0_256": "city", "random512-10-0": "random 10 %"}.get(
            name, "maze" if name.startswith("maze") else "game")
        maps.append(BenchMap(name, kind, np.asarray(grid, bool), queries))
    if args.random40:
        grid = np.random.default_rng(40).random((512, 512)) < 0.4
        maps.append(BenchMap("random40-512", "random 40 %", grid, free_pairs(grid, args.per_map, 40)))
    if (args.paper_dir / "forest").is_dir():
        for size, stride in (("261x261", 101), ("462x462", 25)):
            for family in datasets.FAMILIES:
                for m in datasets.prepared_maps(args.paper_dir, family, size,
                                                indices=[k * stride for k in range(args.per_family)]):
                    grid = np.asarray(m.grid, bool)
                    queries = [(tuple(m.start), tuple(m.goal))] + free_pairs(grid, args.per_map - 1, len(maps))
                    maps.append(BenchMap(m.map_id, f"paper {size}", grid, queries))
    elif args.per_family:
        print(f"paper dataset not found in {args.paper_dir}: skipped", file=sys.stderr)
    return maps


# ---------------------------------------------------------------------------------------------- paths


def cells_of_points(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cells a polyline of sub-cell points passes, sampled every 1/8 cell: (inside, touched).

    A sample is inside the cell whose centre is nearest, unless it lies on a
    cell edge or corner (within 1e-6); touched cells also count those, as
    every cell the edge or corner belongs to (a path through the corner of
    a blocked cell touches it without entering it).
    """
    a, b = points[:-1], points[1:]
    t = np.linspace(0.0, 1.0, 9)[:, None, None]
    samples = (a[None] + t * (b - a)[None]).reshape(-1, 2) if len(points) > 1 else points
    on_edge = np.abs(np.abs(samples - np.floor(samples)) - 0.5) < 1e-6
    inside = np.unique(np.floor(samples[~on_edge.any(axis=1)] + 0.5).astype(np.int64), axis=0)
    touched = [inside]
    for dr in (0, 1):
        for dc in (0, 1):
            shift = np.array([dr, dc]) * on_edge
            touched.append(np.floor(samples + 0.5 - shift).astype(np.int64))
    return inside, np.unique(np.concatenate(touched), axis=0)


@dataclass
class Outcome:
    seconds: float
    found: bool
    length: float = math.nan
    clearance_min: float = math.nan
    clearance_mean: float = math.nan
    enters_blocked: bool = False
    touches_blocked: bool = False
    weighted: float = math.nan
    note: str = ""


@dataclass
class Row:
    outcomes: dict = field(default_factory=dict)  # planner -> [Outcome]


def polyline_length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


#: rmbcore's planners: (options, over float costs instead of the costmap Planner).
RMBCORE = {"astar": ({"algorithm": "astar", "open_list": "radix"}, False),
           "dijkstra": ({"algorithm": "dijkstra", "open_list": "radix"}, False),
           "rmb n=3": ({"algorithm": "rmb", "n": 3}, False),
           "rmb n=3 corridor=2": ({"algorithm": "rmb", "n": 3, "corridor": 2}, False),
           "rmb n=3 weight=1.5 corridor=2": ({"algorithm": "rmb", "n": 3, "weight": 1.5, "corridor": 2}, False),
           "astar (float costs, heap)": ({"algorithm": "astar"}, True)}


def run_map(lib, m: BenchMap, repeat: int, rmb_options: dict) -> tuple[dict, dict]:
    codes = rmbcore.costmap(m.occupancy, **INFLATION).values
    blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=MULTIPLIER)
    clearance = distance_transform(codes == 254)
    float_planner = rmbcore.Planner(blocked, costs)
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=MULTIPLIER)
    navfns = {"NavFn dijkstra": NavFn(lib, codes, False), "NavFn astar": NavFn(lib, codes, True)}
    options = dict(RMBCORE)
    options.update({k: (v, False) for k, v in rmb_options.items()})
    names = list(navfns) + [f"rmbcore {k}" for k in options]
    out: dict[str, list[Outcome]] = {name: [] for name in names}
    queries = [(s, g) for s, g in m.queries if not blocked[s] and not blocked[g]]
    for k, (start, goal) in enumerate(queries):
        order = names[k % len(names):] + names[: k % len(names)]
        best: dict[str, tuple] = {}
        for _ in range(repeat):
            for name in order:
                if name in navfns:
                    points, status, seconds = navfns[name].request(start, goal)
                    result = (points, status)
                else:
                    t0 = time.perf_counter()
                    opts, floats = options[name.removeprefix("rmbcore ")]
                    r = (float_planner if floats else planner).plan(start, goal, **opts)
                    seconds = time.perf_counter() - t0
                    result = r
                if name not in best or seconds < best[name][0]:
                    best[name] = (seconds, result)
        for name in names:
            seconds, result = best[name]
            if name in navfns:
                points, status = result
                if points is None:
                    note = {0: "no potential at the goal", -1: "propagation cancelled past the time limit",
                            -2: "calcPath failed (max_cycles or zero gradient)"}[min(status, 0)]
                    out[name].append(Outcome(seconds, False, note=note))
                    continue
                cells, touched = cells_of_points(points)
                h, w = codes.shape
                within = (touched[:, 0] >= 0) & (touched[:, 0] < h) & (touched[:, 1] >= 0) & (touched[:, 1] < w)
                on = clearance[cells[:, 0], cells[:, 1]]
                centres = np.rint(points).astype(np.int64)
                on_points = clearance[centres[:, 0], centres[:, 1]]
                touched = touched[within]
                out[name].append(Outcome(seconds, True, polyline_length(points), float(on.min()),
                                         float(on_points.mean()), bool(blocked[cells[:, 0], cells[:, 1]].any()),
                                         bool(blocked[touched[:, 0], touched[:, 1]].any() or not within.all())))
            else:
                r = result
                if not r.found:
                    out[name].append(Outcome(seconds, False, note=r.status))
                    continue
                cells = r.cells()
                on = clearance[cells[:, 0], cells[:, 1]]
                enters = bool(blocked[cells[:, 0], cells[:, 1]].any())
                out[name].append(Outcome(seconds, True, r.cost, float(on.min()), float(on.mean()), enters, enters,
                                         r.weighted_cost))
    # Preparing a changed costmap, alternating, fastest of `repeat` (at least 5) runs.
    prep = {"NavFn setNavArr + setCostmap": math.inf, "rmbcore traversal_costs + Planner": math.inf}
    nav = navfns["NavFn dijkstra"]
    updatable = hasattr(rmbcore.Planner, "update_costmap")
    if updatable:
        prep["rmbcore Planner.update_costmap"] = math.inf
        live = planner
    for _ in range(max(5, repeat)):
        prep["NavFn setNavArr + setCostmap"] = min(prep["NavFn setNavArr + setCostmap"],
                                                   nav.set_costmap_seconds(nav.codes))
        t0 = time.perf_counter()
        g2, c2 = rmbcore.traversal_costs(codes, cost_travel_multiplier=MULTIPLIER)
        rmbcore.Planner(g2, c2)
        prep["rmbcore traversal_costs + Planner"] = min(prep["rmbcore traversal_costs + Planner"],
                                                        time.perf_counter() - t0)
        if updatable:
            t0 = time.perf_counter()
            live.update_costmap(codes)
            prep["rmbcore Planner.update_costmap"] = min(prep["rmbcore Planner.update_costmap"],
                                                         time.perf_counter() - t0)
    for n in navfns.values():
        n.close()
    return out, prep


# ---------------------------------------------------------------------------------------------- report


def geomean(values):
    values = [v for v in values if v > 0 and math.isfinite(v)]
    return math.exp(statistics.fmean(math.log(v) for v in values)) if values else math.nan


def median_s(outcomes):
    return statistics.median(o.seconds for o in outcomes)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--nav2", type=Path, default=NAV2, help="navigation2's git directory (a fetched mirror)")
    parser.add_argument("--build", type=Path, default=Path("/work/peers/navfn"), help="NavFn's build folder")
    parser.add_argument("--paper-dir", type=Path, default=SHARED / "motion_planning_datasets")
    parser.add_argument("--movingai-dir", type=Path, default=SHARED / "movingai")
    parser.add_argument("--movingai", nargs="*", default=list(LARGE_MOVINGAI), help="MovingAI map names")
    parser.add_argument("--no-random40", dest="random40", action="store_false")
    parser.add_argument("--per-family", type=int, default=2, help="paper maps per family and size (default 2)")
    parser.add_argument("--per-map", type=int, default=50, help="queries per map (default 50)")
    parser.add_argument("--repeat", type=int, default=1, help="runs per query and planner, the fastest counts")
    parser.add_argument("--rmb", default="", help="extra rmbcore options for 'rmb n=3', e.g. 'successors=paper'")
    parser.add_argument("--quick", action="store_true", help="3 maps, 6 queries each")
    parser.add_argument("--out", type=Path, help="also write the report there (markdown)")
    args = parser.parse_args(argv)
    if args.quick:
        args.movingai, args.per_family, args.per_map, args.random40 = ["32room_000"], 1, 6, True
        args.paper_dir = args.paper_dir if (args.paper_dir / "forest").is_dir() else args.paper_dir
    extra = {}
    for item in filter(None, args.rmb.split(",")):
        key, value = item.split("=")
        extra[key] = int(value) if value.isdigit() else value
    lib = build_navfn(args.nav2, args.build)
    maps = bench_maps(args)
    if args.quick:
        maps = maps[:3]
    if not maps:
        print("no maps: nothing to measure", file=sys.stderr)
        return 2
    rmb_options = {"rmb n=3": {"algorithm": "rmb", "n": 3, **extra}} if extra else {}
    t0 = time.perf_counter()
    load = os.getloadavg()
    results, preps = {}, {}
    for i, m in enumerate(maps):
        results[m.name], preps[m.name] = run_map(lib, m, args.repeat, rmb_options)
        print(f"  [{i + 1}/{len(maps)}] {m.name}: {len(results[m.name]['NavFn dijkstra'])} queries",
              file=sys.stderr, flush=True)
    elapsed = time.perf_counter() - t0
    load_end = os.getloadavg()
    planners = list(next(iter(results.values())))
    ours = [p for p in planners if p.startswith("rmbcore")]
    commit = (args.build / "commit").read_text()[:12]
    shown = " ".join(argv if argv is not None else sys.argv[1:])
    lines = [f"`python bench/navfn.py{' ' + shown if shown else ''}` — {len(maps)} maps, "
             f"{sum(len(r['NavFn dijkstra']) for r in results.values())} queries, {elapsed:.0f} s; load average "
             f"{load[0]:.2f} at the start, {load_end[0]:.2f} at the end; affinity {sorted(os.sched_getaffinity(0))}; "
             f"navigation2 {commit}; {machine_description()}.", ""]
    lines += ["Per-map median time per query, ms, and rmbcore / NavFn (Dijkstra mode, nav2's default; "
              "NavFn A* mode in the last columns):", ""]
    header = ("| map | kind | queries | NavFn dijkstra | NavFn astar | " + " | ".join(ours) + " | "
              + " | ".join(f"{p.removeprefix('rmbcore ')} / NavFn" for p in ours) + " | astar / NavFn astar |")
    lines += [header, "|---|---|--:|" + "--:|" * (2 + 2 * len(ours) + 1)]
    kinds = {m.name: m.kind for m in maps}
    ratio_cols: dict[str, dict[str, float]] = {p: {} for p in ours + ["astar/astar"]}
    for name, r in results.items():
        nav = median_s(r["NavFn dijkstra"])
        nav_a = median_s(r["NavFn astar"])
        for p in ours:
            ratio_cols[p][name] = median_s(r[p]) / nav
        ratio_cols["astar/astar"][name] = median_s(r["rmbcore astar"]) / nav_a
        lines.append(f"| {name} | {kinds[name]} | {len(r['NavFn dijkstra'])} | {1e3 * nav:.2f} | {1e3 * nav_a:.2f} | "
                     + " | ".join(f"{1e3 * median_s(r[p]):.2f}" for p in ours) + " | "
                     + " | ".join(f"{ratio_cols[p][name]:.2f}" for p in ours)
                     + f" | {ratio_cols['astar/astar'][name]:.2f} |")
    lines.append("")
    groups = {"large (MovingAI, random 40 %)": [m.name for m in maps if not m.kind.startswith("paper")],
              "paper maps": [m.name for m in maps if m.kind.startswith("paper")],
              "all": [m.name for m in maps]}
    lines += ["Geometric means of the per-map ratios (worst map in brackets):", "",
              "| rmbcore / NavFn | " + " | ".join(g for g in groups if groups[g]) + " |",
              "|---|" + "--:|" * sum(1 for g in groups if groups[g])]
    for p, label in [(p, f"{p.removeprefix('rmbcore ')} / NavFn dijkstra") for p in ours] + [
            ("astar/astar", "astar / NavFn astar")]:
        cells = []
        for names in groups.values():
            if not names:
                continue
            worst = max(names, key=lambda n: ratio_cols[p][n])
            cells.append(f"{geomean([ratio_cols[p][n] for n in names]):.2f} ({ratio_cols[p][worst]:.2f} {worst})")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines.append("")
    # RMB against the optimal planner it must beat: time / rmbcore astar's, per kind of map.
    kinds_order = list(dict.fromkeys(m.kind for m in maps))
    rmbs = [p for p in ours if p.startswith("rmbcore rmb")]
    lines += ["RMB's time over rmbcore astar's (per-map medians), geometric mean per kind of map (worst map in "
              "brackets):", "", "| rmbcore / rmbcore astar | " + " | ".join(kinds_order) + " |",
              "|---|" + "--:|" * len(kinds_order)]
    for p in rmbs:
        cells = []
        for kind in kinds_order:
            names = [m.name for m in maps if m.kind == kind]
            ratios = {n: median_s(results[n][p]) / median_s(results[n]["rmbcore astar"]) for n in names}
            worst = max(ratios, key=ratios.get)
            spread = f" ({ratios[worst]:.2f})" if len(names) > 1 else ""
            cells.append(f"{geomean(list(ratios.values())):.2f}{spread}")
        lines.append(f"| {p.removeprefix('rmbcore ')} | " + " | ".join(cells) + " |")
    lines.append("")
    lines += ["Paths, over every query (length and clearance in cells; clearance: to the nearest lethal cell, "
              "min over the path, then the mean over queries; weighted: rmbcore's weighted cost / astar's):", "",
              "| planner | found | not found (reachable) | enters a blocked cell | cuts a blocked corner or edge | "
              "length / astar's | "
              "clearance min | clearance mean | weighted / optimum mean | max |",
              "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|"]
    for p in planners:
        found = reachable_missed = blocked = touching = 0
        lengths, cmin, cmean, weighted, notes = [], [], [], [], {}
        for r in results.values():
            for o, a in zip(r[p], r["rmbcore astar"]):
                if o.found:
                    found += 1
                    blocked += o.enters_blocked
                    touching += o.touches_blocked
                    cmin.append(o.clearance_min)
                    cmean.append(o.clearance_mean)
                    if a.found and a.length > 0:
                        lengths.append(o.length / a.length)
                        if math.isfinite(o.weighted):
                            weighted.append(o.weighted / a.weighted)
                elif a.found:
                    reachable_missed += 1
                    notes[o.note] = notes.get(o.note, 0) + 1
        note = "; ".join(f"{v} {k}" for k, v in notes.items())
        lines.append(f"| {p} | {found} | {reachable_missed}{f' ({note})' if note else ''} | {blocked} | {touching} | "
                     f"{statistics.fmean(lengths):.4f} | {statistics.fmean(cmin):.2f} | "
                     f"{statistics.fmean(cmean):.2f} | "
                     + (f"{statistics.fmean(weighted):.4f} | {max(weighted):.4f} |" if weighted else "— | — |"))
    lines.append("")
    prep_names = list(next(iter(preps.values())))
    lines += ["Preparing a changed costmap for planning, ms (fastest of the runs), on the maps of 480+ cells a side:",
              "", "| map | shape | " + " | ".join(prep_names) + " | rmbcore / NavFn |",
              "|---|---|" + "--:|" * (len(prep_names) + 1)]
    shapes = {m.name: m.occupancy.shape for m in maps}
    for name, prep in preps.items():
        if max(shapes[name]) < 480:
            continue
        best_ours = min(v for k, v in prep.items() if k.startswith("rmbcore"))
        lines.append(f"| {name} | {shapes[name][0]}x{shapes[name][1]} | "
                     + " | ".join(f"{1e3 * v:.3f}" for v in prep.values())
                     + f" | {best_ours / prep['NavFn setNavArr + setCostmap']:.2f} |")
    report = "\n".join(lines)
    print(report)
    if args.out:
        args.out.write_text(report + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
