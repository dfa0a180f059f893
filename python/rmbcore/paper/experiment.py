"""The paper's experiment: its configurations, the worker that plans one map, ``run_experiment`` and ``prepare_maps``.

Runs the evaluation of Kabir et al. (Section IV: Tables I-IV, Figs. 8-14) on the
maps of :mod:`rmbcore.paper.datasets`: every configuration of :data:`CONFIGS` on every
prepared map's query, under one diagonal rule (docs/design.md §7).

* A *case* is one map with all configurations, planned by one
  :class:`rmbcore.Planner` so the search buffers are reused. Workers get the
  map's coordinates ``(source, family, size, index)``, never the grid, and
  return the rows (plus the packed grid when the maps are exported).
* Cases run on the executors of :mod:`rmbcore.paper.runner`: local worker processes
  (never more than there are cases) by default, or the executor of a Dask
  distributed cluster (``scheduler="tcp://HOST:PORT"``; the ``rmbcore[dask]``
  extra). With a remote cluster, the dataset must be at the same path on the
  workers (or use the procedural maps).
* The parent process alone writes ``OUT/results.sqlite``
  (:mod:`rmbcore.paper.results`: schema, protocol check, CSV export), one
  transaction per case, as each case finishes, and, with ``export_maps=True``
  only, ``OUT/maps/...`` (MovingAI ``.map`` + ``.map.scen``; 735 MB for the
  full run, read by nothing in a run: the report rebuilds the few maps it
  draws from the dataset, recorded in the ``map_source`` meta row; ``rmbcore
  prepare`` writes them all for ``bench_rmb``).
* Resumable: a rerun skips every case whose rows are all in the database, so
  after Ctrl-C, a killed worker or a crash nothing finished is recomputed or
  lost; resuming with other settings is refused, naming the key that differs.
* One run per output folder (:func:`rmbcore.paper.runner.output_lock`); worker
  processes die with the parent that started them.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import sqlite3
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .. import _checks
from ..errors import InvalidOptionError
from . import results, runner
from .datasets import (
    FAMILIES,
    SIZES,
    SPLITS,
    PreparedMap,
    check_family,
    check_size,
    map_count,
    map_id_for,
    prepared_map,
    write_prepared_map,
)
from .results import (
    DB_NAME,
    ProtocolMismatchError,
    ResultsDatabaseError,
    check_protocol,
    export_csv,
    finished_maps,
    open_db,
    read_meta,
)
from .runner import (
    ExperimentError,
    OutputInUseError,
    machine_description,
    output_lock,
    pack_grid,
    unpack_grid,
    versions,
)

#: Adaptive-cost weight of the paper's RMB A* (Eq. 3).
PAPER_ALPHA = 0.007
#: Maps per family and size of ``rmbcore reproduce`` without ``--full``.
DEFAULT_MAPS_PER_FAMILY = 12


def rmb_config(n: int, adaptive: bool = True) -> str:
    """The configuration name (``runs.config``) of RMB A* with motion block ``n`` (alpha 0.007, or 0).

    >>> rmb_config(3), rmb_config(3, adaptive=False)
    ('rmb_n3', 'rmb_n3_a0')
    """
    return f"rmb_n{int(n)}" if adaptive else f"rmb_n{int(n)}_a0"


@dataclass(frozen=True)
class Config:
    """One planner configuration of the experiment.

    ``n`` is the motion block size and ``alpha`` the adaptive-cost weight; both
    only matter for ``algorithm="rmb"`` (the baselines are stored with
    ``n = 1, alpha = 0``).

    >>> Config("rmb_n3", "rmb", 3, 0.007).options("no_corner_cut")["n"]
    3
    """

    name: str
    algorithm: str
    n: int = 1
    alpha: float = 0.0

    def options(self, diagonal: str) -> dict[str, Any]:
        # The paper's reading of RMB (docs/design.md §3), whatever plan()'s default rule is.
        # The paper's OPEN list, std::priority_queue, whatever plan()'s default OPEN list is.
        return {"algorithm": self.algorithm, "n": self.n, "alpha": self.alpha, "diagonal": diagonal,
                "successors": "paper", "open_list": "heap"}



#: Every configuration of the experiment: the paper's baselines, RMB A* n = 1..6
#: with the paper's alpha, and RMB A* n = 1..6 with alpha = 0 (to measure what alpha does).
CONFIGS: tuple[Config, ...] = (
    Config("dijkstra", "dijkstra"),
    Config("bfs", "bfs"),
    Config("dfs", "dfs"),
    Config("astar", "astar"),
    *(Config(rmb_config(n), "rmb", n, PAPER_ALPHA) for n in range(1, 7)),
    *(Config(rmb_config(n, adaptive=False), "rmb", n, 0.0) for n in range(1, 7)),
)
CONFIGS_BY_NAME: dict[str, Config] = {c.name: c for c in CONFIGS}


def configs_named(names: Iterable[str]) -> tuple[Config, ...]:
    """The configurations called ``names``, in :data:`CONFIGS` order.

    >>> [c.name for c in configs_named(["rmb_n2", "astar"])]
    ['astar', 'rmb_n2']
    """
    wanted = list(names)
    for name in wanted:
        if name not in CONFIGS_BY_NAME:
            raise InvalidOptionError(f"unknown configuration {name!r}; expected some of: {', '.join(CONFIGS_BY_NAME)}")
    if not wanted:
        raise InvalidOptionError("at least one configuration is needed")
    return tuple(c for c in CONFIGS if c.name in wanted)


@dataclass(frozen=True)
class Case:
    """One unit of work: one map's query under every configuration.

    Small and picklable: the worker prepares the map itself from
    ``(source, family, size, index, split, seed)``.
    """

    source: str | None
    family: str
    size: str
    index: int
    configs: tuple[Config, ...]
    diagonal: str = "no_corner_cut"
    split: str = "train"
    seed: int = 0
    export_map: bool = True

    @property
    def map_id(self) -> str:
        return map_id_for(self.size, self.family, self.index)


@dataclass
class CaseResult:
    """What a worker sends back: the database rows and, when the map is exported, the map bit-packed.

    ``packed_grid`` is empty when the case did not ask for the map
    (:attr:`Case.export_map` false): a run that exports nothing does not pack,
    pickle and send 10-25 kB per map for nothing.
    """

    map_id: str
    rows: list[dict[str, Any]]
    packed_grid: bytes
    shape: tuple[int, int]
    start: tuple[int, int]
    goal: tuple[int, int]
    direction: str
    optimal_cost: float | None

    def prepared(self) -> PreparedMap:
        if not self.packed_grid:
            raise ValueError(f"{self.map_id}: the case was run without its map (export_map=False)")
        grid = unpack_grid(self.packed_grid, self.shape)
        size, family, index = self.map_id.split("/")
        return PreparedMap(self.map_id, family, size, int(index), grid, self.start, self.goal, self.direction)


def run_case(case: Case) -> CaseResult:
    """Plan one map's query with every configuration (runs in a worker)."""
    from ..planning.api import Planner

    prepared = prepared_map(case.source, case.family, case.size, case.index, split=case.split, seed=case.seed)
    planner = Planner(prepared.grid)
    results = {c.name: planner.plan(prepared.start, prepared.goal, **c.options(case.diagonal)) for c in case.configs}
    reference = results.get("astar")
    if reference is None:
        reference = planner.plan(prepared.start, prepared.goal, algorithm="astar", diagonal=case.diagonal,
                                 open_list="heap")
    optimal = float(reference.cost) if reference.found else None
    rows = []
    for config in case.configs:
        r = results[config.name]
        rows.append({
            "config": config.name, "algorithm": config.algorithm, "n": config.n, "alpha": config.alpha,
            "diagonal": case.diagonal, "family": case.family, "size": case.size, "map_id": prepared.map_id,
            "query": 0, "direction": prepared.direction,
            "start_row": prepared.start[0], "start_col": prepared.start[1],
            "goal_row": prepared.goal[0], "goal_col": prepared.goal[1],
            "status": r.status, "cost": float(r.cost) if r.found else None,
            "expanded": r.expanded, "generated": r.generated, "checked": r.checked, "time_s": r.time_s,
            "optimal_cost": optimal,
        })
    packed = pack_grid(prepared.grid)[0] if case.export_map else b""
    return CaseResult(
        prepared.map_id, rows, packed, (prepared.grid.shape[0], prepared.grid.shape[1]),
        prepared.start, prepared.goal, prepared.direction, optimal,
    )



