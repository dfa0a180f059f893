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
* ``OUT/maps/<size>/<family>/<index:04d>.map`` (+ ``.scen``): the maps, which
  Figs. 8 and 13 re-plan to draw the searched cells.

:func:`write_report` writes ``OUT/report.md``, ``OUT/tables/<name>.md`` and
``.csv`` and ``OUT/figures/<name>.png``. The paper's numbers come from one data
file in the package, ``rmbcore/data/paper_values.json`` (:func:`paper_values`),
which also records where the paper disagrees with itself.

Aggregation, as the paper's tables imply: a (configuration, family, size) cell
is the mean over its queries (path cost over the queries where a path was
found); a size's value is the mean over the families; an "average" over sizes
is the mean of the m = 3 per-size values (Eq. 8's form, and Table IV's average
rows). Only queries that every configuration present in the database has run
are used, so that every comparison is between the same maps.
"""

from __future__ import annotations

import csv
import functools
import json
import math
import os
import sqlite3
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple
from urllib.parse import quote

import numpy as np
from numpy.typing import ArrayLike

from .datasets import FAMILIES, SIZES, map_path_for

#: Range of Eq. 5's ranged values.
R_RANGE = 1000.0
#: The motion-block sizes of the paper's experiment.
N_VALUES: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
#: The paper's optimal motion block (Section IV-B-3).
PAPER_OPTIMAL_N = 3
#: The p = 3 parameters of Eq. 6, as ``runs`` columns.
PARAMETERS: tuple[str, ...] = ("expanded", "cost", "time_s")
PARAMETER_LABELS: dict[str, str] = {"expanded": "search cells", "cost": "path cost", "time_s": "time (s)"}
#: The baselines of Table IV, in the paper's order.
BASELINES: tuple[str, ...] = ("dijkstra", "dfs", "bfs", "astar")
ALGORITHM_LABELS: dict[str, str] = {"dijkstra": "Dijkstra", "dfs": "DFS", "bfs": "BFS", "astar": "A*"}
#: The paper's family abbreviations (Figs. 9-12).
FAMILY_ABBREVIATIONS: dict[str, str] = {
    "alternating_gaps": "AG", "forest": "Fr", "bugtrap_forest": "BF", "gaps_and_forest": "GF", "mazes": "Mz",
}


def rmb_config(n: int, adaptive: bool = True) -> str:
    """The ``runs.config`` name of RMB A* with motion block ``n`` (alpha 0.007, or 0).

    >>> rmb_config(3), rmb_config(3, adaptive=False)
    ('rmb_n3', 'rmb_n3_a0')
    """
    return f"rmb_n{int(n)}" if adaptive else f"rmb_n{int(n)}_a0"


#: Every configuration of the full experiment.
EXPECTED_CONFIGS: tuple[str, ...] = (
    ("dijkstra", "bfs", "dfs", "astar")
    + tuple(rmb_config(n) for n in N_VALUES)
    + tuple(rmb_config(n, adaptive=False) for n in N_VALUES)
)


@functools.lru_cache(maxsize=1)
def paper_values() -> dict[str, Any]:
    """The paper's published numbers (``rmbcore/data/paper_values.json``), each with its source.

    Keys: ``table_I``, ``table_II``, ``table_III``, ``table_IV``, ``fig_7``,
    ``fig_13``, ``fig_14``, ``headline``, ``conventions``. Parameters are named
    as the ``runs`` columns (``expanded``, ``cost``, ``time_s``), sizes as
    ``261x261`` / ``462x261`` (261 rows x 462 columns) / ``462x462``.

    >>> paper_values()["headline"]["expanded_reduction_percent"]
    93.98
    """
    text = resources.files("rmbcore").joinpath("data", "paper_values.json").read_text(encoding="utf-8")
    return json.loads(text)


# ---------------------------------------------------------------------------------------------
# Eqs. 5-9
# ---------------------------------------------------------------------------------------------


def ranged(values: ArrayLike, R: float = R_RANGE) -> np.ndarray:
    """Eq. 5: bring ``values`` (one parameter's means over n) into ``[0, R]``.

    ``Ra_j = R * (A_j - min A) / (max A - min A)``. When every value is equal
    (max = min) the ranged values are 0. NaN entries (a motion block that was
    not run) stay NaN and do not take part in the min and max.

    >>> ranged([10.0, 20.0, 30.0]).tolist()
    [0.0, 500.0, 1000.0]
    >>> ranged([5.0, 5.0]).tolist()
    [0.0, 0.0]
    """
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"ranged() takes a 1-D sequence, got shape {array.shape}")
    result = np.full(array.shape, np.nan)
    finite = np.isfinite(array)
    if not finite.any():
        return result
    low, high = array[finite].min(), array[finite].max()
    result[finite] = 0.0 if high == low else R * (array[finite] - low) / (high - low)
    return result


def ranged_average(rows: ArrayLike) -> np.ndarray:
    """Eq. 6: the element-wise mean of the p ranged rows (p = 3: cells, cost, time).

    >>> ranged_average([[1000, 0], [0, 1000], [1000, 500]]).round(2).tolist()
    [666.67, 500.0]
    """
    array = np.asarray(rows, dtype=float)
    if array.ndim != 2 or array.shape[0] == 0:
        raise ValueError(f"ranged_average() takes p rows of equal length, got shape {array.shape}")
    return array.mean(axis=0)


class Selection(NamedTuple):
    """The outcome of Eq. 7: the selected motion block ``n`` and the score of each n."""

    n: int
    scores: dict[int, float]


def optimal_rmb(
    per_map_type_averages: Mapping[str, ArrayLike] | Sequence[ArrayLike],
    n_values: Sequence[int] = N_VALUES,
) -> Selection:
    """Eq. 7: the n whose Eq. 6 average, meaned over the q map types, is smallest.

    ``per_map_type_averages`` holds one Eq. 6 row per map type (q = 5 in the
    paper), as a mapping or a sequence; entry ``j`` of each row belongs to
    ``n_values[j]``. An n whose score is NaN (not run for some map type) is
    not selectable.

    >>> selection = optimal_rmb({"forest": [600, 100, 300], "mazes": [700, 200, 100]}, n_values=(1, 2, 3))
    >>> selection.n, selection.scores
    (2, {1: 650.0, 2: 150.0, 3: 200.0})
    """
    rows = list(per_map_type_averages.values()) if isinstance(per_map_type_averages, Mapping) else list(
        per_map_type_averages
    )
    array = np.asarray(rows, dtype=float)
    if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] != len(n_values):
        raise ValueError(
            f"optimal_rmb() takes q rows of {len(n_values)} values (one per n in {tuple(n_values)}), "
            f"got shape {array.shape}"
        )
    scores = array.mean(axis=0)
    if not np.isfinite(scores).any():
        raise ValueError("optimal_rmb(): no motion block has a score for every map type")
    best = int(np.nanargmin(np.where(np.isfinite(scores), scores, np.nan)))
    return Selection(int(n_values[best]), {int(n): float(s) for n, s in zip(n_values, scores)})


def impact(conventional: ArrayLike, proposed: ArrayLike) -> float:
    """Eq. 8: percentage reduction of the mean over the m sizes, conventional -> proposed.

    ``IE = (mean(x) - mean(y)) / mean(x) * 100``; positive means the proposed
    value is smaller. A scalar is a single size.

    >>> round(impact([46878.88], [2824.45]), 2)  # Table IV averages: A* vs proposed
    93.98
    """
    x = np.atleast_1d(np.asarray(conventional, dtype=float))
    y = np.atleast_1d(np.asarray(proposed, dtype=float))
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"impact() needs the same sizes on both sides, got {x.shape} and {y.shape}")
    mean_x = float(x.mean())
    if mean_x == 0:
        raise ValueError("impact(): the conventional mean is 0; the reduction is undefined")
    return (mean_x - float(y.mean())) / mean_x * 100.0


def performance(values: ArrayLike, maximum: float) -> float:
    """Eq. 9: the mean of the per-size values as a percentage of ``maximum``.

    >>> round(performance([43440.25, 73496.51, 137696.72], 133654.33), 2)  # Dijkstra cells, Fig. 14
    63.51
    """
    if not maximum > 0:
        raise ValueError(f"performance(): the maximum must be > 0, got {maximum!r}")
    return float(np.mean(np.atleast_1d(np.asarray(values, dtype=float)))) / float(maximum) * 100.0


# ---------------------------------------------------------------------------------------------
# Loading the results
# ---------------------------------------------------------------------------------------------

_REQUIRED_COLUMNS = (
    "config", "algorithm", "n", "alpha", "diagonal", "family", "size", "map_id", "query", "status",
    "cost", "expanded", "time_s", "optimal_cost", "start_row", "start_col", "goal_row", "goal_col",
)


@dataclass(frozen=True)
class Summary:
    """Means of one (configuration, family, size) cell of the results.

    ``queries`` rows in all, ``found`` of them with a path; ``expanded`` and
    ``time_s`` are means over all rows, ``cost`` over the found ones (NaN
    when none), ``cost_over_optimal`` the mean of cost / optimal cost over the
    found rows that have an optimal cost.
    """

    queries: int
    found: int
    expanded: float
    cost: float
    time_s: float
    cost_over_optimal: float

    def value(self, parameter: str) -> float:
        return float(getattr(self, parameter))


@dataclass
class Results:
    """The runs of one results folder, reduced to per-(config, family, size) :class:`Summary`."""

    out_dir: Path
    db_path: Path
    meta: dict[str, str]
    rows: list[dict[str, Any]] = field(repr=False)
    summaries: dict[tuple[str, str, str], Summary] = field(repr=False)
    configs: list[str]
    families: list[str]
    sizes: list[str]
    total_queries: int
    dropped_queries: int

    def get(self, config: str, family: str, size: str) -> Summary | None:
        return self.summaries.get((config, family, size))

    def value(self, config: str, family: str, size: str, parameter: str) -> float:
        summary = self.get(config, family, size)
        return math.nan if summary is None else summary.value(parameter)

    def size_mean(self, config: str, size: str, parameter: str) -> float:
        """Mean over the families of ``config``'s per-family means at ``size`` (NaN if none)."""
        values = [self.value(config, f, size, parameter) for f in self.families]
        values = [v for v in values if math.isfinite(v)]
        return float(np.mean(values)) if values else math.nan

    def per_size(self, config: str, parameter: str) -> dict[str, float]:
        return {size: self.size_mean(config, size, parameter) for size in self.sizes}

    def queries(self, config: str, size: str | None = None) -> int:
        return sum(s.queries for (c, _, z), s in self.summaries.items() if c == config and size in (None, z))

    def found(self, config: str, size: str | None = None) -> int:
        return sum(s.found for (c, _, z), s in self.summaries.items() if c == config and size in (None, z))


def _ordered(present: Iterable[str], known: Sequence[str]) -> list[str]:
    present = set(present)
    return [k for k in known if k in present] + sorted(present - set(known))


def _summarize(rows: Sequence[Mapping[str, Any]]) -> Summary:
    expanded = [r["expanded"] for r in rows if r["expanded"] is not None]
    times = [r["time_s"] for r in rows if r["time_s"] is not None]
    found = [r for r in rows if r["status"] == "found" and r["cost"] is not None]
    ratios = [r["cost"] / r["optimal_cost"] for r in found if r["optimal_cost"] and r["optimal_cost"] > 0]
    return Summary(
        queries=len(rows),
        found=len(found),
        expanded=float(np.mean(expanded)) if expanded else math.nan,
        cost=float(np.mean([r["cost"] for r in found])) if found else math.nan,
        time_s=float(np.mean(times)) if times else math.nan,
        cost_over_optimal=float(np.mean(ratios)) if ratios else math.nan,
    )


def load_results(out_dir: str | os.PathLike[str]) -> Results:
    """Read ``OUT/results.sqlite`` (read-only) into per-(config, family, size) means.

    Only the queries (``map_id``, ``query``) that every configuration present
    has run are kept (an interrupted run leaves some half done); how many
    were left out is ``dropped_queries``.

    Raises
    ------
    FileNotFoundError
        There is no ``results.sqlite`` in ``out_dir``.
    ValueError
        The file is not a results database (no ``runs`` table, missing
        columns) or holds no runs; the message names the file.
    """
    out_dir = Path(out_dir)
    db_path = out_dir / "results.sqlite"
    if not db_path.is_file():
        raise FileNotFoundError(
            f"no results database at {db_path} (run 'rmbcore reproduce --out {out_dir}' first)"
        )
    try:
        connection = sqlite3.connect(f"file:{quote(str(db_path.resolve()))}?mode=ro", uri=True)
    except sqlite3.Error as error:
        raise ValueError(f"{db_path}: cannot open the results database: {error}") from None
    try:
        connection.row_factory = sqlite3.Row
        tables = {r[0] for r in connection.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if "runs" not in tables:
            raise ValueError(f"{db_path}: not a results database (no 'runs' table; tables: {sorted(tables)})")
        columns = {r[1] for r in connection.execute("PRAGMA table_info(runs)")}
        missing = [c for c in _REQUIRED_COLUMNS if c not in columns]
        if missing:
            raise ValueError(f"{db_path}: the runs table lacks the columns {', '.join(missing)}")
        rows = [dict(r) for r in connection.execute("SELECT * FROM runs")]
        meta = {}
        if "meta" in tables:
            meta = {str(k): str(v) for k, v in connection.execute("SELECT key, value FROM meta")}
    except sqlite3.DatabaseError as error:
        raise ValueError(f"{db_path}: cannot read the results database: {error}") from None
    finally:
        connection.close()
    if not rows:
        raise ValueError(f"{db_path}: the runs table holds no rows")

    configs = _ordered((r["config"] for r in rows), EXPECTED_CONFIGS)
    by_query: dict[tuple[str, int], set[str]] = {}
    for r in rows:
        by_query.setdefault((r["map_id"], r["query"]), set()).add(r["config"])
    complete = {key for key, done in by_query.items() if len(done) == len(configs)}
    used = [r for r in rows if (r["map_id"], r["query"]) in complete] if complete else rows
    dropped = len(by_query) - len(complete) if complete else 0

    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for r in used:
        groups.setdefault((r["config"], r["family"], r["size"]), []).append(r)
    return Results(
        out_dir=out_dir,
        db_path=db_path,
        meta=meta,
        rows=used,
        summaries={key: _summarize(group) for key, group in groups.items()},
        configs=configs,
        families=_ordered((r["family"] for r in used), FAMILIES),
        sizes=_ordered((r["size"] for r in used), SIZES),
        total_queries=len(by_query),
        dropped_queries=dropped,
    )


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------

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


def _short_label(parameter: str) -> str:
    """``"search cells"``, ``"path cost"``, ``"time"``."""
    return PARAMETER_LABELS[parameter].replace(" (s)", "")


def _metric_header(parameters: Sequence[str] = PARAMETERS) -> tuple[list[str], list[str | None]]:
    columns: list[str] = []
    formats: list[str | None] = []
    for parameter in parameters:
        columns += _compare_columns(PARAMETER_LABELS[parameter])
        formats += [_FORMATS[parameter]] * 3
    return columns, formats


def _average_over_sizes(per_size: Mapping[str, float]) -> float:
    values = [v for v in per_size.values() if math.isfinite(v)]
    return float(np.mean(values)) if values else math.nan


def _paired_impact(results: Results, conventional: str, proposed: str, parameter: str) -> float:
    """Eq. 8 over the sizes where both configurations have a value."""
    x = results.per_size(conventional, parameter)
    y = results.per_size(proposed, parameter)
    sizes = [s for s in results.sizes if math.isfinite(x[s]) and math.isfinite(y[s])]
    if not sizes or not any(x[s] for s in sizes):
        return math.nan
    return impact([x[s] for s in sizes], [y[s] for s in sizes])


def _paper_block(table: str, family: str, size: str) -> dict[str, Any] | None:
    for block in paper_values()[table]["blocks"]:
        if block["family"] == family and block["size"] == size:
            return block
    return None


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
            ours = _average_over_sizes(results.per_size(config, parameter))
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
                    ours = _paired_impact(results, "astar", config, parameter)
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
            block = _paper_block("table_II", family, size)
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
            block = {p: ranged(means[p]) for p in PARAMETERS}
            block["average"] = ranged_average([block[p] for p in PARAMETERS])
            blocks[(family, size)] = block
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
        printed = _paper_block("table_III", family, size)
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
                ours = _average_over_sizes(per_size) if size == "average" else per_size[size]
                printed = None if paper_row is None or size not in paper_row else paper_row[size][parameter]
                row += _compare(ours, printed)
            table.rows.append(row)
    missing = [c for c in BASELINES if c not in results.configs]
    if missing:
        table.notes.append(f"Not in the results: {', '.join(missing)}.")
    table.notes.append(f"Paper: {paper['source']}.")
    table.notes += [f"Paper: {note}." for note in paper["inconsistencies"]]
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
                row += _compare(_paired_impact(results, "astar", config, parameter), paper_row.get(parameter))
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
    columns = [c for p in PARAMETERS for c in _compare_columns(f"{_short_label(p)} %")]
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
        values = {(c, p): _average_over_sizes(results.per_size(c, p)) for c in (adaptive, plain) for p in PARAMETERS}
        plain_cells = values[(plain, "expanded")]
        ratio = values[(adaptive, "expanded")] / plain_cells if plain_cells else math.nan
        table.rows.append([n, values[(adaptive, "expanded")], values[(plain, "expanded")], ratio,
                           values[(adaptive, "cost")], values[(plain, "cost")],
                           values[(adaptive, "time_s")], values[(plain, "time_s")]])
    table.notes.append("The paper has no alpha = 0 runs; this table measures what Eqs. 2-3's adaptive term does.")
    return table


def all_tables(results: Results) -> list[Table]:
    """Every table of the report, in the report's order."""
    return [table_i(results), table_ii(results), table_iii(results), table_optimal(results), table_iv(results),
            table_impact(results), table_performance(results), table_alpha(results)]


# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------

#: Families drawn in Fig. 8, per size, as in the paper (a: bugtrap_forest, b: gaps_and_forest, c: mazes).
FIG8_FAMILIES: dict[str, str] = {"261x261": "bugtrap_forest", "462x261": "gaps_and_forest", "462x462": "mazes"}



def _new_figure(width: float, height: float, top_in: float = 0.75, bottom_in: float = 0.45, **adjust: float) -> Any:
    # A bare Figure renders with Agg on savefig, whatever pyplot's backend is, and is never shown.
    # Fixed margins (in inches, so a one-row figure keeps room for its titles) rather than a layout
    # engine: constrained layout costs more than the drawing.
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height))
    figure.subplots_adjust(**{"left": 0.06, "right": 0.98, "bottom": bottom_in / height, "top": 1 - top_in / height,
                              "wspace": 0.25, "hspace": 0.45, **adjust})
    return figure


