"""The paper's experiment: configurations, a resumable parallel runner, the results database.

Runs the evaluation of Kabir et al. (Section IV: Tables I-IV, Figs. 8-14) on the
maps of :mod:`rmbcore.datasets`: every configuration of :data:`CONFIGS` on every
prepared map's query, under one diagonal rule.

* A *case* is one map with all configurations, planned by one
  :class:`rmbcore.Planner` so the search buffers are reused. Workers get the
  map's coordinates ``(source, family, size, index)``, never the grid, and
  return the rows (plus the packed grid when the maps are exported).
* Cases are spread over a :class:`concurrent.futures.Executor`: a local
  :class:`~concurrent.futures.ProcessPoolExecutor` by default, or the executor
  of a Dask distributed cluster (``scheduler="tcp://HOST:PORT"``; the
  ``rmbcore[dask]`` extra). With a remote cluster, the dataset must be at the
  same path on the workers (or use the procedural maps).
* The parent process alone writes ``OUT/results.sqlite`` (WAL mode, one
  transaction per case), as each case finishes, and, with
  ``export_maps=True`` only, ``OUT/maps/...`` (MovingAI ``.map`` +
  ``.map.scen``; 735 MB for the full run, read by nothing in a run: the
  report rebuilds the few maps it draws from the dataset, recorded in the
  ``map_source`` meta row; ``rmbcore prepare`` writes them all for
  ``bench_rmb``).
* Resumable: a rerun skips every case whose rows are all in the database, so
  after Ctrl-C, a killed worker or a crash nothing finished is recomputed or
  lost. The ``protocol`` meta row holds the run's settings; resuming with other
  settings is refused, naming the key that differs.
* One run per output folder: a run holds ``OUT/.rmbcore.lock``
  (:func:`output_lock`) while it writes; a second run on the same folder is
  refused with :class:`OutputInUseError` naming the holder (pid, command,
  whether its settings differ). The kernel releases the lock when the holder
  exits, even by SIGKILL. Worker processes die with the parent that started
  them (:func:`_die_with_parent`).

The schema (``runs`` and ``meta``) is the contract with :mod:`rmbcore.report`:
one row per (config, map_id, query); ``cost`` is the polyline length of the
path in cells, NULL when none was found; ``time_s`` is the search's wall time
in seconds measured in C++; ``optimal_cost`` is the A* optimum of the query.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import datetime
import errno
import json
import os
import platform
import signal
import sqlite3
import sys
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .datasets import (
    FAMILIES,
    SIZES,
    PreparedMap,
    check_family,
    check_size,
    map_count,
    map_id_for,
    prepared_map,
    write_prepared_map,
)
from .errors import InvalidOptionError

#: Adaptive-cost weight of the paper's RMB A* (Eq. 3).
PAPER_ALPHA = 0.007
#: Database file inside the output folder.
DB_NAME = "results.sqlite"
#: Maps per family and size of ``rmbcore reproduce`` without ``--full``.
DEFAULT_MAPS_PER_FAMILY = 12

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
  config TEXT NOT NULL,
  algorithm TEXT NOT NULL, n INTEGER NOT NULL, alpha REAL NOT NULL, diagonal TEXT NOT NULL,
  family TEXT NOT NULL, size TEXT NOT NULL, map_id TEXT NOT NULL, query INTEGER NOT NULL,
  direction TEXT NOT NULL,
  start_row INTEGER, start_col INTEGER, goal_row INTEGER, goal_col INTEGER,
  status TEXT NOT NULL, cost REAL, expanded INTEGER, generated INTEGER, checked INTEGER, time_s REAL,
  optimal_cost REAL,
  PRIMARY KEY (config, map_id, query));
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
"""

