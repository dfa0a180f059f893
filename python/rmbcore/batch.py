"""Many queries on one grid, across threads: :func:`plan_many`.

The queries run in the C++ core on ``std::thread`` workers with the GIL
released. Each worker owns one native planner (16 bytes of search state per
cell) and reuses it for every query it takes, so a query allocates nothing
proportional to the grid. The result of a query does not depend on the thread
that ran it: ``plan_many`` returns exactly what one-by-one :func:`rmbcore.plan`
calls return (``time_s`` aside, which is measured per query).

Conventions are those of :func:`rmbcore.plan`: cells are ``(row, col)``,
non-zero cells are obstacles, a path's cost is its polyline length.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._grid import as_costs, as_grid
from ._planning import PlanResult, make_options
from .errors import BlockedCellError, InvalidOptionError, OutOfGridError
from .inflation import inflated_for_queries

__all__ = ["plan_many"]


def _as_cells(values: Any, what: str) -> np.ndarray:
    """``values`` as a ``(K, 2)`` int64 array of integer cells; errors name the bad query."""
    array = np.asarray(values)
    if array.size == 0:
        return np.zeros((0, 2), np.int64)
    if array.ndim != 2 or array.shape[1] != 2:
        raise InvalidOptionError(f"{what} must be a (K, 2) array of (row, col) cells, got shape {array.shape}")
    if array.dtype == np.bool_ or not (
        np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)
    ):
        raise TypeError(f"{what} must hold integer (row, col) cells, got dtype {array.dtype}")
    if np.issubdtype(array.dtype, np.floating):
        bad = ~(np.isfinite(array) & (array == np.round(array))).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise TypeError(f"query {i}: {what[:-1]} {tuple(array[i].tolist())} is not a pair of integers")
        array = np.clip(array, -(2**40), 2**40)  # out of any grid, still reported as outside
    return array.astype(np.int64)


def _check_queries(grid: np.ndarray, cells: np.ndarray, what: str) -> None:
    """Raise for the first query whose cell is outside the grid or blocked, naming its index."""
    rows, cols = cells[:, 0], cells[:, 1]
    outside = (rows < 0) | (rows >= grid.shape[0]) | (cols < 0) | (cols >= grid.shape[1])
    if outside.any():
        i = int(np.argmax(outside))
        raise OutOfGridError(
            f"query {i}: {what} {tuple(cells[i].tolist())} is outside the grid of shape {grid.shape}"
        )
    blocked = grid[rows, cols] != 0
    if blocked.any():
        i = int(np.argmax(blocked))
        raise BlockedCellError(f"query {i}: {what} {tuple(cells[i].tolist())} is an obstacle")


def plan_many(
    grid: Any, starts: Any, goals: Any, *, threads: int = 0, robot_radius: float = 0.0, costs: Any = None,
    **options: Any,
) -> list[PlanResult]:
    """Plan many queries on one grid across threads.

    Parameters
    ----------
    grid : array-like, 2-D
        Non-zero cells are obstacles (as for :func:`rmbcore.plan`).
    starts, goals : array-like, shape (K, 2)
        Query ``i`` goes from ``starts[i]`` to ``goals[i]``, ``(row, col)`` cells.
    threads : int
        Number of worker threads; ``0`` (default) uses every core
        (``std::thread::hardware_concurrency``). Never more than ``K`` are started.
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
        ``record_expanded``); the same for every query.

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
        raise TypeError(f"threads must be an integer >= 0 (0 = all cores), got {threads!r}")
    if threads < 0:
        raise InvalidOptionError(f"threads must be >= 0 (0 = all cores), got {threads}")
    opts = make_options(**options)
    s = _as_cells(starts, "starts")
    g = _as_cells(goals, "goals")
    if len(s) != len(g):
        raise InvalidOptionError(f"starts and goals differ in length: {len(s)} and {len(g)}")
    if robot_radius:
        _check_queries(as_grid(grid), s, "start")
        _check_queries(as_grid(grid), g, "goal")
        labelled = [(f"query {i}: {what}", cell) for i in range(len(s)) for what, cell in
                    (("start", s[i].tolist()), ("goal", g[i].tolist()))]
        grid = inflated_for_queries(grid, robot_radius, labelled)
    array = as_grid(grid)
    _check_queries(array, s, "start")
    _check_queries(array, g, "goal")
    weights = as_costs(costs, array)
    if weights is None:
        raws = _core.plan_many(array, s, g, opts, int(threads))
    else:
        raws = _core.plan_many(array, s, g, opts, int(threads), weights)
    return [PlanResult._from_raw(raw, opts, weights is not None) for raw in raws]