def _protocol(results: Results) -> dict[str, Any]:
    try:
        protocol = json.loads(results.meta.get("protocol", "{}"))
    except json.JSONDecodeError:
        return {}
    return protocol if isinstance(protocol, dict) else {}


def _rows_by_map(results: Results) -> dict[str, dict[str, dict[str, Any]]]:
    """``{map_id: {config: row}}`` for query 0 of every map."""
    by_map: dict[str, dict[str, dict[str, Any]]] = {}
    for row in results.rows:
        if row["query"] == 0:
            by_map.setdefault(row["map_id"], {})[row["config"]] = row
    return by_map


def _pick_map(results: Results, size: str, configs: Sequence[str], family: str | None = None) -> str | None:
    """A typical map of ``size``: the one with the median search cells of ``configs[0]``.

    Candidates are the maps that every config ran and whose map file exists,
    of ``family`` when it has any (else of every family); ties go to the
    lowest map id. A typical map rather than the first shows what the tables
    average.
    """
    by_map = _rows_by_map(results)
    candidates = [m for m, rows in by_map.items()
                  if all(c in rows for c in configs) and rows[configs[0]]["size"] == size]
    of_family = [m for m in candidates if by_map[m][configs[0]]["family"] == family]
    candidates = sorted(m for m in (of_family or candidates) if map_path_for(results.out_dir, m).is_file())
    if not candidates:
        return None
    median = float(np.median([by_map[m][configs[0]]["expanded"] for m in candidates]))
    return min(candidates, key=lambda m: (abs(by_map[m][configs[0]]["expanded"] - median), m))