#: The columns of ``runs``, in table order.
COLUMNS: tuple[str, ...] = (
    "config", "algorithm", "n", "alpha", "diagonal", "family", "size", "map_id", "query", "direction",
    "start_row", "start_col", "goal_row", "goal_col", "status", "cost", "expanded", "generated", "checked",
    "time_s", "optimal_cost",
)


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
        return {"algorithm": self.algorithm, "n": self.n, "alpha": self.alpha, "diagonal": diagonal,
                "successors": "paper"}


#: Every configuration of the experiment: the paper's baselines, RMB A* n = 1..6
#: with the paper's alpha, and RMB A* n = 1..6 with alpha = 0 (to measure what alpha does).
CONFIGS: tuple[Config, ...] = (
    Config("dijkstra", "dijkstra"),
    Config("bfs", "bfs"),
    Config("dfs", "dfs"),
    Config("astar", "astar"),
    *(Config(f"rmb_n{n}", "rmb", n, PAPER_ALPHA) for n in range(1, 7)),
    *(Config(f"rmb_n{n}_a0", "rmb", n, 0.0) for n in range(1, 7)),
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
        bits = np.unpackbits(np.frombuffer(self.packed_grid, np.uint8), count=self.shape[0] * self.shape[1])
        grid = bits.reshape(self.shape).astype(bool)
        size, family, index = self.map_id.split("/")
        return PreparedMap(self.map_id, family, size, int(index), grid, self.start, self.goal, self.direction)


def run_case(case: Case) -> CaseResult:
    """Plan one map's query with every configuration (runs in a worker)."""
    from ._planning import Planner

    prepared = prepared_map(case.source, case.family, case.size, case.index, split=case.split, seed=case.seed)
    planner = Planner(prepared.grid)
    results = {c.name: planner.plan(prepared.start, prepared.goal, **c.options(case.diagonal)) for c in case.configs}
    reference = results.get("astar")
    if reference is None:
        reference = planner.plan(prepared.start, prepared.goal, algorithm="astar", diagonal=case.diagonal)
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
    packed = np.packbits(prepared.grid).tobytes() if case.export_map else b""
    return CaseResult(
        prepared.map_id, rows, packed, (prepared.grid.shape[0], prepared.grid.shape[1]),
        prepared.start, prepared.goal, prepared.direction, optimal,
    )


# --------------------------------------------------------------------------- database


class ProtocolMismatchError(ValueError):
    """The output folder holds a run made with other settings."""


class ExperimentError(RuntimeError):
    """The run stopped (a worker died or a case failed); finished cases are saved."""


class ResultsDatabaseError(ValueError):
    """``results.sqlite`` is not a database this runner can read (corrupt, or not SQLite)."""


class OutputInUseError(RuntimeError):
    """Another run holds the output folder; the message names it (pid, command, settings)."""


#: Lock file of an output folder, held by the run that writes it.
LOCK_NAME = ".rmbcore.lock"

try:
    import fcntl
except ImportError:  # not POSIX: runs are not serialised
    fcntl = None  # type: ignore[assignment]

_LOCKS_HELD: set[str] = set()
_LOCKS_GUARD = threading.Lock()


@contextlib.contextmanager
def output_lock(out_dir: str | os.PathLike[str], what: str, protocol: dict[str, Any]) -> Iterator[None]:
    """Hold ``out_dir``'s lock for a run, or raise :class:`OutputInUseError` naming its holder.

    One output folder, one run at a time: two runs on one ``results.sqlite``
    would mix their rows (different settings) or plan every case twice (the
    same settings). The lock is a POSIX record lock (``fcntl.lockf``) on
    ``OUT/.rmbcore.lock``: the kernel drops it when the holder exits, however
    it exits (a SIGKILL too), so a killed run leaves no stale lock, and worker
    processes forked by the run do not inherit it. The file holds the holder's
    pid, command line and settings, for the message of a run that is refused.
    A second run in the same process is refused too.
    """
    path = Path(out_dir) / LOCK_NAME
    key = str(path.resolve())
    with _LOCKS_GUARD:
        if key in _LOCKS_HELD:
            raise OutputInUseError(f"{out_dir} is in use by another {what} run in this process")
        _LOCKS_HELD.add(key)
    fd = -1
    try:
        if fcntl is not None:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                if exc.errno not in (errno.EACCES, errno.EAGAIN):
                    raise
                raise OutputInUseError(_in_use_message(out_dir, fd, protocol)) from None
            holder = {"pid": os.getpid(), "command": " ".join(sys.argv), "started_at": _now(), "run": what,
                      "protocol": protocol}
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(holder, sort_keys=True).encode(), 0)
        yield
    finally:
        if fd >= 0:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
            os.close(fd)  # releases the lock
        with _LOCKS_GUARD:
            _LOCKS_HELD.discard(key)


