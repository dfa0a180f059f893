"""Many queries on one grid, across threads: :func:`plan_many`.

The queries run in the C++ core on ``std::thread`` workers with the GIL
released. Each worker owns one native planner (16 bytes of search state per
cell) and reuses it for every query it takes, so a query allocates nothing
proportional to the grid. The result of a query does not depend on the thread
that ran it: ``plan_many`` returns exactly what one-by-one :func:`rmbcore.plan`
calls return (``time_s`` aside, which is measured per query). With
``algorithm="jps_plus"`` the jump table is built once for the batch and the
workers share it, read-only.

Conventions are those of :func:`rmbcore.plan`: cells are ``(row, col)``,
non-zero cells are obstacles, a path's cost is its polyline length.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from .._grid import as_cell, as_costs, as_grid, number_text
from ..costmaps.inflation import inflated_for_queries
from ..errors import BlockedCellError, InvalidOptionError, OutOfGridError
from .api import PlanResult, cancel_arg
from .options import make_options

__all__ = ["plan_many"]


#: Most worker threads ``plan_many`` starts (each owns search buffers sized to the grid).
MAX_THREADS = 1024

# Coordinates are clipped to this before the int64 cast: out of any grid, and never wrapping.
_FAR = 2**62


def _as_cells(values: Any, what: str) -> tuple[np.ndarray, np.ndarray]:
    """``values`` as a ``(K, 2)`` int64 array of integer cells, and the array as given (for messages).

    Errors name the bad query. Values beyond any grid are clipped, so a
    ``uint64`` or ``1e20`` coordinate stays outside the grid instead of wrapping.
    """
    if isinstance(values, np.ma.MaskedArray):
        raise TypeError(f"{what} is a masked array; drop the masked queries first (np.ma.compress_rows)")
    if isinstance(values, (dict, set, frozenset, str, bytes)):
        raise TypeError(f"{what} must be a (K, 2) array-like of (row, col) cells, got a {type(values).__name__}")
    try:
        array = np.asarray(values)
    except ValueError:  # ragged nested lists
        detail = ""
        try:
            for i, value in enumerate(values):
                if not hasattr(value, "__len__") or len(value) != 2:
                    text = repr(value)
                    detail = f": query {i} is {text if len(text) < 60 else text[:57] + '...'}, not a (row, col) pair"
                    break
        except TypeError:
            pass
        raise InvalidOptionError(f"{what} is ragged (every query must be a (row, col) pair){detail}") from None
    if array.size == 0:
        return np.zeros((0, 2), np.int64), array
    # Messages name a query as given: numpy turns [(np.uint64(2**64 - 1), 0)] into float64, which rounds it.
    given = values if isinstance(values, (list, tuple)) and len(values) == len(array) else array
    if array.ndim != 2 or array.shape[1] != 2:
        raise InvalidOptionError(f"{what} must be a (K, 2) array of (row, col) cells, got shape {array.shape}")
    if array.dtype == object:  # Python ints beyond int64 (or mixed types): each query checked as plan() does
        return _object_cells(array, what), array
    if array.dtype == np.bool_ or not (
        np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)
    ):
        raise TypeError(f"{what} must hold integer (row, col) cells, got dtype {array.dtype}")
    if np.issubdtype(array.dtype, np.floating):
        bad = ~(np.isfinite(array) & (array == np.round(array))).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise TypeError(f"query {i}: {what[:-1]} {tuple(array[i].tolist())} is not a pair of integers")
        return np.clip(array, -_FAR, _FAR).astype(np.int64), given
    if array.dtype == np.uint64:
        return np.minimum(array, _FAR).astype(np.int64), given
    return array.astype(np.int64), given


def _object_cells(array: np.ndarray, what: str) -> np.ndarray:
    """An object array of (row, col) pairs as clipped int64 cells; ``TypeError`` naming a query that is not integers."""
    cells = np.empty(array.shape, np.int64)
    for i, pair in enumerate(array):
        try:
            row, col = as_cell(tuple(pair), what[:-1])
        except TypeError:
            raise TypeError(f"query {i}: {what[:-1]} {tuple(pair)} is not a pair of integers") from None
        cells[i] = (max(-_FAR, min(_FAR, row)), max(-_FAR, min(_FAR, col)))
    return cells


def _cell_text(original: Any, i: int) -> tuple[int, ...]:
    """Query ``i``'s cell as the caller gave it (``1e20`` as 100000000000000000000, not a clipped value)."""
    return tuple(int(v) for v in original[i])


