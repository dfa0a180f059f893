"""The report's figures: Figs. 8-14 of the paper, ours beside the paper's (matplotlib, Agg, PNG).

Figs. 8 and 13 re-plan stored queries on the maps under ``OUT/maps`` to draw
the searched cells; a re-plan that disagrees with the database is noted. A
map that is not exported there (``rmbcore reproduce`` writes none without
``--export-maps``) is rebuilt from the dataset the run recorded in its
``map_source`` meta row (:func:`map_available`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .datasets import FAMILIES, SIZES, map_path_for, prepared_map
from .experiment import rmb_config
from .report_data import (
    ALGORITHM_LABELS,
    FAMILY_ABBREVIATIONS,
    PAPER_OPTIMAL_N,
    Results,
    paper_block,
    paper_values,
    protocol_of,
    rows_by_map,
)
from .report_tables import Table, our_table_iii, paper_selections, selected_n, selections, short_label
from .selection import N_VALUES, PARAMETER_LABELS, PARAMETERS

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


def _map_source(results: Results) -> dict[str, Any] | None:
    """The run's ``map_source`` meta row (the arguments of ``prepared_map``) when its maps can be rebuilt."""
    try:
        recorded = json.loads(results.meta.get("map_source", "null"))
    except json.JSONDecodeError:
        return None
    if not isinstance(recorded, dict) or not {"source", "split", "seed"} <= set(recorded):
        return None
    source = recorded["source"]
    if source is not None and not Path(str(source)).is_dir():
        return None  # the dataset is not here (another machine, moved)
    return recorded


def map_available(results: Results, map_id: str) -> bool:
    """Whether the map ``map_id`` can be drawn: its ``OUT/maps`` file exists, or the run's dataset is here."""
    return map_path_for(results.out_dir, map_id).is_file() or _map_source(results) is not None


def _pick_map(results: Results, size: str, configs: Sequence[str], family: str | None = None) -> str | None:
    """A typical map of ``size``: the one with the median search cells of ``configs[0]``.

    Candidates are the maps that every config ran and that can be drawn (:func:`map_available`),
    of ``family`` when it has any (else of every family); ties go to the
    lowest map id. A typical map rather than the first shows what the tables
    average.
    """
    by_map = rows_by_map(results)
    candidates = [m for m, rows in by_map.items()
                  if all(c in rows for c in configs) and rows[configs[0]]["size"] == size]
    of_family = [m for m in candidates if by_map[m][configs[0]]["family"] == family]
    candidates = sorted(m for m in (of_family or candidates) if map_available(results, m))
    if not candidates:
        return None
    median = float(np.median([by_map[m][configs[0]]["expanded"] for m in candidates]))
    return min(candidates, key=lambda m: (abs(by_map[m][configs[0]]["expanded"] - median), m))


class Replanner:
    """Re-plans stored queries with ``record_expanded=True`` and notes where they disagree with the DB."""

    def __init__(self, results: Results) -> None:
        self.results = results
        protocol = protocol_of(results)
        self.complete = bool(protocol.get("complete", True))
        self.heuristic = str(protocol.get("heuristic", "euclidean"))
        self.mismatches: list[str] = []
        self._grids: dict[str, np.ndarray] = {}

    def grid(self, map_id: str) -> np.ndarray:
        """The map's file under ``OUT/maps`` if there is one, else the map rebuilt from the run's dataset."""
        from ..maps.movingai import read_map

        if map_id not in self._grids:
            path = map_path_for(self.results.out_dir, map_id)
            recorded = None if path.is_file() else _map_source(self.results)
            if recorded is None:
                self._grids[map_id] = read_map(path)
            else:
                size, family, index = map_id.split("/")
                self._grids[map_id] = prepared_map(recorded["source"], family, size, int(index),
                                                   split=recorded["split"], seed=int(recorded["seed"])).grid
        return self._grids[map_id]

    def plan(self, row: Mapping[str, Any]) -> Any:
        from ..planning.api import plan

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
    from ..plot import plot_result

    plot_result(grid, result, ax=ax, title=title, legend=False, path_width=1.2 * scale, marker_size=5 * scale)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("")
    ax.set_ylabel("")
    ax.title.set_fontsize(7)


def figure_8(results: Results, replanner: Replanner, path: Path) -> str | None:
    """Fig. 8: one map per size, RMB n = 1..6 (path red, searched cells cyan, start green, goal blue)."""
    configs = [rmb_config(n) for n in N_VALUES if rmb_config(n) in results.configs]
    if not configs:
        return "Fig. 8 needs RMB runs (rmb_n1..rmb_n6); none are in the results."
    # The map is picked by A*'s search cells when A* ran (as Fig. 13), so both show a typical map.
    typical = ["astar"] if "astar" in results.configs else []
    by_map = rows_by_map(results)
    picked = []
    for size in results.sizes:
        map_id = _pick_map(results, size, typical + configs, FIG8_FAMILIES.get(size))
        if map_id is not None:
            picked.append((size, map_id))
    if not picked:
        return (f"Fig. 8 needs the map files under {results.out_dir / 'maps'} or the run's dataset; neither was "
                "found for the RMB runs.")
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