class _Replanner:
    """Re-plans stored queries with ``record_expanded=True`` and notes where they disagree with the DB."""

    def __init__(self, results: Results) -> None:
        self.results = results
        protocol = _protocol(results)
        self.complete = bool(protocol.get("complete", True))
        self.heuristic = str(protocol.get("heuristic", "euclidean"))
        self.mismatches: list[str] = []
        self._grids: dict[str, np.ndarray] = {}

    def grid(self, map_id: str) -> np.ndarray:
        from .movingai import read_map

        if map_id not in self._grids:
            self._grids[map_id] = read_map(map_path_for(self.results.out_dir, map_id))
        return self._grids[map_id]

    def plan(self, row: Mapping[str, Any]) -> Any:
        from ._planning import plan

        result = plan(self.grid(row["map_id"]), (row["start_row"], row["start_col"]),
                      (row["goal_row"], row["goal_col"]), algorithm=row["algorithm"], n=int(row["n"]),
                      alpha=float(row["alpha"]), diagonal=row["diagonal"], complete=self.complete,
                      heuristic=self.heuristic, record_expanded=True)
        if result.expanded != row["expanded"] or result.status != row["status"]:
            self.mismatches.append(
                f"{row['config']} on {row['map_id']}: re-planned {result.status} with {result.expanded} "
                f"search cells, the database has {row['status']} with {row['expanded']}"
            )
        return result


