"""rmbcore's optimal grid planners against warthog, the JPS family's reference code.

warthog (ShortestPathLab: warthog-jps with warthog-core) is built outside this
project (bench/README.md says which versions); ``--warthog DIR`` is its build
folder, holding the ``warthog-jps`` program (jps, jps2, jps+, jps2+) and
warthog-core's ``warthog`` program (astar). Nothing of warthog is part of
rmbcore.

For every map of ``--maps`` (default ../shared/datasets/movingai), the same
``--limit`` scenarios (spread evenly over the .scen file) are written to a
scratch folder and solved by ``bench_rmb`` (rmbcore astar with the octile
heuristic, jps, jps_plus; per-grid tables built before the queries, untimed)
and by warthog's astar, jps, jps2, jps+ and jps2+ (octile heuristic; its
tables are built when the program loads the map, untimed), one process per
planner, so a planner's queries run back to back on warm caches. Both report the
time of each query from their own in-process timer (bench_rmb: steady_clock
around ``Planner::plan``, path reconstruction included; warthog: its search
timer, the ``nanos`` column). Each program runs ``--runs`` times per map, the
order of the programs reversed from one run to the next; a query's time is its
fastest run. The table gives per-map medians over the queries, the ratios of
rmbcore to warthog, and their geometric means over the maps. Every query is
checked: bench_rmb ``--check`` and warthog ``--checkopt`` against the .scen
optimal lengths, and rmbcore's cost against warthog's.

    python bench/warthog.py --warthog /work/warthog/build
    python bench/warthog.py --warthog DIR --limit 200 --runs 1   # quicker
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("RMBCORE_SHARED_DATASETS", ROOT.parent / "shared" / "datasets"))

OURS = ("astar", "jps", "jps_plus")
THEIRS = ("astar", "jps", "jps2", "jps+", "jps2+")
#: (rmbcore, warthog) pairs whose time ratio is reported.
RATIOS = [("astar", "astar"), ("jps", "jps"), ("jps", "jps2"), ("jps", "jps+"), ("jps", "jps2+"),
          ("jps_plus", "jps+"), ("jps_plus", "jps2+")]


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


def sample_scen(scen: Path, limit: int) -> list[str]:
    """The header and ``limit`` scenario lines spread evenly over the file (bench_rmb's --limit rule)."""
    lines = scen.read_text().splitlines()
    header, body = lines[:1], [line for line in lines[1:] if line.strip()]
    if limit < len(body):
        stride = len(body) / limit
        body = [body[int(i * stride)] for i in range(limit)]
    return header + body


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"warthog.py: {' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return done


def run_ours(bench_rmb: Path, alg: str, folder: Path, tables: dict) -> list:
    """[(ns, expanded, cost)] by query; the table line, if any, goes to ``tables[alg]``."""
    done = run([str(bench_rmb), "--maps", str(folder), "--algorithms", alg, "--heuristic", "octile", "--check"])
    rows = csv.DictReader(io.StringIO(done.stdout))
    for line in done.stderr.splitlines():
        parts = line.split()
        if parts[:2] == ["bench_rmb:", "table"]:
            tables[parts[3]] = (float(parts[5]), float(parts[7]))
    return [(int(r["time_ns"]), int(r["expanded"]), float(r["cost"])) for r in rows]


def run_theirs(program: Path, alg: str, scen: Path, map_file: Path) -> list:
    done = run([str(program), "--alg", alg, "--scen", str(scen), "--map", str(map_file), "--checkopt"])
    rows = csv.DictReader(io.StringIO(done.stdout), delimiter="\t")
    return [(int(r["nanos"]), int(r["expanded"]), float(r["pcost"])) for r in rows]


def geomean(values: list[float]) -> float:
    return math.exp(statistics.fmean(math.log(v) for v in values))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--warthog", required=True, type=Path, help="warthog's build folder")
    parser.add_argument("--maps", type=Path, default=SHARED / "movingai")
    parser.add_argument("--limit", type=int, default=1000, help="scenarios per map (default 1000)")
    parser.add_argument("--runs", type=int, default=2, help="runs per program and map, order alternating")
    parser.add_argument("--bench-rmb", help="the bench_rmb program (default: next to this python)")
    parser.add_argument("--out", type=Path, help="also write the report there (markdown)")
    args = parser.parse_args()
    if args.limit < 1 or args.runs < 1:
        parser.error("--limit and --runs must be >= 1")
    jps_program = find_program(args.warthog, "warthog-jps")
    core_program = find_program(args.warthog, "warthog")
    bench_rmb = find_bench_rmb(args.bench_rmb)
    maps = sorted(p for p in args.maps.glob("*.map") if Path(f"{p}.scen").exists())
    if not maps:
        sys.exit(f"warthog.py: no *.map with its .scen in {args.maps}")

    medians: dict[str, dict[str, float]] = {}   # map -> planner -> median us
    rates: dict[str, tuple[float, float]] = {}  # map -> astar expansions per second (ours, warthog)
    tables: dict[str, dict] = {}
    counts: dict[str, int] = {}
    disagreements = 0
    with tempfile.TemporaryDirectory() as scratch:
        for map_path in maps:
            folder = Path(scratch) / map_path.stem
            folder.mkdir()
            map_file = folder / map_path.name
            map_file.symlink_to(map_path.resolve())
            scen = folder / f"{map_path.name}.scen"
            scen.write_text("\n".join(sample_scen(Path(f"{map_path}.scen"), args.limit)) + "\n")
            # One process per planner and run, for both: a planner's queries
            # run back to back, none evicting another planner's data.
            jobs = [f"rmbcore {a}" for a in OURS] + [f"warthog {a}" for a in THEIRS]
            results: dict[str, list] = defaultdict(list)  # planner -> per run -> rows
            tables[map_path.name] = {}
            for run_index in range(args.runs):
                for job in jobs if run_index % 2 == 0 else jobs[::-1]:
                    who, alg = job.split()
                    if who == "rmbcore":
                        results[job].append(run_ours(bench_rmb, alg, folder, tables[map_path.name]))
                    else:
                        program = core_program if alg == "astar" else jps_program
                        results[job].append(run_theirs(program, alg, scen, map_file))
            n = len(results["rmbcore astar"][0])
            counts[map_path.name] = n
            per_map = {}
            for planner, runs in results.items():
                assert all(len(r) == n for r in runs), (map_path.name, planner)
                fastest = [min(r[i][0] for r in runs) for i in range(n)]
                per_map[planner] = statistics.median(fastest) / 1e3
            medians[map_path.name] = per_map
            reference = results["warthog astar"][0]
            for planner in (f"rmbcore {a}" for a in OURS):
                for mine, theirs in zip(results[planner][0], reference):
                    disagreements += abs(mine[2] - theirs[2]) > 1e-5 * max(1.0, theirs[2])  # it prints 6 digits
            rate = []
            for planner in ("rmbcore astar", "warthog astar"):
                rows = results[planner]
                expanded = sum(r[1] for r in rows[0])
                seconds = sum(min(run[i][0] for run in rows) for i in range(n)) / 1e9
                rate.append(expanded / seconds)
            rates[map_path.name] = (rate[0], rate[1])
            print(f"{map_path.name}: {n} queries done", file=sys.stderr)

    planners = [f"rmbcore {a}" for a in OURS] + [f"warthog {a}" for a in THEIRS]
    lines = [f"warthog.py: {len(maps)} maps of {args.maps}, up to {args.limit} scenarios each, {args.runs} runs "
             f"in alternating order; bench_rmb {bench_rmb}; warthog {args.warthog}", ""]
    lines.append("Per-map median time per query, microseconds (fastest of the runs per query):")
    lines.append("")
    lines.append("| map | queries | " + " | ".join(planners) + " |")
    lines.append("|---|---:|" + "---:|" * len(planners))
    for name, per_map in medians.items():
        lines.append(f"| {name} | {counts[name]} | " + " | ".join(f"{per_map[p]:.2f}" for p in planners) + " |")
    lines.append("")
    labels = [f"{a} / w.{b}" for a, b in RATIOS] + ["astar exp/s / w.astar exp/s"]
    lines.append("Ratios rmbcore / warthog of the per-map medians (below 1: rmbcore faster; "
                 "last column: expansions per second, above 1: rmbcore faster):")
    lines.append("")
    lines.append("| map | " + " | ".join(labels) + " |")
    lines.append("|---|" + "---:|" * len(labels))
    columns: list[list[float]] = [[] for _ in labels]
    for name, per_map in medians.items():
        values = [per_map[f"rmbcore {a}"] / per_map[f"warthog {b}"] for a, b in RATIOS]
        values.append(rates[name][0] / rates[name][1])
        for column, v in zip(columns, values):
            column.append(v)
        lines.append(f"| {name} | " + " | ".join(f"{v:.2f}" for v in values) + " |")
    lines.append("| **geometric mean** | " + " | ".join(f"**{geomean(c):.2f}**" for c in columns) + " |")
    lines.append("")
    lines.append("rmbcore per-grid tables (built once per map, untimed above):")
    lines.append("")
    lines.append("| map | jps bit grids: build ms | bytes per cell | jps_plus jump table: build ms | bytes per cell |")
    lines.append("|---|---:|---:|---:|---:|")
    for name, t in tables.items():
        lines.append(f"| {name} | {t['jps'][0]:.3f} | {t['jps'][1]:.3f} | {t['jps_plus'][0]:.3f} | "
                     f"{t['jps_plus'][1]:.0f} |")
    lines.append("")
    lines.append(f"Every query optimal for every planner (bench_rmb --check, warthog --checkopt); "
                 f"rmbcore costs differing from warthog astar's by more than 1e-5 relative: {disagreements}.")
    report = "\n".join(lines)
    print(report)
    if args.out:
        args.out.write_text(report + "\n")


if __name__ == "__main__":
    main()
