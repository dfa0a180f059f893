"""Robot geometry and map coordinates: obstacle inflation, cell <-> world, planning in metres.

The paper (Kabir et al.) plans for a point robot on a grid; a real robot has a
size. :func:`inflate` grows every blocked cell by the robot's radius, as the
lethal/inscribed part of a ROS costmap's inflation layer does, so that a path of
free cell centres keeps the robot's disc off the obstacles' centres.

Coordinates
-----------
Grid cells are ``(row, col)`` in image order (row 0 on top; see
:mod:`rmbcore.maps`). The map frame follows ROS: ``x`` grows with ``col``,
``y`` grows as ``row`` *decreases*, and the map index of a cell is ``(i, j) =
(col, H - 1 - row)``. A cell's centre is, before the origin's rotation,

    x = origin_x + (i + 0.5) * resolution,   y = origin_y + (j + 0.5) * resolution

and the ``origin`` yaw rotates the whole grid counter-clockwise about
``(origin_x, origin_y)`` (handled exactly; most maps have yaw 0). Distances are
metres in the world and cells on the grid.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from ._planning import PlanResult, _as_cell, _check_cell, as_grid, plan
from .errors import BlockedCellError, InvalidOptionError, OutOfGridError
from .maps import GridMap


class InflatedCellError(BlockedCellError):
    """A start or goal is free on the map but within the robot's radius of an obstacle.

    ``distance`` is the distance from the cell's centre to the nearest blocked
    cell's centre (in the units the radius was given in), ``radius`` the
    inflation radius.
    """

    def __init__(self, message: str, distance: float = math.nan, radius: float = math.nan) -> None:
        super().__init__(message)
        self.distance = distance
        self.radius = radius


def _radius(value: Any, what: str = "robot_radius") -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{what} must be a number, got {value!r}")
    r = float(value)
    if not math.isfinite(r) or r < 0:
        raise InvalidOptionError(f"{what} must be a finite number >= 0, got {value!r}")
    return r


def disc_offsets(radius_cells: float) -> np.ndarray:
    """``(dr, dc)`` offsets with ``dr**2 + dc**2 <= radius**2``: the cells a disc covers.

    >>> disc_offsets(1).tolist()
    [[-1, 0], [0, -1], [0, 0], [0, 1], [1, 0]]
    """
    k = int(math.floor(radius_cells + 1e-9))
    d = np.arange(-k, k + 1)
    dr, dc = np.meshgrid(d, d, indexing="ij")
    inside = dr * dr + dc * dc <= radius_cells * radius_cells + 1e-9
    return np.stack([dr[inside], dc[inside]], axis=1)


def inflate(grid: Any, radius_m: float, resolution: float = 1.0) -> np.ndarray:
    """Grow blocked cells by a disc of ``radius_m / resolution`` cells.

    A cell is blocked in the result when its centre is within that Euclidean
    distance of a blocked cell's centre (distance <= radius: touching counts).
    The grid's edge is not an obstacle.

    Parameters
    ----------
    grid : array-like or GridMap
        Non-zero = blocked. For a :class:`~rmbcore.maps.GridMap` its
        ``resolution`` is used and the ``resolution`` argument must be left at 1.
    radius_m : float
        Robot radius, in metres (or cells with ``resolution=1``).
    resolution : float
        Metres per cell.

    Returns
    -------
    (H, W) bool array

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((5, 5), bool); g[2, 2] = True
    >>> inflate(g, 1.0).astype(int)
    array([[0, 0, 0, 0, 0],
           [0, 0, 1, 0, 0],
           [0, 1, 1, 1, 0],
           [0, 0, 1, 0, 0],
           [0, 0, 0, 0, 0]])
    >>> int(inflate(g, 0.15, resolution=0.1).sum())     # 1.5 cells: the 3 x 3 block
    9
    """
    if isinstance(grid, GridMap):
        if resolution != 1.0:
            raise InvalidOptionError(
                f"inflate: a GridMap carries its resolution ({grid.resolution:g} m/cell); "
                f"do not pass resolution={resolution!r}"
            )
        resolution = grid.resolution
    blocked = as_grid(grid) != 0
    r = _radius(radius_m, "radius_m")
    res = _radius(resolution, "resolution")
    if res == 0:
        raise InvalidOptionError("resolution must be > 0 metres per cell, got 0")
    radius_cells = r / res
    if radius_cells < 1 - 1e-9 or not blocked.any():
        return blocked.copy()
    h, w = blocked.shape
    k = int(math.floor(radius_cells + 1e-9))
    # A disc is a stack of horizontal runs: row offset dr covers columns within
    # half_width(dr). Each run is a sliding-window "any" done with a cumulative
    # sum, so the cost is O((2k + 1) * H * W) rather than O(k^2 * H * W).
    csum = np.zeros((h, w + 1), dtype=np.int32)
    np.cumsum(blocked, axis=1, out=csum[:, 1:])
    cols = np.arange(w)
    runs: dict[int, np.ndarray] = {}
    out = np.zeros_like(blocked)
    for dr in range(-k, k + 1):
        half = int(math.floor(math.sqrt(max(radius_cells * radius_cells - dr * dr, 0.0)) + 1e-9))
        if half not in runs:
            hi = np.minimum(cols + half + 1, w)
            lo = np.maximum(cols - half, 0)
            runs[half] = (csum[:, hi] - csum[:, lo]) > 0
        run = runs[half]
        # out[row] |= run[row + dr]: a blocked cell at row + dr reaches row.
        if dr >= 0:
            out[: h - dr] |= run[dr:]
        else:
            out[-dr:] |= run[: h + dr]
    return out


def nearest_obstacle_distance(grid: Any, cell: Sequence[int], limit: float) -> float:
    """Distance (cells) from ``cell``'s centre to the nearest blocked cell's centre, or inf beyond ``limit``.

    >>> import numpy as np
    >>> g = np.zeros((5, 5), bool); g[0, 4] = True
    >>> nearest_obstacle_distance(g, (3, 1), 10)
    4.242640687119285
    """
    blocked = as_grid(grid)
    r, c = int(cell[0]), int(cell[1])
    k = int(math.ceil(limit))
    window = blocked[max(r - k, 0) : r + k + 1, max(c - k, 0) : c + k + 1]
    hits = np.argwhere(window)
    if len(hits) == 0:
        return math.inf
    hits = hits + (max(r - k, 0) - r, max(c - k, 0) - c)
    d = float(np.sqrt((hits.astype(np.float64) ** 2).sum(axis=1)).min())
    return d if d <= limit else math.inf


def inflated_for_planning(
    grid: Any, robot_radius: float, start: Sequence[int], goal: Sequence[int]
) -> np.ndarray:
    """The grid :func:`rmbcore.plan` searches when given ``robot_radius``.

    ``robot_radius`` is in metres for a :class:`~rmbcore.maps.GridMap` (its
    resolution converts it), in cells for a plain array. Start and goal are
    checked on the original grid first (outside / obstacle errors as usual),
    then on the inflated one, where being blocked raises
    :class:`InflatedCellError`.
    """
    return inflated_for_queries(grid, robot_radius, [("start", start), ("goal", goal)])


def inflated_for_queries(
    grid: Any, robot_radius: float, labelled_cells: Sequence[tuple[str, Sequence[int]]]
) -> np.ndarray:
    """Inflate ``grid`` once for many cells, checked as :func:`inflated_for_planning` checks its two.

    ``labelled_cells`` are ``(label, cell)`` pairs; the label starts the error
    message (``"start"``, ``"query 3: goal"``).
    """
    resolution = grid.resolution if isinstance(grid, GridMap) else 1.0
    unit = "m" if isinstance(grid, GridMap) else "cells"
    r = _radius(robot_radius)
    base = as_grid(grid)
    cells = [(what, _as_cell(c, what)) for what, c in labelled_cells]
    for what, cell in cells:
        _check_cell(base, cell, what)
    inflated = inflate(base, r, resolution)
    for what, cell in cells:
        if inflated[cell]:
            d = nearest_obstacle_distance(base, cell, r / resolution + 1) * resolution
            raise InflatedCellError(
                f"{what} {cell} is free, but within the robot radius {r:g} {unit} of an obstacle "
                f"(nearest obstacle cell centre {d:.3g} {unit} away); move it or use a smaller radius",
                distance=d,
                radius=r,
            )
    return inflated


# --------------------------------------------------------------------------------------------
# Coordinates
# --------------------------------------------------------------------------------------------


def _frame(gridmap: GridMap) -> tuple[float, float, float, float, int]:
    ox, oy, yaw = gridmap.origin
    return ox, oy, yaw, gridmap.resolution, gridmap.shape[0]


def cell_to_world(gridmap: GridMap, cells: Any) -> np.ndarray:
    """World ``(x, y)`` (metres) of cell centres; ``cells`` is one ``(row, col)`` or an ``(N, 2)`` array.

    >>> import numpy as np
    >>> m = GridMap(np.zeros((4, 6), bool), resolution=0.5, origin=(10.0, 20.0, 0.0))
    >>> cell_to_world(m, (3, 0)).tolist()          # bottom-left cell
    [10.25, 20.25]
    >>> cell_to_world(m, [(0, 5), (3, 5)]).tolist()
    [[12.75, 21.75], [12.75, 20.25]]
    """
    ox, oy, yaw, res, h = _frame(gridmap)
    a = np.asarray(cells, dtype=np.float64)
    single = a.ndim == 1
    a = a.reshape(-1, 2)
    local_x = (a[:, 1] + 0.5) * res
    local_y = (h - 1 - a[:, 0] + 0.5) * res
    if yaw:
        c, s = math.cos(yaw), math.sin(yaw)
        local_x, local_y = c * local_x - s * local_y, s * local_x + c * local_y
    xy = np.stack([ox + local_x, oy + local_y], axis=1)
    return xy[0] if single else xy


def world_to_cell(gridmap: GridMap, xy: Any, *, check: bool = True) -> Any:
    """The ``(row, col)`` cell containing world point ``xy`` (metres); ``(N, 2)`` in, ``(N, 2)`` out.

    With ``check`` (default) a point outside the map raises
    :class:`~rmbcore.errors.OutOfGridError` naming the point and the map's extent.

    >>> import numpy as np
    >>> m = GridMap(np.zeros((4, 6), bool), resolution=0.5, origin=(10.0, 20.0, 0.0))
    >>> world_to_cell(m, (10.1, 20.1)), world_to_cell(m, (12.99, 21.99))
    ((3, 0), (0, 5))
    >>> world_to_cell(m, (9.9, 20.0))
    Traceback (most recent call last):
    ...
    rmbcore._core.OutOfGridError: point (x 9.9, y 20) m is outside the map: x in [10, 13), y in [20, 22) m
    """
    ox, oy, yaw, res, h = _frame(gridmap)
    a = np.asarray(xy, dtype=np.float64)
    if a.shape[-1:] != (2,) or a.ndim > 2:
        raise TypeError(f"world points must be (x, y) or an (N, 2) array, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InvalidOptionError(f"world point {a.tolist()} is not finite")
    single = a.ndim == 1
    a = a.reshape(-1, 2)
    dx, dy = a[:, 0] - ox, a[:, 1] - oy
    if yaw:
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = c * dx + s * dy, -s * dx + c * dy
    i = np.floor(dx / res).astype(np.int64)
    j = np.floor(dy / res).astype(np.int64)
    cells = np.stack([h - 1 - j, i], axis=1)
    if check:
        outside = (i < 0) | (i >= gridmap.shape[1]) | (j < 0) | (j >= h)
        if outside.any():
            x, y = a[np.argmax(outside)]
            extent = (
                f"x in [{ox:g}, {ox + gridmap.width_m:g}), y in [{oy:g}, {oy + gridmap.height_m:g}) m"
                if not yaw
                else f"{gridmap.width_m:g} m x {gridmap.height_m:g} m at origin {gridmap.origin}"
            )
            raise OutOfGridError(f"point (x {x:g}, y {y:g}) m is outside the map: {extent}")
    return (int(cells[0, 0]), int(cells[0, 1])) if single else cells


class WorldPlan(NamedTuple):
    """What :func:`plan_world` returns: the grid result and the same path in metres.

    ``path_xy`` is ``(N, 2)`` world points of the waypoints' cell centres,
    ``cost_m`` the polyline length in metres (``inf`` when no path), and
    ``start_cell`` / ``goal_cell`` the cells the poses fell into.
    """

    result: PlanResult
    path_xy: np.ndarray
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]
    cost_m: float


def plan_world(
    gridmap: GridMap,
    start_xy: Sequence[float],
    goal_xy: Sequence[float],
    *,
    robot_radius: float = 0.0,
    **plan_options: Any,
) -> WorldPlan:
    """Plan between two world points (metres) on a :class:`~rmbcore.maps.GridMap`.

    The points are snapped to the cells containing them; the path runs between
    those cells' centres. ``robot_radius`` (metres) inflates the obstacles
    first; the other options are :func:`rmbcore.plan`'s.

    Raises
    ------
    OutOfGridError
        A point outside the map.
    BlockedCellError, InflatedCellError
        A point on an obstacle, or within ``robot_radius`` of one.

    Examples
    --------
    >>> import numpy as np
    >>> grid = np.zeros((20, 40), bool); grid[5:, 20] = True    # a wall from below
    >>> m = GridMap(grid, resolution=0.1, origin=(0.0, 0.0, 0.0))
    >>> wp = plan_world(m, (0.5, 0.5), (3.5, 0.5), robot_radius=0.2, algorithm="astar")
    >>> wp.result.found, wp.start_cell, wp.goal_cell, round(wp.cost_m, 2)
    (True, (14, 5), (14, 35), 3.99)
    >>> wp.path_xy[[0, -1]].round(3).tolist()         # the cell centres
    [[0.55, 0.55], [3.55, 0.55]]
    """
    if not isinstance(gridmap, GridMap):
        raise TypeError(f"plan_world needs a GridMap (rmbcore.load_map), got {type(gridmap).__name__}")
    s = world_to_cell(gridmap, start_xy)
    g = world_to_cell(gridmap, goal_xy)
    result = plan(gridmap, s, g, robot_radius=robot_radius, **plan_options)
    path_xy = cell_to_world(gridmap, result.path) if len(result.path) else np.zeros((0, 2))
    cost_m = result.cost * gridmap.resolution if result.found else math.inf
    return WorldPlan(result, path_xy, s, g, cost_m)