def _caption(expanded: float, cost: float | None, time_s: float) -> str:
    cost_text = "—" if cost is None or not math.isfinite(cost) else f"{cost:.0f}"
    return f"CS: {expanded:.0f}; PC: {cost_text}; TC: {time_s:.3g}s"


def _draw(ax: Any, grid: np.ndarray, result: Any, title: str, scale: float) -> None:
    from .plot import plot_result

    plot_result(grid, result, ax=ax, title=title, legend=False, path_width=1.2 * scale, marker_size=5 * scale)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("")
    ax.set_ylabel("")
    ax.title.set_fontsize(7)


def figure_8(results: Results, replanner: _Replanner, path: Path) -> str | None:
    """Fig. 8: one map per size, RMB n = 1..6 (path red, searched cells cyan, start green, goal blue)."""
    configs = [rmb_config(n) for n in N_VALUES if rmb_config(n) in results.configs]
    if not configs:
        return "Fig. 8 needs RMB runs (rmb_n1..rmb_n6); none are in the results."
    # The map is picked by A*'s search cells when A* ran (as Fig. 13), so both show a typical map.
    typical = ["astar"] if "astar" in results.configs else []
    by_map = _rows_by_map(results)
    picked = []
    for size in results.sizes:
        map_id = _pick_map(results, size, typical + configs, FIG8_FAMILIES.get(size))
        if map_id is not None:
            picked.append((size, map_id))
    if not picked:
        return f"Fig. 8 needs the map files under {results.out_dir / 'maps'}; none were found for the RMB runs."
    figure = _new_figure(2.4 * len(configs), 2.4 * len(picked) + 0.6, top_in=0.9, bottom_in=0.1, left=0.02,
                         hspace=0.3, wspace=0.1)
    axes = figure.subplots(len(picked), len(configs), squeeze=False)
    for i, (_, map_id) in enumerate(picked):
        for j, config in enumerate(configs):
            row = by_map[map_id][config]
            result = replanner.plan(row)
            title = f"{map_id}, n = {row['n']}\n" + _caption(row["expanded"], row["cost"], row["time_s"])
            _draw(axes[i][j], replanner.grid(map_id), result, title, 0.5)
    figure.suptitle("Fig. 8 — RMB A* (alpha 0.007), n = 1..6, on the map with the median A* search cells of the "
                    "paper's map type for each size; cyan = searched cells, red = path", fontsize=9)
    figure.savefig(path, dpi=110)
    return None


