"""rmbcore against the grid planners a user could install instead, in one process.

Maps: a fixed sample of the paper's prepared maps (261 x 261 and 462 x 462,
every family, the queries of docs/design.md §7) from ../shared/datasets/motion_planning_datasets,
and a sample of scenarios from the MovingAI maps in ../shared/datasets/movingai.

Planners: rmbcore astar, dijkstra, jps and rmb (n = 1..6); tcod (AStar,
Dijkstra, path2d), pyastar2d, scikit-image (route_through_array), pathfinding
(AStarFinder), and scipy.sparse.csgraph.dijkstra, which is also the optimality
oracle. Every peer is run under its own diagonal rule, found by probing it
(see PEER_RULES); its path cost is compared with the oracle's optimum under
that rule. Path cost is always the Euclidean length of the returned path.

Timing: per query, each planner runs ``--repeat`` times back to back (the
queries interleave the planners, so a load spike hits all of them) and the
fastest run counts; the table gives the median and 90th percentile over the
queries, and each median divided by rmbcore astar's median in the same run.
The time is the wall time of the Python call, with the map already in the
peer's own format (conversion is not timed; a reusable peer object such as
tcod's AStar is built once per map, untimed).

    python bench/peers.py                       # everything, ~10 minutes on 2 cores
    python bench/peers.py --quick               # a smaller sample
    python bench/peers.py --out bench/results/peers.md

Needs the optional extra: ``pip install rmbcore[bench]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
import warnings
from collections import defaultdict
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Callable

import numpy as np

import rmbcore
from rmbcore.maps import movingai
from rmbcore.paper import datasets
from rmbcore.paper.runner import machine_description

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("RMBCORE_SHARED_DATASETS", ROOT.parent / "shared" / "datasets"))
SQRT2 = math.sqrt(2.0)

#: MovingAI map -> map type (the PROVENANCE table of the dataset folder).
MOVINGAI_TYPES = {
    "arena": "game", "brc202d": "game", "lak303d": "game", "den312d": "game", "AR0011SR": "game",
    "32room_000": "room", "Berlin_0_256": "street",
    "maze512-1-0": "maze", "maze512-32-9": "maze", "random512-10-0": "random",
}

#: How each peer moves, as probed on small grids (bench/README.md):
#: "allow" = a diagonal step checks only its destination (it may cut a corner),
#: "no_corner_cut" = both orthogonal neighbours must be free (rmbcore's default).
PEER_RULES = {
    "tcod.AStar": "allow",
    "tcod.Dijkstra": "allow",
    "tcod.path2d": "allow",
    "pyastar2d": "allow",
    "skimage.route": "allow",
    "pathfinding.AStar": "no_corner_cut",
    "scipy.dijkstra": "no_corner_cut",
}


def grid_moves(blocked: np.ndarray, diagonal: str):
    """The legal single moves of a grid, a direction at a time: ``(diagonal_move, from, to)``, flat cell indices."""
    h, w = blocked.shape
    free = ~blocked
    index = np.arange(h * w).reshape(h, w)
    for dr, dc in ((1, 0), (0, 1), (-1, 0), (0, -1), (-1, -1), (-1, 1), (1, -1), (1, 1)):
        r0, r1, c0, c1 = max(0, -dr), h - max(0, dr), max(0, -dc), w - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc and diagonal == "no_corner_cut":
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        yield bool(dr and dc), index[r0:r1, c0:c1][ok], index[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok]


def move_graph(blocked: np.ndarray, diagonal: str, weight):
    """The moves of :func:`grid_moves` as a scipy CSR matrix; ``weight(diagonal_move, from, to)`` gives their costs."""
    from scipy.sparse import csr_matrix

    rows, cols, weights = [], [], []
    for diagonal_move, src, dst in grid_moves(blocked, diagonal):
        rows.append(src)
        cols.append(dst)
        weights.append(weight(diagonal_move, src, dst))
    n = blocked.size
    return csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def grid_graph(blocked: np.ndarray, diagonal: str):
    """The move graph of a grid (step costs 1 and sqrt 2) as a scipy CSR matrix."""
    def step(diagonal_move: bool, src: np.ndarray, _dst: np.ndarray) -> np.ndarray:
        return np.full(src.size, SQRT2 if diagonal_move else 1.0)

    return move_graph(blocked, diagonal, step)


@dataclass
class Query:
    suite: str          # "paper 261x261", "paper 462x462", "movingai game", ...
    map_id: str
    grid: np.ndarray    # bool, True = obstacle
    start: tuple[int, int]
    goal: tuple[int, int]


@dataclass
class Outcome:
    seconds: float
    cost: float            # inf when no path
    expanded: int | None
    optimum: float         # the oracle's, under the planner's rule


@dataclass
class Planner:
    name: str
    rule: str
    optimal: bool                          # optimal for Euclidean step costs under its rule
    prepare: Callable[[np.ndarray], Any]   # grid -> context, untimed, once per map
    run: Callable[[Any, tuple, tuple], tuple[np.ndarray | None, int | None]]
    repeat: int = 0                        # 0: the --repeat default
    max_queries_per_map: int | None = None
    note: str = ""
    results: dict[str, list[Outcome]] = field(default_factory=lambda: defaultdict(list))


def rmbcore_planner(label: str, **options: Any) -> Planner:
    def run(ctx, s, g):
        r = rmbcore.plan(ctx, s, g, **options)
        return (r.path if r.found else None), r.expanded

    return Planner(label, "no_corner_cut", options["algorithm"] in ("astar", "dijkstra", "jps"),
                   lambda grid: grid, run)


def peer_planners(skip: set[str]) -> list[Planner]:
    planners: list[Planner] = []
    try:
        import tcod.path
    except ImportError:
        print("tcod not installed: skipped", file=sys.stderr)
    else:
        def tcod_astar(ctx, s, g):
            p = ctx.get_path(s[0], s[1], g[0], g[1])  # the start is left out
            return (np.array([s] + p) if p or s == g else None), None

        def tcod_dijkstra(ctx, s, g):
            ctx.set_goal(s[0], s[1])  # floods the whole map from the start
            p = ctx.get_path(g[0], g[1])
            return (np.array([s] + p) if p or s == g else None), None

        def tcod_path2d(ctx, s, g):
            p = tcod.path.path2d(ctx, start_points=[s], end_points=[g], cardinal=985, diagonal=1393)
            return (p if len(p) else None), None

        planners += [
            Planner("tcod.AStar", PEER_RULES["tcod.AStar"], True,
                    lambda grid: tcod.path.AStar((~grid).astype(np.int8), diagonal=SQRT2), tcod_astar),
            Planner("tcod.Dijkstra", PEER_RULES["tcod.Dijkstra"], True,
                    lambda grid: tcod.path.Dijkstra((~grid).astype(np.int8), diagonal=SQRT2), tcod_dijkstra),
            Planner("tcod.path2d", PEER_RULES["tcod.path2d"], True,
                    lambda grid: (~grid).astype(np.int32), tcod_path2d,
                    note="integer step costs 985 / 1393 (ratio 1.4142132)"),
        ]
    try:
        import pyastar2d
    except ImportError:
        print("pyastar2d not installed: skipped", file=sys.stderr)
    else:
        def run_pyastar(ctx, s, g):
            return pyastar2d.astar_path(ctx, s, g, allow_diagonal=True), None

        planners.append(Planner(
            "pyastar2d", PEER_RULES["pyastar2d"], False,
            lambda grid: np.where(grid, np.inf, 1.0).astype(np.float32), run_pyastar,
            note="a diagonal step costs the same as a cardinal one, so it is not shortest in length"))
    try:
        from skimage.graph import route_through_array
    except ImportError:
        print("scikit-image not installed: skipped", file=sys.stderr)
    else:
        def run_skimage(ctx, s, g):
            path, _ = route_through_array(ctx, s, g, fully_connected=True, geometric=True)
            return np.array(path), None

        planners.append(Planner("skimage.route", PEER_RULES["skimage.route"], True,
                                lambda grid: np.where(grid, np.inf, 1.0), run_skimage))
    try:
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid
        from pathfinding.finder.a_star import AStarFinder
    except ImportError:
        print("pathfinding not installed: skipped", file=sys.stderr)
    else:
        finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)

        def run_pathfinding(ctx, s, g):
            ctx.cleanup()  # the grid object is reused: clearing it is part of a query
            path, runs = finder.find_path(ctx.node(s[1], s[0]), ctx.node(g[1], g[0]), ctx)
            return (np.array([(n.y, n.x) for n in path]) if path else None), runs

        planners.append(Planner(
            "pathfinding.AStar", PEER_RULES["pathfinding.AStar"], True,
            lambda grid: Grid(matrix=(~grid).astype(int).tolist()), run_pathfinding, repeat=1,
            max_queries_per_map=3, note="pure Python; expansions = its loop iterations; 3 queries per map"))
    from scipy.sparse.csgraph import dijkstra

    def run_scipy(ctx, s, g):
        graph, w = ctx
        dist, pred = dijkstra(graph, indices=s[0] * w + s[1], return_predecessors=True)
        j = g[0] * w + g[1]
        if math.isinf(dist[j]):
            return None, None
        chain = [j]
        while chain[-1] != s[0] * w + s[1]:
            chain.append(pred[chain[-1]])
        return np.array([divmod(int(i), w) for i in reversed(chain)]), None

    planners.append(Planner("scipy.dijkstra", PEER_RULES["scipy.dijkstra"], True,
                            lambda grid: (grid_graph(grid, "no_corner_cut"), grid.shape[1]), run_scipy,
                            note="the oracle; graph built once per map, untimed"))
    return [p for p in planners if p.name not in skip]


def path_length(path: np.ndarray) -> float:
    d = np.diff(np.asarray(path, dtype=float), axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum()) if len(path) > 1 else 0.0


def paper_queries(source: Path, per_family: int) -> list[Query]:
    queries = []
    # Map k uses direction k mod 4: strides 101 and 25 are 1 mod 4, so
    # consecutive picks cycle through the four directions.
    for size, stride in (("261x261", 101), ("462x462", 25)):
        for family in datasets.FAMILIES:
            for m in datasets.prepared_maps(source, family, size, indices=[k * stride for k in range(per_family)]):
                queries.append(Query(f"paper {size}", m.map_id, np.asarray(m.grid, bool), tuple(m.start),
                                     tuple(m.goal)))
    return queries


def movingai_queries(folder: Path, per_map: int) -> list[Query]:
    queries = []
    for map_path in sorted(folder.glob("*.map")):
        if not Path(f"{map_path}.scen").exists():
            continue
        grid, scenarios = movingai.read_map_and_scen(map_path)
        ordered = sorted(scenarios, key=lambda s: (s.bucket, s.line))
        # Evenly over the buckets, from the middle of each stride.
        step = max(1, len(ordered) // per_map)
        kind = MOVINGAI_TYPES.get(map_path.stem, "other")
        for s in ordered[step // 2 :: step][:per_map]:
            queries.append(Query(f"movingai {kind}", map_path.stem, np.asarray(grid, bool), s.start, s.goal))
    return queries


def run_all(queries: list[Query], planners: list[Planner], repeat: int, progress: bool) -> None:
    by_map: dict[str, list[Query]] = defaultdict(list)
    for q in queries:
        by_map[q.map_id].append(q)
    for n_map, (map_id, qs) in enumerate(by_map.items()):
        grid = qs[0].grid
        contexts = {p.name: p.prepare(grid) for p in planners}
        graphs = {rule: grid_graph(grid, rule) for rule in ("no_corner_cut", "allow")}
        from scipy.sparse.csgraph import dijkstra

        for k, q in enumerate(qs):
            w = grid.shape[1]
            optimum = {rule: float(dijkstra(g, indices=q.start[0] * w + q.start[1])[q.goal[0] * w + q.goal[1]])
                       for rule, g in graphs.items()}
            for p in planners:
                if p.max_queries_per_map is not None and k >= p.max_queries_per_map:
                    continue
                best = math.inf
                for _ in range(p.repeat or repeat):
                    t0 = time.perf_counter()
                    path, expanded = p.run(contexts[p.name], q.start, q.goal)
                    best = min(best, time.perf_counter() - t0)
                cost = math.inf if path is None else path_length(path)
                if path is not None:
                    assert tuple(path[0]) == q.start and tuple(path[-1]) == q.goal, (p.name, map_id)
                p.results[q.suite].append(Outcome(best, cost, expanded, optimum[p.rule]))
        if progress:
            print(f"  [{n_map + 1}/{len(by_map)}] {map_id}: {len(qs)} queries", file=sys.stderr, flush=True)


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else math.nan


def summary(planners: list[Planner], suite: str) -> list[dict[str, Any]]:
    rows = []
    reference = next(p for p in planners if p.name == "rmbcore astar").results[suite]
    ref_median = statistics.median(o.seconds for o in reference)
    ref_expanded = statistics.mean(o.expanded for o in reference)
    for p in planners:
        outs = p.results.get(suite, [])
        if not outs:
            continue
        times = [o.seconds for o in outs]
        solved = [o for o in outs if math.isfinite(o.optimum)]
        ratios = [o.cost / o.optimum for o in solved if o.optimum > 0]
        missed = sum(1 for o in solved if math.isinf(o.cost))
        expanded = [o.expanded for o in outs if o.expanded is not None]
        rows.append({
            "planner": p.name, "rule": p.rule, "optimal": p.optimal, "queries": len(outs),
            "median_ms": 1e3 * statistics.median(times), "p90_ms": 1e3 * pct(times, 90),
            "mean_ms": 1e3 * statistics.mean(times),
            "vs_astar": statistics.median(times) / ref_median,
            "cost_mean": statistics.mean(r for r in ratios if math.isfinite(r)) if ratios else math.nan,
            "cost_max": max(ratios) if ratios else math.nan, "missed": missed,
            "expanded": statistics.mean(expanded) if expanded else None,
            "exp_vs_astar": statistics.mean(expanded) / ref_expanded if expanded and p.name.startswith(
                "rmbcore") else None,
        })
    return rows


def markdown(planners: list[Planner], suites: list[str]) -> str:
    lines = []
    for suite in suites:
        rows = summary(planners, suite)
        lines += [f"#### {suite}", "",
                  "| planner | diagonal rule | optimal | queries | median ms | p90 ms | mean ms "
                  "| median / rmbcore astar | cost / optimum (mean, max) | expanded (mean) | expanded / astar |",
                  "|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|"]
        for r in rows:
            exp = "—" if r["expanded"] is None else f"{r['expanded']:.0f}"
            exp_ratio = "—" if r["exp_vs_astar"] is None else f"{r['exp_vs_astar']:.3f}"
            missed = f", {r['missed']} missed" if r["missed"] else ""
            lines.append(
                f"| {r['planner']} | {r['rule']} | {'yes' if r['optimal'] else 'no'} | {r['queries']} | "
                f"{r['median_ms']:.3f} | {r['p90_ms']:.3f} | {r['mean_ms']:.3f} | {r['vs_astar']:.3f} | "
                f"{r['cost_mean']:.4f}, {r['cost_max']:.4f}{missed} | {exp} | {exp_ratio} |")
        lines.append("")
    return "\n".join(lines)


def targets(planners: list[Planner], suites: list[str]) -> str:
    by_name = {p.name: p for p in planners}

    def med(name: str, suite: str) -> float:
        return statistics.median(o.seconds for o in by_name[name].results[suite])

    def mean(name: str, suite: str) -> float:
        return statistics.mean(o.seconds for o in by_name[name].results[suite])

    lines = ["| target | suite | measured | met |", "|---|---|---|---|"]
    peers = [p for p in planners if p.optimal and not p.name.startswith("rmbcore") and p.name != "scipy.dijkstra"]
    for suite in [s for s in suites if s.startswith("paper")]:
        times = {p.name: med(p.name, suite) for p in peers if p.results.get(suite)}
        if times:
            fastest = min(times, key=times.get)
            a = med("rmbcore astar", suite) / times[fastest]
            j = med("rmbcore jps", suite) / times[fastest]
            means = {p.name: mean(p.name, suite) for p in peers if p.results.get(suite)}
            fastest_mean = min(means, key=means.get)
            am = mean("rmbcore astar", suite) / means[fastest_mean]
            jm = mean("rmbcore jps", suite) / means[fastest_mean]
            lines.append(f"| astar median <= 0.5 x fastest optimal peer | {suite} | {a:.3f} x {fastest} "
                         f"({1e3 * times[fastest]:.3f} ms); by mean time {am:.3f} x {fastest_mean} | "
                         f"{'yes' if a <= 0.5 else 'no'} |")
            lines.append(f"| jps median <= 0.1 x fastest optimal peer | {suite} | {j:.3f} x {fastest}; "
                         f"by mean time {jm:.3f} x {fastest_mean} | {'yes' if j <= 0.1 else 'no'} |")
        astar, rmb3 = by_name["rmbcore astar"].results[suite], by_name["rmbcore rmb n=3"].results[suite]
        saved = 1 - sum(o.expanded for o in rmb3) / sum(o.expanded for o in astar)
        worst = max(b.cost / a.cost for a, b in zip(astar, rmb3) if a.cost > 0)
        mean_cost = statistics.mean(b.cost / a.cost for a, b in zip(astar, rmb3) if a.cost > 0)
        lines.append(f"| rmb n=3: >= 90 % fewer expansions than astar, cost within 1 % | {suite} | "
                     f"{100 * saved:.1f} % fewer; cost / astar mean {mean_cost:.4f}, max {worst:.4f} | "
                     f"{'yes' if saved >= 0.9 and worst <= 1.01 else 'no'} |")
    for suite in [s for s in suites if s.startswith("movingai")]:
        astar, jps = by_name["rmbcore astar"].results[suite], by_name["rmbcore jps"].results[suite]
        speedups = [a.seconds / j.seconds for a, j in zip(astar, jps)]
        ratio = med("rmbcore astar", suite) / med("rmbcore jps", suite)
        goal = suite.split()[-1] in ("game", "room", "street")
        lines.append(f"| jps >= 10 x faster than astar{'' if goal else ' (not a target)'} | {suite} | "
                     f"medians {ratio:.1f} x; per-query speed-up median {statistics.median(speedups):.1f} x | "
                     f"{('yes' if ratio >= 10 else 'no') if goal else '—'} |")
    return "\n".join(lines)


def versions() -> str:
    names = ["rmbcore", "numpy", "scipy", "tcod", "pyastar2d", "scikit-image", "pathfinding"]
    found = []
    for n in names:
        try:
            found.append(f"{n} {metadata.version(n)}")
        except metadata.PackageNotFoundError:
            pass
    return f"{machine_description()}; Python {platform.python_version()}; " + ", ".join(found)


def sample_parser(description: str, per_family: int, per_map: int, quick: tuple[int, int, int]):
    """The arguments every peer bench takes: where the maps are, how many, how often, where to write."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--paper-dir", type=Path, default=SHARED / "motion_planning_datasets")
    parser.add_argument("--movingai-dir", type=Path, default=SHARED / "movingai")
    parser.add_argument("--per-family", type=int, default=per_family,
                        help=f"paper maps per family and size (default {per_family})")
    parser.add_argument("--per-map", type=int, default=per_map, help=f"MovingAI scenarios per map (default {per_map})")
    parser.add_argument("--repeat", type=int, default=3, help="runs per query; the fastest counts (default 3)")
    parser.add_argument("--quick", action="store_true",
                        help=f"{quick[0]} maps per family, {quick[1]} scenarios per map, {quick[2]} run")
    parser.add_argument("--out", type=Path, help="also write the Markdown report here")
    parser.set_defaults(quick_sample=quick)
    return parser


