"""``rmbcore select-n``: the paper's optimal-RMB selection (Eqs. 5-7) run on any set of maps.

:func:`select_n` finds the maps (:func:`find_maps`), picks their queries
(MovingAI scenarios spread over the buckets, :func:`spread_scenarios`, or
seeded random reachable pairs, :func:`random_queries`), plans them with RMB A*
for n = 1..N on the workers of :mod:`rmbcore.paper.runner`, and applies the pure
equations of :mod:`rmbcore.paper.selection` to the means (:func:`rmbcore.paper.selection.select_from_rows`).
"""

from __future__ import annotations

import csv
import json
import math
import os
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _checks, registry
from ..errors import InvalidOptionError, MapFormatError
from ..registry import OPTIONS
from . import runner
from .selection import PARAMETERS, Selection, select_from_rows

__all__ = ["DEFAULT_MAX_N", "DEFAULT_SCENARIOS", "SelectionTable", "find_maps", "random_queries", "select_n",
           "spread_scenarios"]

#: Largest motion block tried by default (the paper's n = 1..6).
DEFAULT_MAX_N = 6
#: Scenarios per MovingAI map by default (a seeded spread over the buckets): about a minute for the
#: ten maps of ``../shared/datasets/movingai`` with n = 1..6 on two cores.
DEFAULT_SCENARIOS = 100
#: Queries per batch sent to a worker.
_BATCH = 10
_MAP_SUFFIXES = (".map", ".yaml", ".yml", ".npy")


def _image_suffixes() -> tuple[str, ...]:
    from ..maps import IMAGE_EXTENSIONS

    return tuple(IMAGE_EXTENSIONS)


def find_maps(sources: Iterable[str | os.PathLike[str]]) -> list[tuple[Path, str]]:
    """The map files named by ``sources`` (files, or folders searched recursively), each with its display name.

    A folder yields its ``.map``, ``.yaml``/``.yml``, ``.npy`` and image files,
    except the images a YAML file of the folder names (they are that map's
    picture). The name is the path relative to the folder given.

    Raises
    ------
    FileNotFoundError
        A source does not exist, or a folder holds no map file.
    """
    from ..maps import read_ros_metadata

    found: list[tuple[Path, str]] = []
    suffixes = _MAP_SUFFIXES + _image_suffixes()
    for source in sources:
        path = Path(source)
        if path.is_file():
            found.append((path, path.name))
            continue
        if not path.is_dir():
            raise FileNotFoundError(f"map or folder {str(source)!r} does not exist")
        files = sorted(f for f in path.rglob("*") if f.is_file() and f.suffix.lower() in suffixes)
        pictures = set()
        for f in files:
            if f.suffix.lower() in (".yaml", ".yml"):
                pictures.add(read_ros_metadata(f).image.resolve())
        maps = [f for f in files if f.resolve() not in pictures]
        if not maps:
            raise FileNotFoundError(
                f"no map files in the folder {str(source)!r} (looked for {', '.join(suffixes)})"
            )
        found += [(f, f.relative_to(path).as_posix()) for f in maps]
    if not found:
        raise FileNotFoundError("no maps given")
    return found


def spread_scenarios(count: int, limit: int | None, rng: np.random.Generator) -> list[int]:
    """Indices of ``limit`` of ``count`` scenarios ordered by bucket: one drawn from each of ``limit`` equal strata.

    The strata cover the bucket-ordered list evenly, so short and long queries
    are kept in proportion. ``limit`` None (or >= ``count``) keeps them all.

    >>> spread_scenarios(10, 5, np.random.default_rng(0))
    [1, 3, 5, 6, 8]
    """
    if limit is None or limit >= count:
        return list(range(count))
    edges = np.linspace(0, count, limit + 1)
    picks = []
    for low, high in zip(edges[:-1], edges[1:]):
        first, last = int(math.ceil(low)), max(int(math.ceil(high)) - 1, int(math.ceil(low)))
        picks.append(int(rng.integers(first, last + 1)))
    return picks