def _grouped_bars(ax: Any, families: Sequence[str], series: Mapping[int, Sequence[float]], log: bool) -> None:
    width = 0.8 / max(1, len(series))
    x = np.arange(len(families))
    for k, (n, values) in enumerate(series.items()):
        ax.bar(x + (k - (len(series) - 1) / 2) * width, values, width, label=f"n = {n}")
    ax.set_xticks(x, [FAMILY_ABBREVIATIONS.get(f, f) for f in families])
    if log:
        ax.set_yscale("log")
    ax.tick_params(labelsize=7)


def _legend_above(figure: Any, ax: Any) -> None:
    # One legend for the figure, under the title, where it hides no bar.
    handles, labels = ax.get_legend_handles_labels()
    figure.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=7, frameon=False,
                  bbox_to_anchor=(0.5, 1 - 0.35 / figure.get_figheight()))


def _cost_limits(ax: Any, values: Iterable[float]) -> None:
    finite = [v for v in values if math.isfinite(v)]
    if finite:
        ax.set_ylim(0.97 * min(finite), 1.02 * max(finite))


def figure_9_11(results: Results, size: str, path: Path, number: int) -> None:
    """Figs. 9-11: per-family bars of cells, cost and time vs n for one size; ours above, the paper's below."""
    figure = _new_figure(12, 6.8, top_in=0.95)
    axes = figure.subplots(2, 3, squeeze=False)
    for j, parameter in enumerate(PARAMETERS):
        ours = {n: [results.value(rmb_config(n), f, size, parameter) for f in results.families] for n in N_VALUES
                if rmb_config(n) in results.configs}
        blocks = {f: _paper_block("table_II", f, size) for f in FAMILIES}
        paper = {n: [block[parameter][n - 1] if block else math.nan for block in blocks.values()] for n in N_VALUES}
        for i, (source, families, series) in enumerate((("ours", results.families, ours),
                                                         ("paper", FAMILIES, paper))):
            ax = axes[i][j]
            _grouped_bars(ax, families, series, log=parameter != "cost")
            if parameter == "cost":
                _cost_limits(ax, [v for values in series.values() for v in values])
            ax.set_title(f"{source}: {PARAMETER_LABELS[parameter]}", fontsize=8)
    _legend_above(figure, axes[0][0])
    missing = [f for f in FAMILIES if _paper_block("table_II", f, size) is None]
    note = f" (paper: no Table II block for {', '.join(missing)})" if missing else ""
    figure.suptitle(f"Fig. {number} — RMB A* per map type, size {size}{note}; "
                    "AG alternating_gaps, Fr forest, BF bugtrap_forest, GF gaps_and_forest, Mz mazes", fontsize=9)
    figure.savefig(path, dpi=110)


