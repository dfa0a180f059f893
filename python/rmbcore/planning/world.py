"""Map coordinates: cell <-> world, and planning between world points in metres.

Obstacle inflation for a robot's radius lives in :mod:`rmbcore.costmaps.inflation`
(map preparation, below planning). This module sits
above planning: :func:`plan_world` converts poses to cells and calls
:func:`rmbcore.plan`; nothing below calls back up into it.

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

from .._grid import number_text
from ..errors import InvalidOptionError, OutOfGridError
from ..maps import GridMap
from .api import PlanResult, plan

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
    :class:`~rmbcore.errors.OutOfGridError` naming the point as given and the
    map's extent; without, a far point gives a cell outside the map (never
    one wrapped into it). A coordinate beyond the float range is an
    ``OutOfGridError`` either way.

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
    extent = (
        f"x in [{ox:g}, {ox + gridmap.width_m:g}), y in [{oy:g}, {oy + gridmap.height_m:g}) m"
        if not yaw
        else f"{gridmap.width_m:g} m x {gridmap.height_m:g} m at origin {gridmap.origin}"
    )
    try:
        a = np.asarray(xy, dtype=np.float64)
    except OverflowError:  # an int beyond the float range: outside every map
        x, y = next(p for p in ([xy] if len(xy) == 2 and np.ndim(xy[0]) == 0 else xy) if not _floats(p))
        raise OutOfGridError(f"point (x {_metres(x)}, y {_metres(y)}) m is outside the map: {extent}") from None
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
    # Compared as floats and clipped before the cast: a far point stays outside, never wraps.
    fi, fj = np.floor(dx / res), np.floor(dy / res)
    if check:
        outside = (fi < 0) | (fi >= gridmap.shape[1]) | (fj < 0) | (fj >= h)
        if outside.any():
            k = int(np.argmax(outside))
            try:
                x, y = xy if single else xy[k]  # as given (an int stays an int)
            except (TypeError, ValueError, IndexError, KeyError):
                x, y = a[k]
            raise OutOfGridError(f"point (x {_metres(x)}, y {_metres(y)}) m is outside the map: {extent}")
    i = np.clip(fi, -_FAR_CELL, _FAR_CELL).astype(np.int64)
    j = np.clip(fj, -_FAR_CELL, _FAR_CELL).astype(np.int64)
    cells = np.stack([h - 1 - j, i], axis=1)
    return (int(cells[0, 0]), int(cells[0, 1])) if single else cells


# Cells of far points are clipped to this before the int64 cast: outside every map, never wrapping.
_FAR_CELL = float(2**62)


def _floats(pair: Any) -> bool:
    try:
        [float(v) for v in pair]
    except OverflowError:
        return False
    return True


def _metres(value: Any) -> str:
    """A coordinate as given, shortest: ``20`` for 20.0, ``12345678.9``, ``1e+300``, an int's digits."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        return str(int(value)) if abs(int(value)) < 10**30 else number_text(value)
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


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
