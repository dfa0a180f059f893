"""The results of ``rmbcore reproduce`` for the report: configurations, the paper's numbers, loading.

Reads the experiment's on-disk contract (``OUT/results.sqlite``, see
:mod:`rmbcore.paper.report`) into per-(configuration, family, size) means
(:class:`Results`), and holds the paper's published values
(:func:`paper_values`) and the names of the experiment's configurations.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sqlite3
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from .datasets import FAMILIES, SIZES
from .experiment import CONFIGS
from .selection import impact

#: The paper's optimal motion block (Section IV-B-3).
PAPER_OPTIMAL_N = 3
#: The baselines of Table IV, in the paper's order.
BASELINES: tuple[str, ...] = ("dijkstra", "dfs", "bfs", "astar")
ALGORITHM_LABELS: dict[str, str] = {"dijkstra": "Dijkstra", "dfs": "DFS", "bfs": "BFS", "astar": "A*"}
#: The paper's family abbreviations (Figs. 9-12).
FAMILY_ABBREVIATIONS: dict[str, str] = {
    "alternating_gaps": "AG", "forest": "Fr", "bugtrap_forest": "BF", "gaps_and_forest": "GF", "mazes": "Mz",
}


#: Every configuration of the full experiment, named as the experiment names them.
EXPECTED_CONFIGS: tuple[str, ...] = tuple(c.name for c in CONFIGS)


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


def average_over_sizes(per_size: Mapping[str, float]) -> float:
    values = [v for v in per_size.values() if math.isfinite(v)]
    return float(np.mean(values)) if values else math.nan


def paired_impact(results: Results, conventional: str, proposed: str, parameter: str) -> float:
    """Eq. 8 over the sizes where both configurations have a value."""
    x = results.per_size(conventional, parameter)
    y = results.per_size(proposed, parameter)
    sizes = [s for s in results.sizes if math.isfinite(x[s]) and math.isfinite(y[s])]
    if not sizes or not any(x[s] for s in sizes):
        return math.nan
    return impact([x[s] for s in sizes], [y[s] for s in sizes])


def paper_block(table: str, family: str, size: str) -> dict[str, Any] | None:
    for block in paper_values()[table]["blocks"]:
        if block["family"] == family and block["size"] == size:
            return block
    return None


def protocol_of(results: Results) -> dict[str, Any]:
    try:
        protocol = json.loads(results.meta.get("protocol", "{}"))
    except json.JSONDecodeError:
        return {}
    return protocol if isinstance(protocol, dict) else {}


def rows_by_map(results: Results) -> dict[str, dict[str, dict[str, Any]]]:
    """``{map_id: {config: row}}`` for query 0 of every map."""
    by_map: dict[str, dict[str, dict[str, Any]]] = {}
    for row in results.rows:
        if row["query"] == 0:
            by_map.setdefault(row["map_id"], {})[row["config"]] = row
    return by_map


# The names these helpers had before they were shared by the report's modules.
_average_over_sizes, _paired_impact, _rows_by_map, _paper_block, _protocol = (
    average_over_sizes, paired_impact, rows_by_map, paper_block, protocol_of)
