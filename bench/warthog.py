"""rmbcore's optimal grid planners against warthog, the JPS family's reference code.

warthog (ShortestPathLab: warthog-jps with warthog-core) is built outside this
project (bench/README.md says which versions); ``--warthog DIR`` is its build
folder, holding the ``warthog-jps`` program (jps, jps2, jps+, jps2+) and
warthog-core's ``warthog`` program (astar). Nothing of warthog is part of
rmbcore.

Queries, as a user would pick them: for every map of each ``--maps`` folder
(any folder of MovingAI ``.map`` files with their ``.map.scen``; default
../shared/datasets/movingai), ``--per-bucket`` scenarios from *every* bucket
of its scenario file (spread evenly over the bucket), so short and long
queries weigh alike, in a seeded shuffled order (the same for both
programs). Then, as its own measurement, the per-query floor:
``--floor-queries`` queries per map (default 1000; 0: none) whose goal is a
free cardinal neighbour of the start (seeded), which measures what a query
pays besides its search. ``--trivial`` measures the floor alone.

The same scenario file goes to ``bench_rmb`` (rmbcore astar with the octile
heuristic, jps, jps_plus, jps2, jps2_plus and any ``--ours`` planners; per-grid tables built
before the queries, untimed) and to warthog's astar, jps, jps2, jps+ and jps2+
(octile heuristic; its tables are built when the program loads the map,
untimed), one process per planner, so a planner's queries run back to back on
warm caches. Every process is pinned to ``--cpu`` (taskset). Per map, the
programs alternate rmbcore / warthog and run ``--runs`` times, the order
reversed from one run to the next; a query's time is its fastest run. Both
report the time of each query from their own in-process timer over the same
span: ``bench_rmb --timer search`` (the search from clearing OPEN to the goal
settled, as warthog's; path reconstruction and result building excluded) and
warthog's search timer (the ``nanos`` column). ``--timer plan`` times rmbcore's
whole ``Planner::plan`` instead. rmbcore's astar runs with a Planner's default
OPEN list, ``--open-list auto`` (without costs: the indexed heap);
``--open-list heap`` measures the paper's, bench_rmb's own default.

The report: per-map medians over the queries, of the scenarios and of the
floor; the ratios of rmbcore to warthog per map and their geometric means;
per map class (MovingAI sets, from the name: room, game, street = the city
maps, maze, random), the scenarios and the floor each as a row; per bucket
band. Every query is checked: bench_rmb ``--check`` and warthog
``--checkopt`` against the .scen optimal lengths (the floor's optimal length
is 1), and rmbcore's costs against warthog jps's.

    python bench/warthog.py --warthog /work/peers/warthog/build
    python bench/warthog.py --warthog DIR --maps DIR1 --maps DIR2 --per-bucket 1 --runs 1   # quicker
    python bench/warthog.py --warthog DIR --trivial                # the floor alone
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("RMBCORE_SHARED_DATASETS", ROOT.parent / "shared" / "datasets"))

OURS = ("astar", "jps", "jps_plus", "jps2", "jps2_plus")
THEIRS = ("astar", "jps", "jps2", "jps+", "jps2+")
#: (rmbcore, warthog) pairs whose time ratio is reported: each planner against its counterpart first.
RATIOS = [("astar", "astar"), ("jps", "jps"), ("jps_plus", "jps+"), ("jps2_plus", "jps2+"), ("jps2", "jps2"),
          ("jps_plus", "jps2+")]
#: Bucket bands of the per-bucket table (MovingAI: bucket = floor(optimal length / 4)).
BANDS = [(0, 3), (4, 15), (16, 63), (64, 255), (256, 1 << 30)]


def map_class(stem: str) -> str:
    """The MovingAI benchmark set a map belongs to, from its name."""
    name = stem.lower()
    if "room" in name:
        return "room"
    if name.startswith("maze"):
        return "maze"
    if name.startswith("random"):
        return "random"
    if "_" in name and name.split("_")[-1].isdigit():  # cities: Berlin_0_256, Boston_0_512, ...
        return "street"
    return "game"  # Dragon Age (arena, brc202d, den312d, lak303d, orz900d, ...), Baldur's Gate, StarCraft


def find_program(directory: Path, name: str) -> Path:
    hits = sorted(p for p in directory.rglob(name) if p.is_file() and os.access(p, os.X_OK))
    if not hits:
        sys.exit(f"warthog.py: no executable '{name}' under {directory}; see bench/README.md for the build")
    return hits[0]


def find_bench_rmb(given: str | None) -> Path:
    candidates = [given] if given else [str(Path(sys.executable).parent / "bench_rmb"), shutil.which("bench_rmb")]
    for c in candidates:
        if c and Path(c).is_file():
            return Path(c)
    sys.exit("warthog.py: bench_rmb not found (pip install . puts it next to python; or pass --bench-rmb)")


def sample_buckets(scen: Path, per_bucket: int) -> tuple[list[str], list[int]]:
    """The header, and ``per_bucket`` lines of every bucket spread evenly over it; their buckets."""
    lines = scen.read_text().splitlines()
    header, body = lines[:1], [line for line in lines[1:] if line.strip()]
    by_bucket: dict[int, list[str]] = defaultdict(list)
    for line in body:
        by_bucket[int(line.split()[0])].append(line)
    picked = []
    for bucket in sorted(by_bucket):
        group = by_bucket[bucket]
        k = min(per_bucket, len(group))
        picked += [(bucket, group[(2 * i + 1) * len(group) // (2 * k)]) for i in range(k)]
    # A seeded shuffle: the first queries of a process pay its cold caches and
    # first allocations; in file order those would all be the shortest ones.
    random.Random(f"18:{scen.name}").shuffle(picked)
    return header + [line for _, line in picked], [bucket for bucket, _ in picked]


def trivial_queries(map_path: Path, count: int, seed: int) -> tuple[list[str], list[int]]:
    """``count`` queries whose goal is a free cardinal neighbour of the start."""
    from rmbcore.maps import movingai

    blocked = movingai.read_map(map_path)
    h, w = blocked.shape
    rng = random.Random(f"{seed}:{map_path.name}")
    free = [(r, c) for r in range(h) for c in range(w) if not blocked[r, c]]
    lines = ["version 1"]
    while len(lines) <= count:
        r, c = rng.choice(free)
        dr, dc = rng.choice([(0, 1), (1, 0), (0, -1), (-1, 0)])
        gr, gc = r + dr, c + dc
        if 0 <= gr < h and 0 <= gc < w and not blocked[gr, gc]:
            lines.append(f"0\t{map_path.name}\t{w}\t{h}\t{c}\t{r}\t{gc}\t{gr}\t1.00000000")
    return lines, [0] * count


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"warthog.py: {' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return done


def run_ours(pin: list[str], bench_rmb: Path, alg: str, folder: Path, args: argparse.Namespace,
             tables: dict) -> list:
    """[(ns, expanded, cost)] by query; the table line, if any, goes to ``tables[alg]``."""
    timed = ["--timer", args.timer] if args.timer != "plan" else []  # plan: bench_rmb's span before --timer existed
    # bench_rmb's own default OPEN list is the paper's heap; a Planner's is auto.
    listed = ["--open-list", args.open_list] if args.open_list != "heap" else []
    done = run(pin + [str(bench_rmb), "--maps", str(folder), "--algorithms", alg, "--heuristic", "octile",
                      "--check"] + timed + listed)
    rows = csv.DictReader(io.StringIO(done.stdout))
    for line in done.stderr.splitlines():
        parts = line.split()
        if parts[:2] == ["bench_rmb:", "table"]:
            tables[parts[3]] = (float(parts[5]), float(parts[7]))
    return [(int(r["time_ns"]), int(r["expanded"]), float(r["cost"])) for r in rows]


def run_theirs(pin: list[str], program: Path, alg: str, scen: Path, map_file: Path) -> list:
    done = run(pin + [str(program), "--alg", alg, "--scen", str(scen), "--map", str(map_file), "--checkopt"])
    rows = csv.DictReader(io.StringIO(done.stdout), delimiter="\t")
    return [(int(r["nanos"]), int(r["expanded"]), float(r["pcost"])) for r in rows]


def geomean(values: list[float]) -> float:
    return math.exp(statistics.fmean(math.log(v) for v in values)) if values else float("nan")


def load_average() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def measure(pin: list[str], bench_rmb: Path, programs: tuple[Path, Path], ours: list[str], warthogs: list[str],
            map_path: Path, lines: list[str], folder: Path, args: argparse.Namespace, tables: dict) -> dict:
    """Runs every planner on the queries `lines` of one map: planner -> [fastest ns by query], and more."""
    core_program, jps_program = programs
    folder.mkdir()
    map_file = folder / map_path.name
    map_file.symlink_to(map_path.resolve())
    scen = folder / f"{map_path.name}.scen"
    scen.write_text("\n".join(lines) + "\n")
    # rmbcore and warthog alternate; the order reverses from run to run.
    jobs = [j for pair in zip([f"rmbcore {a}" for a in ours], [f"warthog {a}" for a in warthogs]) for j in pair]
    jobs += [f"rmbcore {a}" for a in ours[len(warthogs):]] + [f"warthog {a}" for a in warthogs[len(ours):]]
    results: dict[str, list] = defaultdict(list)  # planner -> per run -> rows
    for run_index in range(args.runs):
        for job in jobs if run_index % 2 == 0 else jobs[::-1]:
            who, alg = job.split()
            if who == "rmbcore":
                results[job].append(run_ours(pin, bench_rmb, alg, folder, args, tables))
            else:
                program = core_program if alg == "astar" else jps_program
                results[job].append(run_theirs(pin, program, alg, scen, map_file))
    n = len(lines) - 1
    times, expansions = {}, {}
    for planner, runs in results.items():
        assert all(len(r) == n for r in runs), (map_path, planner, n, [len(r) for r in runs])
        times[planner] = [min(r[i][0] for r in runs) for i in range(n)]
        expansions[planner] = sum(row[1] for row in runs[0])
    reference = results["warthog jps"][0]
    disagreements = 0
    for planner in (f"rmbcore {a}" for a in ours):
        for mine, theirs in zip(results[planner][0], reference):
            disagreements += abs(mine[2] - theirs[2]) > 1e-5 * max(1.0, theirs[2])  # it prints 6 digits
    return {"times": times, "expansions": expansions, "disagreements": disagreements}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--warthog", required=True, type=Path, help="warthog's build folder")
    parser.add_argument("--maps", type=Path, action="append",
                        help="a MovingAI map folder, .map with .scen (repeatable; default ../shared/datasets/movingai)")
    parser.add_argument("--per-bucket", type=int, default=1, help="scenarios per bucket (default 1)")
    parser.add_argument("--floor-queries", type=int, default=1000,
                        help="per map, queries whose goal is next to the start: the per-query floor (0: none)")
    parser.add_argument("--trivial", action="store_true", help="only the per-query floor, no scenarios")
    parser.add_argument("--trivial-queries", type=int, help="the same as --floor-queries (older name)")
    parser.add_argument("--runs", type=int, default=2, help="runs per program and map, order alternating")
    parser.add_argument("--cpu", type=int, default=1, help="the core every process is pinned to (-1: not pinned)")
    parser.add_argument("--timer", choices=("search", "plan"), default="search", help="bench_rmb's timed span")
    parser.add_argument("--open-list", choices=("auto", "heap", "indexed", "radix"), default="auto",
                        help="rmbcore astar's OPEN list (default auto, a Planner's default; heap: the paper's)")
    parser.add_argument("--ours", default="", help=f"more rmbcore planners beside {','.join(OURS)} (comma-separated)")
    parser.add_argument("--no-astar", action="store_true", help="leave out both A*s (the slowest part of a run)")
    parser.add_argument("--bench-rmb", help="the bench_rmb program (default: next to this python)")
    parser.add_argument("--out", type=Path, help="also write the report there (markdown)")
    parser.add_argument("--csv", type=Path, help="write every query's times there")
    args = parser.parse_args()
    if args.trivial_queries is not None:
        args.floor_queries = args.trivial_queries
    if args.per_bucket < 1 or args.runs < 1 or args.floor_queries < 0 or (args.trivial and args.floor_queries < 1):
        parser.error("--per-bucket and --runs must be >= 1, --floor-queries >= 0 (>= 1 with --trivial)")
    folders = args.maps or [SHARED / "movingai"]
    ours = list(OURS) + [a for a in args.ours.split(",") if a and a not in OURS]
    warthogs = list(THEIRS)
    ratios = RATIOS + [(a, b) for a in ours[len(OURS):] for b in ("jps", "jps+", "jps2", "jps2+")]
    if args.no_astar:
        ours.remove("astar")
        warthogs.remove("astar")
        ratios = [(a, b) for a, b in ratios if a != "astar"]
    programs = (find_program(args.warthog, "warthog"), find_program(args.warthog, "warthog-jps"))
    bench_rmb = find_bench_rmb(args.bench_rmb)
    pin = ["taskset", "-c", str(args.cpu)] if args.cpu >= 0 and shutil.which("taskset") else []
    maps = []
    for folder in folders:
        found = sorted(p for p in folder.glob("*.map") if Path(f"{p}.scen").exists() or args.trivial)
        if not found:
            sys.exit(f"warthog.py: no *.map with its .scen in {folder}")
        maps += found
    loads = [load_average()]

    # per kind ("scen": the scenarios, "floor": start next to goal), per map:
    # planner -> [fastest ns by query]; buckets by query
    kinds = ([] if args.trivial else ["scen"]) + (["floor"] if args.floor_queries else [])
    times: dict[str, dict[str, dict[str, list[int]]]] = {k: {} for k in kinds}
    buckets_of: dict[str, list[int]] = {}
    rates: dict[str, tuple[float, float]] = {}  # map -> astar expansions per second (ours, warthog)
    tables: dict[str, dict] = {}
    disagreements = 0
    planners = [f"rmbcore {a}" for a in ours] + [f"warthog {a}" for a in warthogs]
    keys: list[str] = []
    with tempfile.TemporaryDirectory() as scratch:
        for map_path in maps:
            key = map_path.name
            if key in keys:
                key = f"{map_path.parent.name}/{map_path.name}"
            keys.append(key)
            tables[key] = {}
            for kind in kinds:
                if kind == "floor":
                    lines, buckets = trivial_queries(map_path, args.floor_queries, 18)
                else:
                    lines, buckets = sample_buckets(Path(f"{map_path}.scen"), args.per_bucket)
                    buckets_of[key] = buckets
                folder = Path(scratch) / f"{kind}_{key.replace('/', '_')}"
                done = measure(pin, bench_rmb, programs, ours, warthogs, map_path, lines, folder, args, tables[key])
                times[kind][key] = done["times"]
                disagreements += done["disagreements"]
                if kind == "scen" and not args.no_astar:
                    rate = []
                    for planner in ("rmbcore astar", "warthog astar"):
                        seconds = max(sum(done["times"][planner]) / 1e9, 1e-12)
                        rate.append(done["expansions"][planner] / seconds)
                    rates[key] = (rate[0], rate[1])
                loads.append(load_average())
                print(f"{key}: {len(buckets)} {kind} queries done (load {loads[-1]})", file=sys.stderr)

    if args.csv:
        with args.csv.open("w", newline="") as f:
            out = csv.writer(f)
            out.writerow(["map", "class", "kind", "query", "bucket"] + planners)
            for kind, per_kind in times.items():
                for key, per_map in per_kind.items():
                    n = len(per_map[planners[0]])
                    for i in range(n):
                        bucket = buckets_of[key][i] if kind == "scen" else 0
                        out.writerow([key, map_class(Path(key).stem), kind, i, bucket]
                                     + [per_map[p][i] for p in planners])

    def median_us(kind: str, key: str, planner: str, band: tuple[int, int] | None = None) -> float | None:
        per_map = times[kind][key][planner]
        values = [t for i, t in enumerate(per_map) if band is None or band[0] <= buckets_of[key][i] <= band[1]]
        return statistics.median(values) / 1e3 if values else None

    def ratio_row(kind: str, keys: list[str], band: tuple[int, int] | None = None) -> list[float]:
        row = []
        for a, b in ratios:
            values = []
            for key in keys:
                mine, theirs = median_us(kind, key, f"rmbcore {a}", band), median_us(kind, key, f"warthog {b}", band)
                if mine is not None and theirs:
                    values.append(mine / theirs)
            row.append(geomean(values))
        return row

    classes: dict[str, list[str]] = defaultdict(list)
    for key in keys:
        classes[map_class(Path(key).stem)].append(key)
    labels = [f"{a} / w.{b}" for a, b in ratios]
    what = []
    if "scen" in kinds:
        what.append(f"{args.per_bucket} scenario(s) of every bucket")
    if "floor" in kinds:
        what.append(f"{args.floor_queries} floor queries (goal a free cardinal neighbour of the start)")
    lines = [f"warthog.py: {len(maps)} maps of {', '.join(str(f) for f in folders)}; per map {' and '.join(what)}; "
             f"{args.runs} runs, rmbcore and warthog alternating, order reversed run to run; pinned to cpu {args.cpu}; "
             f"bench_rmb --timer {args.timer} --open-list {args.open_list}; "
             f"load average (1, 5, 15 min) {loads[0]} at the start, "
             f"{loads[-1]} at the end", ""]
    titles = {"scen": "scenarios of every bucket", "floor": "the per-query floor (goal next to the start)"}
    for kind in kinds:
        lines.append(f"Per-map median time per query, microseconds, {titles[kind]} (fastest of the runs per query):")
        lines.append("")
        lines.append("| map | class | queries | " + " | ".join(planners) + " |")
        lines.append("|---|---|---:|" + "---:|" * len(planners))
        for key in keys:
            lines.append(f"| {key} | {map_class(Path(key).stem)} | {len(times[kind][key][planners[0]])} | "
                         + " | ".join(f"{median_us(kind, key, p):.2f}" for p in planners) + " |")
        lines.append("")
    for kind in kinds:
        rated = kind == "scen" and bool(rates)
        lines.append(f"Ratios rmbcore / warthog of the per-map medians, {titles[kind]} (below 1: rmbcore faster)"
                     + ("; last column: A* expansions per second, rmbcore / warthog (above 1: rmbcore faster):"
                        if rated else ":"))
        lines.append("")
        lines.append("| map | class | " + " | ".join(labels) + " |" + (" astar exp/s |" if rated else ""))
        lines.append("|---|---|" + "---:|" * (len(labels) + rated))
        for key in keys:
            rate = f" {rates[key][0] / rates[key][1]:.2f} |" if rated else ""
            lines.append(f"| {key} | {map_class(Path(key).stem)} | "
                         + " | ".join(f"{v:.2f}" for v in ratio_row(kind, [key])) + " |" + rate)
        rate = f" **{geomean([a / b for a, b in rates.values()]):.2f}** |" if rated else ""
        lines.append("| **geometric mean** | | " + " | ".join(f"**{v:.2f}**" for v in ratio_row(kind, keys)) + " |"
                     + rate)
        lines.append("")
    lines.append("By map class (MovingAI sets; street = the city maps): geometric mean of the per-map ratios, "
                 "each class with the scenarios of every bucket and, as its own row, the per-query floor:")
    lines.append("")
    lines.append("| class | queries | maps | " + " | ".join(labels) + " |")
    lines.append("|---|---|---:|" + "---:|" * len(labels))
    for name in sorted(classes):
        for kind in kinds:
            label = "scenarios" if kind == "scen" else "floor"
            lines.append(f"| {name} | {label} | {len(classes[name])} | "
                         + " | ".join(f"{v:.2f}" for v in ratio_row(kind, classes[name])) + " |")
    for kind in kinds:
        label = "scenarios" if kind == "scen" else "floor"
        lines.append(f"| **all** | {label} | {len(keys)} | "
                     + " | ".join(f"**{v:.2f}**" for v in ratio_row(kind, keys)) + " |")
    lines.append("")
    if "scen" in kinds:
        lines.append("By bucket band (MovingAI bucket = optimal length // 4; geometric mean over the maps "
                     "of the per-map, per-band median ratios):")
        lines.append("")
        lines.append("| buckets | maps | queries | " + " | ".join(labels) + " |")
        lines.append("|---|---:|---:|" + "---:|" * len(labels))
        for band in BANDS:
            in_band = [k for k in keys if any(band[0] <= b <= band[1] for b in buckets_of[k])]
            if not in_band:
                continue
            count = sum(band[0] <= b <= band[1] for k in in_band for b in buckets_of[k])
            label = f"{band[0]}-{band[1]}" if band[1] < 1 << 29 else f">= {band[0]}"
            lines.append(f"| {label} | {len(in_band)} | {count} | "
                         + " | ".join(f"{v:.2f}" for v in ratio_row("scen", in_band, band)) + " |")
        lines.append("")
    if tables and all("jps" in t and "jps_plus" in t for t in tables.values()):
        lines.append("rmbcore per-grid tables (built once per map, untimed above):")
        lines.append("")
        lines.append("| map | jps bit grids: build ms | bytes per cell | jps_plus jump table: build ms "
                     "| bytes per cell |")
        lines.append("|---|---:|---:|---:|---:|")
        for name, t in tables.items():
            lines.append(f"| {name} | {t['jps'][0]:.3f} | {t['jps'][1]:.3f} | {t['jps_plus'][0]:.3f} | "
                         f"{t['jps_plus'][1]:.0f} |")
        lines.append("")
    lines.append("Every query optimal for every planner (bench_rmb --check, warthog --checkopt); "
                 f"rmbcore costs differing from warthog jps's by more than 1e-5 relative: {disagreements}.")
    report = "\n".join(lines)
    print(report)
    if args.out:
        args.out.write_text(report + "\n")


if __name__ == "__main__":
    main()