def _check_queries(grid: np.ndarray, cells: np.ndarray, what: str, original: np.ndarray | None = None) -> None:
    """Raise for the first query whose cell is outside the grid or blocked, naming its index."""
    shown = cells if original is None else original
    rows, cols = cells[:, 0], cells[:, 1]
    outside = (rows < 0) | (rows >= grid.shape[0]) | (cols < 0) | (cols >= grid.shape[1])
    if outside.any():
        i = int(np.argmax(outside))
        raise OutOfGridError(
            f"query {i}: {what} {_cell_text(shown, i)} is outside the grid of shape {grid.shape}"
        )
    blocked = grid[rows, cols] != 0
    if blocked.any():
        i = int(np.argmax(blocked))
        raise BlockedCellError(f"query {i}: {what} {_cell_text(shown, i)} is an obstacle")


def plan_many(
    grid: Any, starts: Any, goals: Any, *, threads: int = 0, robot_radius: float = 0.0, costs: Any = None,
    cancel: Any = None, **options: Any,
) -> list[PlanResult]:
    """Plan many queries on one grid across threads.

    Parameters
    ----------
    grid : array-like, 2-D
        Non-zero cells are obstacles (as for :func:`rmbcore.plan`).
    starts, goals : array-like, shape (K, 2)
        Query ``i`` goes from ``starts[i]`` to ``goals[i]``, ``(row, col)`` cells.
    threads : int
        Number of worker threads, ``0..MAX_THREADS`` (1024); ``0`` (default)
        uses every core (``std::thread::hardware_concurrency``). Never more
        than ``K`` are started.
    robot_radius : float
        As for :func:`rmbcore.plan`: the obstacles are grown once by this radius
        (metres for a GridMap, cells for an array) and every start and goal is
        checked against the grown grid.
    costs : array-like, optional
        Per-cell traversal costs, as for :func:`rmbcore.plan`; validated once
        and shared by every query (float32 row-major is viewed, not copied).
    **options
        The planner options of :func:`rmbcore.plan` (``algorithm``, ``n``,
        ``alpha``, ``heuristic``, ``diagonal``, ``complete``, ``weight``,
        ``record_expanded``, ``successors``, and the bounds ``max_expansions``
        and ``time_limit``, which apply to each query); the same for every query.
    cancel : rmbcore.CancelToken, optional
        Cancelling it (from another thread) stops the batch: the searches in
        progress return ``"cancelled"`` within 1024 expansions, the queries
        not yet started are ``"cancelled"`` too, and the list comes back
        (no exception; Ctrl-C raises ``KeyboardInterrupt`` instead).

    Returns
    -------
    list of PlanResult
        One per query, in query order, equal to what ``rmbcore.plan`` returns
        for it (``time_s`` is measured per query).

    Raises
    ------
    OutOfGridError, BlockedCellError
        A start or goal outside the grid or on an obstacle; checked for every
        query before any runs, and the message names the query's index.
    InvalidOptionError, TypeError
        A bad grid, option, ``threads`` value, or mismatched ``starts`` / ``goals``.

    Examples
    --------
    >>> import numpy as np, rmbcore
    >>> grid = np.zeros((20, 20), bool); grid[5:15, 10] = True
    >>> results = rmbcore.plan_many(grid, [(0, 0), (10, 0)], [(19, 19), (10, 19)],
    ...                             algorithm="astar", threads=2)
    >>> [r.status for r in results], round(results[1].cost, 3)
    (['found', 'found'], 23.142)
    >>> rmbcore.plan_many(grid, [(0, 0), (10, 10)], [(1, 1), (2, 2)])
    Traceback (most recent call last):
    ...
    rmbcore._core.BlockedCellError: query 1: start (10, 10) is an obstacle
    """
    if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads must be an integer in 0..{MAX_THREADS} (0 = all cores), got {threads!r}")
    if not 0 <= threads <= MAX_THREADS:
        raise InvalidOptionError(f"threads must be in 0..{MAX_THREADS} (0 = all cores), got {number_text(threads)}")
    opts = make_options(**options)
    token = cancel_arg(cancel)
    s, s_given = _as_cells(starts, "starts")
    g, g_given = _as_cells(goals, "goals")
    if len(s) != len(g):
        raise InvalidOptionError(f"starts and goals differ in length: {len(s)} and {len(g)}")
    if robot_radius:
        _check_queries(as_grid(grid), s, "start", s_given)
        _check_queries(as_grid(grid), g, "goal", g_given)
        labelled = [(f"query {i}: {what}", cell) for i in range(len(s)) for what, cell in
                    (("start", s[i].tolist()), ("goal", g[i].tolist()))]
        grid = inflated_for_queries(grid, robot_radius, labelled)
    array = as_grid(grid)
    _check_queries(array, s, "start", s_given)
    _check_queries(array, g, "goal", g_given)
    weights = as_costs(costs, array)
    raws = _core.plan_many(array, s, g, opts, int(threads), weights, token)
    return [PlanResult._from_raw(raw, opts, weights is not None) for raw in raws]