def _in_use_message(out_dir: object, fd: int, protocol: dict[str, Any]) -> str:
    try:
        holder = json.loads(os.pread(fd, 1 << 20, 0).decode() or "{}")
    except (OSError, ValueError):
        holder = {}
    if not isinstance(holder, dict):
        holder = {}
    who = (f"pid {holder.get('pid', '?')}, started {holder.get('started_at', '?')}, "
           f"command {holder.get('command', '?')!r}")
    theirs = holder.get("protocol")
    if isinstance(theirs, dict) and theirs != protocol:
        key = next(k for k in sorted(set(theirs) | set(protocol)) if theirs.get(k) != protocol.get(k))
        return (f"{out_dir} is in use by another {holder.get('run', 'rmbcore')} run ({who}) with other settings "
                f"({key}={theirs.get(key)!r}, this run has {key}={protocol.get(key)!r}); "
                "use another --out, or wait for it to finish")
    return (f"{out_dir} is in use by another {holder.get('run', 'rmbcore')} run ({who}) with the same settings; "
            "when it has finished, rerun this command: it resumes where that run stopped")


def _database_error(exc: sqlite3.DatabaseError, db_path: object) -> Exception:
    """A corrupt or foreign file as a :class:`ResultsDatabaseError` naming it; other errors as they are."""
    name = getattr(exc, "sqlite_errorname", "")
    if name in ("SQLITE_NOTADB", "SQLITE_CORRUPT") or type(exc) is sqlite3.DatabaseError:
        return ResultsDatabaseError(f"{db_path}: not a usable results database ({exc}); move it away or use "
                                    "another --out")
    return exc


def open_db(path: str | os.PathLike[str]) -> sqlite3.Connection:
    """Open (creating if needed) a results database in WAL mode.

    Raises :class:`ResultsDatabaseError` (a ValueError) naming the file when
    it is not an SQLite database or is corrupt.
    """
    con = sqlite3.connect(str(path), timeout=60.0)
    try:
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
        con.executescript(SCHEMA)
        con.execute("SELECT COUNT(*) FROM meta").fetchone()
    except sqlite3.DatabaseError as exc:
        con.close()
        raise _database_error(exc, path) from None
    return con


def read_meta(con: sqlite3.Connection) -> dict[str, str]:
    return dict(con.execute("SELECT key, value FROM meta"))


def _set_meta(con: sqlite3.Connection, items: dict[str, str]) -> None:
    con.executemany("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", items.items())


def check_protocol(con: sqlite3.Connection, protocol: dict[str, Any], db_path: object) -> None:
    """Record ``protocol``, or refuse if the database was written with other settings.

    The read and the write are one ``BEGIN IMMEDIATE`` transaction, so two
    processes opening a new database together cannot both record theirs.
    """
    con.execute("BEGIN IMMEDIATE")
    try:
        stored = read_meta(con).get("protocol")
        if stored is None:
            _set_meta(con, {"protocol": json.dumps(protocol, sort_keys=True)})
        con.commit()
    except BaseException:
        con.rollback()
        raise
    if stored is None:
        return
    previous = json.loads(stored)
    for key in sorted(set(previous) | set(protocol)):
        if previous.get(key) != protocol.get(key):
            raise ProtocolMismatchError(
                f"{db_path} holds a run with {key}={previous.get(key)!r}, but this run has "
                f"{key}={protocol.get(key)!r}; rerun with the same settings to resume, or use another --out"
            )


