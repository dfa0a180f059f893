"""The paper's evaluation from a results folder: Eqs. 5-9, Tables I-IV, Figs. 8-14, ``report.md``.

Implements the analysis of Kabir et al., "Enhanced Robot Motion Block of A-star
Algorithm for Robotic Path Planning": the optimal robot-motion-block selection
of Section III-C (Eq. 5 ranged values, Eq. 6 their average over the p = 3
parameters, Eq. 7 the argmin over the q = 5 map types), the impact evaluation of
Eq. 8 and the performance percentages of Eq. 9 (Section IV-B), and Tables I-IV
and Figures 8-14 regenerated from a results folder ``OUT`` with the paper's
published value beside each value measured here.

The folder is the experiment's on-disk contract (written by
``rmbcore reproduce``):

* ``OUT/results.sqlite``: table ``runs``, one row per (configuration, map,
  query) with ``expanded`` (the paper's "search cells"), ``cost`` (Euclidean
  polyline length, in cells; NULL when no path was found), ``time_s`` (search
  wall time in seconds, measured in C++) and ``optimal_cost``; table ``meta``
  (protocol, dataset, machine, versions, started_at, finished_at).
* ``OUT/maps/<size>/<family>/<index:04d>.map`` (+ ``.scen``, written by
  ``reproduce --export-maps``): the maps, which Figs. 8 and 13 re-plan to draw
  the searched cells; without them, the maps drawn are rebuilt from the
  dataset named by the ``map_source`` meta row.

:func:`write_report` writes ``OUT/report.md``, ``OUT/tables/<name>.md`` and
``.csv`` and ``OUT/figures/<name>.png``. The paper's numbers come from one data
file in the package, ``rmbcore/data/paper_values.json`` (:func:`paper_values`),
which also records where the paper disagrees with itself.

The parts live in their own modules:
the equations in :mod:`rmbcore.paper.selection`, the results folder
and the paper's numbers in :mod:`rmbcore.paper.report_data`, the tables in
:mod:`rmbcore.paper.report_tables`, the figures in :mod:`rmbcore.paper.report_figures`;
this module writes the narrative of ``report.md``.

Aggregation, as the paper's tables imply: a (configuration, family, size) cell
is the mean over its queries (path cost over the queries where a path was
found); a size's value is the mean over the families; an "average" over sizes
is the mean of the m = 3 per-size values (Eq. 8's form, and Table IV's average
rows). Only queries that every configuration present in the database has run
are used, so that every comparison is between the same maps.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .datasets import FAMILIES, SIZES
from .experiment import rmb_config
from .report_data import (
    EXPECTED_CONFIGS,
    PAPER_OPTIMAL_N,
    Results,
    average_over_sizes,
    load_results,
    paired_impact,
    paper_values,
    rows_by_map,
)
from .report_figures import Replanner, figure_8, figure_9_11, figure_12, figure_13, figure_14
from .report_tables import (
    REPRODUCED_PERCENT,
    all_tables,
    paper_selections,
    selected_n,
    selections,
    table_cells_vs_paper,
)
from .selection import N_VALUES, PARAMETERS

# ---------------------------------------------------------------------------------------------
# report.md
# ---------------------------------------------------------------------------------------------


def _reduction(percent: float) -> str:
    """An Eq. 8 value in words: positive is a reduction."""
    if not math.isfinite(percent):
        return "not measured"
    if abs(percent) < 0.005:
        return "unchanged (0.00 %)"
    return f"reduced by {percent:.2f} %" if percent > 0 else f"increased by {-percent:.2f} %"


def _percent_change(new: float, old: float) -> str:
    return f"{(new - old) / old * 100:+.2f} %" if old else "—"


def _missing_section(results: Results, replanner: Replanner, skipped: Sequence[str]) -> list[str]:
    lines = []
    configs = [c for c in EXPECTED_CONFIGS if c not in results.configs]
    if configs:
        lines.append(f"- Configurations not in the results: {', '.join(configs)}.")
    for what, known, present in (("Sizes", SIZES, results.sizes), ("Map types", FAMILIES, results.families)):
        absent = [k for k in known if k not in present]
        if absent:
            lines.append(f"- {what} not in the results: {', '.join(absent)}.")
    if results.dropped_queries:
        lines.append(
            f"- {results.dropped_queries} of {results.total_queries} queries were not run by every configuration "
            "(an interrupted or partial run) and are left out of every table and figure."
        )
    full = PAPER_MAPS_PER_FAMILY
    reference = results.configs[0]
    short = [f"{f} {s}: {results.get(reference, f, s).queries}"  # type: ignore[union-attr]
             for f in results.families for s in results.sizes
             if results.get(reference, f, s) and results.get(reference, f, s).queries < full.get(s, 0)]  # type: ignore[union-attr]
    if short:
        lines.append(
            "- Fewer maps than the paper's 800 / 400 / 200 per map type and size (queries used): "
            + "; ".join(short) + "."
        )
    for config in results.configs:
        queries, found = results.queries(config), results.found(config)
        if found < queries:
            lines.append(f"- {config}: a path was found on {found} of {queries} queries (path cost averages "
                         "only the found ones).")
    lines += [f"- {note}" for note in skipped]
    lines += [f"- Re-planning for a figure disagreed with the database: {m}." for m in replanner.mismatches]
    return lines or ["- Nothing: every configuration, size and map type of the full experiment is present."]


def _differences(results: Results) -> list[str]:
    """Sentences stating measured facts where this run and the paper differ; each built from the numbers."""
    paper = paper_values()
    out = []
    ours_sel, paper_sel = selections(results), paper_selections()
    if "overall" in ours_sel:
        per_size = ", ".join(f"{s}: n = {ours_sel[s].n}" for s in results.sizes if s in ours_sel)
        families = [f for f in results.families if f in ours_sel and ours_sel[f].n != paper_sel[f].n]
        out.append(
            f"**Optimal motion block.** Eq. 7 selects n = {ours_sel['overall'].n} here overall ({per_size}); "
            f"the paper selects n = {PAPER_OPTIMAL_N}, and Eq. 7 on its printed Table III gives "
            f"n = {paper_sel['overall'].n} overall and for every size. "
            + ("Per map type our selection differs from the paper's Table III for: "
               + ", ".join(f"{f} (ours n = {ours_sel[f].n}, paper n = {paper_sel[f].n})" for f in families) + "."
               if families else "Per map type it agrees with the paper's Table III.")
        )
    if "astar" in results.configs:
        sentences = []
        for n in sorted({ours_sel["overall"].n if "overall" in ours_sel else PAPER_OPTIMAL_N, PAPER_OPTIMAL_N}):
            config = rmb_config(n)
            if config in results.configs:
                cells, cost, time_s = (paired_impact(results, "astar", config, p) for p in PARAMETERS)
                over = f"the {len(results.sizes)} sizes" if len(results.sizes) > 1 else f"size {results.sizes[0]}"
                sentences.append(f"RMB n = {n} vs conventional A* (Eq. 8 over {over}): "
                                 f"search cells {_reduction(cells)}, time {_reduction(time_s)}, path cost "
                                 f"{_reduction(cost)}")
        if sentences:
            out.append("**Headline reductions.** " + "; ".join(sentences) + ". The paper reports "
                       f"{paper['headline']['expanded_reduction_percent']} % and "
                       f"{paper['headline']['time_s_reduction_percent']} % for n = 3 (its Table IV averages give "
                       "these exactly).")
    pairs = [(n, rmb_config(n), rmb_config(n, False)) for n in N_VALUES
             if rmb_config(n) in results.configs and rmb_config(n, False) in results.configs]
    if pairs:
        changes = []
        for n, adaptive, plain in pairs:
            a = average_over_sizes(results.per_size(adaptive, "expanded"))
            b = average_over_sizes(results.per_size(plain, "expanded"))
            changes.append(f"n = {n}: {a:.1f} vs {b:.1f} ({_percent_change(a, b)})")
        text = ("**What alpha does.** Mean search cells with alpha = 0.007 vs alpha = 0 (same n, same maps): "
                + "; ".join(changes) + ". (Eqs. 2-3 are read additively, docs/design.md §3: alpha * h(q) is added "
                "to g at every step, so it accumulates along a path.)")
        if "astar" in results.configs and "rmb_n1_a0" in results.configs:
            by_map = rows_by_map(results)
            same = [m for m, r in by_map.items() if "astar" in r and "rmb_n1_a0" in r
                    and r["astar"]["expanded"] == r["rmb_n1_a0"]["expanded"]]
            both = [m for m, r in by_map.items() if "astar" in r and "rmb_n1_a0" in r]
            text += (f" RMB n = 1 with alpha = 0 expands exactly as many cells as conventional A* on {len(same)} "
                     f"of {len(both)} maps.")
        if "astar" in results.configs and "rmb_n1" in results.configs:
            text += (f" At n = 1, alpha = 0.007 vs conventional A* (Eq. 8): search cells "
                     f"{_reduction(paired_impact(results, 'astar', 'rmb_n1', 'expanded'))} (the paper: reduced "
                     f"by {paper['table_I']['reductions_percent']['expanded']} %).")
        out.append(text)
    timing = []
    for config, paper_row in (("astar", paper["table_IV"]["rows"]["astar"]),
                              (rmb_config(PAPER_OPTIMAL_N), paper["table_IV"]["rows"]["proposed"])):
        if config in results.configs:
            ours = average_over_sizes(results.per_size(config, "time_s"))
            printed = paper_row["average"]["time_s"]
            timing.append(f"{config} {ours * 1e3:.3f} ms vs the paper's {printed} s "
                          f"(the paper's is {printed / ours:.0f} times longer)" if ours > 0 else config)
    if timing:
        text = "**Time.** Times here are the search alone, measured in C++ (steady_clock): " + "; ".join(timing) + "."
        if "astar" in results.configs and rmb_config(PAPER_OPTIMAL_N) in results.configs:
            ours_ratio = (average_over_sizes(results.per_size("astar", "time_s"))
                          / average_over_sizes(results.per_size(rmb_config(PAPER_OPTIMAL_N), "time_s")))
            paper_ratio = (paper["table_IV"]["rows"]["astar"]["average"]["time_s"]
                           / paper["table_IV"]["rows"]["proposed"]["average"]["time_s"])
            text += (f" Within one implementation, A* takes {ours_ratio:.1f} times as long as RMB n = 3 here, "
                     f"{paper_ratio:.1f} times in the paper.")
        out.append(text)
    optimal = []
    for config in ("astar", "dijkstra", "bfs", "dfs", *(rmb_config(n) for n in N_VALUES)):
        if config in results.configs:
            ratios = [s.cost_over_optimal for (c, _, _), s in results.summaries.items()
                      if c == config and math.isfinite(s.cost_over_optimal)]
            if ratios:
                optimal.append(f"{config} {np.mean(ratios):.4f}")
    if optimal:
        out.append("**Path cost vs the optimum.** Mean path cost / optimal length (the scenario's A* length, "
                   "averaged per map type and size): " + ", ".join(optimal) + ".")
    gap = _gap_sentence(results)
    if gap:
        out.append(gap)
    out.append("**The paper's own numbers.** " + " ".join(
        [paper["table_II"]["note"], *(n + "." for n in paper["table_IV"]["inconsistencies"]),
         *(f"Fig. 14 {i['algorithm']} {i['parameter']}: {i['note']}." for i in paper["fig_14"]["inconsistent"]),
         paper["fig_14"]["maxima_note"]]))
    return out


#: Maps per map type and size of the paper's experiment (the train split, docs/design.md §7).
PAPER_MAPS_PER_FAMILY: dict[str, int] = {"261x261": 800, "462x261": 400, "462x462": 200}


def _fewest_maps(results: Results, size: str) -> int:
    """The smallest number of queries of any (configuration, map type) at ``size``."""
    counts = [s.queries for (_, _, z), s in results.summaries.items() if z == size]
    return min(counts) if counts else 0


def _gap_sentence(results: Results) -> str | None:
    """Which of Table IV's search cells this run reproduces, per algorithm and size, and what that says."""
    table = table_cells_vs_paper(results)
    if not table.rows:
        return None
    by_algorithm: dict[str, list[list[Any]]] = {}
    for row in table.rows:
        by_algorithm.setdefault(row[0], []).append(row)
    parts, reproduced, not_reproduced = [], [], []
    for label, rows in by_algorithm.items():
        cells = []
        for _, size, _, ours, printed, ratio, difference, verdict in rows:
            if verdict != "not reproduced":
                cells.append(f"{size} {ours:.0f} vs {printed:.0f} ({difference:+.1f} %, {verdict})")
            else:
                times = (f"the paper's is {1 / ratio:.2f} times ours" if ratio < 1
                         else f"ours is {ratio:.2f} times the paper's")
                cells.append(f"{size} {ours:.0f} vs {printed:.0f} ({times})")
        parts.append(f"{label}: " + "; ".join(cells))
        missed = [r for r in rows if r[7] == "not reproduced"]
        if not missed:
            reproduced.append(label)
        else:
            ratios = sorted(r[5] for r in missed)
            span = f"{ratios[0]:.2f}" if len(ratios) == 1 else f"{ratios[0]:.2f}-{ratios[-1]:.2f}"
            where = "" if len(missed) == len(rows) else " on " + ", ".join(r[1] for r in missed)
            not_reproduced.append(f"{label}{where} (ours / paper {span})")
    text = ("**Where the paper's gap comes from.** Search cells per size, ours vs the paper's Table IV "
            "(`tables/table_cells_vs_paper.csv`): " + ". ".join(parts) + ". ")
    if reproduced:
        text += f"Reproduced within {REPRODUCED_PERCENT:g} % on every size: {', '.join(reproduced)}. "
    if not_reproduced:
        text += f"Not reproduced: {', '.join(not_reproduced)}. "
    exhaustive = [label for label in ("Dijkstra", "BFS") if label in by_algorithm]
    dataset = results.meta.get("dataset", "")
    if dataset.startswith("procedural"):
        text += (f"This run uses the procedural maps ({dataset}), not the paper's images, so these counts are "
                 "not expected to match; run with --dataset to compare.")
    elif exhaustive:
        verdicts = {(r[0], r[1]): r for r in table.rows if r[0] in exhaustive}
        sizes = sorted({size for _, size in verdicts}, key=SIZES.index)
        agreeing = {size: [label for label in exhaustive if (label, size) in verdicts
                           and verdicts[(label, size)][7] != "not reproduced"] for size in sizes}
        off = [size for size in sizes if not agreeing[size]]
        if not off:
            both = " and ".join(exhaustive) if len(exhaustive) > 1 else exhaustive[0]
            text += (f"{both} expand nearly every cell reachable before the goal, so their counts depend on the "
                     f"maps and queries alone; at every size {'one of them' if len(exhaustive) > 1 else 'it'} "
                     f"agrees with the paper within {REPRODUCED_PERCENT:g} %: the maps and queries match the "
                     "paper's, and what differs elsewhere comes from the planners, not from the data.")
            for (label, size), row in verdicts.items():
                if row[7] == "not reproduced":
                    other = verdicts[(agreeing[size][0], size)]
                    text += (f" {label} on {size} is {row[6]:+.1f} % from the paper's while {other[0]} on the same "
                             f"maps is {other[6]:+.1f} %: that gap is {label}'s own, not the data's.")
        else:
            sampled = [f"{size}: {_fewest_maps(results, size)} of the paper's {PAPER_MAPS_PER_FAMILY[size]}"
                       for size in off if _fewest_maps(results, size) < PAPER_MAPS_PER_FAMILY[size]]
            if sampled:
                text += (f"{' and '.join(exhaustive)} differ from the paper by more than {REPRODUCED_PERCENT:g} % "
                         f"on {', '.join(off)}, where this run has fewer maps per map type than the paper ("
                         + "; ".join(sampled) + "): a sample of the paper's maps, so its means carry sampling "
                         "error; `rmbcore reproduce --full` compares like with like.")
            else:
                text += (f"{' and '.join(exhaustive)} differ from the paper by more than {REPRODUCED_PERCENT:g} % "
                         f"on {', '.join(off)} with all of the paper's maps, so the maps or queries there differ "
                         "from the paper's, and every other comparison at that size carries that difference too.")
    return text.rstrip()


