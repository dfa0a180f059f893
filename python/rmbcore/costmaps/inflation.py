"""Map preparation for a robot with a size: the exact Euclidean distance transform and obstacle inflation.

The paper (Kabir et al.) plans for a point robot on a grid; a real robot has a
size. :func:`inflate` grows every blocked cell by the robot's radius, as the
lethal/inscribed part of a ROS costmap's inflation layer does, so that a path
of free cell centres keeps the robot's disc off the obstacles' centres. The
distance to the nearest obstacle comes from :func:`distance_transform`, exact
(Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions",
Theory of Computing 8, 2012) and linear in the number of cells whatever the
radius; :mod:`rmbcore.costmaps.model` builds nav2's cost decay on the same transform.

This module sits below planning: it takes a grid and gives back a grid, and
:func:`rmbcore.plan` (``robot_radius=``) calls it, never the other way round.
Distances are centre to centre, in cells (metres only where a
:class:`~rmbcore.maps.GridMap`'s resolution converts them).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _checks, _core
from .._grid import as_cell, as_grid, check_cell
from ..errors import BlockedCellError, InvalidOptionError
from ..maps import GridMap

__all__ = [
    "InflatedCellError",
    "distance_transform",
    "inflate",
    "inflated_for_queries",
    "nearest_obstacle_distance",
    "squared_distance_transform",
]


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


def nonnegative(value: Any, what: str) -> float:
    """``value`` as a finite float >= 0; ``TypeError`` / ``InvalidOptionError`` naming ``what`` otherwise."""
    v = _checks.number(value, what, finite=False)
    if not math.isfinite(v) or v < 0:
        raise InvalidOptionError(f"{what} must be a finite number >= 0, got {value!r}")
    return v


def _lower_envelope(f: np.ndarray) -> np.ndarray:
    """``min_k (q - k)**2 + f[:, k]`` for every row and column ``q``: the 1-D squared transform of each row.

    Felzenszwalb & Huttenlocher's lower envelope of parabolas, run on every
    row at once: the loops go over columns and the arithmetic over rows, so
    the Python work is linear in the number of columns.
    """
    h, w = f.shape
    rows = np.arange(h)
    # Flat arrays with per-row offsets: one gather per step instead of 2-D fancy indexing.
    vb, zb = rows * w, rows * (w + 1)
    v = np.zeros(h * w, np.int64)  # apex columns of each row's envelope parabolas
    z = np.empty(h * (w + 1))  # their boundaries; parabola k owns [z[k], z[k + 1])
    z[zb] = -np.inf
    z[zb + 1] = np.inf
    k = np.zeros(h, np.int64)
    fq2 = (f + np.arange(w, dtype=np.float64) ** 2).ravel()  # f[q] + q**2, in every intersection
    for q in range(1, w):
        apex = v[vb + k]
        s = (fq2[vb + q] - fq2[vb + apex]) / (2.0 * (q - apex))
        sub = np.flatnonzero(s <= z[zb + k])
        while len(sub):  # pop the parabolas the new one hides, in the rows that have such
            k[sub] -= 1
            apex = v[vb[sub] + k[sub]]
            s_sub = (fq2[vb[sub] + q] - fq2[vb[sub] + apex]) / (2.0 * (q - apex))
            s[sub] = s_sub
            sub = sub[s_sub <= z[zb[sub] + k[sub]]]
        k += 1
        v[vb + k] = q
        z[zb + k] = s
        z[zb + k + 1] = np.inf
    out = np.empty((h, w))
    flat = f.ravel()
    k[:] = 0
    for q in range(w):
        sub = np.flatnonzero(z[zb + k + 1] < q)
        while len(sub):
            k[sub] += 1
            sub = sub[z[zb[sub] + k[sub] + 1] < q]
        apex = v[vb + k]
        out[:, q] = (q - apex) ** 2 + flat[vb + apex]
    return out


def squared_distance_transform(blocked: Any) -> np.ndarray:
    """Squared Euclidean distance (cells, centre to centre) from every cell to the nearest blocked cell.

    Exact (integers, as float64); 0 on blocked cells; ``inf`` everywhere when
    nothing is blocked. Linear in the number of cells: the C++ core's two 1-D
    passes (docs/design.md §6), holding one 2- or 4-byte value a cell beyond
    the result, with the GIL released.

    >>> import numpy as np
    >>> g = np.zeros((3, 4), bool); g[0, 0] = True
    >>> squared_distance_transform(g).astype(int).tolist()
    [[0, 1, 4, 9], [1, 2, 5, 10], [4, 5, 8, 13]]
    """
    return _core.squared_distance_transform(as_grid(blocked))


def distance_transform(blocked: Any) -> np.ndarray:
    """Euclidean distance (cells) from every cell's centre to the nearest blocked cell's centre.

    0 on blocked cells, ``inf`` everywhere when nothing is blocked; the grid's
    edge is not an obstacle.

    >>> import numpy as np
    >>> g = np.zeros((3, 3), bool); g[1, 1] = True
    >>> distance_transform(g).round(3).tolist()
    [[1.414, 1.0, 1.414], [1.0, 0.0, 1.0], [1.414, 1.0, 1.414]]
    """
    distances = squared_distance_transform(blocked)
    return np.sqrt(distances, out=distances)


def _radius_in_cells(grid: Any, radius: Any, resolution: Any, what: str) -> tuple[float, float]:
    """``(radius in cells, resolution)``: a GridMap's resolution converts metres; else ``resolution``."""
    if isinstance(grid, GridMap):
        if resolution != 1.0:
            raise InvalidOptionError(
                f"a GridMap carries its resolution ({grid.resolution:g} m/cell); "
                f"do not pass resolution={resolution!r}"
            )
        resolution = grid.resolution
    r = nonnegative(radius, what)
    res = nonnegative(resolution, "resolution")
    if res == 0:
        raise InvalidOptionError("resolution must be > 0 metres per cell, got 0")
    return r / res, res


