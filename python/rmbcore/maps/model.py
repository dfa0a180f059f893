"""The map model: :class:`GridMap`, an occupancy grid with its place in the world, and ROS's OccupancyGrid data.

Conventions (docs/design.md §2)
-------------------------------
* ``GridMap.occupancy`` is a 2-D bool array, ``True`` = blocked, indexed
  ``(row, col)`` **in image order**: row 0 is the top row of the image, the
  row with the largest ``y`` in the map frame. So ``plt.imshow(occupancy)``
  (``origin="upper"``) shows the map upright, and a cell's ``(row, col)`` is
  the pixel you see in an image editor.
* ROS stores maps bottom row first (``nav_msgs/OccupancyGrid.data[j * width +
  i]`` with ``j = 0`` at the map origin); map_server flips the image
  vertically on load. Here the flip happens in :func:`from_occupancy_grid` and
  in :func:`rmbcore.planning.world.cell_to_world` instead: map index
  ``(i, j) = (col, height - 1 - row)``.
* ``resolution`` is metres per cell (1.0 when the format has none) and
  ``origin`` is ``(x, y, yaw)`` of the lower-left corner of the lower-left cell,
  in metres and radians (the ROS convention).
* ``unknown`` is a bool mask of cells the source marks as unknown (ROS ``-1``,
  transparent image pixels), or ``None`` when the format has no such notion.
  The ``unknown=`` option of the loaders says whether they are ``"blocked"``
  (default, what a careful robot assumes) or ``"free"`` in ``occupancy``.

>>> import numpy as np
>>> m = from_occupancy_grid([0, 100, -1, 0, 0, 0], width=3, height=2, resolution=0.5)
>>> m.occupancy.astype(int).tolist()       # data row 0 (y = 0) is the bottom row
[[0, 0, 0], [0, 1, 1]]
>>> m.unknown.astype(int).tolist()
[[0, 0, 0], [0, 0, 1]]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _checks
from ..errors import InvalidOptionError, MapFormatError

__all__ = ["UNKNOWN_POLICIES", "GridMap", "from_occupancy_grid", "to_occupancy_grid"]

#: What the loaders' ``unknown=`` option may say unknown cells become.
UNKNOWN_POLICIES = ("blocked", "free")


@dataclass(frozen=True, eq=False)
class GridMap:
    """An occupancy grid with its place in the world.

    Parameters
    ----------
    occupancy : (H, W) bool array
        ``True`` = blocked, rows in image order (row 0 on top, largest ``y``).
    resolution : float
        Metres per cell, > 0 (1.0 when unknown).
    origin : (x, y, yaw)
        Pose of the lower-left corner of cell ``(H - 1, 0)`` in the map frame.
    source : str or None
        The file it was read from.
    unknown : (H, W) bool array or None
        Cells the source marks as unknown; already folded into ``occupancy``
        by the loader's ``unknown=`` policy.
    occupancy_values : (H, W) int8 array or None
        The source's ``nav_msgs/OccupancyGrid`` values in image order (``0..100``
        percent, ``-1`` unknown) when it has them (ROS YAML in every mode,
        :func:`from_occupancy_grid`): :func:`rmbcore.costmap` turns the
        in-between values of ``scale`` and ``raw`` maps into costs, as nav2's
        static layer does, instead of thresholding them away.

    ``np.asarray(gridmap)`` is the occupancy, so a GridMap can be passed to
    :func:`rmbcore.plan` directly (there ``robot_radius`` is then in metres).

    >>> import numpy as np, rmbcore
    >>> m = GridMap(np.zeros((4, 6), bool), resolution=0.1)
    >>> m.shape, m.width_m, m.height_m
    ((4, 6), 0.6000000000000001, 0.4)
    >>> rmbcore.plan(m, (0, 0), (3, 5)).found
    True
    """

    occupancy: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str | None = None
    unknown: np.ndarray | None = field(default=None)
    occupancy_values: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.size == 0:
            raise InvalidOptionError(f"GridMap occupancy must be a non-empty 2-D array, got {occ.shape}")
        object.__setattr__(self, "occupancy", bool_copy(occ))
        res = finite(self.resolution, "resolution")
        if res <= 0:
            raise InvalidOptionError(f"GridMap resolution must be > 0 m/cell, got {self.resolution!r}")
        object.__setattr__(self, "resolution", res)
        try:
            x, y, yaw = self.origin
        except (TypeError, ValueError):
            raise InvalidOptionError(f"GridMap origin must be (x, y, yaw), got {self.origin!r}") from None
        object.__setattr__(
            self, "origin", (finite(x, "origin x"), finite(y, "origin y"), finite(yaw, "origin yaw"))
        )
        check_extent(res, self.origin, occ.shape, "GridMap", InvalidOptionError)
        if self.unknown is not None:
            unk = bool_copy(np.asarray(self.unknown))
            if unk.shape != occ.shape:
                raise InvalidOptionError(
                    f"GridMap unknown mask has shape {unk.shape}, the occupancy has {occ.shape}"
                )
            object.__setattr__(self, "unknown", unk)
        if self.occupancy_values is not None:
            values = np.asarray(self.occupancy_values)
            if values.shape != occ.shape or not np.issubdtype(values.dtype, np.integer):
                raise InvalidOptionError(
                    f"GridMap occupancy_values must be integers of shape {occ.shape}, "
                    f"got {values.dtype} of shape {values.shape}"
                )
            object.__setattr__(self, "occupancy_values", np.ascontiguousarray(values, dtype=np.int8))
        if self.source is not None:
            object.__setattr__(self, "source", str(self.source))

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return (int(self.occupancy.shape[0]), int(self.occupancy.shape[1]))

    @property
    def width_m(self) -> float:
        """Extent along the map's x axis (columns), metres."""
        return self.shape[1] * self.resolution

    @property
    def height_m(self) -> float:
        """Extent along the map's y axis (rows), metres."""
        return self.shape[0] * self.resolution

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        if dtype is not None and np.dtype(dtype) != self.occupancy.dtype:
            return self.occupancy.astype(dtype)
        return self.occupancy.copy() if copy else self.occupancy

    def __repr__(self) -> str:
        where = f", source={self.source!r}" if self.source else ""
        return (
            f"GridMap(shape={self.shape}, resolution={self.resolution:g}, origin={self.origin}, "
            f"blocked={int(self.occupancy.sum())}{where})"
        )