def figure_12(results: Results, path: Path) -> None:
    """Fig. 12: the Eq. 6 averages per n, per family and size, with the Eq. 7 mean; ours above, the paper's below."""
    ours_blocks, ours_sel, paper_sel = our_table_iii(results), selections(results), paper_selections()
    figure = _new_figure(12, 6.8, top_in=0.95)
    axes = figure.subplots(2, len(SIZES), squeeze=False)
    for j, size in enumerate(SIZES):
        ours = {f: list(b["average"]) for (f, s), b in ours_blocks.items() if s == size}
        paper = {f: (_paper_block("table_III", f, size) or {}).get("average", [math.nan] * 6) for f in FAMILIES}
        for i, (source, rows, selection) in enumerate((("ours", ours, ours_sel.get(size)),
                                                       ("paper", paper, paper_sel[size]))):
            ax = axes[i][j]
            series = {n: [rows[f][n - 1] for f in rows] for n in N_VALUES}
            _grouped_bars(ax, list(rows), series, log=False)
            chosen = f", Eq. 7: n = {selection.n}" if selection else ""
            ax.set_title(f"{source}: {size}{chosen}", fontsize=8)
            ax.set_ylim(0, 1050)
    _legend_above(figure, axes[0][0])
    figure.suptitle("Fig. 12 — Eq. 6 ranged averages Ra' per n (lower is better)", fontsize=9)
    figure.savefig(path, dpi=110)