def random_queries(grid: np.ndarray, count: int, rng: np.random.Generator, diagonal: str,
                   name: str) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """``count`` start/goal pairs of distinct free cells, each reachable under ``diagonal`` (checked with BFS).

    Raises
    ------
    ValueError
        Fewer than two free cells, or not enough reachable pairs in ``200 * count`` draws.
    """
    from ..planning.api import Planner

    free = np.argwhere(~grid)
    if len(free) < 2:
        raise InvalidOptionError(f"{name}: {len(free)} free cells; random queries need at least 2")
    planner = Planner(grid)
    queries: list[tuple[tuple[int, int], tuple[int, int]]] = []
    attempts = 200 * count
    for _ in range(attempts):
        a, b = rng.integers(0, len(free), size=2)
        if a == b:
            continue
        start, goal = (int(free[a][0]), int(free[a][1])), (int(free[b][0]), int(free[b][1]))
        if planner.plan(start, goal, algorithm="bfs", diagonal=diagonal).found:
            queries.append((start, goal))
            if len(queries) == count:
                return queries
    raise InvalidOptionError(
        f"{name}: found only {len(queries)} reachable start/goal pairs of the {count} asked in {attempts} "
        "random draws (the free space is split into small pieces)"
    )


@dataclass(frozen=True)
class _Batch:
    """Queries of one map for a worker: the grid bit-packed, the options, the motion blocks."""

    map_id: str
    map_type: str
    packed_grid: bytes
    shape: tuple[int, int]
    queries: tuple[tuple[int, tuple[int, int], tuple[int, int]], ...]
    n_values: tuple[int, ...]
    options: tuple[tuple[str, Any], ...]


def _run_batch(batch: _Batch) -> list[dict[str, Any]]:
    """Plan every query of ``batch`` with RMB A* for each n (runs in a worker)."""
    from ..planning.api import Planner

    planner = Planner(runner.unpack_grid(batch.packed_grid, batch.shape))
    options = dict(batch.options)
    rows = []
    for index, start, goal in batch.queries:
        for n in batch.n_values:
            r = planner.plan(start, goal, algorithm="rmb", n=n, **options)
            rows.append({
                "map_type": batch.map_type, "map": batch.map_id, "query": index, "n": n,
                "start_row": start[0], "start_col": start[1], "goal_row": goal[0], "goal_col": goal[1],
                "status": r.status, "expanded": r.expanded, "cost": float(r.cost) if r.found else None,
                "time_s": r.time_s,
            })
    return rows


@dataclass
class SelectionTable:
    """What :func:`select_n` measured and selected.

    ``n`` is Eq. 7's choice and ``scores`` the Eq. 7 score of each n (the mean
    over the map types of the Eq. 6 averages; lower is better). ``rows`` has
    one dict per (map type, n): ``queries``, ``found`` (by this n),
    ``compared`` (the queries every n found), the means of every parameter
    over the compared queries, their Eq. 5 ranged values ``Ra <parameter>``
    and the Eq. 6 average ``Ra'``. ``excluded`` names map types left out (no
    query found by every n); ``settings`` records how it was run; ``runs``
    holds one dict per (map, query, n) planned (``query`` is the scenario's
    index in its ``.scen`` file, or the random query's number).
    """

    n: int
    scores: dict[int, float]
    rows: list[dict[str, Any]]
    n_values: tuple[int, ...]
    parameters: tuple[str, ...]
    settings: dict[str, Any] = field(default_factory=dict)
    excluded: list[str] = field(default_factory=list)
    runs: list[dict[str, Any]] = field(default_factory=list, repr=False)

    @property
    def selection(self) -> Selection:
        return Selection(self.n, dict(self.scores))

    def columns(self) -> list[str]:
        return (["map_type", "n", "queries", "found", "compared"] + list(self.parameters)
                + [f"Ra {p}" for p in self.parameters] + ["Ra'"])

    def format(self) -> str:
        """The ranged table and the selection as aligned text."""
        formats = {"expanded": "{:.1f}", "cost": "{:.3f}", "time_s": "{:.3e}"}
        header = self.columns()
        lines = []
        for row in self.rows:
            cells = []
            for column in header:
                value = row[column]
                if isinstance(value, float) and not math.isfinite(value):
                    cells.append("-")
                elif column in formats:
                    cells.append(formats[column].format(value))
                elif column.startswith("Ra"):
                    cells.append(f"{value:.2f}")
                else:
                    cells.append(str(value))
            lines.append(cells)
        widths = [max(len(h), *(len(c[i]) for c in lines)) for i, h in enumerate(header)]
        text = ["  ".join(h.rjust(w) if i else h.ljust(w) for i, (h, w) in enumerate(zip(header, widths)))]
        text += ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths)))
                 for cells in lines]
        q = len({r["map_type"] for r in self.rows})
        text += ["", f"Eq. 7 scores (mean of Ra' over the q = {q} map types; lower is better):",
                 "  " + "  ".join(f"n = {n}: {self.scores[n]:.2f}" for n in self.n_values)]
        partial = sorted({r["map_type"] for r in self.rows if r["compared"] < r["queries"]})
        if partial:
            text.append("Means are over the queries every n found ('compared'); fewer than all on: "
                        + ", ".join(partial))
        if self.excluded:
            text.append("Left out (no query found by every n): " + ", ".join(self.excluded))
        text.append(f"Selected motion block: n = {self.n}")
        return "\n".join(text)

    def to_json(self) -> dict[str, Any]:
        def clean(value: Any) -> Any:
            return None if isinstance(value, float) and not math.isfinite(value) else value

        return {"selected_n": self.n, "scores": {str(n): self.scores[n] for n in self.n_values},
                "n_values": list(self.n_values), "parameters": list(self.parameters), "excluded": self.excluded,
                "settings": self.settings,
                "rows": [{k: clean(v) for k, v in row.items()} for row in self.rows]}

    def write(self, out: str | os.PathLike[str]) -> list[Path]:
        """Write ``out.json`` or ``out.csv`` by its suffix; any other path is a folder for ``selection.{csv,json}``."""
        path = Path(out)
        if path.suffix.lower() in (".json", ".csv"):
            targets = [path]
        else:
            path.mkdir(parents=True, exist_ok=True)
            targets = [path / "selection.csv", path / "selection.json"]
        for target in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            if target.suffix.lower() == ".json":
                target.write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")
            else:
                with open(target, "w", newline="", encoding="utf-8") as handle:
                    writer = csv.writer(handle)
                    writer.writerow(self.columns())
                    for row in self.rows:
                        writer.writerow(["" if isinstance(v, float) and not math.isfinite(v) else v
                                         for v in (row[c] for c in self.columns())])
                    for n in self.n_values:  # the Eq. 7 scores, one line per n
                        writer.writerow(["Eq. 7 score", n] + [""] * (len(self.columns()) - 3) + [self.scores[n]])
        return targets



