"""rmbcore's optimal costmap search against nav2's global planners: NavFn, Smac 2D and Theta*.

The peers are built from a fetched navigation2 source at run time, outside
this project (``--nav2``, the git directory; ``--build``, default
/work/peers/nav2_peers): NavFn as ``bench/navfn.py`` builds it, and Smac 2D
(``nav2_smac_planner``'s SmacPlanner2D: ``AStarAlgorithm<Node2D>`` and its
smoother) and Theta* (``nav2_theta_star_planner``) together with
``bench/nav2_peers_driver.cpp`` and the stand-in headers of
``bench/nav2_shims`` (rclcpp, the messages, tf2, angles, nav2's lifecycle node
and costmap wrapper) into one shared library called through ctypes. Nothing
of navigation2 is part of rmbcore. Smac 2D's headers name OMPL's state spaces
(its Hybrid-A* and lattice nodes), so OMPL's headers must be installed
(Debian: ``apt-get install libompl-dev nlohmann-json3-dev``); no OMPL code
runs in a 2D request (the smoother builds a Dubins space when configured and
uses it only for non-holonomic paths). A request is what the plugin's ``createPlan`` does
(nav2_peers_driver.cpp says exactly what), with the parameters the plugin
declares by default; Smac 2D also runs with ``cost_travel_multiplier`` set
to the bench's (4.032), where its cost model is exactly rmbcore's.

Maps, queries and costmap: those of ``bench/navfn.py`` (its ``bench_maps``):
the same nav2 codes ``rmbcore.costmap(grid, inscribed_radius=0.5,
inflation_radius=6, cost_scaling_factor=0.7)`` (cells) for every planner, the
map's outermost cells made lethal first (NavFn never enters them), and ``cost_travel_multiplier=4.032`` for
rmbcore (a cell with code c costs 1 + 0.016 c: NavFn's 50 + 0.8 c scaled by
1/50). The nav2 planners read a Costmap2D of 0.05 m cells (Smac's
tolerance, 0.125 m, is then 2.5 cells).

rmbcore's planners, each a ``Planner.from_costmap(codes,
cost_travel_multiplier=4.032).plan(start, goal, ...)``: ``algorithm="astar"``
with the default options, with ``open_list="radix"``, and every planner of
``rmbcore.ALGORITHMS`` whose name has "jps" and "cost" in it (with its
default options).

Timing: one process, the planners alternating per query (the order rotating
from query to query), each run ``--repeat`` times, the fastest counting; pin
it to one core (``taskset -c 1``). rmbcore's time is the wall time of
``Planner.plan()`` in Python; a nav2 planner's is its whole request measured
in C++ (steady_clock). Ratios of the per-map median times, their geometric
mean over maps and the worst map.

Path costs, per query, against the optimum: rmbcore astar's weighted cost
(the sum of move length x cost of the cell entered, docs/design.md §6; astar
is optimal over it, tests/test_weighted_costs.py). Each path is costed by the
same model: a grid path (rmbcore, Smac 2D's A* cells before its smoother)
move by move; an any-angle path (NavFn's gradient descent, Theta*'s vertices,
Smac's smoothed plan) as the integral of the cell cost along the polyline,
sampled every 1/8 cell, against the same integral along astar's path. The
peers' own cost models differ: NavFn minimises a potential over
4-connected cells with cost 50 + 0.8 c; Smac 2D minimises move length x (1 +
m c / 252) with m = 1 by default (with m = 4.032 it is rmbcore's model,
though it may cut a blocked cell's corner, which rmbcore's default
``diagonal="no_corner_cut"`` does not: its optimum with ``diagonal="allow"``
is shown too); Theta* minimises segment length + 2 (26 + 0.9 c)² / 252² per
cell visited.

    taskset -c 1 python bench/nav2_peers.py --quick      # 3 maps, 6 queries each
    taskset -c 1 python bench/nav2_peers.py              # bench/results/nav2_peers.md
"""

from __future__ import annotations

import argparse
import ctypes
import glob
import math
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rmbcore.experiment import machine_description