def inflate(grid: Any, radius_m: float, resolution: float = 1.0) -> np.ndarray:
    """Grow blocked cells by a disc of ``radius_m / resolution`` cells.

    A cell is blocked in the result when its centre is within that Euclidean
    distance of a blocked cell's centre (distance <= radius: touching counts).
    The grid's edge is not an obstacle. Any radius is allowed: one wider than
    the grid blocks every cell when the grid has an obstacle. It thresholds
    the exact squared distance transform in the C++ core (docs/design.md §6),
    so the cost stays linear in the grid's size whatever the radius, and what
    it holds beyond the result is at most one value a cell (none below 254
    cells: the result's own memory).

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
    radius_cells, _ = _radius_in_cells(grid, radius_m, resolution, "radius_m")
    blocked = as_grid(grid) != 0
    if radius_cells < 1 - 1e-9 or not blocked.any():
        return blocked.copy()
    return _core.within_squared_distance(blocked, _max_squared(radius_cells + 1e-9, blocked.shape))


def _max_squared(limit: float, shape: tuple[int, int]) -> int:
    """The largest integer ``s`` (a squared distance on a grid of ``shape``) with ``sqrt(s) <= limit``.

    ``sqrt`` is float64's, correctly rounded, as in ``distance_transform(g) <= limit``.
    """
    top = (shape[0] - 1) ** 2 + (shape[1] - 1) ** 2  # no squared distance on the grid is larger
    if math.sqrt(top) <= limit:
        return top
    s = min(int(limit * limit), top)
    while s < top and math.sqrt(s + 1) <= limit:
        s += 1
    while s > 0 and math.sqrt(s) > limit:
        s -= 1
    return s


def nearest_obstacle_distance(grid: Any, cell: Sequence[int], limit: float) -> float:
    """Distance (cells) from ``cell``'s centre to the nearest blocked cell's centre, or inf beyond ``limit``.

    >>> import numpy as np
    >>> g = np.zeros((5, 5), bool); g[0, 4] = True
    >>> nearest_obstacle_distance(g, (3, 1), 10)
    4.242640687119285
    """
    blocked = as_grid(grid)
    r, c = int(cell[0]), int(cell[1])
    k = int(math.ceil(min(limit, blocked.shape[0] + blocked.shape[1])))
    window = blocked[max(r - k, 0) : r + k + 1, max(c - k, 0) : c + k + 1]
    hits = np.argwhere(window)
    if len(hits) == 0:
        return math.inf
    hits = hits + (max(r - k, 0) - r, max(c - k, 0) - c)
    d = float(np.sqrt((hits.astype(np.float64) ** 2).sum(axis=1)).min())
    return d if d <= limit else math.inf


def inflated_for_queries(
    grid: Any, robot_radius: float, labelled_cells: Sequence[tuple[str, Sequence[int]]]
) -> np.ndarray:
    """Inflate ``grid`` by ``robot_radius`` once and check every labelled cell on both grids.

    ``robot_radius`` is in metres for a :class:`~rmbcore.maps.GridMap` (its
    resolution converts it), in cells for a plain array. ``labelled_cells``
    are ``(label, cell)`` pairs; the label starts the error message
    (``"start"``, ``"query 3: goal"``). Each cell is checked on the original
    grid first (outside / obstacle errors as usual), then on the inflated one,
    where being blocked raises :class:`InflatedCellError`.

    >>> import numpy as np
    >>> g = np.zeros((7, 7), bool); g[3, 3] = True
    >>> int(inflated_for_queries(g, 2, [("start", (0, 0))]).sum())
    13
    >>> inflated_for_queries(g, 2, [("goal", (3, 5))])
    Traceback (most recent call last):
    ...
    rmbcore.costmaps.inflation.InflatedCellError: goal (3, 5) is free, but within the robot radius 2 cells ...
    """
    unit = "m" if isinstance(grid, GridMap) else "cells"
    r = nonnegative(robot_radius, "robot_radius")
    radius_cells, resolution = _radius_in_cells(grid, r, 1.0, "robot_radius")
    base = as_grid(grid)
    cells = [(what, as_cell(c, what)) for what, c in labelled_cells]
    for what, cell in cells:
        check_cell(base, cell, what)
    inflated = inflate(base, radius_cells)
    for what, cell in cells:
        if inflated[cell]:
            d = nearest_obstacle_distance(base, cell, radius_cells + 1) * resolution
            raise InflatedCellError(
                f"{what} {cell} is free, but within the robot radius {r:g} {unit} of an obstacle "
                f"(nearest obstacle cell centre {d:.3g} {unit} away); move it or use a smaller radius",
                distance=d,
                radius=r,
            )
    return inflated