def bool_copy(array: np.ndarray) -> np.ndarray:
    """A C-contiguous bool copy, non-zero = True (a bool array is copied as it is: 3x faster than ``!= 0``)."""
    if array.dtype == np.bool_:
        return np.array(array, dtype=np.bool_, order="C", copy=True)
    return np.ascontiguousarray(array != 0)


def finite(value: Any, what: str) -> float:
    """``value`` as a finite float (docs/design.md §9: wrong type TypeError, bad value InvalidOptionError)."""
    return _checks.number(value, what)


def check_extent(
    resolution: float, origin: Sequence[float], shape: Sequence[int], where: str,
    error: type[ValueError] = MapFormatError,
) -> None:
    """Refuse a resolution and origin that put the map's far corner beyond the largest float.

    Otherwise world coordinates, lengths in metres and ``--json`` output would
    hold ``inf`` (``resolution: 1.0e+308`` is a finite number).
    """
    corner = max(abs(float(origin[0])), abs(float(origin[1]))) + float(resolution) * max(int(shape[0]), int(shape[1]))
    if not math.isfinite(corner):
        raise error(
            f"{where}: a resolution of {float(resolution):g} m/cell with origin "
            f"({float(origin[0]):g}, {float(origin[1]):g}) puts the far corner of the {shape[0]} x {shape[1]} "
            "map beyond the largest float"
        )


def check_unknown_policy(unknown: Any) -> str:
    if unknown not in UNKNOWN_POLICIES:
        raise InvalidOptionError(f"unknown= must be one of {UNKNOWN_POLICIES}, got {unknown!r}")
    return str(unknown)


# A GridMap whose cells are cost codes (rmbcore.costmaps.Costmap) registers its class here, so the
# map files read and write it while this package imports nothing from the costmap layer above it.
_CODED_MAPS: list[type] = []


def register_coded_map(cls: type) -> type:
    """Class decorator: ``cls`` (a GridMap with ``values`` codes and ``parameters``) is a coded map."""
    if cls not in _CODED_MAPS:
        _CODED_MAPS.append(cls)
    return cls


def is_coded_map(gridmap: Any) -> bool:
    """Is ``gridmap`` a map of cost codes (a registered coded map class)?"""
    return bool(_CODED_MAPS) and isinstance(gridmap, tuple(_CODED_MAPS))