import rmbcore

sys.path.insert(0, str(Path(__file__).resolve().parent))
import navfn  # noqa: E402
from navfn import INFLATION, MULTIPLIER, NAV2, SHARED, NavFn, bench_maps, geomean  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SHIMS = ROOT / "bench" / "nav2_shims"
DRIVER = ROOT / "bench" / "nav2_peers_driver.cpp"
RESOLUTION = 0.05  # metres a cell of the Costmap2D the nav2 planners read
SOURCES = ("nav2_costmap_2d/src/costmap_2d.cpp", "nav2_costmap_2d/src/footprint_collision_checker.cpp",
           "nav2_smac_planner/src/node_2d.cpp", "nav2_smac_planner/src/collision_checker.cpp",
           "nav2_smac_planner/src/smoother.cpp", "nav2_theta_star_planner/src/theta_star.cpp",
           "nav2_theta_star_planner/src/parameter_handler.cpp")
INCLUDES = ("nav2_costmap_2d/include", "nav2_smac_planner/include", "nav2_theta_star_planner/include",
            "nav2_util/include", "nav2_core/include")


# ---------------------------------------------------------------------------------------------- build


def ompl_include() -> Path:
    found = sorted(glob.glob("/usr/include/ompl-*/ompl/config.h"))
    if not found:
        raise SystemExit("OMPL's headers are not installed (Smac 2D's headers name its state spaces): "
                         "apt-get install libompl-dev nlohmann-json3-dev")
    return Path(found[-1]).parent.parent


def build_peers(nav2: Path, build: Path, commit: str) -> ctypes.CDLL:
    """Extract Smac 2D's and Theta*'s sources at ``commit`` into ``build`` and compile them with the driver."""
    build.mkdir(parents=True, exist_ok=True)
    library = build / "libnav2_peers_bench.so"
    sha = subprocess.run(["git", "--git-dir", str(nav2), "rev-parse", commit], check=True, capture_output=True,
                         text=True).stdout.strip()
    stamp = build / "commit"
    newest = max(p.stat().st_mtime for p in [DRIVER, *SHIMS.rglob("*.h*")])
    fresh = library.exists() and stamp.exists() and stamp.read_text() == sha and library.stat().st_mtime > newest
    if not fresh:
        archive = subprocess.run(["git", "--git-dir", str(nav2), "archive", sha, *SOURCES, *INCLUDES], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(build)], input=archive, check=True)
        ompl = ompl_include()
        # -O2: the optimisation of ROS's release packages (RelWithDebInfo), as NavFn's.
        subprocess.run(["g++", "-O2", "-std=c++17", "-fPIC", "-shared", "-w", f"-I{SHIMS}",
                        *(f"-I{build / inc}" for inc in INCLUDES), f"-I{ompl}", "-I/usr/include/eigen3",
                        *(str(build / s) for s in SOURCES), str(DRIVER), "-lompl", "-o", str(library)], check=True)
        stamp.write_text(sha)
    lib = ctypes.CDLL(str(library))
    vp, ip, dp = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
    lib.map_create.restype = vp
    lib.map_create.argtypes = [vp, ip, ip, dp]
    lib.map_destroy.argtypes = [vp]
    lib.smac_create.restype = vp
    lib.smac_create.argtypes = [vp, dp]
    lib.smac_destroy.argtypes = [vp]
    lib.theta_create.restype = vp
    lib.theta_create.argtypes = [vp]
    lib.theta_destroy.argtypes = [vp]
    for name in ("smac_request", "theta_request"):
        fn = getattr(lib, name)
        fn.restype = ip
        fn.argtypes = [vp, ip, ip, ip, ip, vp, ip, vp, vp, vp, vp]
    return lib