def _matplotlib_version() -> str:
    import matplotlib

    return str(matplotlib.__version__)


def _meta_block(results: Results) -> list[str]:
    lines = []
    for key in ("dataset", "machine", "started_at", "finished_at"):
        lines.append(f"- **{key}**: {results.meta.get(key, 'not recorded')}")
    for key in ("protocol", "versions"):
        value = results.meta.get(key)
        if value is None:
            lines.append(f"- **{key}**: not recorded")
            continue
        try:
            parsed = json.loads(value)
        except json.JSONDecodeError:
            parsed = None
        if isinstance(parsed, dict):  # one line per setting: long lists stay on their line
            pretty = "\n".join(f"{k}: {json.dumps(v)}" for k, v in sorted(parsed.items()))
        else:
            pretty = value
        lines += [f"- **{key}**:", "", "```", pretty, "```", ""]
    return lines


def write_report(out_dir: str | os.PathLike[str]) -> Path:
    """Write ``OUT/report.md`` with every table (``OUT/tables``) and figure (``OUT/figures``).

    Reads ``OUT/results.sqlite`` read-only and the maps under ``OUT/maps``,
    or rebuilds them from the run's dataset when they were not exported
    (Figs. 8 and 13 re-plan them to draw the searched cells). A database
    with missing configurations, sizes or maps yields a report of what is
    there that lists what is missing.

    Returns
    -------
    pathlib.Path
        ``OUT/report.md``.

    Raises
    ------
    FileNotFoundError
        ``OUT/results.sqlite`` does not exist.
    ValueError
        It is not a results database or has no runs.
    """
    from .. import __version__

    results = load_results(out_dir)
    out = Path(out_dir)
    tables_dir, figures_dir = out / "tables", out / "figures"
    figures_dir.mkdir(parents=True, exist_ok=True)
    tables = all_tables(results)
    for table in tables:
        table.write(tables_dir)
    by_name = {t.name: t for t in tables}

    replanner = Replanner(results)
    skipped: list[str] = []
    figures: list[tuple[str, str]] = []

    def figure(name: str, caption: str, draw: Any, *args: Any) -> None:
        path = figures_dir / f"{name}.png"
        problem = draw(*args, path)
        if problem:
            skipped.append(problem)
        else:
            figures.append((name, caption))

    figure("fig08_rmb_sizes", "Fig. 8 — RMB n = 1..6 on one map per size", figure_8, results, replanner)
    for number, size in zip((9, 10, 11), SIZES):
        if size in results.sizes:
            figure(f"fig{number:02d}_{size}", f"Fig. {number} — cells, cost, time per map type, {size}",
                   lambda p, s=size, k=number: figure_9_11(results, s, p, k))
        else:
            skipped.append(f"Fig. {number} ({size}): no runs of this size.")
    figure("fig12_ranged_averages", "Fig. 12 — Eq. 6 ranged averages per n", figure_12, results)
    figure("fig13_algorithms", "Fig. 13 — the five algorithms on one map", figure_13, results, replanner)
    figure("fig14_performance", "Fig. 14 — Eq. 9 performance percentages", figure_14, by_name["table_performance"])

    chosen = selected_n(results)
    lines = [
        "# The paper's evaluation, regenerated",
        "",
        "Kabir et al., *Enhanced Robot Motion Block of A-star Algorithm for Robotic Path Planning*: Tables I–IV, "
        "Eqs. 5–9 and Figs. 8–14 from the runs in `results.sqlite`, each beside the paper's published value "
        "(from `rmbcore/data/paper_values.json`). Written by `rmbcore.paper.report.write_report` "
        f"(rmbcore {__version__}, numpy {np.__version__}, matplotlib {_matplotlib_version()}).",
        "",
        f"{len(results.rows)} runs: {len(results.configs)} configurations x "
        f"{results.total_queries - results.dropped_queries} queries ({', '.join(results.sizes)}; "
        f"{', '.join(results.families)}). "
        + (f"Eq. 7 selects n = {chosen} here (the paper: n = {PAPER_OPTIMAL_N})." if chosen else ""),
        "",
        "Conventions: search cells = nodes expanded; path cost = Euclidean length of the path, in cells "
        "(means over the found paths); time = the search's wall time in seconds. A cell of a table is the mean "
        "over its maps; a size's value is the mean over the map types; an average over sizes is the mean of "
        "the per-size values. Δ = ours − paper.",
        "",
        "## Protocol, machine, versions",
        "",
        *_meta_block(results),
        "",
        "## What is missing",
        "",
        *_missing_section(results, replanner, skipped),
        "",
        "## Where we differ from the paper, and why",
        "",
        *(f"- {sentence}" for sentence in _differences(results)),
        "",
        "## Tables",
        "",
    ]
    for table in tables:
        lines += [table.markdown(), f"CSV: [`tables/{table.name}.csv`](tables/{table.name}.csv)", ""]
    lines += ["## Figures", ""]
    for name, caption in figures:
        lines += [f"### {caption}", "", f"![{caption}](figures/{name}.png)", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report


__all__ = ["load_results", "paper_values", "write_report"]