def coded_map(*args: Any, **kwargs: Any) -> GridMap:
    """A map of cost codes, of the registered class (``Costmap(values, resolution, origin, source, **parameters)``)."""
    if not _CODED_MAPS:
        raise MapFormatError("a costmap file needs rmbcore.costmaps, which is not imported")
    return _CODED_MAPS[0](*args, **kwargs)


# --------------------------------------------------------------------------------------------
# OccupancyGrid-style data
# --------------------------------------------------------------------------------------------


def from_occupancy_grid(
    data: Any,
    width: int,
    height: int,
    *,
    resolution: float = 1.0,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    threshold: int = 65,
    unknown: str = "blocked",
    source: str | None = None,
) -> GridMap:
    """A :class:`GridMap` from ``nav_msgs/OccupancyGrid``-style data (no ROS needed).

    Parameters
    ----------
    data : array-like of int
        ``width * height`` values, flat or ``(height, width)``, **bottom row
        first** as ROS stores them: ``-1`` unknown, ``0..100`` occupancy
        probability in percent.
    width, height : int
        ``info.width`` (columns) and ``info.height`` (rows).
    resolution, origin :
        ``info.resolution`` (m/cell) and ``info.origin`` as ``(x, y, yaw)``.
    threshold : int
        A cell with ``value >= threshold`` is blocked (default 65, the
        map_saver's ``occupied_thresh`` of 0.65).
    unknown : {"blocked", "free"}
        What ``-1`` cells become in ``occupancy``.

    >>> m = from_occupancy_grid([[0, 0], [70, -1]], width=2, height=2, unknown="free")
    >>> m.occupancy.tolist(), m.unknown.tolist()
    ([[True, False], [False, False]], [[False, True], [False, False]])
    """
    policy = check_unknown_policy(unknown)
    for name, v in (("width", width), ("height", height), ("threshold", threshold)):
        _checks.integer(v, name)
    if width <= 0 or height <= 0:
        raise InvalidOptionError(f"width and height must be positive, got width {width}, height {height}")
    if not 0 <= threshold <= 101:
        raise InvalidOptionError(f"threshold must be in 0..101 (percent), got {threshold}")
    values = np.asarray(data)
    if values.dtype == object or not (np.issubdtype(values.dtype, np.integer)):
        raise InvalidOptionError(f"occupancy data must be integers (int8 in ROS), got dtype {values.dtype}")
    if values.size != width * height:
        raise InvalidOptionError(
            f"occupancy data has {values.size} values, width x height is {width} x {height}"
        )
    if values.ndim == 2 and values.shape != (height, width):
        raise InvalidOptionError(f"2-D occupancy data has shape {values.shape}, expected ({height}, {width})")
    values = values.reshape(height, width)
    # Two reductions in the data's own dtype: before the narrowing to int8 (65536 cannot wrap
    # to 0, free) and without temporary masks, so a 16 M-cell map from ROS is checked in place.
    if values.min() < -1 or values.max() > 100:
        j, i = np.argwhere((values < -1) | (values > 100))[0]
        raise InvalidOptionError(
            f"occupancy value {int(values[j, i])} at data index {j * width + i} (x {i}, y {j}) "
            "is not -1 or 0..100"
        )
    values = values.astype(np.int8, copy=False)[::-1]  # bottom row first -> image order
    unknown_mask = values == -1
    occupancy = values >= threshold
    if policy == "blocked":
        occupancy |= unknown_mask
    return GridMap(occupancy, resolution, tuple(origin), source, unknown_mask, values)  # type: ignore[arg-type]


def to_occupancy_grid(gridmap: GridMap) -> np.ndarray:
    """The ``(height, width)`` int8 data, bottom row first: 100 blocked, 0 free, -1 unknown.

    ``to_occupancy_grid(m).ravel()`` is what ``OccupancyGrid.data`` holds.

    >>> m = from_occupancy_grid([0, 100, -1, 0], width=2, height=2)
    >>> to_occupancy_grid(m).ravel().tolist()
    [0, 100, -1, 0]
    """
    values = np.where(gridmap.occupancy, 100, 0).astype(np.int8)
    if gridmap.unknown is not None:
        values[gridmap.unknown] = -1
    return np.ascontiguousarray(values[::-1])