def finished_maps(con: sqlite3.Connection, n_configs: int) -> set[str]:
    """map_ids whose rows for every configuration are in the database."""
    rows = con.execute("SELECT map_id FROM runs GROUP BY map_id HAVING COUNT(*) >= ?", (n_configs,))
    return {map_id for (map_id,) in rows}


def store_case(con: sqlite3.Connection, result: CaseResult) -> None:
    """Write one case's rows in one transaction."""
    placeholders = ", ".join("?" for _ in COLUMNS)
    sql = f"INSERT OR REPLACE INTO runs ({', '.join(COLUMNS)}) VALUES ({placeholders})"
    with con:
        con.executemany(sql, [tuple(row[c] for c in COLUMNS) for row in result.rows])


def export_csv(db: str | os.PathLike[str], path: str | os.PathLike[str]) -> int:
    """Write every row of ``runs`` to a CSV file (header = column names); return the row count.

    Rows are ordered by size, family, map_id, query and configuration; a NULL
    ``cost`` (no path) is an empty field.
    """
    db = Path(db)
    if db.is_dir():
        db = db / DB_NAME
    if not db.is_file():
        raise FileNotFoundError(f"{db}: no results database here (run 'rmbcore reproduce' first)")
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        try:
            cursor = con.execute(
                f"SELECT {', '.join(COLUMNS)} FROM runs ORDER BY size, family, map_id, query, config"
            )
        except sqlite3.DatabaseError as exc:
            raise _database_error(exc, db) from None
        count = 0
        with open(path, "w", newline="") as out:
            writer = csv.writer(out)
            writer.writerow(COLUMNS)
            try:
                for row in cursor:
                    writer.writerow(["" if v is None else v for v in row])
                    count += 1
            except sqlite3.DatabaseError as exc:
                raise _database_error(exc, db) from None
    finally:
        con.close()
    return count


# --------------------------------------------------------------------------- runner


def machine_description() -> str:
    """One line on the machine: CPU model, logical cores, memory, OS."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = ""
    try:
        pages, page_size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
        memory = f", {pages * page_size / 2**30:.1f} GiB"
    except (ValueError, OSError, AttributeError):
        pass
    return f"{cpu}, {os.cpu_count()} logical cores{memory}, {platform.system()} {platform.release()}"


def versions() -> dict[str, str]:
    from . import __version__

    found = {"rmbcore": __version__, "python": platform.python_version(), "numpy": np.__version__}
    for name in ("PIL", "dask", "distributed"):
        module = sys.modules.get(name)
        if module is not None:
            found[name] = getattr(module, "__version__", "?")
    return found


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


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


class _DaskExecutor:
    """A Dask distributed client's executor, closing the client on shutdown."""

    def __init__(self, address: str) -> None:
        try:
            from dask.distributed import Client
        except ImportError:
            raise ImportError(
                "--scheduler needs Dask distributed; install it with: pip install 'rmbcore[dask]'"
            ) from None
        try:
            self.client = Client(address, timeout="30s")
        except (OSError, TimeoutError) as exc:
            raise OSError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
        self.executor = self.client.get_executor(pure=False)
        self.workers = max(1, sum(self.client.nthreads().values()))

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        return self.executor.submit(fn, *args)

    def shutdown(self, wait: bool = True, cancel_futures: bool = False) -> None:
        self.executor.shutdown(wait=wait and not cancel_futures)
        self.client.close()


