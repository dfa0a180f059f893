"""Planning on numpy occupancy grids: :func:`plan` and :class:`PlanResult`.

Conventions (the same everywhere in rmbcore):

* A grid is any 2-D array-like; a non-zero cell is an obstacle.
* Cells are ``(row, col)`` in numpy order.
* Moves are 8-connected; ``diagonal`` says when a diagonal step is legal:
  ``"no_corner_cut"`` (default; both orthogonal neighbours must be free — the
  MovingAI rule), ``"allow"`` (only the destination is checked) or ``"never"``
  (4-connected).
* A path is a ``(N, 2)`` int32 array of waypoints, start first and goal last.
  Its ``cost`` is the Euclidean length of the polyline through the waypoints,
  whatever cost the planner searched with.
* ``costs`` (optional) gives each cell a traversal cost ``>= 1``: a move costs
  its length (1 or sqrt 2) times the cost of the cell it enters; an RMB
  motion-block move the sum of that over the cells its sweep passes. astar,
  dijkstra and rmb minimise that (``PlanResult.weighted_cost``); bfs and dfs
  ignore costs; jps refuses them (it needs uniform costs).

Layering: map preparation (:mod:`rmbcore.costmaps.inflation` for ``robot_radius``,
:mod:`rmbcore.costmaps` for costs) runs first and hands this module a grid and
costs; nothing here calls back up into it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from .._grid import as_cell as _as_cell
from .._grid import as_costs, as_grid, costmap_codes, unknown_code
from .._grid import check_cell as _check_cell
from .._grid import check_inside as _check_inside
from ..costmaps.codes import COST_TRAVEL_MULTIPLIER
from ..costmaps.inflation import inflated_for_queries, nonnegative
from ..errors import BlockedCellError, InvalidOptionError, OutOfGridError
from ..maps import GridMap
from .options import _D, _OPTIONS_CACHE_SIZE, ALGORITHMS, DIAGONAL_RULES, HEURISTICS, OPEN_LISTS, make_options

__all__ = [
    "ALGORITHMS", "DIAGONAL_RULES", "HEURISTICS", "OPEN_LISTS", "BlockedCellError", "InvalidOptionError",
    "OutOfGridError", "PlanResult", "Planner", "as_costs", "as_grid", "make_options", "path_cost", "plan",
    "segment_free",
]

@dataclass(frozen=True)
class PlanResult:
    """The outcome of one query. ``bool(result)`` is ``result.found``.

    ``status`` is ``"found"``, ``"no_path"`` (the goal is unreachable),
    ``"not_found"`` (strict RMB, ``complete=False``, gave up although a path
    may exist), or, for a bounded search, ``"expansion_limit"``
    (``max_expansions`` reached), ``"time_limit"`` (``time_limit`` seconds
    passed) or ``"cancelled"`` (the search's cancellation flag was set, as
    an interrupted :func:`rmbcore.plan_many` does); those three return no path.
    ``path`` holds the waypoints, start and goal included (shape
    ``(0, 2)`` when none); ``cost`` is their polyline length (``math.inf``
    when none). ``expanded`` counts nodes taken from OPEN and expanded (the
    paper's "search cells"), ``generated`` pushes onto OPEN, ``checked`` cells
    examined by sweeps; ``time_s`` is the search's wall time measured in C++.
    ``expanded_cells`` is the ``(expanded, 2)`` array of expanded cells in
    expansion order when planned with ``record_expanded=True``, else ``None``.
    ``weighted_cost`` is the cost the search minimised: the path's cost over
    the cell costs when planned with ``costs`` (sum of move length x cost of
    the cell entered), else the same as ``cost`` up to float rounding
    (``math.inf`` when no path). ``weighted`` says whether the search ran
    over a cost array.
    """

    status: str
    path: np.ndarray
    cost: float
    expanded: int
    generated: int
    checked: int
    time_s: float
    algorithm: str = ""
    expanded_cells: np.ndarray | None = field(default=None, repr=False, compare=False)
    options: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    fallbacks: int = 0
    weighted_cost: float = math.inf
    weighted: bool = False

    @property
    def found(self) -> bool:
        return self.status == "found"

    def __bool__(self) -> bool:
        return self.found

    def cells(self) -> np.ndarray:
        """Every cell the path traverses, start and goal included, as a chain of single moves.

        >>> import numpy as np
        >>> plan(np.zeros((3, 5)), (0, 0), (0, 4), algorithm="rmb", n=4).cells().tolist()
        [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4]]
        """
        return _core.densify(self.path) if len(self.path) else np.zeros((0, 2), np.int32)

    @classmethod
    def _from_raw(cls, raw: Any, options: _core.Options, weighted: bool = False) -> PlanResult:
        status = raw.status
        # Filled in directly rather than through the frozen dataclass __init__
        # (one object.__setattr__ per field): this is on every query's path and
        # is most of the Python call overhead of a short query.
        result = object.__new__(cls)
        result.__dict__.update(
            status=status,
            path=raw.waypoints,
            cost=float(raw.cost) if status == "found" else math.inf,
            expanded=int(raw.expanded),
            generated=int(raw.generated),
            checked=int(raw.checked),
            time_s=float(raw.time_s),
            fallbacks=int(raw.fallbacks),
            weighted_cost=float(raw.weighted_cost) if status == "found" else math.inf,
            weighted=weighted,
            algorithm=options.algorithm,
            expanded_cells=raw.expanded_cells if options.record_expanded else None,
            options=_options_dict(options),
        )
        return result


# id(options) -> (options, its dict); the options object is kept alive so its id stays its own.
_OPTIONS_DICTS: dict[int, tuple[_core.Options, dict[str, Any]]] = {}


def _options_dict(options: _core.Options) -> dict[str, Any]:
    hit = _OPTIONS_DICTS.get(id(options))
    if hit is not None and hit[0] is options:
        return dict(hit[1])  # a copy: each result owns its dict
    values = _options_values(options)
    if len(_OPTIONS_DICTS) < _OPTIONS_CACHE_SIZE:
        _OPTIONS_DICTS[id(options)] = (options, values)
    return dict(values)


def _options_values(options: _core.Options) -> dict[str, Any]:
    return {
        "algorithm": options.algorithm,
        "n": options.n,
        "alpha": options.alpha,
        "heuristic": options.heuristic,
        "diagonal": options.diagonal,
        "complete": options.complete,
        "weight": options.weight,
        "record_expanded": options.record_expanded,
        "successors": options.successors,
        "max_expansions": options.max_expansions or None,
        "time_limit": options.time_limit_s or None,
        "open_list": options.open_list,
        "corridor": options.corridor,
    }


def plan(
    grid: Any,
    start: Sequence[int],
    goal: Sequence[int],
    *,
    algorithm: str = _D["algorithm"],
    n: int = _D["n"],
    alpha: float = _D["alpha"],
    heuristic: str = _D["heuristic"],
    diagonal: str = _D["diagonal"],
    complete: bool = _D["complete"],
    weight: float = _D["weight"],
    record_expanded: bool = _D["record_expanded"],
    robot_radius: float = 0.0,
    successors: str = _D["successors"],
    costs: Any = None,
    max_expansions: int | None = None,
    time_limit: float | None = None,
    open_list: str = _D["open_list"],
    cancel: Any = None,
    corridor: int = _D["corridor"],
) -> PlanResult:
    """Plan a path on an occupancy grid, optionally over per-cell traversal costs.

    Parameters
    ----------
    grid : array-like, 2-D
        Non-zero cells are obstacles. bool/uint8/int8 arrays are viewed without
        a copy; other dtypes are converted with ``grid != 0``.
    start, goal : (row, col)
        Free cells inside the grid.
    algorithm : str
        One of :data:`ALGORITHMS`: ``"rmb"`` (robot motion block A*, default),
        ``"astar"``, ``"dijkstra"``, ``"bfs"``, ``"dfs"``, ``"jps"`` (Jump Point
        Search: optimal, fast on open maps; ``diagonal="no_corner_cut"`` only),
        ``"jps_plus"`` (JPS+: JPS with its jumps precomputed per grid, 16
        bytes per cell; this one-off call builds that table, milliseconds on a
        512 x 512 grid, so for many queries keep a :class:`Planner`, which
        builds it once, or use :func:`plan_many`), ``"jps2"`` and
        ``"jps2_plus"`` (jps and jps_plus with intermediate pruning: the same
        costs, fewer expansions).
    n : int
        Motion block size of RMB A* (Eq. 1 of the paper); ignored by the others.
    alpha : float
        Adaptive-cost weight of RMB A* (Eq. 3), ``>= 0``; 0 gives plain A* over
        the motion block.
    heuristic : {"euclidean", "octile"}
    diagonal : {"no_corner_cut", "allow", "never"}
    complete : bool
        RMB only: when the strict motion-block search runs dry, fall back to
        short moves, so a path is found whenever one exists. ``False`` keeps
        the paper's strict behaviour and may answer ``"not_found"``.
        ``PlanResult.fallbacks`` counts the times that global fallback ran.
    successors : {"openings", "paper"}
        RMB only: which swept cells become successors. ``"paper"`` is the
        paper's reading (docs/design.md §3), what ``rmbcore reproduce`` runs;
        ``"openings"`` also keeps the last free cell of a sweep stopped early
        and the cells where a side opens (doors, corridor mouths), and lets
        them into OPEN when the motion-block lattice runs dry, before the
        global fallback. See the README for the measurements behind the default.
    weight : float
        Heuristic weight ``>= 1`` (weighted A*): ``f = g + weight * h``; for
        astar the cost is then at most ``weight`` times the optimum. Used by
        astar and rmb; ignored by the others.
    record_expanded : bool
        Also return the expanded cells (``PlanResult.expanded_cells``), e.g. to
        draw the searched area.
    robot_radius : float
        Grow obstacles by this radius first (:func:`rmbcore.inflate`): in
        cells for a plain array, in metres for a :class:`rmbcore.GridMap`. A
        start or goal within it raises :class:`rmbcore.costmaps.InflatedCellError`.
    costs : array-like, optional
        Traversal cost of entering each cell, the grid's shape, every free
        cell's cost a finite number ``>= 1`` (values at obstacle cells are
        ignored, ``inf`` included). A move costs its length (1 or sqrt 2) times
        the cost of the cell it enters; an RMB move the sum over the cells
        its sweep passes. astar, dijkstra and rmb minimise that; the
        Euclidean heuristic stays admissible because costs are >= 1, so
        astar and dijkstra are optimal over the costs and weighted A* is
        within ``weight`` of that optimum. bfs and dfs ignore costs; jps
        refuses them. C-contiguous float32 is viewed without a copy; other
        numeric dtypes (uint8, float64, ...) are converted (a copy). Make them
        from a map with :func:`rmbcore.costmap` and :func:`rmbcore.traversal_costs`.
    max_expansions : int, optional
        Stop the search after this many expansions (``>= 1``) with status
        ``"expansion_limit"`` and no path. ``None`` (default): no bound.
    time_limit : float, optional
        Stop the search after this many seconds of wall time (``> 0``) with
        status ``"time_limit"`` and no path; the clock is read every 1024
        expansions, so the search overruns the limit by at most that many.
        The time is the search's own (a ``jps_plus`` table this call builds
        first is not counted). ``None`` (default): no bound.
    open_list : {"auto", "indexed", "heap", "radix"}
        The OPEN list of astar and dijkstra. ``"auto"`` (default): over costs
        the fastest exact search (astar with ``weight=1``: jump point search
        over costs, ``jps_cost``, or the cost search; dijkstra: the cost
        search), optimal, paths of equal cost may differ from the heap's;
        otherwise ``"indexed"``. ``"heap"`` is the binary heap
        (``std::priority_queue``, lazy deletion) the paper's configurations
        run; ``"indexed"`` (beyond the paper) a binary heap with
        decrease-key that takes the nodes in the heap's order (the same
        paths and counters) without its stale entries; ``"radix"`` (beyond
        the paper) a radix heap over f: the same optimal costs, paths of
        equal cost may differ, and over costs (a costmap Planner, or float
        costs) it runs the cost search of docs/design.md §6, an exact bucket
        queue over a flat search state, much faster (bench/README.md).
        Needs ``weight=1`` for astar. Planners other
        than astar and dijkstra ignore ``"heap"`` and ``"indexed"``.
    cancel : rmbcore.CancelToken, optional
        Stop the search when the token is cancelled (from another thread):
        it then returns within 1024 expansions with status ``"cancelled"``
        and no path. Not a CancelToken: ``TypeError``. Ctrl-C (SIGINT) during
        the search stops it the same way, then raises ``KeyboardInterrupt``
        (on the main thread, with Python's SIGINT handler in place; the
        token is left as it was).
    corridor : int
        RMB only (beyond the paper; docs/design.md §4): ``r >= 1`` follows
        RMB's search with an optimal search over the cells within ``r``
        (Chebyshev distance) of RMB's path, and returns that corridor's
        optimum, never below the optimum; its ``weighted_cost`` never exceeds
        RMB's own (where rounding puts the corridor's an ulp above, RMB's
        path is returned; on a tie, the corridor's).
        ``0`` (default): RMB alone. Over costmaps it brings RMB close to the
        optimum for little time (bench/README.md).

    Returns
    -------
    PlanResult
        "No path" is a result (``status == "no_path"``), not an exception.

    Raises
    ------
    OutOfGridError (an IndexError)
        ``start`` or ``goal`` is outside the grid.
    BlockedCellError (a ValueError)
        ``start`` or ``goal`` is an obstacle (a lethal or inscribed cell of a
        costmap's grid).
    InvalidOptionError (a ValueError), TypeError
        A bad grid, option or cost array; the message names the value (and,
        for costs, the cell).

    Examples
    --------
    >>> import numpy as np, rmbcore
    >>> grid = np.zeros((5, 7), dtype=bool)
    >>> grid[1:4, 3] = True                      # a wall
    >>> r = rmbcore.plan(grid, (2, 0), (2, 6), algorithm="astar")
    >>> r.found, round(r.cost, 3), r.path[0].tolist(), r.path[-1].tolist()
    (True, 7.657, [2, 0], [2, 6])
    """
    if robot_radius:  # map preparation first; radius 0 adds no work here
        grid = inflated_for_queries(grid, robot_radius, [("start", start), ("goal", goal)])
    array = as_grid(grid)
    options = make_options(
        algorithm=algorithm, n=n, alpha=alpha, heuristic=heuristic, diagonal=diagonal,
        complete=complete, weight=weight, record_expanded=record_expanded, successors=successors,
        max_expansions=max_expansions, time_limit=time_limit, open_list=open_list, corridor=corridor,
    )
    s, g = _as_cell(start, "start"), _as_cell(goal, "goal")
    _check_cell(array, s, "start")
    _check_cell(array, g, "goal")
    token = cancel_arg(cancel)
    # The native plan() reuses this thread's search buffers for the grid's size.
    weights = as_costs(costs, array)
    return PlanResult._from_raw(_core.plan(array, s, g, options, weights, token), options, weights is not None)


class Planner:
    """Plans many queries on one grid (and optional cell costs), reusing its search buffers.

    A query then allocates nothing proportional to the grid: starting a search
    touches only a generation counter, and the search state grows with the
    cells a search touches (16 bytes each), not with the map. The per-grid
    tables of ``jps`` (the bit-packed grid) and ``jps_plus`` (the jump table)
    are built on the first query that needs them and kept until :meth:`update`.

    The Planner plans on its own copy of the grid, taken here (one byte per
    cell; :attr:`grid`, read-only): changing the array it was made from
    afterwards changes nothing for it, for every algorithm alike, until
    :meth:`update` takes a new copy (and drops the tables, rebuilt on the
    next query that needs them). So a wall built in place is never crossed
    by a planner that was told of it, and never half-seen (by astar but not
    by the jump tables of jps). ``costs`` are validated here, as
    :func:`plan` does, and the Planner plans on its own copy of them too: an
    array changed in place afterwards has no effect on its plans (so never
    a negative or wrong cost) until :meth:`update` (the same array, validated
    again) or :meth:`update_costs` (new costs) hands them over.

    Over a nav2 costmap, make it with :meth:`from_costmap`: it takes the
    uint8 codes as nav2 hands them (one byte per cell, copied), and a
    changed costmap or a changed window of it goes in with
    :meth:`update_costmap`, without rebuilding anything.

    One Planner may be shared by several threads: the search runs with the GIL
    released and each concurrent call gets search buffers of its own, so calls
    proceed in parallel and never see each other's state; :meth:`update`
    waits for the searches in progress.

    >>> import numpy as np
    >>> grid = np.zeros((4, 4), bool)
    >>> p = Planner(grid)
    >>> [round(p.plan((0, 0), (3, c), algorithm="astar").cost, 6) for c in (0, 3)]
    [3.0, 4.242641]
    >>> grid[:, 1] = True                        # a wall, built in place
    >>> p.plan((0, 0), (0, 3), algorithm="jps").status  # the Planner's copy has no wall
    'found'
    >>> p.update()                               # take the grid as it is now
    >>> p.plan((0, 0), (0, 3), algorithm="jps").status, p.plan((0, 0), (0, 3), algorithm="astar").status
    ('no_path', 'no_path')
    """

    def __init__(self, grid: Any, costs: Any = None) -> None:
        self._source = grid
        self.grid = _owned_copy(as_grid(grid))
        self.costs = as_costs(costs, self.grid)
        self._weighted = self.costs is not None
        self._costmap_model: tuple[float, Any] | None = None
        # The planner's own copy of the costs: what it was validated on is what it plans on.
        self._native = _core.Planner(self.grid, None if self.costs is None else self.costs.copy())

    @classmethod
    def from_costmap(
        cls, costmap: Any, *, cost_travel_multiplier: float = COST_TRAVEL_MULTIPLIER, unknown: Any = "blocked"
    ) -> Planner:
        """A Planner over nav2 costmap codes, as a ROS costmap (``nav2_costmap_2d``) hands them.

        Parameters
        ----------
        costmap : Costmap or 2-D array-like of uint8 codes
            0 free, 1..252 inflated, 253 inscribed, 254 lethal, 255 unknown
            (:func:`rmbcore.costmap` makes them; so does nav2). Copied, one
            byte per cell: the caller's array may change afterwards.
        cost_travel_multiplier, unknown
            As :func:`rmbcore.traversal_costs`: a free or inflated cell with
            code ``c`` costs ``1 + cost_travel_multiplier * c / 252``;
            inscribed and lethal cells are blocked; unknown cells are
            ``"blocked"``, ``"free"`` or cost as the code given.

        The plans are exactly those over ``traversal_costs(costmap, ...)``
        (same path, cost and counters). Start and goal must be free cells;
        astar and dijkstra take ``open_list="radix"`` (faster over costmaps).

        >>> import numpy as np
        >>> codes = np.zeros((5, 9), np.uint8); codes[0:4, 4] = 254     # a wall, open at the bottom
        >>> p = Planner.from_costmap(codes, cost_travel_multiplier=2.0)
        >>> round(p.plan((2, 0), (2, 8), algorithm="astar").weighted_cost, 3)
        9.657
        >>> codes[4, 4] = 252                          # the caller's array: no effect ...
        >>> round(p.plan((2, 0), (2, 8), algorithm="astar").weighted_cost, 3)
        9.657
        >>> p.update_costmap(codes[4:, 4:5], origin=(4, 4))   # ... until the window is handed over
        >>> round(p.plan((2, 0), (2, 8), algorithm="astar").weighted_cost, 3)
        11.657
        """
        codes = costmap_codes(_codes_of(costmap))
        multiplier, code = _costmap_model(cost_travel_multiplier, unknown)
        planner = cls.__new__(cls)
        planner._source = None
        planner.grid = None
        planner.costs = None
        planner._weighted = True
        planner._costmap_model = (multiplier, unknown)
        planner._native = _core.Planner(codes, multiplier, code)
        return planner

    def update_costmap(self, costmap: Any, origin: Sequence[int] | None = None) -> None:
        """Hand a :meth:`from_costmap` Planner a changed costmap, or a changed window of it.

        ``costmap`` is the whole costmap (the planner's shape; ``origin``
        None) or a window of it whose first cell is at ``origin`` =
        ``(row, col)`` (what nav2's ``costmap_updates`` carries). The codes
        are copied and mapped in one pass; the next plans are exactly those of
        a fresh :meth:`from_costmap` Planner over the updated costmap.
        Searches running in other threads finish first. An ``origin``
        outside the costmap is an :class:`OutOfGridError`, a window that does
        not fit from it an :class:`InvalidOptionError`.
        """
        if self._costmap_model is None:
            raise InvalidOptionError("update_costmap needs a Planner made with Planner.from_costmap")
        codes = costmap_codes(_codes_of(costmap), "costmap window" if origin is not None else "costmap")
        if origin is None:
            self._native.update_costmap(codes, 0, 0, False)
        else:
            row, col = _as_cell(origin, "origin")
            _check_inside(self.shape, (row, col), "origin", "costmap")  # named as given, before the core narrows it
            self._native.update_costmap(codes, row, col, True)

    def update_costs(self, costs: Any) -> None:
        """New cell costs for this Planner's grid, validated and copied as in the constructor."""
        if self._costmap_model is not None:
            raise InvalidOptionError("a costmap Planner takes update_costmap(codes), not update_costs")
        checked = as_costs(costs, self.grid)
        if checked is None:
            raise InvalidOptionError("update_costs needs a cost array; make a new Planner to drop the costs")
        self._native.rebind(self.grid, checked.copy())
        self.costs = checked
        self._weighted = True

    def costmap_codes(self) -> np.ndarray:
        """A copy of a costmap Planner's codes as it holds them (0..252 free, 254 blocked)."""
        if self._costmap_model is None:
            raise InvalidOptionError("costmap_codes needs a Planner made with Planner.from_costmap")
        return self._native.costmap_codes()

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self._native.shape)  # type: ignore[return-value]

    def update(self, grid: Any = None) -> None:
        """Plan from now on on a new copy of ``grid``, or of the array the Planner was made from.

        The jps / jps_plus tables are dropped (rebuilt on the next query that
        needs them); the search buffers are kept. The costs, if any, stay and
        are validated again against the new grid (its shape must match them).
        """
        if self._costmap_model is not None:
            raise InvalidOptionError("a costmap Planner takes update_costmap(codes), not update(grid)")
        source = self._source if grid is None else grid
        array = _owned_copy(as_grid(source))
        costs = None if self.costs is None else as_costs(self.costs, array)
        self._native.rebind(array, None if costs is None else costs.copy())
        self._source, self.grid, self.costs = source, array, costs

    def plan(self, start: Sequence[int], goal: Sequence[int], *, cancel: Any = None, **options: Any) -> PlanResult:
        """Same as :func:`plan` on this planner's grid; ``cancel`` (a :class:`rmbcore.CancelToken`) stops it."""
        opts = make_options(**options)
        token = cancel_arg(cancel)
        s, g = _as_cell(start, "start"), _as_cell(goal, "goal")
        if self.grid is not None:
            _check_cell(self.grid, s, "start")
            _check_cell(self.grid, g, "goal")
        else:  # a costmap Planner: the core checks blocked cells, cells in range only
            _check_inside(self.shape, s, "start")
            _check_inside(self.shape, g, "goal")
        return PlanResult._from_raw(self._native.plan(s, g, opts, token), opts, self._weighted)


def _codes_of(costmap: Any) -> Any:
    """The codes of a :class:`rmbcore.Costmap` (a GridMap with ``values``), or ``costmap`` itself."""
    if isinstance(costmap, GridMap):
        if not hasattr(costmap, "values"):
            raise TypeError("a GridMap is an occupancy map; make its costmap with rmbcore.costmap(gridmap, ...)")
        return costmap.values
    return costmap


def _costmap_model(multiplier: Any, unknown: Any) -> tuple[float, int]:
    m = nonnegative(multiplier, "cost_travel_multiplier")
    if 1.0 + m > float(np.finfo(np.float32).max):
        raise InvalidOptionError(f"cost_travel_multiplier {multiplier!r} overflows float32 costs")
    code = unknown_code(unknown)
    return m, -1 if code is None else code


def cancel_arg(cancel: Any) -> Any:
    """``cancel`` checked: None or a :class:`rmbcore.CancelToken`; anything else is a TypeError naming it."""
    if cancel is None or isinstance(cancel, _core.CancelToken):
        return cancel
    raise TypeError(f"cancel must be a rmbcore.CancelToken or None, got {type(cancel).__name__} {cancel!r:.60}")


def _owned_copy(array: np.ndarray) -> np.ndarray:
    """A read-only C-contiguous copy of a one-byte grid, owned by the caller alone."""
    copy = np.array(array, order="C", copy=True)
    copy.flags.writeable = False
    return copy


def segment_free(grid: Any, a: Sequence[int], b: Sequence[int], diagonal: str = "no_corner_cut") -> bool:
    """Is the straight segment between the centres of cells ``a`` and ``b`` collision-free?

    The segment is walked cell by cell (supercover line); where it passes
    exactly through a cell corner, the diagonal rule decides.

    An end outside the grid is an :class:`~rmbcore.errors.OutOfGridError`
    naming it, as a start or goal outside the grid is in :func:`plan`.

    >>> import numpy as np
    >>> g = np.zeros((3, 3), bool); g[1, 1] = True
    >>> segment_free(g, (0, 0), (2, 2)), segment_free(g, (0, 0), (0, 2))
    (False, True)
    >>> segment_free(g, (0, 0), (0, 2**70))
    Traceback (most recent call last):
    ...
    rmbcore._core.OutOfGridError: segment end b (0, 1180591620717411303424) is outside the grid of shape (3, 3)
    """
    if diagonal not in DIAGONAL_RULES:
        raise InvalidOptionError(
            f"unknown diagonal rule {diagonal!r}; expected one of: {', '.join(DIAGONAL_RULES)}"
        )
    array, ca, cb = as_grid(grid), _as_cell(a, "a"), _as_cell(b, "b")
    for cell, what in ((ca, "a"), (cb, "b")):  # any int, checked before the core narrows it
        _check_inside(array.shape, cell, f"segment end {what}")
    return bool(_core.segment_free(array, ca, cb, diagonal))


def path_cost(path: Any) -> float:
    """Euclidean length of the polyline through ``path``'s waypoints.

    >>> path_cost([(0, 0), (3, 4)])
    5.0
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0