@dataclass
class RunSummary:
    """What :func:`run_experiment` did."""

    db_path: Path
    cases_total: int
    cases_skipped: int
    cases_run: int
    rows: int
    wall_s: float
    dataset: str
    protocol: dict[str, Any] = field(repr=False, default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.cases_skipped + self.cases_run == self.cases_total


def plan_cases(
    source: str | None,
    families: Sequence[str],
    sizes: Sequence[str],
    maps_per_family: int | None,
    configs: tuple[Config, ...],
    diagonal: str,
    split: str,
    seed: int,
    export_maps: bool = True,
) -> list[Case]:
    """Every case of a run: ``maps_per_family`` first maps (all if ``None``) per family and size."""
    cases: list[Case] = []
    for size in sizes:
        for family in families:
            count = map_count(source, family, size, split)
            wanted = count if maps_per_family is None else min(maps_per_family, count)
            cases.extend(Case(source, family, size, i, configs, diagonal, split, seed, export_maps)
                         for i in range(wanted))
    return cases



def run_experiment(
    out_dir: str | os.PathLike[str] = "rmb_results",
    *,
    dataset: str | os.PathLike[str] | None = None,
    families: Sequence[str] = FAMILIES,
    sizes: Sequence[str] = SIZES,
    maps_per_family: int | None = DEFAULT_MAPS_PER_FAMILY,
    configs: Sequence[Config] = CONFIGS,
    diagonal: str = "no_corner_cut",
    seed: int = 0,
    split: str = "train",
    workers: int | None = None,
    scheduler: str | None = None,
    executor: cf.Executor | None = None,
    progress: bool | None = None,
    export_maps: bool = False,
) -> RunSummary:
    """Run (or resume) the experiment into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Output folder: ``results.sqlite`` (and ``maps/...`` with ``export_maps``).
    dataset : path or None
        The ``motion_planning_datasets`` folder; ``None`` uses the procedural
        generators (seeded by ``seed``).
    families, sizes : sequences of str
        Subsets of :data:`~rmbcore.paper.datasets.FAMILIES` and :data:`~rmbcore.paper.datasets.SIZES`.
    maps_per_family : int or None
        The first K maps of each family at each size; ``None`` takes all
        (800 / 400 / 200 per family from the train split: 7,000 queries).
    configs : sequence of Config
        Default: all of :data:`CONFIGS`.
    diagonal : {"no_corner_cut", "allow", "never"}
        The diagonal rule of every configuration.
    workers : int, optional
        Local worker processes (default: the CPU count).
    scheduler : str, optional
        ``"tcp://HOST:PORT"`` of a Dask distributed scheduler instead of local processes.
    executor : concurrent.futures.Executor, optional
        Use this executor (not shut down here) instead of making one.
    progress : bool, optional
        Show a tqdm bar on stderr; default: only when stderr is a terminal.
    export_maps : bool
        Also write every planned map and its query as MovingAI
        ``OUT/maps/<size>/<family>/<index:04d>.map`` + ``.map.scen`` (A*
        optimal length), as ``rmbcore prepare`` does. Off by default: nothing
        in a run or its report reads them (the report rebuilds the maps it
        draws from the dataset), and the full run's maps are 735 MB. Maps of
        cases a resumed run skips are not written.

    Returns
    -------
    RunSummary

    Raises
    ------
    ProtocolMismatchError (a ValueError)
        ``out_dir`` holds a run with other settings; the message names the key.
    OutputInUseError
        Another run is writing ``out_dir`` now; the message names it.
    ResultsDatabaseError (a ValueError)
        ``out_dir/results.sqlite`` is not a usable SQLite database.
    ExperimentError
        A worker died or a case failed; every finished case is saved and a
        rerun resumes.
    """
    families, sizes, maps_per_family, seed = _check_run(families, sizes, maps_per_family, diagonal, split, seed)
    configs = tuple(configs)
    if not configs:
        raise InvalidOptionError("at least one configuration is needed")
    source = None if dataset is None else str(Path(dataset).resolve())
    dataset_label = f"procedural:{seed}" if source is None else source
    protocol = {
        "dataset": dataset_label, "split": split, "families": families, "sizes": sizes,
        "maps_per_family": "all" if maps_per_family is None else int(maps_per_family),
        "configs": [asdict(c) for c in configs], "diagonal": diagonal, "queries_per_map": 1,
        "heuristic": "euclidean", "complete": True, "successors": "paper", "open_list": "heap",
        # Searches count a diagonal step as sqrt 2 rounded to float (exact ties);
        # results of searches with full-precision sqrt 2 are not mixed in.
        "diagonal_step": "float32-sqrt2",
    }
    cases = plan_cases(source, families, sizes, maps_per_family, configs, diagonal, split, seed, bool(export_maps))
    # Where the report finds a map it draws when OUT/maps does not hold it (datasets.prepared_map's arguments).
    map_source = {"source": source, "split": split, "seed": int(seed)}

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with output_lock(out, "reproduce", protocol):
        return _run_locked(out, protocol, cases, dataset_label, configs, workers, scheduler, executor, progress,
                           map_source, bool(export_maps))


def _run_locked(
    out: Path, protocol: dict[str, Any], cases: list[Case], dataset_label: str, configs: tuple[Config, ...],
    workers: int | None, scheduler: str | None, executor: Any, progress: bool | None,
    map_source: dict[str, Any], export_maps: bool,
) -> RunSummary:
    db_path = out / DB_NAME
    con = open_db(db_path)
    began = time.perf_counter()
    try:
        try:
            check_protocol(con, protocol, db_path)
        except sqlite3.DatabaseError as exc:
            raise results.database_error(exc, db_path) from None
        meta = read_meta(con)
        with con:
            results.set_meta(con, {
                "dataset": dataset_label, "machine": machine_description(),
                "versions": json.dumps(versions(), sort_keys=True),
                "map_source": json.dumps(map_source, sort_keys=True),
                **({} if "started_at" in meta else {"started_at": runner.now()}),
            })
        done = finished_maps(con, len(configs))
        todo = [c for c in cases if c.map_id not in done]
        skipped = len(cases) - len(todo)
        ran = 0
        own_executor = executor is None
        parallelism = 2
        try:
            if todo:
                if own_executor:
                    executor, parallelism = runner.make_executor(workers, scheduler, items=len(todo))

                def save(result: CaseResult) -> None:
                    nonlocal ran
                    if export_maps:
                        write_prepared_map(result.prepared(), out, result.optimal_cost)
                    store_case(con, result)
                    ran += 1

                runner.run_cases(executor, todo, window=max(4, 3 * parallelism), save=save, work=run_case,
                                 describe_saved=lambda: f"{skipped + ran} of {len(cases)} maps are saved in {db_path}",
                                 bar=runner.progress_bar(len(cases), skipped, progress), shutdown=own_executor)
        except BaseException as exc:
            # Also after an interruption: record the time spent. If that fails too (the disk that
            # made the run fail is full), the first error is the one raised, with this one as a note.
            wall = time.perf_counter() - began
            try:
                _record_wall(con, wall, finished=skipped + ran == len(cases))
            except Exception as second:
                if hasattr(exc, "add_note"):
                    exc.add_note(f"(recording the run's time then failed too: {type(second).__name__}: {second})")
            raise
        wall = time.perf_counter() - began
        _record_wall(con, wall, finished=skipped + ran == len(cases))
        rows = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        # Fold the write-ahead log into the database file, so results.sqlite alone holds every row.
        con.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    finally:
        con.close()
    return RunSummary(db_path, len(cases), skipped, ran, rows, wall, dataset_label, protocol)


def _record_wall(con: sqlite3.Connection, wall: float, finished: bool) -> None:
    """Add ``wall`` seconds to the run's time; stamp ``finished_at`` once the run is complete."""
    meta = read_meta(con)
    with con:
        results.set_meta(con, {"wall_s": f"{float(meta.get('wall_s', 0.0)) + wall:.3f}"})
        if finished and "finished_at" not in meta:
            results.set_meta(con, {"finished_at": runner.now()})


def prepare_maps(
    out_dir: str | os.PathLike[str],
    *,
    dataset: str | os.PathLike[str] | None = None,
    families: Sequence[str] = FAMILIES,
    sizes: Sequence[str] = SIZES,
    maps_per_family: int | None = None,
    diagonal: str = "no_corner_cut",
    split: str = "train",
    seed: int = 0,
    workers: int | None = None,
    progress: bool | None = None,
) -> int:
    """Export prepared maps and their queries as MovingAI files under ``out_dir/maps``; return the count.

    Runs the A* reference of each map (for the scenario's optimal length) in
    worker processes, like :func:`run_experiment` with only ``astar``.
    """
    families, sizes, maps_per_family, seed = _check_run(families, sizes, maps_per_family, diagonal, split, seed)
    source = None if dataset is None else str(Path(dataset).resolve())
    cases = plan_cases(source, families, sizes, maps_per_family, configs_named(["astar"]), diagonal, split, seed)
    protocol = {"dataset": f"procedural:{seed}" if source is None else source, "split": split,
                "families": families, "sizes": sizes, "diagonal": diagonal,
                "maps_per_family": "all" if maps_per_family is None else int(maps_per_family)}
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    with output_lock(out_dir, "prepare", protocol):
        executor, parallelism = runner.make_executor(workers, items=len(cases))
        written = 0

        maps_dir = Path(out_dir) / "maps"

        def save(result: CaseResult) -> None:
            nonlocal written
            write_prepared_map(result.prepared(), out_dir, result.optimal_cost)
            written += 1

        runner.run_cases(executor, cases, window=max(4, 3 * parallelism), save=save, work=run_case,
                         describe_saved=lambda: f"{written} of {len(cases)} maps are written in {maps_dir}",
                         bar=runner.progress_bar(len(cases), 0, progress), shutdown=True)
    return len(cases)


def _check_run(families: Sequence[str], sizes: Sequence[str], maps_per_family: Any, diagonal: Any, split: Any,
               seed: Any) -> tuple[list[str], list[str], int | None, int]:
    """The settings every run and every ``prepare`` shares, checked (docs/design.md §9)."""
    from ..planning.api import DIAGONAL_RULES

    if isinstance(families, str) or isinstance(sizes, str):
        raise _checks.OptionTypeError(f"families and sizes must be sequences of names, got {families!r}, {sizes!r}")
    checked_families = [check_family(f) for f in families]
    checked_sizes = [check_size(s) for s in sizes]
    _checks.choice(diagonal, "diagonal rule", DIAGONAL_RULES)
    _checks.choice(split, "split", SPLITS)
    count = _checks.integer(maps_per_family, "maps_per_family", minimum=1, none="all")
    return checked_families, checked_sizes, count, _checks.seed(seed)


def store_case(con: sqlite3.Connection, result: CaseResult) -> None:
    """Write one case's rows in one transaction."""
    results.store_rows(con, result.rows)


__all__ = [
    "CONFIGS",
    "Config",
    "ExperimentError",
    "OutputInUseError",
    "ProtocolMismatchError",
    "ResultsDatabaseError",
    "RunSummary",
    "configs_named",
    "export_csv",
    "open_db",
    "prepare_maps",
    "rmb_config",
    "run_experiment",
]