def figure_13(results: Results, replanner: _Replanner, path: Path) -> str | None:
    """Fig. 13: one map, the five algorithms side by side, with CS / PC / TC captions (ours, then the paper's)."""
    chosen = selected_n(results) or PAPER_OPTIMAL_N
    proposed = rmb_config(chosen)
    configs = [c for c in ("dijkstra", "bfs", "dfs", "astar", proposed) if c in results.configs]
    panels = dict(zip(("dijkstra", "bfs", "dfs", "astar", proposed), "bcdef"))
    by_astar = (["astar"] if "astar" in configs else []) + configs
    if len(configs) < 2:
        return "Fig. 13 needs at least two of dijkstra, bfs, dfs, astar and the selected RMB in the results."
    map_id = None
    for size in reversed(results.sizes):
        map_id = _pick_map(results, size, by_astar)
        if map_id:
            break
    if map_id is None:
        return f"Fig. 13 needs the map files under {results.out_dir / 'maps'}; none were found."
    rows = _rows_by_map(results)[map_id]
    paper = paper_values()["fig_13"]["panels"]
    grid = replanner.grid(map_id)
    figure = _new_figure(12, 9, top_in=1.15, bottom_in=0.1, hspace=0.42)
    axes = figure.subplots(2, 3, squeeze=False).ravel()
    first = rows[configs[0]]
    from .plot import plot_result

    plot_result(grid, None, ax=axes[0], legend=False,
                title=f"(a) {map_id}: {grid.size} cells, {int((~grid).sum())} free")
    axes[0].set_xticks([])
    axes[0].set_yticks([])
    axes[0].set_xlabel("")
    axes[0].set_ylabel("")
    axes[0].plot([first["start_col"]], [first["start_row"]], "o", color="green", markersize=6)
    axes[0].plot([first["goal_col"]], [first["goal_row"]], "o", color="blue", markersize=6)
    for k, config in enumerate(configs, start=1):
        row = rows[config]
        key = "proposed" if config.startswith("rmb") else config
        label = ALGORITHM_LABELS.get(config, f"RMB n = {row['n']}")
        printed = paper.get(key, {})
        title = (f"({panels[config]}) {label}\nours  " + _caption(row["expanded"], row["cost"], row["time_s"])
                 + ("\npaper " + _caption(printed["expanded"], printed["cost"], printed["time_s"]) if printed else ""))
        _draw(axes[k], grid, replanner.plan(row), title, 0.8)
        axes[k].title.set_fontsize(8)
    for ax in axes[len(configs) + 1:]:
        ax.set_axis_off()
    axes[0].title.set_fontsize(8)
    figure.suptitle(f"Fig. 13 — the algorithms on the {map_id.split('/')[0]} map with the median A* search cells "
                    "(CS search cells, PC path cost, TC time; the paper's on its own 461 x 461 map)", fontsize=9)
    figure.savefig(path, dpi=110)
    return None


def figure_14(performance_table: Table, path: Path) -> None:
    """Fig. 14: Eq. 9 performance percentages, ours beside the paper's."""
    figure = _new_figure(12, 4.2, top_in=0.6, bottom_in=0.8)
    axes = figure.subplots(1, 3, squeeze=False)[0]
    labels = performance_table.column("algorithm")
    fig14_maxima = paper_values()["fig_14"]["maxima_used"]
    x = np.arange(len(labels))
    for ax, parameter in zip(axes, PARAMETERS):
        base = _short_label(parameter)
        ours = performance_table.column(f"{base} % (ours)")
        paper = performance_table.column(f"{base} % (paper)")
        ax.bar(x - 0.2, ours, 0.4, label="ours")
        ax.bar(x + 0.2, [v if math.isfinite(v) else 0 for v in paper], 0.4, label="paper")
        ax.set_xticks(x, [label.split(" (")[0] for label in labels], fontsize=7, rotation=20)
        ax.set_title(f"{base} (% of the paper's maximum, {fig14_maxima[parameter]:g})", fontsize=8)
    axes[0].legend(fontsize=7)
    figure.suptitle("Fig. 14 — Eq. 9 performance (lower is better)", fontsize=9)
    figure.savefig(path, dpi=110)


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