def sample_queries(args: argparse.Namespace) -> list[Query]:
    """The queries of a parsed :func:`sample_parser`; empty (with a line on stderr) when no map is found."""
    if args.quick:
        args.per_family, args.per_map, args.repeat = args.quick_sample
    warnings.simplefilter("ignore")
    queries: list[Query] = []
    if (args.paper_dir / "forest").is_dir():
        queries += paper_queries(args.paper_dir, args.per_family)
    else:
        print(f"paper dataset not found in {args.paper_dir}: skipped", file=sys.stderr)
    if any(args.movingai_dir.glob("*.map")):
        queries += movingai_queries(args.movingai_dir, args.per_map)
    else:
        print(f"MovingAI maps not found in {args.movingai_dir}: skipped", file=sys.stderr)
    if not queries:
        print("no maps: nothing to measure", file=sys.stderr)
    return queries


def main(argv: list[str] | None = None) -> int:
    parser = sample_parser(__doc__.split("\n\n")[0], per_family=8, per_map=12, quick=(2, 4, 1))
    parser.add_argument("--skip", nargs="*", default=[], help="peer names to leave out")
    args = parser.parse_args(argv)
    queries = sample_queries(args)
    if not queries:
        return 2

    planners = [rmbcore_planner("rmbcore astar", algorithm="astar"),
                rmbcore_planner("rmbcore dijkstra", algorithm="dijkstra"),
                rmbcore_planner("rmbcore jps", algorithm="jps")]
    planners += [rmbcore_planner(f"rmbcore rmb n={n}", algorithm="rmb", n=n) for n in range(1, 7)]
    planners += peer_planners(set(args.skip))
    suites = list(dict.fromkeys(q.suite for q in queries))
    print(f"{len(queries)} queries, {len(planners)} planners", file=sys.stderr)
    t0 = time.perf_counter()
    run_all(queries, planners, args.repeat, progress=True)
    elapsed = time.perf_counter() - t0

    notes = [f"- {p.name}: {p.note}" for p in planners if p.note]
    report = "\n".join([
        f"### Peers ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})", "",
        f"`python bench/peers.py {' '.join(argv if argv is not None else sys.argv[1:])}`".replace(" `", "`"),
        f"— {len(queries)} queries, {elapsed:.0f} s; {versions()}.", "",
        "Time: wall time of the Python call, fastest of the runs per query. Cost / optimum: the path's "
        "Euclidean length over the scipy optimum under the planner's own diagonal rule.", "",
        *notes, "",
        "#### Targets", "", targets(planners, suites), "",
        markdown(planners, suites),
    ])
    print(report)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(report + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
