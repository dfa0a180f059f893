"""Many independent work items in parallel, safely: the machinery under ``reproduce``, ``prepare``, ``select-n``.

* :func:`make_executor` — local worker processes (never more than there are
  work items, and no more than the machine can hold: :func:`worker_count`)
  or the executor of a Dask distributed cluster;
* :func:`die_with_parent` — the initializer that ends a worker when the
  process that started it ends, however it ends;
* :func:`run_cases` — submits items keeping a window in flight, hands each
  result to ``save`` in this process as it arrives, and on the first failure
  starts nothing new, saves what is in flight and raises
  :class:`ExperimentError`;
* :func:`progress_bar` — a tqdm bar on stderr, shown when it is a terminal;
* :func:`output_lock` — one run per output folder (:class:`OutputInUseError`).

Nothing here knows what a work item is: anything picklable with a
``map_id`` works (docs/design.md §7).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import datetime
import errno
import json
import os
import platform
import signal
import sys
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import _checks
from ..errors import InvalidOptionError

__all__ = [
    "LOCK_NAME",
    "ExperimentError",
    "OutputInUseError",
    "die_with_parent",
    "machine_description",
    "make_executor",
    "max_workers",
    "output_lock",
    "pack_grid",
    "progress_bar",
    "run_cases",
    "unpack_grid",
    "versions",
    "worker_count",
]


class ExperimentError(RuntimeError):
    """The run stopped (a worker died or a case failed); finished cases are saved."""


class OutputInUseError(RuntimeError):
    """Another run holds the output folder; the message names it (pid, command, settings)."""


# --------------------------------------------------------------------------- grids for workers


def pack_grid(grid: np.ndarray) -> tuple[bytes, tuple[int, int]]:
    """A bool grid as 1 bit per cell, for a worker's result or task: ``(bytes, shape)``.

    >>> g = np.array([[True, False, False], [False, False, True]])
    >>> bool((unpack_grid(*pack_grid(g)) == g).all())
    True
    """
    grid = np.asarray(grid, dtype=bool)
    return np.packbits(grid).tobytes(), (int(grid.shape[0]), int(grid.shape[1]))


def unpack_grid(packed: bytes, shape: Sequence[int]) -> np.ndarray:
    """The bool grid :func:`pack_grid` packed."""
    rows, cols = int(shape[0]), int(shape[1])
    bits = np.unpackbits(np.frombuffer(packed, np.uint8), count=rows * cols)
    return bits.reshape(rows, cols).astype(bool)


# --------------------------------------------------------------------------- one run per output folder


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

    The run's lock is the file's byte 0; byte 1 guards that note. A run takes
    byte 1 (waiting for it) around trying byte 0 and writing or reading the
    note, and the holder again around erasing it at the end, so a refused run
    always reads a whole note of the run that holds the folder, never one not
    yet written or being erased. Byte 1 is held for a few system calls, never
    while a run runs.
    """
    path = Path(out_dir) / LOCK_NAME
    key = str(path.resolve())
    with _LOCKS_GUARD:
        if key in _LOCKS_HELD:
            raise OutputInUseError(f"{out_dir} is in use by another {what} run in this process")
        _LOCKS_HELD.add(key)
    fd = -1
    holding = False
    try:
        if fcntl is not None:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
            fcntl.lockf(fd, fcntl.LOCK_EX, 1, 1)  # the note's lock
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB, 1, 0)  # the run's lock
            except OSError as exc:
                if exc.errno not in (errno.EACCES, errno.EAGAIN):
                    raise
                raise OutputInUseError(_in_use_message(out_dir, fd, protocol)) from None
            holding = True
            holder = {"pid": os.getpid(), "command": " ".join(sys.argv), "started_at": now(), "run": what,
                      "protocol": protocol}
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(holder, sort_keys=True).encode(), 0)
            fcntl.lockf(fd, fcntl.LOCK_UN, 1, 1)
        yield
    finally:
        if fd >= 0:
            if holding:  # erase the note (only the holder's own), then release both locks at once
                with contextlib.suppress(OSError):
                    fcntl.lockf(fd, fcntl.LOCK_EX, 1, 1)
                    os.ftruncate(fd, 0)
            os.close(fd)  # releases the locks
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


