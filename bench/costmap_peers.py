"""Planning over costmaps: rmbcore's weighted search against the weighted-grid peers, in one process.

Maps: a sample of the paper's prepared maps (261 x 261 and 462 x 462, every
family, the queries of docs/design.md §7) and of the MovingAI maps and scenarios
(../shared/datasets), the same loaders as bench/peers.py. Each map is turned
into a nav2 costmap with the same inflation (``rmbcore.costmap``: inscribed
radius 0, inflation radius 6 cells, cost_scaling_factor 0.4 per cell) and then
into cell costs ``1 + 2 * code / 252`` (``rmbcore.traversal_costs``, nav2 Smac's
default cost_travel_multiplier 2), so a cell next to a wall costs 2.34 and one
6 cells away 1.18. With inscribed radius 0 the free cells, and so which
queries have a path, are those of the occupancy map.

Planners, each over the same cost array in its own cost model:

* rmbcore astar, dijkstra and rmb n = 1..6 (``Planner(grid, costs=...)``):
  a move costs its length x the cost of the cell entered; no corner cutting.
* ``tcod.path.AStar`` / ``tcod.path.Dijkstra`` (float32 cost array, diagonal
  sqrt 2): length x cost of the cell entered; diagonals may cut corners.
* ``pyastar2d.astar_path`` (float32 weights, inf = obstacle): the weight of
  the cell entered, the same for a diagonal step; corners may be cut.
* ``skimage.graph.MCP_Geometric`` (fully connected): length x the mean of the
  two cells' costs; corners may be cut.

The oracle is scipy.sparse.csgraph.dijkstra on each model's own graph, so a
planner's path cost is divided by the optimum of its own model and rule.
Clearance: the exact distance (cells) from each cell of a path to the nearest
obstacle cell; per query the minimum and the mean over the path's cells, for
rmbcore astar and rmb n=3 over the costs and over occupancy alone.

Timing: per query each planner runs ``--repeat`` times back to back, the
fastest counts; the table gives medians over the queries and each median over
rmbcore astar's (over costs) in the same run. Preparation (cost conversion,
tcod/skimage objects, rmbcore Planner with its cost validation) is once per
map and untimed.

    python bench/costmap_peers.py                  # the sample of bench/README.md
    python bench/costmap_peers.py --quick          # a smaller sample

Needs the optional extra: ``pip install rmbcore[bench]``.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers import Query, move_graph, sample_parser, sample_queries, versions  # noqa: E402

import rmbcore  # noqa: E402
from rmbcore.costmaps.inflation import distance_transform  # noqa: E402

SQRT2 = math.sqrt(2.0)
INFLATION = {"inscribed_radius": 0.0, "inflation_radius": 6.0, "cost_scaling_factor": 0.4}
MULTIPLIER = 2.0

#: cost model -> (how a move of length L from cell u to v costs, diagonal rule)
MODELS = {
    "enter": "L x cost[v]",
    "enter_unit": "cost[v] (diagonal steps too)",
    "mean": "L x (cost[u] + cost[v]) / 2",
}


def weighted_graph(blocked: np.ndarray, costs: np.ndarray, model: str, diagonal: str):
    c = costs.astype(np.float64).ravel()

    def weight(diagonal_move: bool, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
        length = SQRT2 if diagonal_move else 1.0
        if model == "enter":
            return length * c[dst]
        if model == "enter_unit":
            return c[dst]
        return length * (c[dst] + c[src]) / 2

    return move_graph(blocked, diagonal, weight)


def model_cost(cells: np.ndarray, costs: np.ndarray, model: str) -> float:
    cells = np.asarray(cells)
    if len(cells) < 2:
        return 0.0
    diagonal = np.abs(np.diff(cells, axis=0)).sum(axis=1) == 2
    assert (np.abs(np.diff(cells, axis=0)).max(axis=1) == 1).all(), "not a chain of single moves"
    c = costs.astype(np.float64)
    entered = c[cells[1:, 0], cells[1:, 1]]
    if model == "enter":
        return float((np.where(diagonal, SQRT2, 1.0) * entered).sum())
    if model == "enter_unit":
        return float(entered.sum())
    left = c[cells[:-1, 0], cells[:-1, 1]]
    return float((np.where(diagonal, SQRT2, 1.0) * (entered + left) / 2).sum())


@dataclass
class Outcome:
    seconds: float
    cost: float  # under the planner's own model; inf when no path
    optimum: float
    expanded: int | None
    weighted_cost: float | None  # rmbcore's own report
    clearance_min: float
    clearance_mean: float


@dataclass
class Planner:
    name: str
    model: str
    rule: str
    prepare: Callable[[np.ndarray, np.ndarray], Any]  # (blocked, costs) -> context, untimed
    run: Callable[[Any, tuple, tuple], tuple[np.ndarray | None, int | None, float | None]]
    weighted: bool = True
    results: dict[str, list[Outcome]] = field(default_factory=lambda: defaultdict(list))


def rmbcore_planner(name: str, weighted: bool = True, **options: Any) -> Planner:
    def prepare(blocked, costs):
        return rmbcore.Planner(blocked, costs=costs if weighted else None)

    def run(ctx, s, g):
        r = ctx.plan(s, g, **options)
        return (r.cells() if r.found else None), r.expanded, (r.weighted_cost if r.found else None)

    return Planner(name, "enter", "no_corner_cut", prepare, run, weighted=weighted)


def peer_planners() -> list[Planner]:
    planners = []
    try:
        import tcod.path
    except ImportError:
        print("tcod not installed: skipped", file=sys.stderr)
    else:
        def tcod_cost(blocked, costs):
            return np.where(blocked, 0, costs).astype(np.float32)

        def run_astar(ctx, s, g):
            p = ctx.get_path(s[0], s[1], g[0], g[1])
            return (np.array([s] + p) if p else None), None, None

        def run_dijkstra(ctx, s, g):
            ctx.set_goal(s[0], s[1])
            p = ctx.get_path(g[0], g[1])
            return (np.array([s] + p) if p else None), None, None

        planners += [
            Planner("tcod.AStar", "enter", "allow",
                    lambda b, c: tcod.path.AStar(tcod_cost(b, c), diagonal=SQRT2), run_astar),
            Planner("tcod.Dijkstra", "enter", "allow",
                    lambda b, c: tcod.path.Dijkstra(tcod_cost(b, c), diagonal=SQRT2), run_dijkstra),
        ]
    try:
        import pyastar2d
    except ImportError:
        print("pyastar2d not installed: skipped", file=sys.stderr)
    else:
        def run_pyastar(ctx, s, g):
            p = pyastar2d.astar_path(ctx, s, g, allow_diagonal=True)
            return p, None, None

        planners.append(Planner("pyastar2d", "enter_unit", "allow",
                                lambda b, c: np.where(b, np.inf, c).astype(np.float32), run_pyastar))
    try:
        from skimage.graph import MCP_Geometric
    except ImportError:
        print("scikit-image not installed: skipped", file=sys.stderr)
    else:
        def run_mcp(ctx, s, g):
            cumulative, _ = ctx.find_costs([s], [g])
            if not math.isfinite(cumulative[g]):
                return None, None, None
            return np.array(ctx.traceback(g)), None, None

        planners.append(Planner(
            "skimage.MCP_Geometric", "mean", "allow",
            lambda b, c: MCP_Geometric(np.where(b, np.inf, c.astype(np.float64)), fully_connected=True), run_mcp))
    return planners


def run_all(queries: list[Query], planners: list[Planner], repeat: int) -> None:
    from scipy.sparse.csgraph import dijkstra

    by_map: dict[str, list[Query]] = defaultdict(list)
    for q in queries:
        by_map[q.map_id].append(q)
    for n_map, (map_id, qs) in enumerate(by_map.items()):
        occupancy = qs[0].grid
        blocked, costs = rmbcore.traversal_costs(rmbcore.costmap(occupancy, **INFLATION),
                                                 cost_travel_multiplier=MULTIPLIER)
        clearance = distance_transform(occupancy)
        contexts = {p.name: p.prepare(blocked, costs) for p in planners}
        graphs = {key: weighted_graph(blocked, costs, *key) for key in {(p.model, p.rule) for p in planners}}
        w = blocked.shape[1]
        for q in qs:
            optimum = {key: float(dijkstra(g, indices=q.start[0] * w + q.start[1])[q.goal[0] * w + q.goal[1]])
                       for key, g in graphs.items()}
            for p in planners:
                best = math.inf
                for _ in range(repeat):
                    t0 = time.perf_counter()
                    path, expanded, weighted = p.run(contexts[p.name], q.start, q.goal)
                    best = min(best, time.perf_counter() - t0)
                if path is None:
                    p.results[q.suite].append(Outcome(best, math.inf, optimum[p.model, p.rule], expanded, None,
                                                      math.nan, math.nan))
                    continue
                path = np.asarray(path)
                assert tuple(path[0]) == q.start and tuple(path[-1]) == q.goal, (p.name, map_id)
                assert not blocked[path[:, 0], path[:, 1]].any(), (p.name, map_id)
                cost = model_cost(path, costs, p.model)
                on_path = clearance[path[:, 0], path[:, 1]]
                p.results[q.suite].append(Outcome(best, cost, optimum[p.model, p.rule], expanded, weighted,
                                                  float(on_path.min()), float(on_path.mean())))
        print(f"  [{n_map + 1}/{len(by_map)}] {map_id}: {len(qs)} queries", file=sys.stderr, flush=True)


def _median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan


def table(planners: list[Planner], suite: str) -> list[str]:
    ref = next(p for p in planners if p.name == "rmbcore astar").results[suite]
    ref_median = _median([o.seconds for o in ref])
    ref_expanded = sum(o.expanded for o in ref)
    lines = [f"#### {suite}", "",
             "| planner | cost model | diagonal rule | queries | median ms | median / rmbcore astar "
             "| cost / own optimum (mean, max) | expanded / astar | clearance min (mean) | clearance mean |",
             "|---|---|---|--:|--:|--:|--:|--:|--:|--:|"]
    for p in planners:
        outs = p.results.get(suite, [])
        if not outs:
            continue
        solved = [o for o in outs if math.isfinite(o.optimum)]
        ratios = [o.cost / o.optimum for o in solved if o.optimum > 0 and math.isfinite(o.cost)]
        missed = sum(1 for o in solved if math.isinf(o.cost))
        found = [o for o in outs if math.isfinite(o.cost)]
        model = MODELS[p.model] if p.weighted else "occupancy only (length)"
        exp = ("—" if outs[0].expanded is None
               else f"{sum(o.expanded for o in outs) / ref_expanded:.3f}")
        lines.append(
            f"| {p.name} | {model} | {p.rule} | {len(outs)} | {1e3 * _median([o.seconds for o in outs]):.3f} | "
            f"{_median([o.seconds for o in outs]) / ref_median:.3f} | "
            f"{statistics.mean(ratios):.4f}, {max(ratios):.4f}{f', {missed} missed' if missed else ''} | {exp} | "
            f"{statistics.mean(o.clearance_min for o in found):.2f} | "
            f"{statistics.mean(o.clearance_mean for o in found):.2f} |")
    lines.append("")
    return lines


def targets(planners: list[Planner], suites: list[str]) -> list[str]:
    by_name = {p.name: p for p in planners}
    lines = ["| target | suite | measured | met |", "|---|---|---|---|"]
    for suite in suites:
        astar = by_name["rmbcore astar"].results[suite]
        # "Optimal" peers: those whose every path in this suite was optimal under their own model.
        optimal, same_model = {}, {}
        for p in planners:
            if p.name.startswith("rmbcore"):
                continue
            outs = [o for o in p.results[suite] if math.isfinite(o.optimum)]
            worst = max((o.cost / o.optimum for o in outs if o.optimum > 0), default=math.nan)
            entry = (_median([o.seconds for o in p.results[suite]]), worst)
            if outs and all(math.isfinite(o.cost) and o.cost <= o.optimum * (1 + 1e-6) + 1e-9 for o in outs):
                optimal[p.name] = entry
            if p.model == "enter":
                same_model[p.name] = entry
        for which, pool in (("optimal under its own model", optimal),
                            ("on rmbcore's cost model, L x cost entered", same_model)):
            if not pool:
                continue
            fastest = min(pool, key=lambda k: pool[k][0])
            ratio = _median([o.seconds for o in astar]) / pool[fastest][0]
            lines.append(f"| weighted astar median time <= 0.5 x fastest weighted peer ({which}) | "
                         f"{suite} | {ratio:.3f} x {fastest} ({1e3 * pool[fastest][0]:.3f} ms; its cost / optimum "
                         f"max {pool[fastest][1]:.4f}) | {'yes' if ratio <= 0.5 else 'no'} |")
        rmb3 = by_name["rmbcore rmb n=3"].results[suite]
        expanded = sum(o.expanded for o in rmb3) / sum(o.expanded for o in astar)
        over = [o.weighted_cost / a.weighted_cost for o, a in zip(rmb3, astar)
                if o.weighted_cost is not None and a.weighted_cost]
        lines.append(f"| rmb n=3 over costs: <= 0.3 x astar's expansions, weighted cost within 3 % | {suite} | "
                     f"{expanded:.3f} x expansions; weighted cost / optimum mean {statistics.mean(over):.4f}, "
                     f"max {max(over):.4f} | {'yes' if expanded <= 0.3 and max(over) <= 1.03 else 'no'} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = sample_parser(__doc__.split("\n\n")[0], per_family=4, per_map=6, quick=(1, 2, 1))
    args = parser.parse_args(argv)
    queries = sample_queries(args)
    if not queries:
        return 2
    # Two suites: the paper's maps and MovingAI's (per-type suites would hold a handful of queries each).
    for q in queries:
        q.suite = q.suite.split()[0] if q.suite.startswith("movingai") else q.suite
    planners = [rmbcore_planner("rmbcore astar", algorithm="astar"),
                rmbcore_planner("rmbcore dijkstra", algorithm="dijkstra")]
    planners += [rmbcore_planner(f"rmbcore rmb n={n}", algorithm="rmb", n=n) for n in range(1, 7)]
    planners += peer_planners()
    planners += [rmbcore_planner("rmbcore astar (no costs)", weighted=False, algorithm="astar"),
                 rmbcore_planner("rmbcore rmb n=3 (no costs)", weighted=False, algorithm="rmb", n=3)]
    suites = list(dict.fromkeys(q.suite for q in queries))
    print(f"{len(queries)} queries, {len(planners)} planners", file=sys.stderr)
    t0 = time.perf_counter()
    run_all(queries, planners, args.repeat)
    elapsed = time.perf_counter() - t0
    shown = " ".join(argv if argv is not None else sys.argv[1:])
    report = [
        f"### Costmap peers ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})", "",
        f"`python bench/costmap_peers.py{' ' + shown if shown else ''}` — {len(queries)} queries, "
        f"{elapsed:.0f} s; {versions()}.", "",
        f"Costmap: `rmbcore.costmap(grid, {', '.join(f'{k}={v:g}' for k, v in INFLATION.items())})`, costs "
        f"`traversal_costs(..., cost_travel_multiplier={MULTIPLIER:g})`. Cost / own optimum: the path's cost "
        "under the planner's own model over scipy's optimum of that model and diagonal rule (rows 'no costs': "
        "their path under rmbcore's model over its weighted optimum). Clearance in cells.", "",
        "#### Targets", "", *targets(planners, suites), "",
    ]
    for suite in suites:
        report += table(planners, suite)
    text = "\n".join(report)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