class Nav2Peer:
    """Smac 2D or Theta* over one costmap: ``request(start, goal)`` as the plugin's createPlan."""

    STATUS = {0: "no valid path", -1: "max_planning_time", -2: "max_iterations", -3: "start or goal unsafe"}

    def __init__(self, lib, codes: np.ndarray, kind: str, cost_travel_multiplier: float = -1.0):
        self.lib, self.kind = lib, kind
        self.codes = np.ascontiguousarray(codes, dtype=np.uint8).copy()
        h, w = codes.shape
        self.map = lib.map_create(self.codes.ctypes.data, w, h, RESOLUTION)
        self.handle = (lib.smac_create(self.map, cost_travel_multiplier) if kind == "smac"
                       else lib.theta_create(self.map))
        self.capacity = 16 * (h + w) + 16
        self.path = np.zeros(2 * self.capacity, np.float64)
        self.raw = np.zeros(2 * self.capacity, np.float64)
        self.raw_count = ctypes.c_int(0)
        self.iterations = ctypes.c_int(0)
        self.times = np.zeros(3, np.float64)

    def request(self, start, goal):
        """(points (N, 2) (row, col) or None, raw (M, 2) (row, col) or None, status, request seconds)."""
        fn = self.lib.smac_request if self.kind == "smac" else self.lib.theta_request
        status = fn(self.handle, start[1], start[0], goal[1], goal[0], self.path.ctypes.data, self.capacity,
                    self.raw.ctypes.data, ctypes.byref(self.raw_count), self.times.ctypes.data,
                    ctypes.byref(self.iterations))
        if status <= 0:
            return None, None, status, float(self.times[0])
        points = self.path[: 2 * status].reshape(-1, 2)[:, ::-1].copy()
        raw = self.raw[: 2 * self.raw_count.value].reshape(-1, 2)[:, ::-1].copy()
        return points, raw, status, float(self.times[0])

    def close(self):
        (self.lib.smac_destroy if self.kind == "smac" else self.lib.theta_destroy)(self.handle)
        self.lib.map_destroy(self.map)


# ---------------------------------------------------------------------------------------------- costs


def grid_cost(cells: np.ndarray, costs: np.ndarray) -> float:
    """docs/design.md §6's cost of a chain of single moves: move length x cost of the cell entered."""
    if len(cells) < 2:
        return 0.0
    steps = np.abs(np.diff(cells, axis=0))
    if steps.max() > 1:
        raise ValueError("not a chain of single moves")
    lengths = np.where(steps.sum(axis=1) == 2, math.sqrt(2.0), 1.0)
    return float((lengths * costs[cells[1:, 0], cells[1:, 1]]).sum())


def line_cost(points: np.ndarray, costs: np.ndarray, blocked: np.ndarray) -> tuple[float, bool]:
    """The integral of the cell cost along a polyline (sampled every 1/8 cell), and whether it enters a blocked cell."""
    if len(points) < 2:
        return 0.0, False
    a, b = points[:-1], points[1:]
    seg = np.hypot(*(b - a).T)
    n = np.maximum(1, np.ceil(8 * seg).astype(np.int64))
    k = np.repeat(np.arange(len(seg)), n)
    offsets = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    t = (offsets + 0.5) / n[k]
    samples = a[k] + t[:, None] * (b - a)[k]
    cells = np.clip(np.floor(samples + 0.5).astype(np.int64), 0, np.array(costs.shape) - 1)
    c = costs[cells[:, 0], cells[:, 1]]
    enters = bool(blocked[cells[:, 0], cells[:, 1]].any())
    return float((np.where(np.isfinite(c), c, 0.0) * (seg[k] / n[k])).sum()), enters


# ---------------------------------------------------------------------------------------------- run


@dataclass
class Outcome:
    seconds: float
    found: bool
    length: float = math.nan
    grid: float = math.nan  # docs/design.md §6 cost of the grid path
    line: float = math.nan  # cell cost integrated along the returned polyline
    enters_blocked: bool = False
    off_goal: bool = False  # Smac 2D: the path ends within its tolerance, not at the goal
    note: str = ""