def _missing_rmb(results: Results, what: str) -> str | None:
    """The note for a figure of the RMB runs when none of rmb_n1..rmb_n6 ran, else None."""
    if any(rmb_config(n) in results.configs for n in N_VALUES):
        return None
    return (f"{what} needs RMB runs ({', '.join(rmb_config(n) for n in N_VALUES)}); none are in the results "
            f"(present: {', '.join(results.configs)}).")


def figure_9_11(results: Results, size: str, path: Path, number: int) -> str | None:
    """Figs. 9-11: per-family bars of cells, cost and time vs n for one size; ours above, the paper's below."""
    problem = _missing_rmb(results, f"Fig. {number} ({size})")
    if problem:
        return problem
    figure = _new_figure(12, 6.8, top_in=0.95)
    axes = figure.subplots(2, 3, squeeze=False)
    for j, parameter in enumerate(PARAMETERS):
        ours = {n: [results.value(rmb_config(n), f, size, parameter) for f in results.families] for n in N_VALUES
                if rmb_config(n) in results.configs}
        blocks = {f: paper_block("table_II", f, size) for f in FAMILIES}
        paper = {n: [block[parameter][n - 1] if block else math.nan for block in blocks.values()] for n in N_VALUES}
        for i, (source, families, series) in enumerate((("ours", results.families, ours),
                                                         ("paper", FAMILIES, paper))):
            ax = axes[i][j]
            _grouped_bars(ax, families, series, log=parameter != "cost")
            if parameter == "cost":
                _cost_limits(ax, [v for values in series.values() for v in values])
            ax.set_title(f"{source}: {PARAMETER_LABELS[parameter]}", fontsize=8)
    _legend_above(figure, axes[0][0])
    missing = [f for f in FAMILIES if paper_block("table_II", f, size) is None]
    note = f" (paper: no Table II block for {', '.join(missing)})" if missing else ""
    figure.suptitle(f"Fig. {number} — RMB A* per map type, size {size}{note}; "
                    "AG alternating_gaps, Fr forest, BF bugtrap_forest, GF gaps_and_forest, Mz mazes", fontsize=9)
    figure.savefig(path, dpi=110)
    return None


def figure_12(results: Results, path: Path) -> str | None:
    """Fig. 12: the Eq. 6 averages per n, per family and size, with the Eq. 7 mean; ours above, the paper's below."""
    problem = _missing_rmb(results, "Fig. 12")
    if problem:
        return problem
    ours_blocks, ours_sel, paper_sel = our_table_iii(results), selections(results), paper_selections()
    figure = _new_figure(12, 6.8, top_in=0.95)
    axes = figure.subplots(2, len(SIZES), squeeze=False)
    for j, size in enumerate(SIZES):
        ours = {f: list(b["average"]) for (f, s), b in ours_blocks.items() if s == size}
        paper = {f: (paper_block("table_III", f, size) or {}).get("average", [math.nan] * 6) for f in FAMILIES}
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
    return None


def figure_13(results: Results, replanner: Replanner, path: Path) -> str | None:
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
        return f"Fig. 13 needs the map files under {results.out_dir / 'maps'} or the run's dataset; neither was found."
    rows = rows_by_map(results)[map_id]
    paper = paper_values()["fig_13"]["panels"]
    grid = replanner.grid(map_id)
    figure = _new_figure(12, 9, top_in=1.15, bottom_in=0.1, hspace=0.42)
    axes = figure.subplots(2, 3, squeeze=False).ravel()
    first = rows[configs[0]]
    from ..plot import plot_result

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


def figure_14(performance_table: Table, path: Path) -> str | None:
    """Fig. 14: Eq. 9 performance percentages, ours beside the paper's."""
    if not performance_table.rows:
        return ("Fig. 14 needs at least one of dijkstra, dfs, bfs, astar or rmb_n3 in the results; "
                "none are there.")
    figure = _new_figure(12, 4.2, top_in=0.6, bottom_in=0.8)
    axes = figure.subplots(1, 3, squeeze=False)[0]
    labels = performance_table.column("algorithm")
    fig14_maxima = paper_values()["fig_14"]["maxima_used"]
    x = np.arange(len(labels))
    for ax, parameter in zip(axes, PARAMETERS):
        base = short_label(parameter)
        ours = performance_table.column(f"{base} % (ours)")
        paper = performance_table.column(f"{base} % (paper)")
        ax.bar(x - 0.2, ours, 0.4, label="ours")
        ax.bar(x + 0.2, [v if math.isfinite(v) else 0 for v in paper], 0.4, label="paper")
        ax.set_xticks(x, [label.split(" (")[0] for label in labels], fontsize=7, rotation=20)
        ax.set_title(f"{base} (% of the paper's maximum, {fig14_maxima[parameter]:g})", fontsize=8)
    axes[0].legend(fontsize=7)
    figure.suptitle("Fig. 14 — Eq. 9 performance (lower is better)", fontsize=9)
    figure.savefig(path, dpi=110)
    return None


_Replanner = Replanner  # its name before the report's modules shared it