def make_executor(workers: int | None = None, scheduler: str | None = None) -> tuple[Any, int]:
    """The executor of a run and its parallelism: local processes, or a Dask cluster."""
    if scheduler:
        dask = _DaskExecutor(scheduler)
        return dask, dask.workers
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidOptionError(f"workers must be an integer >= 1, got {workers!r}")
    count = workers or os.cpu_count() or 1
    executor = cf.ProcessPoolExecutor(max_workers=count, initializer=_die_with_parent, initargs=(os.getpid(),))
    return executor, count


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: end this process when the run's parent process ends.

    A worker blocked reading its task pipe would otherwise outlive a parent
    killed with SIGKILL forever (the other workers hold the pipe's write end
    open, so it never sees EOF), holding the terminal's stdout open. On Linux
    the kernel sends the worker SIGKILL when its parent dies
    (``prctl(PR_SET_PDEATHSIG)``); everywhere, a daemon thread also checks
    once a second that the parent is still the one it started with.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    parent = os.getppid()
    # The parent may have died before prctl took effect (then this process was re-parented).
    if parent != parent_pid and not _process_alive(parent_pid):
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="rmbcore-parent-watch", daemon=True).start()


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(1)


def _progress_bar(total: int, initial: int, enabled: bool | None, unit: str = "map") -> Any:
    from tqdm import tqdm

    show = sys.stderr.isatty() if enabled is None else enabled
    return tqdm(total=total, initial=initial, unit=unit, desc=f"{unit}s", file=sys.stderr, disable=not show,
                dynamic_ncols=True, smoothing=0.05)


class _CaseStream:
    """Submits cases keeping ``window`` in flight and yields ``(case, future)`` as they finish.

    Futures that finish together are yielded in submission order. After
    :meth:`stop`, no new case is submitted; those in flight are still yielded,
    so their results can be saved. ``work`` is the function a worker runs on
    a case (picklable: a module-level function).
    """

    def __init__(self, executor: Any, cases: Iterable[Any], window: int,
                 work: Callable[[Any], Any] = run_case) -> None:
        self.executor, self.cases, self.window, self.work = executor, iter(cases), window, work
        self.stopped = False

    def stop(self) -> None:
        self.stopped = True

    def __iter__(self) -> Iterator[tuple[Any, cf.Future]]:
        pending: dict[cf.Future, Any] = {}

        def refill() -> None:
            while not self.stopped and len(pending) < self.window:
                case = next(self.cases, None)
                if case is None:
                    return
                pending[self.executor.submit(self.work, case)] = case

        refill()
        while pending:
            done, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for future in [f for f in pending if f in done]:
                yield pending.pop(future), future
            refill()