def _scenario_queries(path: Path, name: str, grid: np.ndarray, limit: int | None,
                      rng: np.random.Generator) -> list[tuple[int, tuple[int, int], tuple[int, int]]]:
    from ..maps.movingai import read_scen

    scen = Path(str(path) + ".scen")
    scenarios = read_scen(scen, map_name=path.name, shape=grid.shape)
    if not scenarios:
        raise MapFormatError(f"{scen}: holds no scenario")
    ordered = sorted(range(len(scenarios)), key=lambda i: (scenarios[i].bucket, scenarios[i].line))
    picks = spread_scenarios(len(ordered), limit, rng)
    out = []
    for i in picks:
        sc = scenarios[ordered[i]]
        for what, cell in (("start", sc.start), ("goal", sc.goal)):
            if grid[cell]:
                raise MapFormatError(f"{scen}:{sc.line}: the {what} (row {cell[0]}, col {cell[1]}) is blocked")
        out.append((ordered[i], sc.start, sc.goal))
    return out


def select_n(
    maps: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
    *,
    max_n: int = DEFAULT_MAX_N,
    queries: int | None = None,
    scenarios: int | None = DEFAULT_SCENARIOS,
    seed: int = 0,
    alpha: float = OPTIONS["alpha"].default,
    diagonal: str = OPTIONS["diagonal"].default,
    heuristic: str = OPTIONS["heuristic"].default,
    complete: bool = OPTIONS["complete"].default,
    parameters: Sequence[str] = PARAMETERS,
    group: str = "map",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | None = None,
    **options: Any,
) -> SelectionTable:
    """Select the motion block n for a set of maps by Eqs. 5-7 (the paper's optimal RMB, on your maps).

    Runs RMB A* with n = 1..``max_n`` on every query of every map, means each
    parameter per map type and n, ranges them (Eq. 5), averages the ranged
    parameters (Eq. 6) and picks the n with the smallest mean over the map
    types (Eq. 7).

    Parameters
    ----------
    maps : path or paths
        Map files or folders (searched recursively): MovingAI ``.map`` with
        its ``.map.scen``, ROS ``.yaml``, images, ``.npy``.
    max_n : int
        Try n = 1..max_n (default 6).
    queries : int, optional
        Seeded random reachable start/goal pairs per map, for the maps that
        have no ``.scen`` (required for those).
    scenarios : int or None
        At most this many scenarios per ``.scen``, a seeded spread over its
        buckets (default 100); None takes every scenario.
    seed : int
        Seed of the scenario spread and the random queries (per map, from the
        seed and the map's name).
    alpha, diagonal, heuristic, complete, **options
        Passed to :func:`rmbcore.plan` (``options`` only when given, e.g.
        ``successors=``).
    parameters : sequence of str
        The p parameters of Eq. 6, some of ``"expanded"``, ``"cost"``,
        ``"time_s"`` (default all three, as the paper); without ``time_s`` the
        selection does not depend on the machine.
    group : {"map", "folder"}
        What a map type (Eq. 7's q) is: each map, or each folder of maps.
    workers, scheduler, progress
        As :func:`rmbcore.paper.experiment.run_experiment` (never more workers than batches of queries).

    Returns
    -------
    SelectionTable

    Raises
    ------
    FileNotFoundError
        A path does not exist, a folder has no maps, or a map has no ``.scen``
        and ``queries`` is not given.
    InvalidOptionError, MapFormatError (ValueErrors), TypeError
        Bad options or files; the message names the value.
    """
    from ..maps import load_map
    from ..maps.movingai import read_map

    max_n = _checks.integer(max_n, "max_n", minimum=1)
    queries = _checks.integer(queries, "queries", minimum=1, none=True)
    scenarios = _checks.integer(scenarios, "scenarios", minimum=1, none=True)
    seed = _checks.seed(seed)
    parameters = tuple(parameters)
    unknown = [p for p in parameters if p not in PARAMETERS]
    if unknown or not parameters or len(set(parameters)) != len(parameters):
        raise InvalidOptionError(f"parameters must be distinct names among {', '.join(PARAMETERS)}, "
                                 f"got {list(parameters)!r}")
    _checks.choice(group, "group", ("map", "folder"))
    n_values = tuple(range(1, max_n + 1))
    plan_options = {"alpha": alpha, "diagonal": diagonal, "heuristic": heuristic, "complete": complete, **options}
    # Bad options fail here, with the planner's own message, before any map is read (as the workers plan).
    registry.check(algorithm="rmb", n=max_n, **plan_options)

    if isinstance(maps, (str, os.PathLike)):
        maps = [maps]
    found = find_maps(maps)
    batches: list[_Batch] = []
    total_queries = 0
    for path, name in found:
        rng = np.random.default_rng([seed, zlib.crc32(name.encode("utf-8"))])
        if path.suffix.lower() == ".map":
            grid = read_map(path)
        else:
            grid = np.asarray(load_map(path).occupancy, dtype=bool)
        if Path(str(path) + ".scen").is_file():
            picked = _scenario_queries(path, name, grid, scenarios, rng)
        elif queries is not None:
            picked = [(i, s, g) for i, (s, g) in enumerate(random_queries(grid, queries, rng, diagonal, name))]
        else:
            raise FileNotFoundError(
                f"{path}: no scenario file {path.name}.scen beside it; give queries=K (--queries K) "
                "for K random reachable start/goal pairs"
            )
        map_type = name if group == "map" else (Path(name).parent.as_posix() or ".")
        packed, shape = runner.pack_grid(grid)
        total_queries += len(picked)
        for first in range(0, len(picked), _BATCH):
            batches.append(_Batch(name, map_type, packed, shape,
                                  tuple(picked[first:first + _BATCH]), n_values, tuple(plan_options.items())))

    rows: list[dict[str, Any]] = []
    saved = 0

    def save(result: list[dict[str, Any]]) -> None:
        nonlocal saved
        rows.extend(result)
        saved += 1

    executor, parallelism = runner.make_executor(workers, scheduler, items=len(batches))
    runner.run_cases(executor, batches, window=max(4, 3 * parallelism), save=save,
                     describe_saved=lambda: f"{saved} of {len(batches)} batches were planned",
                     bar=runner.progress_bar(len(batches), 0, progress, unit="batch"),
                     shutdown=True, work=_run_batch)
    rows.sort(key=lambda r: (r["map_type"], r["map"], r["query"], r["n"]))
    table, selection, excluded = select_from_rows(rows, n_values, parameters)
    settings = {"maps": [name for _, name in found], "queries": total_queries, "max_n": max_n,
                "scenarios_per_map": "all" if scenarios is None else scenarios,
                "random_queries_per_map": queries, "seed": seed, "group": group,
                "options": {k: v for k, v in plan_options.items()}}
    return SelectionTable(selection.n, selection.scores, table, n_values, parameters, settings, excluded, rows)