# --------------------------------------------------------------------------- the machine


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
    from .. import __version__

    found = {"rmbcore": __version__, "python": platform.python_version(), "numpy": np.__version__}
    for name in ("PIL", "dask", "distributed"):
        module = sys.modules.get(name)
        if module is not None:
            found[name] = getattr(module, "__version__", "?")
    return found


def now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


# --------------------------------------------------------------------------- executors


class DaskExecutor:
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


#: Local worker processes per logical core beyond which a run is refused: each is a Python process
#: with its own planner buffers (tens of MB), and more of them than this only queue for the cores.
WORKERS_PER_CORE = 8


def max_workers() -> int:
    """The most local worker processes a run may start on this machine (:data:`WORKERS_PER_CORE` per core, >= 32)."""
    return max(32, WORKERS_PER_CORE * (os.cpu_count() or 1))


def worker_count(workers: int | None, items: int | None = None) -> int:
    """How many local worker processes to start for ``items`` work items.

    ``workers`` (default: the CPU count), never more than ``items`` (there is
    nothing for the others to do) and at least 1. A count beyond
    :func:`max_workers` that the run would really start is refused with
    :class:`~rmbcore.errors.InvalidOptionError`, naming both numbers.

    >>> worker_count(1000, items=5)
    5
    >>> worker_count(2, items=5)
    2
    """
    workers = _checks.integer(workers, "workers", minimum=1, none=True)
    count = int(workers) if workers else (os.cpu_count() or 1)
    if items is not None:
        count = max(1, min(count, int(items)))
    if count > max_workers():
        raise InvalidOptionError(
            f"workers={workers} would start {count} worker processes; this machine ({os.cpu_count()} logical "
            f"cores) runs at most {max_workers()}; use fewer"
        )
    return count


def make_executor(
    workers: int | None = None, scheduler: str | None = None, items: int | None = None,
) -> tuple[Any, int]:
    """The executor of a run and its parallelism: local processes (:func:`worker_count`), or a Dask cluster.

    ``items`` is the number of work items the run has, when known: no more
    processes are started than there are items.
    """
    if scheduler:
        dask = DaskExecutor(scheduler)
        return dask, dask.workers
    count = worker_count(workers, items)
    executor = cf.ProcessPoolExecutor(max_workers=count, initializer=die_with_parent, initargs=(os.getpid(),))
    return executor, count


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent_pid: int) -> None:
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


def progress_bar(total: int, initial: int, enabled: bool | None, unit: str = "map") -> Any:
    from tqdm import tqdm

    show = sys.stderr.isatty() if enabled is None else enabled
    return tqdm(total=total, initial=initial, unit=unit, desc=f"{unit}s", file=sys.stderr, disable=not show,
                dynamic_ncols=True, smoothing=0.05)


class CaseStream:
    """Submits cases keeping ``window`` in flight and yields ``(case, future)`` as they finish.

    Futures that finish together are yielded in submission order. After
    :meth:`stop`, no new case is submitted; those in flight are still yielded,
    so their results can be saved. ``work`` is the function a worker runs on
    a case (picklable: a module-level function).
    """

    def __init__(self, executor: Any, cases: Iterable[Any], window: int, work: Callable[[Any], Any]) -> None:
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


def run_cases(
    executor: Any,
    cases: Sequence[Any],
    *,
    window: int,
    save: Callable[[Any], None],
    describe_saved: Callable[[], str],
    bar: Any,
    shutdown: bool,
    work: Callable[[Any], Any],
) -> None:
    """Run ``cases``, calling ``save`` on each result as it arrives, in this process.

    On the first failure no new case starts; the ones in flight are saved, then
    :class:`ExperimentError` names the failed map. The progress ``bar`` is
    advanced per saved case and closed; ``shutdown`` also shuts the executor down.
    ``work`` is what a worker runs on a case (a module-level function, so it
    pickles); any case with a ``map_id`` works.
    """
    stream = CaseStream(executor, cases, window, work)
    failure: tuple[Any, BaseException] | None = None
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