def rmbcore_source() -> str:
    """Where the rmbcore under test comes from: its folder and, in a git checkout, the commit (+ if modified)."""
    folder = Path(rmbcore.__file__).resolve().parent.parent.parent
    git = ["git", "-C", str(folder)]
    head = subprocess.run([*git, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    if head.returncode != 0 or Path(subprocess.run([*git, "rev-parse", "--show-toplevel"], capture_output=True,
                                                   text=True).stdout.strip() or "/") != folder:
        return f"rmbcore from {folder}"
    dirty = subprocess.run([*git, "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True)
    return f"rmbcore {head.stdout.strip()}{'+' if dirty.stdout.strip() else ''} ({folder})"


def rmbcore_planners() -> dict[str, dict]:
    planners = {"rmbcore astar": {"algorithm": "astar"},
                "rmbcore astar radix": {"algorithm": "astar", "open_list": "radix"}}
    for name in rmbcore.ALGORITHMS:
        if "jps" in name and "cost" in name:
            planners[f"rmbcore {name}"] = {"algorithm": name}
    return planners


def with_border(occupancy: np.ndarray) -> np.ndarray:
    """The map with its outermost cells blocked: NavFn's propagation never enters them (setupNavFn), so every
    planner gets the same 1-cell lethal border."""
    blocked = np.array(occupancy, bool)
    blocked[[0, -1], :] = True
    blocked[:, [0, -1]] = True
    return blocked


def run_map(navfn_lib, peers_lib, m, repeat: int, smac_model: bool) -> dict:
    codes = rmbcore.costmap(with_border(m.occupancy), **INFLATION).values
    blocked, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=MULTIPLIER)
    costs = np.where(blocked, np.inf, costs)
    planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=MULTIPLIER)
    nav2 = {"NavFn dijkstra": NavFn(navfn_lib, codes, False), "NavFn astar": NavFn(navfn_lib, codes, True),
            "Smac 2D": Nav2Peer(peers_lib, codes, "smac"), "Theta*": Nav2Peer(peers_lib, codes, "theta")}
    if smac_model:
        nav2["Smac 2D m=4.032"] = Nav2Peer(peers_lib, codes, "smac", MULTIPLIER)
    ours = rmbcore_planners()
    names = list(nav2) + list(ours)
    out: dict[str, list[Outcome]] = {name: [] for name in names + ["optimum, diagonal=allow"]}
    queries = [(s, g) for s, g in m.queries if not blocked[s] and not blocked[g]]
    for k, (start, goal) in enumerate(queries):
        order = names[k % len(names):] + names[: k % len(names)]
        best: dict[str, tuple] = {}
        for _ in range(repeat):
            for name in order:
                if name.startswith("NavFn"):
                    points, status, seconds = nav2[name].request(start, goal)
                    result = (points, None, status)
                elif name in nav2:
                    points, raw, status, seconds = nav2[name].request(start, goal)
                    result = (points, raw, status)
                else:
                    t0 = time.perf_counter()
                    result = planner.plan(start, goal, **ours[name])
                    seconds = time.perf_counter() - t0
                if name not in best or seconds < best[name][0]:
                    best[name] = (seconds, result)
        for name in names:
            seconds, result = best[name]
            if name in nav2:
                points, raw, status = result
                if points is None:
                    note = ({0: "no potential at the goal", -1: "cancelled past the time limit",
                             -2: "calcPath failed"} if name.startswith("NavFn") else Nav2Peer.STATUS)[min(status, 0)]
                    out[name].append(Outcome(seconds, False, note=note))
                    continue
                # Theta*'s interpolated plan leaves its last vertex out: cost its vertices.
                shape = raw if name == "Theta*" else points
                line, enters = line_cost(shape, costs, blocked)
                grid = grid_cost(raw.astype(np.int64), costs) if name.startswith("Smac") else math.nan
                off = bool(np.abs(raw[-1] - np.asarray(goal)).max() > 0.5) if name.startswith("Smac") else False
                out[name].append(Outcome(seconds, True, navfn.polyline_length(shape), grid, line, enters, off))
            else:
                r = result
                if not r.found:
                    out[name].append(Outcome(seconds, False, note=r.status))
                    continue
                cells = r.cells()
                line, enters = line_cost(cells.astype(np.float64), costs, blocked)
                out[name].append(Outcome(seconds, True, r.cost, grid_cost(cells, costs), line, enters))
        # The optimum where a diagonal may cut a blocked cell's corner (Smac 2D's moves): untimed.
        r = planner.plan(start, goal, algorithm="astar", diagonal="allow")
        out["optimum, diagonal=allow"].append(
            Outcome(math.nan, r.found, r.cost, grid_cost(r.cells(), costs) if r.found else math.nan))
    for p in nav2.values():
        p.close()
    return out


# ---------------------------------------------------------------------------------------------- report


def median_s(outcomes):
    return statistics.median(o.seconds for o in outcomes)


def report(results: dict, maps, header: str, peers: list[str], ours: list[str]) -> str:
    kinds = {m.name: m.kind for m in maps}
    lines = [header, "", "Per-map median time per query, ms:", "",
             "| map | kind | queries | " + " | ".join(peers + ours) + " |",
             "|---|---|--:|" + "--:|" * (len(peers) + len(ours))]
    for name, r in results.items():
        lines.append(f"| {name} | {kinds[name]} | {len(r[peers[0]])} | "
                     + " | ".join(f"{1e3 * median_s(r[p]):.2f}" for p in peers + ours) + " |")
    lines += ["", "rmbcore / nav2 planner, geometric mean of the per-map median ratios over the maps "
              "(worst map in brackets):", "",
              "| rmbcore / | " + " | ".join(peers) + " |", "|---|" + "--:|" * len(peers)]
    groups = {"all maps": list(results), "paper maps": [n for n in results if kinds[n].startswith("paper")],
              "large maps (MovingAI, random 40 %)": [n for n in results if not kinds[n].startswith("paper")]}
    for group, names in groups.items():
        if not names:
            continue
        if group != "all maps":
            lines.append(f"| *{group}* |" + " |" * len(peers))
        for o in ours:
            cells = []
            for p in peers:
                ratio = {n: median_s(results[n][o]) / median_s(results[n][p]) for n in names}
                worst = max(ratio, key=ratio.get)
                cells.append(f"{geomean(list(ratio.values())):.2f} ({ratio[worst]:.2f} {worst})")
            lines.append(f"| {o.removeprefix('rmbcore ')} | " + " | ".join(cells) + " |")
    lines += ["", "Paths over every query, against rmbcore astar's (the optimum): grid cost = docs/design.md §6's "
              "cost of a grid path (Smac 2D: its A* cells before the smoother); line cost = the cell cost "
              "integrated along the returned polyline (Theta*: its vertices), over the same integral along astar's "
              "path; length over astar's; a path that ends within Smac 2D's tolerance, off the goal, is counted "
              "but not costed:", "",
              "| planner | found | not found (reachable: why) | ends off the goal | enters a blocked cell | "
              "grid cost / optimum, "
              "mean (min, max) | grid cost / optimum with diagonal=allow, mean (min, max) | "
              "line cost / astar's, mean (min, max) | length / astar's, mean |",
              "|---|--:|--:|--:|--:|--:|--:|--:|--:|"]
    ref = "rmbcore astar"
    for p in peers + ours + ["optimum, diagonal=allow"]:
        found = enters = off = 0
        grid, grid_allow, line, length, notes = [], [], [], [], {}
        for r in results.values():
            for o, a, a2 in zip(r[p], r[ref], r["optimum, diagonal=allow"]):
                if o.found:
                    found += 1
                    enters += o.enters_blocked
                    off += o.off_goal
                    if a.found and a.grid > 0 and not o.off_goal:
                        if math.isfinite(o.grid):
                            grid.append(o.grid / a.grid)
                            grid_allow.append(o.grid / a2.grid)
                        if math.isfinite(o.line):
                            line.append(o.line / a.line)
                        length.append(o.length / a.length)
                elif a.found:
                    notes[o.note] = notes.get(o.note, 0) + 1

        def stat(v):
            return f"{statistics.fmean(v):.4f} ({min(v):.4f}, {max(v):.4f})" if v else "—"

        missed = sum(notes.values())
        why = "; ".join(f"{v} {k}" for k, v in notes.items())
        shown_enters = enters if p != "optimum, diagonal=allow" else "—"
        lines.append(f"| {p} | {found} | {missed}{f' ({why})' if why else ''} | {off} | {shown_enters} | "
                     f"{stat(grid)} | {stat(grid_allow)} | {stat(line)} | "
                     + (f"{statistics.fmean(length):.4f} |" if length else "— |"))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--nav2", type=Path, default=NAV2, help="navigation2's git directory (a fetched mirror)")
    parser.add_argument("--commit", default="HEAD", help="navigation2 commit for Smac 2D and Theta* (default HEAD)")
    parser.add_argument("--build", type=Path, default=Path("/work/peers/nav2_peers"), help="build folder")
    parser.add_argument("--navfn-build", type=Path, default=Path("/work/peers/navfn"), help="NavFn's build folder")
    parser.add_argument("--paper-dir", type=Path, default=SHARED / "motion_planning_datasets")
    parser.add_argument("--movingai-dir", type=Path, default=SHARED / "movingai")
    parser.add_argument("--movingai", nargs="*", default=list(navfn.LARGE_MOVINGAI), help="MovingAI map names")
    parser.add_argument("--no-random40", dest="random40", action="store_false")
    parser.add_argument("--per-family", type=int, default=2, help="paper maps per family and size (default 2)")
    parser.add_argument("--per-map", type=int, default=20, help="queries per map (default 20)")
    parser.add_argument("--repeat", type=int, default=1, help="runs per query and planner, the fastest counts")
    parser.add_argument("--no-smac-model", dest="smac_model", action="store_false",
                        help="leave out Smac 2D with cost_travel_multiplier 4.032 (rmbcore's cost model)")
    parser.add_argument("--quick", action="store_true", help="3 maps, 6 queries each")
    parser.add_argument("--out", type=Path, help="also write the report there (markdown)")
    args = parser.parse_args(argv)
    if args.quick:
        args.movingai, args.per_family, args.per_map, args.random40 = ["32room_000"], 1, 6, True
    navfn_lib = navfn.build_navfn(args.nav2, args.navfn_build)
    peers_lib = build_peers(args.nav2, args.build, args.commit)
    maps = bench_maps(args)
    if args.quick:
        maps = maps[:3]
    if not maps:
        print("no maps: nothing to measure", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    load = os.getloadavg()
    results = {}
    for i, m in enumerate(maps):
        results[m.name] = run_map(navfn_lib, peers_lib, m, args.repeat, args.smac_model)
        print(f"  [{i + 1}/{len(maps)}] {m.name}: {len(results[m.name]['rmbcore astar'])} queries",
              file=sys.stderr, flush=True)
    elapsed = time.perf_counter() - t0
    load_end = os.getloadavg()
    planners = [p for p in next(iter(results.values())) if p != "optimum, diagonal=allow"]
    ours = [p for p in planners if p.startswith("rmbcore")]
    peers = [p for p in planners if not p.startswith("rmbcore")]
    shown = " ".join(argv if argv is not None else sys.argv[1:])
    navfn_commit, peers_commit = ((b / "commit").read_text()[:12] for b in (args.navfn_build, args.build))
    header = (f"`python bench/nav2_peers.py{' ' + shown if shown else ''}` — {len(maps)} maps, "
              f"{sum(len(r['rmbcore astar']) for r in results.values())} queries, {elapsed:.0f} s; load average "
              f"{load[0]:.2f} at the start, {load_end[0]:.2f} at the end; affinity "
              f"{sorted(os.sched_getaffinity(0))}; NavFn at navigation2 {navfn_commit}, Smac 2D and Theta* at "
              f"{peers_commit}; {rmbcore_source()}; {machine_description()}.")
    text = report(results, maps, header, peers, ours)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
