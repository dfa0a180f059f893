"""Costmaps the way ROS navigation makes them, and the traversal costs rmbcore plans over.

A robot does not plan on black and white. nav2's static layer reads the map,
its inflation layer gives every free cell near an obstacle a cost that decays
with the distance ``d`` from the cell's centre to the nearest obstacle cell's
centre, and its planners prefer paths that keep away from walls.
:func:`costmap` computes that layer exactly (nav2_costmap_2d
``InflationLayer::computeCost``), on the exact Euclidean distance transform of
:mod:`rmbcore.costmaps.inflation` (nav2 propagates distances cell by cell, which can be
a little off the true nearest obstacle; this is exact):

============================  ==============================================
cell                          code (uint8)
============================  ==============================================
obstacle (``d = 0``)          254 lethal
``0 < d <= inscribed``        253 inscribed
``inscribed < d <= inflation`` ``floor(252 * exp(-k * (d - inscribed)))``
                              with ``k = cost_scaling_factor`` (0..252)
``d > inflation``             0 free (or the static layer's value)
unknown                       255 (253 within the inscribed radius; any
                              inflated code with ``inflate_unknown=True``)
============================  ==============================================

Radii are in metres and ``cost_scaling_factor`` per metre for a
:class:`~rmbcore.maps.GridMap` (its resolution converts them), in cells (per
cell) for a bare grid. The static layer: a GridMap read from ROS YAML in
``scale`` or ``raw`` mode or from ``nav_msgs/OccupancyGrid`` data keeps its
values 0..100; a free cell with value ``v`` gets nav2's static layer code
(:func:`rmbcore.costmaps.static_layer_codes` with ``trinary=False``:
``floor(v / 100 * 254)``, 99 inscribed, 100 lethal) and the inflation cost is
the maximum of the two. The map's blocked cells (the loader's ``threshold``)
are the lethal ones, its unknown cells unknown.

:func:`traversal_costs` maps the codes to what the planner minimises, nav2
Smac's ``cost_travel_multiplier`` rule: a free or inflated cell with code
``c`` costs ``1 + cost_travel_multiplier * c / 252`` to enter; inscribed and
lethal cells are blocked; unknown cells follow a policy. A move's cost is its
length (1 or sqrt 2) times the cost of the cell it enters, so every cost is
at least the Euclidean length and the heuristics stay admissible.

>>> import numpy as np, rmbcore
>>> grid = np.zeros((9, 9), bool); grid[4, 4] = True
>>> cm = rmbcore.costmap(grid, inscribed_radius=1.0, inflation_radius=3.0, cost_scaling_factor=1.0)
>>> cm.values[4].tolist()
[0, 34, 92, 253, 254, 253, 92, 34, 0]
>>> grid2, costs = rmbcore.traversal_costs(cm, cost_travel_multiplier=2.0)
>>> grid2[4].astype(int).tolist(), costs[4, :3].astype(float).round(3).tolist()
([0, 0, 0, 1, 1, 1, 0, 0, 0], [1.0, 1.27, 1.73])
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from .. import _checks, _core
from .._grid import as_cell, as_grid, costmap_codes, unknown_code
from ..errors import BlockedCellError, InvalidOptionError, OutOfGridError
from ..maps import GridMap
from ..maps.model import register_coded_map
from .codes import (
    COST_TRAVEL_MULTIPLIER,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    NO_INFORMATION,
)
from .inflation import nonnegative
from .static_layer import static_layer_table

__all__ = ["INSCRIBED_INFLATED_OBSTACLE", "LETHAL_OBSTACLE", "MAX_NON_OBSTACLE", "NO_INFORMATION", "Costmap",
           "TraversalCosts", "check_cells", "costmap", "inflation_cost", "traversal_costs"]

UNKNOWN_COST_POLICIES = ("blocked", "free")
_TOUCH = 1e-9  # distances within this of a radius count as on it (float rounding of d * resolution)


@register_coded_map
class Costmap(GridMap):
    """A nav2-style costmap: one uint8 code per cell, with the map's place in the world.

    ``values`` holds nav2's codes: 0 free, 1..252 inflated (the higher, the
    nearer an obstacle), 253 inscribed (the robot's centre there puts its
    disc on an obstacle), 254 lethal (an obstacle), 255 unknown. It is a
    :class:`GridMap` whose ``occupancy`` is ``values >= 253`` (inscribed,
    lethal and unknown cells blocked) and whose ``unknown`` is ``values ==
    255``, so anything that takes a GridMap takes a Costmap; to plan *over* the
    costs use :func:`rmbcore.traversal_costs`. :func:`rmbcore.costmap` makes
    one; ``inscribed_radius``, ``inflation_radius`` and ``cost_scaling_factor``
    record how (``nan`` when unknown), in metres (per metre) when the map has
    a resolution, in cells otherwise.

    :func:`rmbcore.save_map` writes a Costmap as ROS map_server YAML in ``raw`` mode
    with a PGM of the codes and an ``rmbcore_costmap`` key holding the
    parameters; :func:`rmbcore.load_map` reads it back exactly. (ROS's own map_server
    reads raw pixels above 100 as unknown, so ROS tools see lethal and
    inscribed cells there as unknown; it is a costmap file, not an occupancy
    map.)

    >>> import numpy as np
    >>> c = Costmap(np.array([[0, 128, 253], [254, 255, 0]], np.uint8), resolution=0.05)
    >>> c.occupancy.astype(int).tolist(), c.unknown.astype(int).tolist()
    ([[0, 0, 1], [1, 1, 0]], [[0, 0, 0], [0, 1, 0]])
    """

    def __init__(
        self,
        values: Any,
        resolution: float = 1.0,
        origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
        source: str | None = None,
        *,
        inscribed_radius: float = math.nan,
        inflation_radius: float = math.nan,
        cost_scaling_factor: float = math.nan,
    ) -> None:
        codes = np.asarray(values)
        if codes.dtype == object or codes.dtype == np.bool_ or not np.issubdtype(codes.dtype, np.number):
            raise InvalidOptionError(f"Costmap values must be uint8 codes 0..255, got dtype {codes.dtype}")
        if codes.ndim != 2 or codes.size == 0:
            raise InvalidOptionError(f"Costmap values must be a non-empty 2-D array, got shape {codes.shape}")
        if codes.dtype != np.uint8:
            bad = ~((codes >= 0) & (codes <= 255) & (codes == np.round(codes)))
            if bad.any():
                r, c = np.argwhere(bad)[0]
                raise InvalidOptionError(
                    f"Costmap values[{r}, {c}] is {codes[r, c]!r}, not a code 0..255"
                )
        codes = np.ascontiguousarray(codes, dtype=np.uint8)
        codes.setflags(write=False)
        GridMap.__init__(self, codes >= INSCRIBED_INFLATED_OBSTACLE, resolution, origin, source,
                         codes == NO_INFORMATION)
        object.__setattr__(self, "values", codes)
        for name, v in (("inscribed_radius", inscribed_radius), ("inflation_radius", inflation_radius),
                        ("cost_scaling_factor", cost_scaling_factor)):
            object.__setattr__(self, name, _checks.number(v, f"Costmap {name}", finite=False))

    values: np.ndarray
    inscribed_radius: float
    inflation_radius: float
    cost_scaling_factor: float

    @property
    def parameters(self) -> dict[str, float]:
        """``inscribed_radius``, ``inflation_radius`` and ``cost_scaling_factor`` as a dict."""
        return {
            "inscribed_radius": self.inscribed_radius,
            "inflation_radius": self.inflation_radius,
            "cost_scaling_factor": self.cost_scaling_factor,
        }

    def __repr__(self) -> str:
        where = f", source={self.source!r}" if self.source else ""
        v = self.values
        return (
            f"Costmap(shape={self.shape}, resolution={self.resolution:g}, origin={self.origin}, "
            f"lethal={int((v == LETHAL_OBSTACLE).sum())}, inscribed={int((v == INSCRIBED_INFLATED_OBSTACLE).sum())}, "
            f"inflated={int(((v > 0) & (v <= MAX_NON_OBSTACLE)).sum())}, unknown={int((v == NO_INFORMATION).sum())}"
            f"{where})"
        )


def inflation_cost(distance: Any, inscribed_radius: float, cost_scaling_factor: float) -> np.ndarray:
    """nav2's inflation code for a distance to the nearest obstacle (any units, the same for all three).

    254 at distance 0, 253 up to ``inscribed_radius``, then
    ``floor(252 * exp(-cost_scaling_factor * (distance - inscribed_radius)))``
    (nav2 truncates to ``unsigned char``). The inflation radius cut-off is
    :func:`costmap`'s.

    >>> inflation_cost([0.0, 0.5, 1.0, 1.5, 3.0], 1.0, 2.0).tolist()
    [254, 253, 253, 92, 4]
    """
    d = np.asarray(distance, dtype=np.float64)
    decay = np.floor(MAX_NON_OBSTACLE * np.exp(-cost_scaling_factor * np.maximum(d - inscribed_radius, 0.0)))
    # Touching counts (as in rmbcore.inflate): a cell at exactly the radius, up to rounding, is inside.
    codes = np.where(d <= inscribed_radius + _TOUCH, INSCRIBED_INFLATED_OBSTACLE, decay)
    return np.where(d == 0, LETHAL_OBSTACLE, codes).astype(np.uint8)


def costmap(
    gridmap_or_grid: Any,
    *,
    inscribed_radius: float = 0.0,
    inflation_radius: float,
    cost_scaling_factor: float,
    inflate_unknown: bool = False,
) -> Costmap:
    """nav2's static + inflation layers of a map, as a :class:`Costmap` of uint8 codes.

    Parameters
    ----------
    gridmap_or_grid : GridMap or array-like
        The map. Blocked cells (non-zero, or a GridMap's ``occupancy``) that are
        not unknown are lethal; a GridMap's ``unknown`` cells are 255 and are
        no obstacles for inflation (as in nav2); its ``occupancy_values`` (ROS
        ``scale``/``raw`` maps, OccupancyGrid data) are the static layer.
    inscribed_radius : float
        The robot's inscribed radius: cells whose centre is within it of an
        obstacle cell's centre are 253. Metres for a GridMap, cells otherwise.
    inflation_radius : float
        Cells farther than this from every obstacle are not inflated (code 0).
        ``>= inscribed_radius``; same units.
    cost_scaling_factor : float
        ``k >= 0`` of the decay ``252 * exp(-k * (d - inscribed_radius))``: per
        metre for a GridMap, per cell otherwise (nav2's default is 10 per metre).
    inflate_unknown : bool
        nav2's ``inflate_unknown``: unknown cells take any inflation code
        (default: only 253, so unknown stays unknown beyond the inscribed radius).

    Returns
    -------
    Costmap
        With the map's resolution and origin, and the parameters it was made with.

    Examples
    --------
    >>> import numpy as np
    >>> from rmbcore.maps import GridMap
    >>> grid = np.zeros((1, 7), bool); grid[0, 0] = True
    >>> m = GridMap(grid, resolution=0.1)
    >>> costmap(m, inscribed_radius=0.1, inflation_radius=0.45, cost_scaling_factor=10).values.tolist()
    [[254, 253, 92, 34, 12, 0, 0]]
    """
    inscribed = nonnegative(inscribed_radius, "inscribed_radius")
    inflation = nonnegative(inflation_radius, "inflation_radius")
    scaling = nonnegative(cost_scaling_factor, "cost_scaling_factor")
    if inflation < inscribed:
        raise InvalidOptionError(
            f"inflation_radius ({inflation:g}) must be >= inscribed_radius ({inscribed:g})"
        )
    if isinstance(gridmap_or_grid, GridMap):
        m = gridmap_or_grid
        resolution, origin, source = m.resolution, m.origin, m.source
        occupancy, unknown, static = as_grid(m.occupancy), m.unknown, m.occupancy_values
        if unknown is not None:
            unknown = as_grid(unknown)
    else:
        occupancy = as_grid(gridmap_or_grid)  # one byte a cell, non-zero = blocked (viewed, not copied)
        resolution, origin, source = 1.0, (0.0, 0.0, 0.0), None
        unknown = static = None
    if isinstance(gridmap_or_grid, Costmap):
        raise InvalidOptionError("costmap() takes an occupancy map; this is already a Costmap")
    # One pass of the C++ core over the map (docs/design.md §6): the distance transform with the
    # codes of each squared distance from a table of this module's rule, and the layers combined as
    # tests/reference_costmap.py's strip_codes does; beyond the output it holds one byte a cell and a row.
    h, w = occupancy.shape
    reach = _reach_cells(h, w, resolution, inscribed, inflation, scaling) ** 2
    table = _code_table(min(reach + 1, (h - 1) ** 2 + (w - 1) ** 2 + 1, _TABLE_SIZE),
                        resolution, inscribed, inflation, scaling)
    codes = _core.inflation_codes(
        occupancy, unknown, static, None if static is None else _static_codes(), table, reach,
        resolution, inscribed, inflation, scaling, _TOUCH, inflate_unknown,
    )
    return Costmap(
        codes, resolution, origin, source,
        inscribed_radius=inscribed, inflation_radius=inflation, cost_scaling_factor=scaling,
    )


#: Squared distances (cells) whose codes :func:`costmap` tabulates at most (the C++ core
#: evaluates the same rule beyond: cells over 1,024 cells from an obstacle, with a cost there).
_TABLE_SIZE = 1 << 20


def _reach_cells(h: int, w: int, resolution: float, inscribed: float, inflation: float, scaling: float) -> int:
    """Cells farther than this (in cells) from every lethal cell get code 0: past the inflation
    radius, or where ``252 * exp(-k (d - inscribed))`` is below 1 (a cell's margin beyond either)."""
    cut = inflation + _TOUCH
    if scaling > 0:
        cut = min(cut, inscribed + max(_TOUCH, math.log(MAX_NON_OBSTACLE) / scaling) * (1 + 1e-6))
    cells = cut / resolution
    return h + w if not cells < h + w else math.ceil(cells) + 1  # no distance on the map reaches h + w


def _code_table(size: int, resolution: float, inscribed: float, inflation: float, scaling: float) -> np.ndarray:
    """The inflation code of every squared distance 0 .. size - 1 (cells)."""
    d = np.sqrt(np.arange(size, dtype=np.float64)) * resolution
    codes = inflation_cost(d, inscribed, scaling)
    codes[d > inflation + _TOUCH] = 0
    return codes


def _static_codes() -> np.ndarray:
    """The static layer's code of each map byte: nav2's rule with ``trinary_costmap`` false; unknown
    cells are the map's ``unknown`` mask and lethal ones its blocked cells, so the table leaves both out."""
    return static_layer_table(trinary=False, track_unknown=False)


class TraversalCosts(NamedTuple):
    """What :func:`traversal_costs` returns: hand both to :func:`rmbcore.plan` (``plan(grid, s, g, costs=costs)``)."""

    grid: np.ndarray
    """(H, W) bool, True = blocked (lethal, inscribed, and unknown when the policy blocks it)."""
    costs: np.ndarray
    """(H, W) float32 cost of entering each cell, >= 1 (``1 + multiplier`` at blocked cells)."""


def traversal_costs(
    costmap: Any, *, cost_travel_multiplier: float = COST_TRAVEL_MULTIPLIER, unknown: Any = "blocked"
) -> TraversalCosts:
    """Turn nav2 costmap codes into the occupancy grid and float32 cell costs rmbcore plans with.

    Parameters
    ----------
    costmap : Costmap or array-like of uint8 codes
        0 free, 1..252 inflated, 253 inscribed, 254 lethal, 255 unknown.
    cost_travel_multiplier : float
        ``m >= 0``: a free or inflated cell with code ``c`` costs
        ``1 + m * c / 252`` to enter (nav2 Smac's rule; its default is 2).
        0 gives uniform costs of 1, the occupancy-only search.
    unknown : "blocked", "free" or a code 0..252
        What unknown (255) cells are: blocked (default), free (cost 1), or
        traversable with the cost of that code.

    Returns
    -------
    TraversalCosts
        ``(grid, costs)``; inscribed and lethal cells are blocked in ``grid``.

    Examples
    --------
    >>> import numpy as np
    >>> codes = np.array([[0, 126, 252, 253, 254, 255]], np.uint8)
    >>> grid, costs = traversal_costs(codes, unknown=126)
    >>> grid.astype(int).tolist(), costs.tolist()
    ([[0, 0, 0, 1, 1, 0]], [[1.0, 2.0, 3.0, 3.0, 3.0, 2.0]])
    """
    codes = costmap_codes(costmap.values if isinstance(costmap, Costmap) else costmap)
    multiplier = nonnegative(cost_travel_multiplier, "cost_travel_multiplier")
    unknown_code_ = unknown_code(unknown)
    # The rule on each of the 256 codes, then one pass of the C++ core over the map (GIL released):
    # the same values as the rule on whole arrays.
    every = np.arange(256, dtype=np.uint8)
    blocked = (every == INSCRIBED_INFLATED_OBSTACLE) | (every == LETHAL_OBSTACLE)
    effective = np.minimum(every, MAX_NON_OBSTACLE).astype(np.float32)
    if unknown_code_ is None:
        blocked[NO_INFORMATION] = True
    else:
        effective[NO_INFORMATION] = unknown_code_
    if 1.0 + multiplier > float(np.finfo(np.float32).max):
        raise InvalidOptionError(f"cost_travel_multiplier {cost_travel_multiplier!r} overflows float32 costs")
    cost_of = (1.0 + (multiplier / MAX_NON_OBSTACLE) * effective.astype(np.float64)).astype(np.float32)
    grid, costs = _core.traversal_from_codes(codes, blocked.view(np.uint8), cost_of)
    return TraversalCosts(grid, costs)


_CODE_NAMES = {
    INSCRIBED_INFLATED_OBSTACLE: "an inscribed cell (code 253: the robot there would touch an obstacle)",
    LETHAL_OBSTACLE: "a lethal cell (code 254: an obstacle)",
    NO_INFORMATION: "an unknown cell (code 255, blocked by the unknown policy)",
}


def check_cells(costmap: Any, grid: Any, labelled_cells: Any) -> None:
    """Raise for a ``(label, cell)`` outside ``grid`` or blocked in it, naming the cell's costmap code.

    ``grid`` is the one :func:`traversal_costs` returned for ``costmap``.

    >>> import numpy as np
    >>> cm = costmap(np.eye(3, dtype=bool), inscribed_radius=1, inflation_radius=1, cost_scaling_factor=1)
    >>> check_cells(cm, traversal_costs(cm).grid, [("start", (0, 1))])
    Traceback (most recent call last):
    ...
    rmbcore._core.BlockedCellError: start (0, 1) is on an inscribed cell (code 253: ...)
    """
    codes = costmap.values if isinstance(costmap, Costmap) else np.asarray(costmap)
    blocked = np.asarray(grid)
    for what, value in labelled_cells:
        r, c = cell = as_cell(value, what)
        if not (0 <= r < blocked.shape[0] and 0 <= c < blocked.shape[1]):
            raise OutOfGridError(f"{what} {cell} is outside the grid of shape {blocked.shape}")
        if blocked[r, c]:
            name = _CODE_NAMES.get(int(codes[r, c]), f"a blocked cell (code {int(codes[r, c])})")
            raise BlockedCellError(f"{what} {cell} is on {name}")