def _missing_section(results: Results, replanner: _Replanner, skipped: Sequence[str]) -> list[str]:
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
    full = {"261x261": 800, "462x261": 400, "462x462": 200}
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
                cells, cost, time_s = (_paired_impact(results, "astar", config, p) for p in PARAMETERS)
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
            a = _average_over_sizes(results.per_size(adaptive, "expanded"))
            b = _average_over_sizes(results.per_size(plain, "expanded"))
            changes.append(f"n = {n}: {a:.1f} vs {b:.1f} ({_percent_change(a, b)})")
        text = ("**What alpha does.** Mean search cells with alpha = 0.007 vs alpha = 0 (same n, same maps): "
                + "; ".join(changes) + ". (Eqs. 2-3 are read additively, SPEC section 3: alpha * h(q) is added "
                "to g at every step, so it accumulates along a path.)")
        if "astar" in results.configs and "rmb_n1_a0" in results.configs:
            by_map = _rows_by_map(results)
            same = [m for m, r in by_map.items() if "astar" in r and "rmb_n1_a0" in r
                    and r["astar"]["expanded"] == r["rmb_n1_a0"]["expanded"]]
            both = [m for m, r in by_map.items() if "astar" in r and "rmb_n1_a0" in r]
            text += (f" RMB n = 1 with alpha = 0 expands exactly as many cells as conventional A* on {len(same)} "
                     f"of {len(both)} maps.")
        if "astar" in results.configs and "rmb_n1" in results.configs:
            text += (f" At n = 1, alpha = 0.007 vs conventional A* (Eq. 8): search cells "
                     f"{_reduction(_paired_impact(results, 'astar', 'rmb_n1', 'expanded'))} (the paper: reduced "
                     f"by {paper['table_I']['reductions_percent']['expanded']} %).")
        out.append(text)
    timing = []
    for config, paper_row in (("astar", paper["table_IV"]["rows"]["astar"]),
                              (rmb_config(PAPER_OPTIMAL_N), paper["table_IV"]["rows"]["proposed"])):
        if config in results.configs:
            ours = _average_over_sizes(results.per_size(config, "time_s"))
            printed = paper_row["average"]["time_s"]
            timing.append(f"{config} {ours * 1e3:.3f} ms vs the paper's {printed} s "
                          f"(the paper's is {printed / ours:.0f} times longer)" if ours > 0 else config)
    if timing:
        text = "**Time.** Times here are the search alone, measured in C++ (steady_clock): " + "; ".join(timing) + "."
        if "astar" in results.configs and rmb_config(PAPER_OPTIMAL_N) in results.configs:
            ours_ratio = (_average_over_sizes(results.per_size("astar", "time_s"))
                          / _average_over_sizes(results.per_size(rmb_config(PAPER_OPTIMAL_N), "time_s")))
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
    if "astar" in results.configs:
        compared = []
        for size in results.sizes:
            printed = paper["table_IV"]["rows"]["astar"].get(size)
            if printed:
                ours = results.size_mean("astar", size, "expanded")
                compared.append(f"{size}: {ours:.0f} vs {printed['expanded']:.0f}")
        if compared:
            out.append("**Conventional A* search cells per size, ours vs the paper's Table IV** (the baseline of "
                       "every reduction): " + "; ".join(compared) + ".")
    out.append("**The paper's own numbers.** " + " ".join(
        [paper["table_II"]["note"], *(n + "." for n in paper["table_IV"]["inconsistencies"]),
         *(f"Fig. 14 {i['algorithm']} {i['parameter']}: {i['note']}." for i in paper["fig_14"]["inconsistent"]),
         paper["fig_14"]["maxima_note"]]))
    return out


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

    Reads ``OUT/results.sqlite`` read-only and the maps under ``OUT/maps``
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
    from . import __version__

    results = load_results(out_dir)
    out = Path(out_dir)
    tables_dir, figures_dir = out / "tables", out / "figures"
    figures_dir.mkdir(parents=True, exist_ok=True)
    tables = all_tables(results)
    for table in tables:
        table.write(tables_dir)
    by_name = {t.name: t for t in tables}

    replanner = _Replanner(results)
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
        "(from `rmbcore/data/paper_values.json`). Written by `rmbcore.report.write_report` "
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


__all__ = [
    "EXPECTED_CONFIGS",
    "N_VALUES",
    "PARAMETERS",
    "Results",
    "Selection",
    "Summary",
    "Table",
    "impact",
    "load_results",
    "optimal_rmb",
    "paper_values",
    "performance",
    "ranged",
    "ranged_average",
    "rmb_config",
    "selections",
    "write_report",
]
