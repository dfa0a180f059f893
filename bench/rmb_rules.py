"""RMB A*'s two successor rules side by side: ``successors="paper"`` against ``"openings"``.

Usage::

    python bench/rmb_rules.py [--movingai DIR] [--dataset DIR] [--per-map 100]
                              [--paper-maps 20] [--seed 0] [--octile] [--strict-n 1..6] [--only LABELS] [--csv FILE]

One process, one thread, every configuration on the same query one after the
other (the order reversed on every other query, so drift in the machine's load
falls on both rules alike). Configurations: astar, jps, RMB n = 1..6 under the
paper's rule and under the openings rule (alpha 0.007, Euclidean heuristic,
no_corner_cut, complete); with ``--octile`` also astar and RMB n = 3 with the
octile heuristic; strict RMB (``complete=False``) for the n of ``--strict-n``.

Maps: every ``*.map`` of ``--movingai`` with ``--per-map`` scenarios spread over
its ``.scen`` (a seeded offset into evenly spaced scenarios), classified by name
(32room_* room, maze* maze, random* random, Berlin* street, the rest game); and
``--paper-maps`` prepared maps per size (261x261, 462x462) of the paper's
dataset (``rmbcore.paper.datasets.prepared_map``: the map and its one query), spread
over the five families and their indices.

Printed per family and configuration: the median of per-query ratios
expanded / astar expanded and time / astar time (time measured in C++), the
mean path cost over the optimum (the MovingAI length; astar's cost on the
paper's maps), the fallback rate (queries with ``fallbacks > 0``) and the
strict not_found rate; then the targets of issue 10 for RMB n = 3 under the
openings rule, each with its measured value and met / missed.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

import rmbcore
from rmbcore.maps import movingai
from rmbcore.paper import datasets

ROOT = Path(__file__).resolve().parents[1]
RULES = ("paper", "openings")
ALPHA = 0.007


def family_of(name: str) -> str:
    if name.startswith("32room_"):
        return "room"
    if name.startswith("maze"):
        return "maze"
    if name.startswith("random"):
        return "random"
    if name.startswith("Berlin"):
        return "street"
    return "game"


def parse_range(text: str) -> list[int]:
    if not text:
        return []
    if ".." in text:
        lo, hi = text.split("..")
        return list(range(int(lo), int(hi) + 1))
    return [int(v) for v in text.split(",")]


def configurations(octile: bool, strict_n: list[int]) -> list[tuple[str, dict]]:
    configs: list[tuple[str, dict]] = [("astar", {"algorithm": "astar"}), ("jps", {"algorithm": "jps"})]
    for rule in RULES:
        for n in range(1, 7):
            configs.append((f"{rule}_n{n}", {"algorithm": "rmb", "n": n, "alpha": ALPHA, "successors": rule}))
    for rule in RULES:
        for n in strict_n:
            configs.append((f"{rule}_n{n}_strict", {"algorithm": "rmb", "n": n, "alpha": ALPHA,
                                                    "successors": rule, "complete": False}))
    if octile:
        configs.append(("astar_oct", {"algorithm": "astar", "heuristic": "octile"}))
        for rule in RULES:
            configs.append((f"{rule}_n3_oct", {"algorithm": "rmb", "n": 3, "alpha": ALPHA, "successors": rule,
                                               "heuristic": "octile"}))
    return configs


def spread_scenarios(scenarios, count: int, rng: np.random.Generator):
    """``count`` scenarios evenly spaced over the file (sorted by bucket), from a seeded offset."""
    ordered = sorted(scenarios, key=lambda s: (s.bucket, s.line))
    if len(ordered) <= count:
        return ordered
    step = len(ordered) / count
    offset = rng.random() * step
    return [ordered[int(offset + i * step)] for i in range(count)]


def queries(args, rng):
    """Yield (group, family, map name, grid, [(start, goal, optimal or None)])."""
    for path in sorted(Path(args.movingai).glob("*.map")):
        grid, scenarios = movingai.read_map_and_scen(path)
        chosen = spread_scenarios(scenarios, args.per_map, rng)
        yield "movingai", family_of(path.name), path.name, grid, [(s.start, s.goal, s.optimal_length) for s in chosen]
    for size in ("261x261", "462x462"):
        per_family = max(1, args.paper_maps // len(datasets.FAMILIES))
        for family in datasets.FAMILIES:
            count = datasets.map_count(args.dataset, family, size)
            for index in np.linspace(0, count - 1, per_family).round().astype(int):
                m = datasets.prepared_map(args.dataset, family, size, int(index))
                yield f"paper {size}", family, m.map_id, m.grid, [(m.start, m.goal, None)]


def run(args) -> dict:
    configs = configurations(args.octile, parse_range(args.strict_n))
    if args.only:
        wanted = {"astar", *args.only.split(",")}
        configs = [c for c in configs if c[0] in wanted]
    rng = np.random.default_rng(args.seed)
    rows = []  # one dict per query: config -> PlanResult, plus group/family/map/optimal
    started = time.perf_counter()
    turn = 0
    for group, family, name, grid, qs in queries(args, rng):
        planner = rmbcore.Planner(grid)
        t0 = time.perf_counter()
        for start, goal, optimal in qs:
            order = configs if turn % 2 == 0 else configs[::-1]
            turn += 1
            results = {label: planner.plan(start, goal, **options) for label, options in order}
            if optimal is None:
                optimal = results["astar"].cost if results["astar"].found else None
            rows.append({"group": group, "family": family, "map": name, "optimal": optimal, "results": results})
        print(f"  {group:16s} {name:28s} {len(qs):4d} queries  {time.perf_counter() - t0:6.1f} s",
              file=sys.stderr, flush=True)
    return {"configs": [c for c, _ in configs], "rows": rows, "wall_s": time.perf_counter() - started}


def stats(rows, label: str) -> dict:
    exp_ratio, time_ratio, cost_ratio = [], [], []
    fallbacks = not_found = 0
    for row in rows:
        a, r = row["results"]["astar"], row["results"].get(label)
        if r is None:
            return {}
        exp_ratio.append(r.expanded / max(a.expanded, 1))
        time_ratio.append(r.time_s / a.time_s if a.time_s > 0 else math.nan)
        if r.found and row["optimal"]:
            cost_ratio.append(r.cost / row["optimal"])
        fallbacks += r.fallbacks > 0
        not_found += r.status == "not_found"
    finite_times = [t for t in time_ratio if math.isfinite(t)]
    return {
        "queries": len(rows),
        "expanded": statistics.median(exp_ratio),
        "time": statistics.median(finite_times) if finite_times else math.nan,
        "cost": statistics.fmean(cost_ratio) if cost_ratio else math.nan,
        "found": len(cost_ratio),
        "fallback_rate": fallbacks / len(rows),
        "not_found_rate": not_found / len(rows),
    }


def print_family_tables(data) -> dict:
    groups: dict[tuple[str, str], list] = defaultdict(list)
    for row in data["rows"]:
        if row["group"] == "movingai":
            groups[(row["group"], row["family"])].append(row)
            groups[(row["group"], "all families")].append(row)
        else:  # one query per map: medians per size, the five families together
            groups[(row["group"], "all families")].append(row)
    summary = {}
    for (group, family), rows in sorted(groups.items()):
        maps = sorted({r["map"] for r in rows})
        print(f"\n### {group} / {family}: {len(rows)} queries on {len(maps)} map(s)\n")
        print("| config | expanded / astar (median) | time / astar (median) | mean cost / optimum | "
              "fallback rate | strict not_found rate |")
        print("|---|--:|--:|--:|--:|--:|")
        for label in data["configs"]:
            s = stats(rows, label)
            summary[(group, family, label)] = s
            strict = label.endswith("_strict")
            fallback = "" if strict else f"{100 * s['fallback_rate']:.1f} %"
            not_found = f"{100 * s['not_found_rate']:.1f} %" if strict else ""
            print(f"| {label} | {s['expanded']:.3f} | {s['time']:.3f} | {s['cost']:.4f} | {fallback} | {not_found} |")
    return summary


def print_per_map(data, label: str) -> None:
    by_map: dict[str, list] = defaultdict(list)
    for row in data["rows"]:
        if row["group"] == "movingai":
            by_map[row["map"]].append(row)
    paper_label = label.replace("openings", "paper")
    print("\n### MovingAI per map, RMB n = 3: paper rule | openings rule\n")
    print("| map | expanded / astar | time / astar | mean cost / optimum | fallback rate |")
    print("|---|--:|--:|--:|--:|")
    for name, rows in sorted(by_map.items()):
        p, o = stats(rows, paper_label), stats(rows, label)
        print(f"| {name} | {p['expanded']:.3f} \\| {o['expanded']:.3f} | {p['time']:.3f} \\| {o['time']:.3f} | "
              f"{p['cost']:.4f} \\| {o['cost']:.4f} | {100 * p['fallback_rate']:.1f} \\| "
              f"{100 * o['fallback_rate']:.1f} % |")


def print_targets(data) -> None:
    rows = data["rows"]
    mai = [r for r in rows if r["group"] == "movingai"]

    def sel(pred):
        return [r for r in mai if pred(r)]

    targets = []

    def target(text, value, limit, fmt="{:.3f}"):
        ok = value <= limit
        targets.append((text, fmt.format(value), ok))

    room = sel(lambda r: r["family"] == "room")
    maze1 = sel(lambda r: r["map"].startswith("maze512-1-"))
    o3 = "openings_n3"
    target("room: median expanded <= 0.35 x astar", stats(room, o3)["expanded"], 0.35)
    target("room: median time <= 0.5 x astar", stats(room, o3)["time"], 0.5)
    target("maze, 1-wide corridors (maze512-1-0): median expanded <= 1.0 x astar", stats(maze1, o3)["expanded"], 1.0)
    target("maze, 1-wide corridors (maze512-1-0): median time <= 1.0 x astar", stats(maze1, o3)["time"], 1.0)
    for family in ("maze", "game", "street", "random"):
        fam = sel(lambda r, f=family: r["family"] == f)
        if fam:
            target(f"{family}: median time <= 0.5 x astar", stats(fam, o3)["time"], 0.5)
    for family in ("room", "game", "street"):
        fam = sel(lambda r, f=family: r["family"] == f)
        if fam:
            target(f"{family}: mean path cost within 3 % of the optimum", stats(fam, o3)["cost"], 1.03, "{:.4f}")
    fb = sum(r["results"][o3].fallbacks > 0 for r in mai) / max(len(mai), 1)
    target(f"global fallback on <= 1 % of the MovingAI queries ({len(mai)})", 100 * fb, 1.0, "{:.2f} %")
    for size in ("261x261", "462x462"):
        paper_rows = [r for r in rows if r["group"] == f"paper {size}"]
        if not paper_rows:
            continue
        o = sum(r["results"][o3].expanded for r in paper_rows)
        p = sum(r["results"]["paper_n3"].expanded for r in paper_rows)
        target(f"paper {size} ({len(paper_rows)} maps): total expanded, openings / paper rule <= 1.10",
               o / max(p, 1), 1.10)
    same = 0
    paper_rows = [r for r in rows if r["group"].startswith("paper ")]
    for r in paper_rows:
        a, b = r["results"][o3], r["results"]["paper_n3"]
        same += (a.status, a.expanded, a.generated, a.checked, a.cost) == (b.status, b.expanded, b.generated,
                                                                          b.checked, b.cost)
    print("\n### Targets for RMB n = 3 with the openings rule\n")
    print("| target | measured | |")
    print("|---|--:|---|")
    for text, value, ok in targets:
        print(f"| {text} | {value} | {'met' if ok else '**missed**'} |")
    if paper_rows:
        print(f"\nOn the paper's maps, openings n = 3 gives the paper rule's result exactly (status, expanded, "
              f"generated, checked, cost) on {same} of {len(paper_rows)} queries.")


def write_csv(data, path: str) -> None:
    """One line per (query, configuration), for other summaries."""
    import csv

    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["group", "family", "map", "query", "config", "status", "cost", "optimal", "expanded",
                      "generated", "checked", "fallbacks", "time_s"])
        for q, row in enumerate(data["rows"]):
            for label, r in row["results"].items():
                out.writerow([row["group"], row["family"], row["map"], q, label, r.status,
                              r.cost if r.found else "", row["optimal"] or "", r.expanded, r.generated, r.checked,
                              r.fallbacks, f"{r.time_s:.9f}"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--movingai", default=str(ROOT / "../shared/datasets/movingai"))
    parser.add_argument("--dataset", default=str(ROOT / "../shared/datasets/motion_planning_datasets"))
    parser.add_argument("--per-map", type=int, default=100, help="MovingAI scenarios per map")
    parser.add_argument("--paper-maps", type=int, default=20, help="prepared maps per size (261x261, 462x462)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--octile", action="store_true", help="also astar and RMB n = 3 with the octile heuristic")
    parser.add_argument("--strict-n", default="1..6", help="n of the strict (complete=False) runs, e.g. 3 or 1..6")
    parser.add_argument("--only", default="", help="run only these configurations (astar is always run), "
                        "e.g. paper_n3,openings_n3; the targets table needs paper_n3 and openings_n3")
    parser.add_argument("--csv", help="also write every result to this CSV file")
    args = parser.parse_args()
    for folder in (args.movingai, args.dataset):
        if not Path(folder).is_dir():
            parser.error(f"no such folder: {folder}")
    data = run(args)
    print(f"{len(data['rows'])} queries x {len(data['configs'])} configurations in {data['wall_s']:.0f} s "
          f"(seed {args.seed}, {args.per_map} scenarios per MovingAI map, {args.paper_maps} paper maps per size)")
    if args.csv:
        write_csv(data, args.csv)
    print_family_tables(data)
    print_per_map(data, "openings_n3")
    print_targets(data)


if __name__ == "__main__":
    main()