def _run_cases(
    executor: Any,
    cases: Sequence[Any],
    *,
    window: int,
    save: Callable[[Any], None],
    describe_saved: Callable[[], str],
    bar: Any,
    shutdown: bool,
    work: Callable[[Any], Any] = run_case,
) -> None:
    """Run ``cases``, calling ``save`` on each result as it arrives, in this process.

    On the first failure no new case starts; the ones in flight are saved, then
    :class:`ExperimentError` names the failed map. The progress ``bar`` is
    advanced per saved case and closed; ``shutdown`` also shuts the executor down.
    ``work`` is what a worker runs on a case (default :func:`run_case`); any
    case with a ``map_id`` works.
    """
    stream = _CaseStream(executor, cases, window, work)
    failure: tuple[Case, BaseException] | None = None
    try:
        for case, future in stream:
            try:
                result = future.result()
            except Exception as exc:  # a worker died, or planning raised: stop, keep what finished
                if failure is None:
                    failure = (case, exc)
                    stream.stop()
                continue
            save(result)
            bar.update(1)
    finally:
        bar.close()
        if shutdown:
            # Waiting is quick (nothing is left in flight, or the workers died with the interrupt) and avoids
            # CPython's "Bad file descriptor" noise at exit after a pool shut down without waiting.
            executor.shutdown(wait=True, cancel_futures=True)
    if failure is not None:
        failed, error = failure
        what = (f"a worker process died while planning {failed.map_id}" if isinstance(error, cf.BrokenExecutor)
                else f"planning {failed.map_id} failed")
        raise ExperimentError(
            f"{what}: {type(error).__name__}: {error}; {describe_saved()}: rerun the same command to resume"
        ) from error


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
        Subsets of :data:`~rmbcore.datasets.FAMILIES` and :data:`~rmbcore.datasets.SIZES`.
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
    from ._planning import DIAGONAL_RULES

    families = [check_family(f) for f in families]
    sizes = [check_size(s) for s in sizes]
    configs = tuple(configs)
    if not configs:
        raise InvalidOptionError("at least one configuration is needed")
    if diagonal not in DIAGONAL_RULES:
        raise InvalidOptionError(f"unknown diagonal rule {diagonal!r}; expected one of: {', '.join(DIAGONAL_RULES)}")
    if maps_per_family is not None and (isinstance(maps_per_family, bool) or maps_per_family < 1):
        raise InvalidOptionError(f"maps_per_family must be an integer >= 1 or None (all), got {maps_per_family!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidOptionError(f"seed must be an integer >= 0, got {seed!r}")
    source = None if dataset is None else str(Path(dataset).resolve())
    dataset_label = f"procedural:{seed}" if source is None else source
    protocol = {
        "dataset": dataset_label, "split": split, "families": families, "sizes": sizes,
        "maps_per_family": "all" if maps_per_family is None else int(maps_per_family),
        "configs": [asdict(c) for c in configs], "diagonal": diagonal, "queries_per_map": 1,
        "heuristic": "euclidean", "complete": True, "successors": "paper",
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
            raise _database_error(exc, db_path) from None
        meta = read_meta(con)
        with con:
            _set_meta(con, {
                "dataset": dataset_label, "machine": machine_description(),
                "versions": json.dumps(versions(), sort_keys=True),
                "map_source": json.dumps(map_source, sort_keys=True),
                **({} if "started_at" in meta else {"started_at": _now()}),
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
                    executor, parallelism = make_executor(workers, scheduler)

                def save(result: CaseResult) -> None:
                    nonlocal ran
                    if export_maps:
                        write_prepared_map(result.prepared(), out, result.optimal_cost)
                    store_case(con, result)
                    ran += 1

                _run_cases(executor, todo, window=max(4, 3 * parallelism), save=save,
                           describe_saved=lambda: f"{skipped + ran} of {len(cases)} maps are saved in {db_path}",
                           bar=_progress_bar(len(cases), skipped, progress), shutdown=own_executor)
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
        _set_meta(con, {"wall_s": f"{float(meta.get('wall_s', 0.0)) + wall:.3f}"})
        if finished and "finished_at" not in meta:
            _set_meta(con, {"finished_at": _now()})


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
    source = None if dataset is None else str(Path(dataset).resolve())
    families = [check_family(f) for f in families]
    sizes = [check_size(s) for s in sizes]
    cases = plan_cases(source, families, sizes, maps_per_family, configs_named(["astar"]), diagonal, split, seed)
    protocol = {"dataset": f"procedural:{seed}" if source is None else source, "split": split,
                "families": families, "sizes": sizes, "diagonal": diagonal,
                "maps_per_family": "all" if maps_per_family is None else int(maps_per_family)}
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    with output_lock(out_dir, "prepare", protocol):
        executor, parallelism = make_executor(workers)
        written = 0

        def save(result: CaseResult) -> None:
            nonlocal written
            write_prepared_map(result.prepared(), out_dir, result.optimal_cost)
            written += 1

        _run_cases(executor, cases, window=max(4, 3 * parallelism), save=save,
                   describe_saved=lambda: f"{written} of {len(cases)} maps are written in {Path(out_dir) / 'maps'}",
                   bar=_progress_bar(len(cases), 0, progress), shutdown=True)
    return len(cases)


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
    "run_experiment",
]
