"""The report's tables: Tables I-IV, Eq. 7's optimal RMB, Eqs. 8-9, the adaptive cost; Markdown and CSV.

Every generated table puts the paper's figure (:func:`~rmbcore.paper.report_data.paper_values`)
beside the one measured here, and the difference.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .datasets import FAMILIES, SIZES
from .experiment import rmb_config
from .report_data import (
    ALGORITHM_LABELS,
    BASELINES,
    PAPER_OPTIMAL_N,
    Results,
    average_over_sizes,
    paired_impact,
    paper_block,
    paper_values,
)
from .selection import (
    N_VALUES,
    PARAMETER_LABELS,
    PARAMETERS,
    Selection,
    impact,
    optimal_rmb,
    performance,
    ranged_block,
)

#: Markdown number formats per parameter (CSV files keep full precision).
_FORMATS = {"expanded": ".2f", "cost": ".2f", "time_s": ".4g", "ranged": ".2f", "percent": ".2f"}


@dataclass
class Table:
    """A generated table: ``rows`` of values under ``columns``, written as Markdown and CSV.

    ``formats`` gives a format spec per column for Markdown (``None`` for
    text); ``None`` or NaN values print as an em dash in Markdown and as an
    empty field in CSV.
    """

    name: str
    title: str
    columns: list[str]
    formats: list[str | None]
    rows: list[list[Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def column(self, name: str) -> list[Any]:
        index = self.columns.index(name)
        return [row[index] for row in self.rows]

    @staticmethod
    def _cell(value: Any, spec: str | None) -> str:
        if value is None or (isinstance(value, float) and not math.isfinite(value)):
            return "—"
        if spec and isinstance(value, (int, float)) and not isinstance(value, bool):
            text = format(value, spec)
            # A tiny negative difference rounds to "-0.00"; print it as the zero it is.
            return text[1:] if text.startswith("-") and float(text) == 0 else text
        return str(value)

    def markdown(self) -> str:
        lines = [f"**{self.title}**", "", "| " + " | ".join(self.columns) + " |",
                 "|" + "|".join("---" for _ in self.columns) + "|"]
        for row in self.rows:
            lines.append("| " + " | ".join(self._cell(v, s) for v, s in zip(row, self.formats)) + " |")
        lines += [""] + [f"- {note}" for note in self.notes]
        return "\n".join(lines).rstrip() + "\n"

    def write(self, tables_dir: Path) -> tuple[Path, Path]:
        tables_dir.mkdir(parents=True, exist_ok=True)
        md_path, csv_path = tables_dir / f"{self.name}.md", tables_dir / f"{self.name}.csv"
        md_path.write_text(self.markdown(), encoding="utf-8")
        with open(csv_path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(self.columns)
            for row in self.rows:
                writer.writerow(
                    ["" if v is None or (isinstance(v, float) and not math.isfinite(v)) else v for v in row]
                )
        return md_path, csv_path


def _nan(value: float | None) -> float:
    return math.nan if value is None else float(value)


def _compare(ours: float, paper: float | None) -> list[float]:
    """``[ours, paper, ours - paper]`` (NaN where a side is missing)."""
    paper_value = _nan(paper)
    return [ours, paper_value, ours - paper_value]


def _compare_columns(label: str) -> list[str]:
    return [f"{label} (ours)", f"{label} (paper)", f"{label} Δ"]


def short_label(parameter: str) -> str:
    """``"search cells"``, ``"path cost"``, ``"time"``."""
    return PARAMETER_LABELS[parameter].replace(" (s)", "")


def _metric_header(parameters: Sequence[str] = PARAMETERS) -> tuple[list[str], list[str | None]]:
    columns: list[str] = []
    formats: list[str | None] = []
    for parameter in parameters:
        columns += _compare_columns(PARAMETER_LABELS[parameter])
        formats += [_FORMATS[parameter]] * 3
    return columns, formats


def table_i(results: Results) -> Table:
    """Table I: conventional A* vs RMB n = 1 (alpha 0.007, and alpha 0), averaged over the sizes."""
    paper = paper_values()["table_I"]
    columns, formats = _metric_header()
    table = Table("table_1", "Table I — conventional A* vs RMB n = 1 (mean over the sizes of the per-size means)",
                  ["configuration", "queries"] + columns, [None, "d"] + formats)
    for config, label, paper_row in (
        ("astar", "conventional A*", paper["rows"]["astar"]),
        ("rmb_n1", "RMB n = 1, alpha 0.007", paper["rows"]["rmb_n1"]),
        ("rmb_n1_a0", "RMB n = 1, alpha 0", None),
    ):
        if config not in results.configs:
            table.notes.append(f"{label} ({config}) is not in the results.")
            continue
        row: list[Any] = [label, results.queries(config)]
        for parameter in PARAMETERS:
            ours = average_over_sizes(results.per_size(config, parameter))
            row += _compare(ours, None if paper_row is None else paper_row[parameter])
        table.rows.append(row)
    if "astar" in results.configs:
        for config, label, paper_row in (
            ("rmb_n1", "Eq. 8 reduction vs A* (%), alpha 0.007", paper["reductions_percent"]),
            ("rmb_n1_a0", "Eq. 8 reduction vs A* (%), alpha 0", None),
        ):
            if config in results.configs:
                row = [label, None]
                for parameter in PARAMETERS:
                    ours = paired_impact(results, "astar", config, parameter)
                    row += _compare(ours, None if paper_row is None else paper_row[parameter])
                table.rows.append(row)
    table.notes.append(f"Paper: {paper['source']}; reductions: {paper['reductions_percent']['source']}.")
    table.notes.append(f"Paper: {paper['note']}.")
    return table


def table_ii(results: Results) -> Table:
    """Table II: per family x size x n (alpha 0.007): search cells, path cost, time."""
    paper = paper_values()["table_II"]
    columns, formats = _metric_header()
    table = Table("table_2", "Table II — RMB A* (alpha 0.007) per map type, size and motion block n",
                  ["family", "size", "n", "queries", "found"] + columns,
                  [None, None, "d", "d", "d"] + formats)
    for family in results.families:
        for size in results.sizes:
            block = paper_block("table_II", family, size)
            for j, n in enumerate(N_VALUES):
                summary = results.get(rmb_config(n), family, size)
                if summary is None:
                    continue
                row: list[Any] = [family, size, n, summary.queries, summary.found]
                for parameter in PARAMETERS:
                    row += _compare(summary.value(parameter), None if block is None else block[parameter][j])
                table.rows.append(row)
    table.notes.append(f"Paper: {paper['source']}. {paper['note']}")
    return table


def our_table_iii(results: Results) -> dict[tuple[str, str], dict[str, np.ndarray]]:
    """Eqs. 5-6 on our Table II: ``{(family, size): {parameter: Ra, "average": Ra'}}``."""
    blocks = {}
    for family in results.families:
        for size in results.sizes:
            means = {p: [results.value(rmb_config(n), family, size, p) for n in N_VALUES] for p in PARAMETERS}
            if not any(math.isfinite(v) for v in means["expanded"]):
                continue
            blocks[(family, size)] = ranged_block(means)
    return blocks


def table_iii(results: Results) -> Table:
    """Table III: Eq. 5 ranged values (R = 1000) and their Eq. 6 average, ours beside the paper's."""
    paper = paper_values()["table_III"]
    columns, formats = _metric_header()
    columns = [c.replace("search cells", "Ra cells").replace("path cost", "Ra cost").replace("time (s)", "Ra time")
               for c in columns]
    columns += _compare_columns("Ra' average")
    table = Table("table_3", "Table III — Eq. 5 ranged values and Eq. 6 averages on our Table II",
                  ["family", "size", "n"] + columns + ["paper note"],
                  [None, None, "d"] + [".2f"] * 12 + [None])
    for (family, size), block in our_table_iii(results).items():
        printed = paper_block("table_III", family, size)
        flagged = set(printed.get("inconsistent", [])) if printed else set()
        for j, n in enumerate(N_VALUES):
            row: list[Any] = [family, size, n]
            for parameter in (*PARAMETERS, "average"):
                row += _compare(float(block[parameter][j]), None if printed is None else printed[parameter][j])
            row.append("printed rows " + ", ".join(sorted(flagged)) + " inconsistent" if flagged else None)
            table.rows.append(row)
        if printed and printed.get("note"):
            table.notes.append(f"Paper, {family} {size}: {printed['note']}.")
    table.notes.append(f"Paper: {paper['source']}.")
    return table


def selections(results: Results) -> dict[str, Selection]:
    """Eq. 7 on our Table III: per size, overall (mean of the per-size scores) and per family."""
    blocks = our_table_iii(results)
    chosen: dict[str, Selection] = {}
    for size in results.sizes:
        rows = {f: b["average"] for (f, s), b in blocks.items() if s == size}
        if rows:
            chosen[size] = optimal_rmb(rows)
    if chosen:
        per_size = [[sel.scores[n] for n in N_VALUES] for sel in chosen.values()]
        chosen["overall"] = optimal_rmb(per_size)
    for family in results.families:
        rows = {s: b["average"] for (f, s), b in blocks.items() if f == family}
        if rows:
            chosen[family] = optimal_rmb(rows)
    return chosen


def paper_selections() -> dict[str, Selection]:
    """Eq. 7 on the paper's printed Table III averages, scoped as :func:`selections`."""
    blocks = paper_values()["table_III"]["blocks"]
    chosen = {}
    for size in SIZES:
        chosen[size] = optimal_rmb({b["family"]: b["average"] for b in blocks if b["size"] == size})
    chosen["overall"] = optimal_rmb([[chosen[s].scores[n] for n in N_VALUES] for s in SIZES])
    for family in FAMILIES:
        chosen[family] = optimal_rmb({b["size"]: b["average"] for b in blocks if b["family"] == family})
    return chosen


def table_optimal(results: Results) -> Table:
    """The optimal RMB by Eq. 7: the scores per n and the argmin, ours and the paper's."""
    ours, paper = selections(results), paper_selections()
    table = Table("table_optimal_rmb", "Optimal RMB — Eq. 7 scores (mean of Eq. 6 averages) and the selected n",
                  ["scope", "source"] + [f"n = {n}" for n in N_VALUES] + ["selected n"],
                  [None, None] + [".2f"] * len(N_VALUES) + ["d"])
    for scope, selection in ours.items():
        for source, sel in (("ours", selection), ("paper", paper.get(scope))):
            if sel is None:
                continue
            table.rows.append([scope, source] + [sel.scores[n] for n in N_VALUES] + [sel.n])
    table.notes += [
        "Per size: the mean over the map types (q = 5) of the Eq. 6 averages; overall: the mean of the "
        "per-size scores; per family: the mean over its sizes.",
        "Paper rows: Eq. 7 applied to the paper's printed Table III averages (the paper prints no Eq. 7 "
        f"scores; it states n = {PAPER_OPTIMAL_N}: {paper_values()['table_III']['selected_note']}).",
    ]
    return table


def selected_n(results: Results) -> int | None:
    """The n Eq. 7 selects here overall (None when no RMB configuration ran)."""
    chosen = selections(results)
    return chosen["overall"].n if "overall" in chosen else None


def _proposed_configs(results: Results) -> list[tuple[str, str]]:
    """``(config, label)`` of the proposed model: the paper's n = 3, and ours if Eq. 7 differs."""
    out = []
    chosen = selected_n(results)
    if rmb_config(PAPER_OPTIMAL_N) in results.configs:
        label = f"RMB n = {PAPER_OPTIMAL_N} (the paper's optimum" + (", and Eq. 7's here)" if chosen == 3 else ")")
        out.append((rmb_config(PAPER_OPTIMAL_N), label))
    if chosen is not None and chosen != PAPER_OPTIMAL_N and rmb_config(chosen) in results.configs:
        out.append((rmb_config(chosen), f"RMB n = {chosen} (Eq. 7's optimum here)"))
    return out


def table_iv(results: Results) -> Table:
    """Table IV: every algorithm x size, with the average over the sizes."""
    paper = paper_values()["table_IV"]
    columns, formats = _metric_header()
    table = Table("table_4", "Table IV — all algorithms per map size, and the average over the sizes",
                  ["algorithm", "size", "queries", "found"] + columns, [None, None, "d", "d"] + formats)
    entries = [(c, ALGORITHM_LABELS[c], paper["rows"][c]) for c in BASELINES if c in results.configs]
    entries += [(c, label, paper["rows"]["proposed"] if c == rmb_config(PAPER_OPTIMAL_N) else None)
                for c, label in _proposed_configs(results)]
    for config, label, paper_row in entries:
        for size in (*results.sizes, "average"):
            row: list[Any] = [label, size]
            if size == "average":
                row += [results.queries(config), results.found(config)]
            else:
                row += [results.queries(config, size), results.found(config, size)]
            for parameter in PARAMETERS:
                per_size = results.per_size(config, parameter)
                ours = average_over_sizes(per_size) if size == "average" else per_size[size]
                printed = None if paper_row is None or size not in paper_row else paper_row[size][parameter]
                row += _compare(ours, printed)
            table.rows.append(row)
    missing = [c for c in BASELINES if c not in results.configs]
    if missing:
        table.notes.append(f"Not in the results: {', '.join(missing)}.")
    table.notes.append(f"Paper: {paper['source']}.")
    table.notes += [f"Paper: {note}." for note in paper["inconsistencies"]]
    return table


#: Relative differences of search cells that count as reproducing the paper (ours vs Table IV).
CLOSE_PERCENT, REPRODUCED_PERCENT = 1.0, 10.0
#: The configurations compared with Table IV's search cells, with the paper's row for each.
CELLS_VS_PAPER: tuple[tuple[str, str], ...] = (
    ("dijkstra", "dijkstra"), ("bfs", "bfs"), ("dfs", "dfs"), ("astar", "astar"),
    (rmb_config(PAPER_OPTIMAL_N), "proposed"),
)


def cells_verdict(ours: float, paper: float) -> str:
    """``"within 1 %"``, ``"within 10 %"`` or ``"not reproduced"``, by ``|ours - paper| / paper``.

    >>> cells_verdict(101.0, 100.0), cells_verdict(95.0, 100.0), cells_verdict(50.0, 100.0)
    ('within 1 %', 'within 10 %', 'not reproduced')
    """
    difference = abs(ours - paper) / paper * 100.0
    if difference <= CLOSE_PERCENT:
        return f"within {CLOSE_PERCENT:g} %"
    return f"within {REPRODUCED_PERCENT:g} %" if difference <= REPRODUCED_PERCENT else "not reproduced"


def table_cells_vs_paper(results: Results) -> Table:
    """Search cells per algorithm and size, ours against Table IV: which of the paper's counts we reproduce."""
    rows = paper_values()["table_IV"]["rows"]
    table = Table("table_cells_vs_paper", "Search cells per size, ours vs the paper's Table IV: what we reproduce",
                  ["algorithm", "size", "queries", "search cells (ours)", "search cells (paper)", "ours / paper",
                   "difference %", "reproduced"], [None, None, "d", ".2f", ".2f", ".3f", "+.2f", None])
    for config, key in CELLS_VS_PAPER:
        if config not in results.configs:
            continue
        for size in results.sizes:
            printed = rows[key].get(size)
            ours = results.size_mean(config, size, "expanded")
            if not printed or not math.isfinite(ours):
                continue
            paper = float(printed["expanded"])
            table.rows.append([rows[key]["label"] if key != "proposed" else f"RMB n = {PAPER_OPTIMAL_N}", size,
                               results.queries(config, size), ours, paper, ours / paper,
                               (ours - paper) / paper * 100.0, cells_verdict(ours, paper)])
    table.notes += [
        f"Reproduced: within {CLOSE_PERCENT:g} % or {REPRODUCED_PERCENT:g} % of the paper's per-size mean "
        "(|ours - paper| / paper). Dijkstra and BFS expand nearly every cell reachable before the goal, so "
        "their counts depend on the maps and queries alone, not on how a planner breaks ties.",
        f"Paper: {paper_values()['table_IV']['source']}.",
    ]
    return table


def table_impact(results: Results) -> Table:
    """Eq. 8 impact of every RMB configuration vs conventional A* (cells, cost, time)."""
    paper_values_ = paper_values()
    published = {
        "rmb_n1": {**paper_values_["table_I"]["reductions_percent"]},
        "rmb_n3": {
            "expanded": paper_values_["headline"]["expanded_reduction_percent"],
            "time_s": paper_values_["headline"]["time_s_reduction_percent"],
            "cost": None,
        },
    }
    columns, formats = _metric_header()
    chosen = selected_n(results)
    table = Table("table_impact", "Eq. 8 — reduction vs conventional A* (%, over the m sizes; positive = fewer)",
                  ["configuration", "n", "alpha", "Eq. 7 here"] + columns,
                  [None, "d", "g", None] + [".2f"] * 9)
    if "astar" not in results.configs:
        table.notes.append("Conventional A* (astar) is not in the results: no Eq. 8 impact.")
        return table
    for adaptive in (True, False):
        for n in N_VALUES:
            config = rmb_config(n, adaptive)
            if config not in results.configs:
                continue
            paper_row = published.get(config, {}) if adaptive else {}
            row: list[Any] = [config, n, 0.007 if adaptive else 0.0, "selected" if adaptive and n == chosen else None]
            for parameter in PARAMETERS:
                row += _compare(paired_impact(results, "astar", config, parameter), paper_row.get(parameter))
            table.rows.append(row)
    astar = paper_values_["table_IV"]["rows"]["astar"]["average"]
    proposed = paper_values_["table_IV"]["rows"]["proposed"]["average"]
    table.notes += [
        "Paper: n = 1 from the text after Table I; n = 3 from the abstract and Section IV-C (93.98 % cells, "
        "98.94 % time). The paper states no path-cost impact for n = 3; its Table IV averages give "
        f"{impact(astar['cost'], proposed['cost']):.2f} % (a longer path).",
    ]
    return table


def table_performance(results: Results) -> Table:
    """Eq. 9 performance percentages (Fig. 14) with the paper's maxima."""
    fig = paper_values()["fig_14"]
    maxima = fig["maxima_used"]
    columns = [c for p in PARAMETERS for c in _compare_columns(f"{short_label(p)} %")]
    table = Table("table_performance", "Eq. 9 — performance percentages (Fig. 14), using the paper's maxima",
                  ["algorithm"] + columns, [None] + [".2f"] * len(columns))
    entries = [(c, ALGORITHM_LABELS[c], fig["percent"][c]) for c in BASELINES if c in results.configs]
    entries += [(c, label, fig["percent"]["proposed"] if c == rmb_config(PAPER_OPTIMAL_N) else None)
                for c, label in _proposed_configs(results)]
    for config, label, paper_row in entries:
        row: list[Any] = [label]
        for parameter in PARAMETERS:
            per_size = [v for v in results.per_size(config, parameter).values() if math.isfinite(v)]
            ours = performance(per_size, maxima[parameter]) if per_size else math.nan
            row += _compare(ours, None if paper_row is None else paper_row[parameter])
        table.rows.append(row)
    table.notes += [
        "Maxima (the paper's, used for ours too): search cells {expanded}, path cost {cost}, time {time_s} s. "
        .format(**maxima) + fig["maxima_note"],
        "Our times are C++ search times; against the paper's 20 s maximum they are close to 0 %.",
    ] + [f"Paper, {item['algorithm']} {item['parameter']}: {item['note']}." for item in fig["inconsistent"]]
    return table


def table_alpha(results: Results) -> Table:
    """The adaptive cost measured: RMB with alpha 0.007 vs alpha 0, per n (averages over the sizes)."""
    table = Table("table_alpha", "Adaptive cost — RMB alpha 0.007 vs alpha 0 (mean over the sizes)",
                  ["n", "cells alpha 0.007", "cells alpha 0", "cells ratio", "cost alpha 0.007", "cost alpha 0",
                   "time alpha 0.007", "time alpha 0"],
                  ["d", ".2f", ".2f", ".4f", ".2f", ".2f", ".4g", ".4g"])
    for n in N_VALUES:
        adaptive, plain = rmb_config(n), rmb_config(n, adaptive=False)
        if adaptive not in results.configs or plain not in results.configs:
            continue
        values = {(c, p): average_over_sizes(results.per_size(c, p)) for c in (adaptive, plain) for p in PARAMETERS}
        plain_cells = values[(plain, "expanded")]
        ratio = values[(adaptive, "expanded")] / plain_cells if plain_cells else math.nan
        table.rows.append([n, values[(adaptive, "expanded")], values[(plain, "expanded")], ratio,
                           values[(adaptive, "cost")], values[(plain, "cost")],
                           values[(adaptive, "time_s")], values[(plain, "time_s")]])
    table.notes.append("The paper has no alpha = 0 runs; this table measures what Eqs. 2-3's adaptive term does.")
    return table


def all_tables(results: Results) -> list[Table]:
    """Every table of the report, in the report's order; an empty one says which configurations it needs."""
    tables = [table_i(results), table_ii(results), table_iii(results), table_optimal(results), table_iv(results),
              table_cells_vs_paper(results), table_impact(results), table_performance(results),
              table_alpha(results)]
    rmb = ", ".join(rmb_config(n) for n in N_VALUES)
    baselines = f"{', '.join(BASELINES)} or {rmb_config(PAPER_OPTIMAL_N)}"
    needs = {
        "table_1": "astar, rmb_n1 or rmb_n1_a0", "table_2": rmb, "table_3": rmb, "table_optimal_rmb": rmb,
        "table_4": baselines, "table_impact": f"astar and any of {rmb}", "table_performance": baselines,
        "table_cells_vs_paper": f"dijkstra, bfs, dfs, astar or {rmb_config(PAPER_OPTIMAL_N)}",
        "table_alpha": "an RMB configuration with both alphas (rmb_nK and rmb_nK_a0)",
    }
    for table in tables:
        if not table.rows and table.name in needs:
            table.notes.insert(0, f"No rows: this table needs {needs[table.name]}; the results hold "
                                  f"{', '.join(results.configs)}.")
    return tables


_short_label = short_label  # its name before the report's modules shared it
