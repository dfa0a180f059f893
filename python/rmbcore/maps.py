"""Maps a robot actually has: images, ROS map_server YAML, OccupancyGrid data, MovingAI, numpy.

:func:`load_map` reads any of them into a :class:`GridMap`; :func:`save_map`
writes a :class:`GridMap` back, so every format round-trips. The paper (Kabir et
al., Section IV-A) reads its maps from PNG with "pixel < 128 is an obstacle";
the same rule is the default for images here.

Conventions
-----------
* ``GridMap.occupancy`` is a 2-D bool array, ``True`` = blocked, indexed
  ``(row, col)`` **in image order**: row 0 is the top row of the image, the
  row with the largest ``y`` in the map frame. So ``plt.imshow(occupancy)``
  (``origin="upper"``) shows the map upright, and a cell's ``(row, col)`` is
  the pixel you see in an image editor.
* ROS stores maps bottom row first (``nav_msgs/OccupancyGrid.data[j * width +
  i]`` with ``j = 0`` at the map origin); map_server flips the image
  vertically on load. Here the flip happens in :func:`from_occupancy_grid` and
  in :func:`rmbcore.geometry.cell_to_world` instead: map index
  ``(i, j) = (col, height - 1 - row)``.
* ``resolution`` is metres per cell (1.0 when the format has none) and
  ``origin`` is ``(x, y, yaw)`` of the lower-left corner of the lower-left cell,
  in metres and radians (the ROS convention).
* ``unknown`` is a bool mask of cells the source marks as unknown (ROS ``-1``,
  transparent image pixels), or ``None`` when the format has no such notion.
  The ``unknown=`` option of the loaders says whether they are ``"blocked"``
  (default, what a careful robot assumes) or ``"free"`` in ``occupancy``.

Malformed input raises :class:`~rmbcore.errors.MapFormatError` naming the file,
the key or line, and the value.

>>> import numpy as np
>>> m = from_occupancy_grid([0, 100, -1, 0, 0, 0], width=3, height=2, resolution=0.5)
>>> m.occupancy.astype(int).tolist()       # data row 0 (y = 0) is the bottom row
[[0, 0, 0], [0, 1, 1]]
>>> m.unknown.astype(int).tolist()
[[0, 0, 0], [0, 0, 1]]
"""

from __future__ import annotations

import functools
import math
import os
import reprlib
import struct
import zlib
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import movingai
from ._grid import number_text
from .errors import InvalidOptionError, MapFormatError

#: Extensions read as images by Pillow.
IMAGE_EXTENSIONS = (".png", ".pgm", ".ppm", ".pnm", ".bmp", ".tif", ".tiff", ".gif", ".jpg", ".jpeg")
UNKNOWN_POLICIES = ("blocked", "free")
ROS_MODES = ("trinary", "scale", "raw")

# Pixel values the ROS map_saver writes; 205 reads back as unknown in trinary mode.
_ROS_FREE, _ROS_OCCUPIED, _ROS_UNKNOWN = 254, 0, 205
_PNG_KEYS = ("rmbcore.resolution", "rmbcore.origin")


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
        object.__setattr__(self, "occupancy", _bool_copy(occ))
        res = _finite(self.resolution, "resolution")
        if res <= 0:
            raise InvalidOptionError(f"GridMap resolution must be > 0 m/cell, got {self.resolution!r}")
        object.__setattr__(self, "resolution", res)
        try:
            x, y, yaw = self.origin
        except (TypeError, ValueError):
            raise InvalidOptionError(f"GridMap origin must be (x, y, yaw), got {self.origin!r}") from None
        object.__setattr__(
            self, "origin", (_finite(x, "origin x"), _finite(y, "origin y"), _finite(yaw, "origin yaw"))
        )
        _check_extent(res, self.origin, occ.shape, "GridMap", InvalidOptionError)
        if self.unknown is not None:
            unk = _bool_copy(np.asarray(self.unknown))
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


def _bool_copy(array: np.ndarray) -> np.ndarray:
    """A C-contiguous bool copy, non-zero = True (a bool array is copied as it is: 3x faster than ``!= 0``)."""
    if array.dtype == np.bool_:
        return np.array(array, dtype=np.bool_, order="C", copy=True)
    return np.ascontiguousarray(array != 0)


def _finite(value: Any, what: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidOptionError(f"{what} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InvalidOptionError(f"{what} must be finite, got {value!r}")
    return v


def _check_extent(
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


def _check_unknown_policy(unknown: Any) -> str:
    if unknown not in UNKNOWN_POLICIES:
        raise InvalidOptionError(f"unknown= must be one of {UNKNOWN_POLICIES}, got {unknown!r}")
    return str(unknown)


#: nav2's costmap codes (nav2_costmap_2d ``cost_values.hpp``).
FREE_SPACE, MAX_NON_OBSTACLE, INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION = 0, 252, 253, 254, 255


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

    :func:`save_map` writes a Costmap as ROS map_server YAML in ``raw`` mode
    with a PGM of the codes and an ``rmbcore_costmap`` key holding the
    parameters; :func:`load_map` reads it back exactly. (ROS's own map_server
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
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise InvalidOptionError(f"Costmap {name} must be a number, got {v!r}")
            object.__setattr__(self, name, float(v))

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
    policy = _check_unknown_policy(unknown)
    for name, v in (("width", width), ("height", height), ("threshold", threshold)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise InvalidOptionError(f"{name} must be an integer, got {v!r}")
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


# --------------------------------------------------------------------------------------------
# Images
# --------------------------------------------------------------------------------------------


def _open_image(path: Path, source: object) -> Any:
    from PIL import Image, UnidentifiedImageError

    try:
        image = Image.open(path)
        image.load()
    except FileNotFoundError:
        raise MapFormatError(f"{source}: the image file does not exist") from None
    except UnidentifiedImageError:
        raise MapFormatError(f"{source}: not an image Pillow can read") from None
    except Image.DecompressionBombError as exc:  # a header claiming billions of pixels
        raise MapFormatError(f"{source}: image too large ({exc})") from None
    except (OSError, ValueError, SyntaxError) as exc:  # truncated or corrupt files
        raise MapFormatError(f"{source}: cannot read the image ({exc})") from None
    if image.format == "PNG":
        _check_png_rows(path, source)
    return image


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}  # by colour type
_ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2))


def _png_row_bytes(width: int, bits_per_pixel: int) -> int:
    return 1 + (width * bits_per_pixel + 7) // 8  # the filter-type byte, then the pixels


def _check_png_rows(path: Path, source: object) -> None:
    """Refuse a PNG whose data stream ends before its last row.

    Pillow fills the rows a complete-looking but short zlib stream lacks with
    zeros and says nothing (a 1000-row image holding 10 rows loads as 990
    black rows). The stream is inflated again here, counting bytes without
    keeping them, and compared with what the header's size needs.
    """
    chunk_size = 1 << 20
    try:
        with open(path, "rb") as f:
            if f.read(8) != _PNG_SIGNATURE:
                return
            needed = height = row_bytes = interlaced = None
            inflater = zlib.decompressobj()
            got = 0
            while True:
                head = f.read(8)
                if len(head) < 8:
                    break
                length, kind = struct.unpack(">I4s", head)
                if kind == b"IHDR":
                    width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", f.read(13))
                    bits = depth * _PNG_CHANNELS.get(colour, 4)
                    interlaced = interlace == 1
                    row_bytes = _png_row_bytes(width, bits)
                    if interlaced:
                        needed = 0
                        for x0, y0, dx, dy in _ADAM7:
                            pass_w, pass_h = -(-(width - x0) // dx), -(-(height - y0) // dy)
                            if pass_w > 0 and pass_h > 0:
                                needed += pass_h * _png_row_bytes(pass_w, bits)
                    else:
                        needed = height * row_bytes
                    f.seek(length - 13 + 4, os.SEEK_CUR)
                elif kind == b"IDAT" and needed is not None:
                    left = length
                    while left and got < needed:
                        data = f.read(min(left, chunk_size))
                        if not data:
                            break
                        left -= len(data)
                        while data and got < needed:
                            got += len(inflater.decompress(data, chunk_size))
                            data = inflater.unconsumed_tail
                    f.seek(left + 4, os.SEEK_CUR)
                    if got >= needed:
                        return
                elif kind == b"IEND":
                    break
                else:
                    f.seek(length + 4, os.SEEK_CUR)
    except (OSError, struct.error, zlib.error) as exc:
        raise MapFormatError(f"{source}: cannot read the image ({exc})") from None
    if needed is None or got >= needed:
        return
    if interlaced:
        raise MapFormatError(f"{source}: truncated image: its data holds {got} of the {needed} bytes its "
                             "size needs")
    raise MapFormatError(
        f"{source}: truncated image: its data holds {got // row_bytes} of its {height} rows"  # type: ignore[operator]
    )


# Pillow modes whose pixels are read as integers 0..255 after a conversion that keeps 8 bits.
_EIGHT_BIT_MODES = ("1", "L", "P", "RGB", "CMYK", "YCbCr", "LAB", "HSV")
_ALPHA_MODES = ("RGBA", "LA", "PA", "La", "RGBa")
_SIXTEEN_BIT_MODES = ("I;16", "I;16B", "I;16L", "I;16N")
# Pixels converted at a time: the temporaries of a conversion are bounded by this, not by the image.
_STRIP_PIXELS = 1 << 21


class _Grey:
    """An image's grey levels, read strip by strip without a float copy of the image.

    Each strip of rows is converted by Pillow to integer *levels* (uint8 or
    uint16): the grey value of a grey image, the sum of the three channels of
    a colour one, the 16-bit value of a 16-bit one; :attr:`grey_of` maps a
    level to the grey level 0..255 the rules are written in (the sum / 3 is
    the channel mean, map_server's rule). A rule is evaluated once per
    possible level and looked up, so a 12000 x 12000 image costs the decoded
    image plus one byte per pixel of result, not the 32 bytes per pixel of a
    float64 RGB copy. 32-bit integer and float images (modes ``I`` and ``F``)
    are read as float64, a strip at a time too.
    """

    def __init__(self, image: Any, source: object) -> None:
        mode = image.mode
        self.image = image
        self.has_alpha = mode in _ALPHA_MODES or (mode == "P" and "transparency" in image.info)
        self.shape = (int(image.size[1]), int(image.size[0]))
        self.levels = 0  # number of distinct levels; 0 = float values
        self.top = 255.0
        if mode in _SIXTEEN_BIT_MODES:
            self.target, self.levels = None, 65536
            self.grey_of = lambda v: v * (255.0 / 65535.0)
        elif mode in ("I", "F"):
            self.target = None
            extrema = image.getextrema()
            self.top = 65535.0 if extrema and extrema[1] is not None and extrema[1] > 255 else 255.0
            self.grey_of = lambda v: np.clip(v, 0, self.top) * (255.0 / self.top)
        elif self.has_alpha or mode in _EIGHT_BIT_MODES:
            grey = mode in ("1", "L", "LA", "La")
            self.target = ("LA" if self.has_alpha else "L") if grey else ("RGBA" if self.has_alpha else "RGB")
            self.levels = 256 if grey else 766
            self.grey_of = (lambda v: v.astype(np.float64)) if grey else (lambda v: v / 3.0)
        else:
            raise MapFormatError(f"{source}: unsupported image mode {mode!r}")

    def _strips(self) -> Iterator[tuple[int, int, np.ndarray]]:
        """``(first row, end row, pixels)`` of each strip, in the target mode."""
        height, width = self.shape
        rows = max(1, _STRIP_PIXELS // max(1, width))
        for r in range(0, height, rows):
            end = min(height, r + rows)
            strip = self.image.crop((0, r, width, end))
            if self.target is not None and strip.mode != self.target:
                strip = strip.convert(self.target)
            yield r, end, np.asarray(strip)

    def _levels(self, pixels: np.ndarray) -> np.ndarray:
        if self.target is None:
            return pixels.astype(np.uint16 if self.levels else np.float64, copy=False)
        if self.target in ("L", "LA"):
            return pixels if self.target == "L" else pixels[..., 0]
        total = pixels[..., 0].astype(np.uint16)
        total += pixels[..., 1]
        total += pixels[..., 2]
        return total

    def apply(self, rule: Any) -> np.ndarray:
        """``rule(grey)`` for every pixel (``rule`` takes and returns arrays), as one array."""
        table = np.asarray(rule(self.grey_of(np.arange(self.levels)))) if self.levels else None
        out: np.ndarray | None = None
        for r, end, pixels in self._strips():
            levels = self._levels(pixels)
            values = _look_up(table, levels) if table is not None else np.asarray(rule(self.grey_of(levels)))
            if out is None:
                out = np.empty(self.shape, values.dtype)
            out[r:end] = values
        assert out is not None
        return out

    def alpha_below(self, limit: int) -> np.ndarray | None:
        """``alpha < limit`` for every pixel, or None when the image has no alpha."""
        if not self.has_alpha:
            return None
        out = np.empty(self.shape, bool)
        for r, end, pixels in self._strips():
            out[r:end] = pixels[..., -1] < limit
        return out


def _look_up(table: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """``table[levels]``; by comparisons when the table is a few steps (a threshold is one), 10x faster."""
    steps = np.flatnonzero(table[1:] != table[:-1]) + 1
    if len(steps) > 3:
        return np.take(table, levels)
    if table.dtype == np.bool_ and len(steps) == 1:
        return levels >= steps[0] if table[steps[0]] else levels < steps[0]
    values = np.full(levels.shape, table[0], table.dtype)
    for step in steps:
        values[levels >= step] = table[step]
    return values


def _grey_levels(image: Any, source: object) -> _Grey:
    grey = _Grey(image, source)
    if grey.shape[0] == 0 or grey.shape[1] == 0:
        raise MapFormatError(f"{source}: the image is empty (size {image.size[0]} x {image.size[1]})")
    return grey


def image_occupancy(
    path: str | os.PathLike[str],
    *,
    threshold: float = 128,
    negate: bool = False,
    unknown: str = "blocked",
) -> tuple[np.ndarray, np.ndarray | None, dict[str, Any]]:
    """The rule every image loader of rmbcore uses: ``(occupancy, unknown mask or None, image info)``.

    A pixel's grey level is the mean of its colour channels (map_server's
    rule; a grey image's level is its value; 16-bit images are scaled to
    0..255); ``grey < threshold`` is blocked (``grey >= threshold`` with
    ``negate``). Pixels with alpha < 128 are unknown and follow ``unknown``.
    :func:`read_image`, :func:`load_map` and
    :func:`rmbcore.datasets.load_image` all read images through this, so a
    pure green pixel (grey 85) is blocked through every one of them.

    >>> import tempfile, os, numpy as np
    >>> from PIL import Image
    >>> path = os.path.join(tempfile.mkdtemp(), "rgb.png")
    >>> Image.fromarray(np.array([[[0, 255, 0], [255, 255, 0]]], np.uint8)).save(path)
    >>> image_occupancy(path)[0].tolist()          # grey 85 and 170
    [[True, False]]
    """
    policy = _check_unknown_policy(unknown)
    t = _finite(threshold, "threshold")
    image = _open_image(Path(path), path)
    info = dict(image.info)
    try:
        grey = _grey_levels(image, path)
        occupancy = grey.apply((lambda g: g >= t) if negate else (lambda g: g < t))
        unknown_mask = grey.alpha_below(128)
    finally:
        image.close()
    if unknown_mask is not None:
        if policy == "blocked":
            occupancy |= unknown_mask
        else:
            occupancy &= ~unknown_mask
    return occupancy, unknown_mask, info


def read_image(
    path: str | os.PathLike[str],
    *,
    threshold: float = 128,
    negate: bool = False,
    unknown: str = "blocked",
) -> GridMap:
    """Read an image map: a pixel darker than ``threshold`` is blocked.

    Parameters
    ----------
    threshold : number
        Grey level (0..255, mean of the colour channels); ``grey < threshold``
        is blocked (the paper's rule with 128). With ``negate`` the test is
        ``grey >= threshold`` (white = obstacle).
    unknown : {"blocked", "free"}
        Pixels with alpha < 128 are unknown; this says what they become.

    The rule is :func:`image_occupancy`'s. A PNG written by :func:`save_map`
    carries its resolution and origin in text chunks, which are read back;
    otherwise resolution is 1.0. A PNG whose data stream ends before its last
    row is refused (:class:`~rmbcore.errors.MapFormatError`).
    """
    occupancy, unknown_mask, info = image_occupancy(path, threshold=threshold, negate=negate, unknown=unknown)
    resolution, origin = _png_metadata(info, path)
    _check_extent(resolution, origin, occupancy.shape, f"{path}: key {_PNG_KEYS[0]!r}")
    return GridMap(occupancy, resolution, origin, str(path), unknown_mask)


def _png_metadata(info: dict[str, Any], path: object) -> tuple[float, tuple[float, float, float]]:
    resolution: float = 1.0
    origin = (0.0, 0.0, 0.0)
    if _PNG_KEYS[0] in info:
        try:
            resolution = float(info[_PNG_KEYS[0]])
        except (TypeError, ValueError):
            resolution = math.nan
        if not (math.isfinite(resolution) and resolution > 0):
            raise MapFormatError(f"{path}: key {_PNG_KEYS[0]!r}: not a number > 0: {info[_PNG_KEYS[0]]!r}")
    if _PNG_KEYS[1] in info:
        try:
            parts = tuple(float(v) for v in str(info[_PNG_KEYS[1]]).split())
        except ValueError:
            parts = ()
        if len(parts) != 3 or not all(math.isfinite(v) for v in parts):
            raise MapFormatError(f"{path}: key {_PNG_KEYS[1]!r}: expected 'x y yaw': {info[_PNG_KEYS[1]]!r}")
        origin = parts  # type: ignore[assignment]
    return resolution, origin


def write_image(gridmap: GridMap, path: str | os.PathLike[str]) -> None:
    """Write black (blocked) / white (free) pixels; unknown cells get alpha 0.

    PNG files also carry the resolution and origin in text chunks.
    """
    from PIL import Image, PngImagePlugin

    grey = np.where(gridmap.occupancy, 0, 255).astype(np.uint8)
    suffix = Path(path).suffix.lower()
    if gridmap.unknown is not None and gridmap.unknown.any():
        if suffix not in (".png", ".tif", ".tiff"):
            raise InvalidOptionError(
                f"{path}: this map has unknown cells, which need an alpha channel; write a .png instead"
            )
        alpha = np.where(gridmap.unknown, 0, 255).astype(np.uint8)
        image = Image.fromarray(np.dstack([grey, alpha]), mode="LA")
    else:
        image = Image.fromarray(grey, mode="L")
    kwargs: dict[str, Any] = {}
    if suffix == ".png":
        meta = PngImagePlugin.PngInfo()
        meta.add_text(_PNG_KEYS[0], repr(gridmap.resolution))
        meta.add_text(_PNG_KEYS[1], " ".join(repr(v) for v in gridmap.origin))
        kwargs["pnginfo"] = meta
    image.save(path, **kwargs)


# --------------------------------------------------------------------------------------------
# ROS map_server YAML
# --------------------------------------------------------------------------------------------

_ROS_KEYS = ("image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate", "mode")
_COSTMAP_KEY = "rmbcore_costmap"
_COSTMAP_PARAMETERS = ("inscribed_radius", "inflation_radius", "cost_scaling_factor")


def read_ros_yaml(
    path: str | os.PathLike[str],
    *,
    unknown: str = "blocked",
    threshold: int = 65,
) -> GridMap:
    """Read a ROS map_server map: the YAML file and the image it names.

    Keys: ``image`` (a path relative to the YAML file, required),
    ``resolution`` (m/cell, required), ``origin`` ([x, y, yaw], required),
    ``occupied_thresh`` (default 0.65), ``free_thresh`` (default 0.196),
    ``negate`` (0/1 or bool, default 0), ``mode`` (``trinary`` default,
    ``scale``, ``raw``). Other keys are ignored, as map_server does.

    Each pixel (grey level ``v`` = mean of the colour channels) becomes an
    OccupancyGrid value as map_server (ROS 2 nav2_map_server) does it:
    ``p = (255 - v) / 255`` (``v / 255`` with ``negate``); ``trinary``: 100 if
    ``p > occupied_thresh``, 0 if ``p < free_thresh``, else -1; ``scale``:
    the same, except that in-between pixels get ``round(100 * (p - free) /
    (occupied - free))`` and pixels that are not opaque -1; ``raw``: ``v`` itself
    when 0..100, else -1 (``negate`` is not applied). A value ``>= threshold``
    is blocked and -1 follows the ``unknown`` policy, as in
    :func:`from_occupancy_grid`. Rows keep the image order (see the module notes).

    A file with an ``rmbcore_costmap`` key (written by :func:`save_map` for a
    :class:`Costmap`, ``mode: raw``) is read back as that Costmap: its pixels
    are the cost codes (``unknown`` and ``threshold`` do not apply).
    """
    policy = _check_unknown_policy(unknown)
    meta = _read_ros_meta(path)
    source = f"{path}: key 'image': {meta['image_text']!r}"
    image = _open_image(meta["image"], source)
    try:
        grey = _grey_levels(image, source)
        h, w = grey.shape
        _check_extent(meta["resolution"], meta["origin"], (h, w), f"{path}: key 'resolution'")
        if meta["costmap"] is not None:  # the pixels are the codes
            codes = grey.apply(lambda v: np.clip(np.rint(v), 0, 255).astype(np.uint8))
            return Costmap(codes, meta["resolution"], meta["origin"], str(path), **meta["costmap"])
        options = (meta["mode"], meta["negate"], meta["occupied_thresh"], meta["free_thresh"])
        values = grey.apply(_ros_rule(*options))
        if meta["mode"] == "scale" and grey.has_alpha:
            translucent = grey.alpha_below(255)
            translucent &= grey.apply(_ros_rule(*options, between=True))
            values[translucent] = -1
            del translucent
    finally:
        image.close()
    return from_occupancy_grid(
        values[::-1], w, h, resolution=meta["resolution"], origin=meta["origin"],
        threshold=threshold, unknown=policy, source=str(path),
    )


def ros_pixels_to_occupancy(
    grey: np.ndarray,
    alpha: np.ndarray | None = None,
    *,
    mode: str = "trinary",
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.196,
) -> np.ndarray:
    """map_server's pixel -> OccupancyGrid value rule, in image order (int8, -1 unknown).

    >>> ros_pixels_to_occupancy(np.array([[0, 254, 205, 128]])).tolist()
    [[100, 0, -1, -1]]
    >>> ros_pixels_to_occupancy(np.array([[0, 254, 128]]), mode="scale").tolist()
    [[100, 0, 67]]
    """
    grey = np.asarray(grey, dtype=np.float64)
    values = _ros_rule(mode, negate, occupied_thresh, free_thresh)(grey)
    if mode == "scale" and alpha is not None:
        between = _ros_rule(mode, negate, occupied_thresh, free_thresh, between=True)(grey)
        values[between & (np.asarray(alpha) < 255)] = -1
    return values


def _ros_rule(mode: str, negate: bool, occupied_thresh: float, free_thresh: float, between: bool = False) -> Any:
    """The function grey level -> OccupancyGrid value (int8) of :func:`ros_pixels_to_occupancy`.

    With ``between``, the function tells instead which grey levels fall between
    the thresholds (scale mode makes those unknown when not opaque).
    """

    def rule(grey: np.ndarray) -> np.ndarray:
        if mode == "raw":
            v = np.rint(grey)
            return np.where((v >= 0) & (v <= 100), v, -1).astype(np.int8)
        p = grey / 255.0 if negate else (255.0 - grey) / 255.0
        if between:
            return ~((p > occupied_thresh) | (p < free_thresh))
        values = np.full(grey.shape, -1, dtype=np.int8)
        if mode == "scale":
            ratio = (p - free_thresh) / (occupied_thresh - free_thresh)
            values = np.rint(100 * np.clip(ratio, 0, 1)).astype(np.int8)
        values[p > occupied_thresh] = 100
        values[p < free_thresh] = 0
        return values

    return rule


# YAML 1.1 (PyYAML) reads "1:30" as the base-60 number 90; a map file that says
# "resolution: 1:30" means no such thing. These are PyYAML's int and float
# resolvers without their sexagesimal forms, so such a value stays a string and is refused.
_YAML_INT = r"^(?:[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+)$"
_YAML_FLOAT = (
    r"^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?|\.[0-9][0-9_]*(?:[eE][-+][0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)


@functools.lru_cache(maxsize=1)
def _yaml_loader() -> Any:
    import re

    import yaml

    replace = {"tag:yaml.org,2002:int": re.compile(_YAML_INT), "tag:yaml.org,2002:float": re.compile(_YAML_FLOAT)}

    class Loader(yaml.SafeLoader):
        pass

    Loader.yaml_implicit_resolvers = {
        first: [(tag, replace.get(tag, regexp)) for tag, regexp in resolvers]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    return Loader


def _read_ros_meta(path: str | os.PathLike[str]) -> dict[str, Any]:
    import yaml

    try:
        text = Path(path).read_bytes()
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    try:
        doc = yaml.load(text, Loader=_yaml_loader())  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{mark.line + 1}:" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MapFormatError(f"{path}:{where} not valid YAML ({problem})") from None
    except (ValueError, IndexError, KeyError, AttributeError, TypeError, OverflowError, RecursionError) as exc:
        # PyYAML's constructors raise these for bad explicit tags ("!!float ''", "!!bool",
        # "!!timestamp x"; found by bench/fuzz_parsers.py), and absurd nesting recurses too deep.
        raise MapFormatError(f"{path}: not valid YAML ({type(exc).__name__}: {str(exc)[:80]})") from None
    if not isinstance(doc, dict):
        raise MapFormatError(f"{path}: expected a YAML mapping of map_server keys, got {_short(doc)}")

    def key_error(key: str, message: str) -> MapFormatError:
        return MapFormatError(f"{path}: key {key!r}: {message}")

    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise key_error(key, "missing (required by map_server)")

    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise key_error("image", f"expected a file name, got {_short(image)}")
    if "\x00" in image:
        raise key_error("image", f"not a valid file name: {_short(image)}")
    image_path = Path(image) if os.path.isabs(image) else Path(path).parent / image
    if not image_path.is_file():
        raise key_error("image", f"the file {image!r} does not exist (looked for {image_path})")

    def number(key: str, default: float | None = None) -> float:
        value = doc.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise key_error(key, f"expected a number, got {_short(value)}")
        if not _is_finite_number(value):
            raise key_error(key, f"expected a finite number, got {number_text(value)}")
        return float(value)

    resolution = number("resolution")
    if resolution <= 0:
        raise key_error("resolution", f"must be > 0 metres per cell, got {_short(doc['resolution'])}")
    origin = doc["origin"]
    if (
        not isinstance(origin, (list, tuple))
        or len(origin) != 3
        or not all(_is_finite_number(v) for v in origin)
    ):
        raise key_error("origin", f"expected [x, y, yaw] (three finite numbers), got {_short(origin)}")
    occupied = number("occupied_thresh", 0.65)
    free = number("free_thresh", 0.196)
    if not 0 <= free <= occupied <= 1:
        raise key_error(
            "free_thresh", f"need 0 <= free_thresh <= occupied_thresh <= 1, got {free!r} and {occupied!r}"
        )
    negate = doc.get("negate", 0)
    if isinstance(negate, bool):
        negate = int(negate)
    if not isinstance(negate, int) or negate not in (0, 1):
        raise key_error("negate", f"expected 0 or 1, got {_short(negate)}")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in ROS_MODES:
        raise key_error("mode", f"expected one of {', '.join(ROS_MODES)}, got {_short(mode)}")
    if mode.lower() == "scale" and occupied == free:
        raise key_error("free_thresh", f"scale mode needs free_thresh < occupied_thresh, both are {free!r}")
    costmap = doc.get(_COSTMAP_KEY)
    if costmap is not None:
        if mode.lower() != "raw":
            raise key_error(_COSTMAP_KEY, f"a costmap is stored in raw mode, the file says mode {mode!r}")
        if not isinstance(costmap, dict) or set(costmap) - set(_COSTMAP_PARAMETERS):
            raise key_error(_COSTMAP_KEY, f"expected a mapping of {', '.join(_COSTMAP_PARAMETERS)}, "
                                          f"got {_short(costmap)}")
        for name, value in costmap.items():
            if value is not None and not _is_finite_number(value):
                raise key_error(_COSTMAP_KEY, f"{name}: expected a number or null, got {_short(value)}")
        costmap = {k: math.nan if costmap.get(k) is None else float(costmap[k]) for k in _COSTMAP_PARAMETERS}
    return {
        "costmap": costmap,
        "image": image_path, "image_text": image, "resolution": resolution,
        "origin": tuple(float(v) for v in origin), "occupied_thresh": occupied, "free_thresh": free,
        "negate": bool(negate), "mode": mode.lower(),
    }


def _is_finite_number(value: Any) -> bool:
    """A finite int or float that converts to a finite float (YAML ints can have 400 digits)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlevel = 3


def _short(value: Any) -> str:
    # reprlib bounds the work too: YAML aliases can make a small file a huge nested value.
    return _REPR.repr(value)


def write_ros_yaml(gridmap: GridMap, path: str | os.PathLike[str], image_name: str | None = None) -> Path:
    """Write ``path`` (YAML) and the PGM image beside it, as ROS map_saver does.

    Free cells are 254, blocked 0, unknown 205 (read back as -1 in trinary
    mode). Returns the image path.
    """
    import yaml

    yaml_path = Path(path)
    image_name = image_name or yaml_path.with_suffix(".pgm").name
    if isinstance(gridmap, Costmap):
        pixels = gridmap.values.copy()
    else:
        pixels = np.where(gridmap.occupancy, _ROS_OCCUPIED, _ROS_FREE).astype(np.uint8)
        if gridmap.unknown is not None:
            pixels[gridmap.unknown] = _ROS_UNKNOWN
    from PIL import Image

    image_path = yaml_path.parent / image_name
    Image.fromarray(pixels, mode="L").save(image_path)
    doc = {
        "image": image_name,
        "mode": "trinary",
        "resolution": gridmap.resolution,
        "origin": [float(v) for v in gridmap.origin],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    if isinstance(gridmap, Costmap):
        doc["mode"] = "raw"
        doc[_COSTMAP_KEY] = {k: (None if math.isnan(v) else v) for k, v in gridmap.parameters.items()}
    yaml_path.write_text(yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
    return image_path


# --------------------------------------------------------------------------------------------
# MovingAI and numpy
# --------------------------------------------------------------------------------------------


def read_npy(path: str | os.PathLike[str]) -> GridMap:
    """Read a 2-D numeric or bool ``.npy`` array; non-zero is blocked (as in :func:`rmbcore.plan`)."""
    try:
        array = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise MapFormatError(f"{path}: cannot read the file (no such file)") from None
    except (OSError, ValueError, EOFError) as exc:
        raise MapFormatError(f"{path}: not a readable .npy array ({str(exc)[:100]})") from None
    if not isinstance(array, np.ndarray):
        raise MapFormatError(f"{path}: expected one array, got {type(array).__name__}")
    if array.ndim != 2 or array.size == 0:
        raise MapFormatError(f"{path}: expected a non-empty 2-D array, got shape {array.shape}")
    if not (np.issubdtype(array.dtype, np.number) or array.dtype == np.bool_):
        raise MapFormatError(f"{path}: expected a numeric or bool array, got dtype {array.dtype}")
    if np.issubdtype(array.dtype, np.floating) and not np.isfinite(array).all():
        r, c = np.argwhere(~np.isfinite(array))[0]
        raise MapFormatError(f"{path}: cell ({r}, {c}) is {array[r, c]!r}, not a finite number")
    return GridMap(array != 0, source=str(path))


def _sniff(path: Path) -> str:
    try:
        with open(path, "rb") as f:
            head = f.read(512)
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    if head.startswith(b"\x93NUMPY"):
        return "npy"
    if head.startswith((b"\x89PNG", b"BM", b"GIF8", b"\xff\xd8", b"II*\x00", b"MM\x00*")) or (
        len(head) > 1 and head[:1] == b"P" and head[1:2] in b"123456"
    ):
        return "image"
    text = head.lstrip().lower()
    if text.startswith(b"type ") or text.startswith(b"height ") or text.startswith(b"width "):
        return "movingai"
    if b"image:" in head and b"resolution:" in head:
        return "ros"
    raise MapFormatError(
        f"{path}: cannot tell the map format from the extension {path.suffix!r} or the content; "
        "expected .yaml/.yml (ROS), .map (MovingAI), .npy or an image"
    )


_FORMAT_OPTIONS = {
    "ros": ("unknown", "threshold"),
    "image": ("threshold", "negate", "unknown"),
    "movingai": (),
    "npy": (),
}


def map_format(path: str | os.PathLike[str]) -> str:
    """``"ros"``, ``"image"``, ``"movingai"`` or ``"npy"``: by extension, else by content."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return "ros"
    if suffix == ".map":
        return "movingai"
    if suffix == ".npy":
        return "npy"
    if suffix in IMAGE_EXTENSIONS:
        return "image"
    return _sniff(p)


def load_map(path: str | os.PathLike[str], **options: Any) -> GridMap:
    """Read a map file of any supported format into a :class:`GridMap`.

    The reader is chosen by extension (``.yaml``/``.yml`` ROS map_server,
    ``.map`` MovingAI, ``.npy`` numpy, ``.png``/``.pgm``/``.bmp``/... images),
    else by the file's first bytes.

    Parameters
    ----------
    path : path-like
    **options
        Passed to the reader: images take ``threshold`` (128), ``negate``
        (False) and ``unknown`` ("blocked"); ROS YAML takes ``unknown`` and
        ``threshold`` (65, percent); MovingAI and numpy take none. An option
        the format does not take is an :class:`~rmbcore.errors.InvalidOptionError`.

    Raises
    ------
    MapFormatError (a ValueError)
        Missing or malformed files; the message names the file and the key,
        line or value.

    Examples
    --------
    >>> import tempfile, os, numpy as np
    >>> d = tempfile.mkdtemp()
    >>> grid = np.zeros((3, 4), bool); grid[1, 2] = True
    >>> save_map(GridMap(grid, resolution=0.05, origin=(-1.0, 2.0, 0.0)), os.path.join(d, "m.yaml"))
    >>> m = load_map(os.path.join(d, "m.yaml"))
    >>> m.resolution, m.origin, bool((m.occupancy == grid).all())
    (0.05, (-1.0, 2.0, 0.0), True)
    """
    kind = map_format(path)
    allowed = _FORMAT_OPTIONS[kind]
    extra = sorted(set(options) - set(allowed))
    if extra:
        raise InvalidOptionError(
            f"{path}: option {extra[0]!r} does not apply to {kind} maps"
            + (f" (they take: {', '.join(allowed)})" if allowed else " (they take no options)")
        )
    if not Path(path).is_file():
        raise MapFormatError(f"{path}: no such map file")
    if kind == "ros":
        return read_ros_yaml(path, **options)
    if kind == "image":
        return read_image(path, **options)
    if kind == "npy":
        return read_npy(path)
    return GridMap(movingai.read_map(path), source=str(path))


def save_map(
    gridmap: GridMap | np.ndarray,
    path: str | os.PathLike[str],
    *,
    scenarios: Iterable[tuple[int, tuple[int, int], tuple[int, int], float]] | None = None,
) -> None:
    """Write a map in the format its extension names; :func:`load_map` reads it back.

    ``.yaml``/``.yml``: ROS map_server YAML plus a PGM image beside it
    (resolution, origin and unknown cells kept; a :class:`Costmap` is written
    in raw mode with its codes, and only as YAML). ``.png``: black/white image,
    unknown cells transparent, resolution and origin in text chunks. ``.pgm``,
    ``.bmp``: plain black/white image. ``.map``: MovingAI; with
    ``scenarios`` (``(bucket, start, goal, optimal_length)`` tuples, ``(row,
    col)`` cells) also ``path + ".scen"``; the scenarios are checked before
    anything is written, so a bad one (a cell outside the map, a length that
    is not a finite number >= 0, a map name with blanks) leaves no file. ``.npy``: the bool occupancy.
    A plain array is taken as a GridMap with resolution 1.

    Unknown cells are written as unknown where the format can say so and as
    their ``occupancy`` value elsewhere; read back with the same ``unknown=``
    policy, the occupancy is the same.
    """
    m = gridmap if isinstance(gridmap, GridMap) else GridMap(np.asarray(gridmap))
    p = Path(path)
    suffix = p.suffix.lower()
    if isinstance(m, Costmap) and suffix not in (".yaml", ".yml"):
        raise InvalidOptionError(
            f"{path}: a Costmap is saved as ROS map YAML (raw mode PGM of its codes); use a .yaml path"
        )
    scen_lines = None
    if scenarios is not None:  # checked before anything is written
        if suffix != ".map":
            raise InvalidOptionError(f"{path}: scenarios are written only beside a .map file")
        scen_lines = movingai.scen_lines(p.name, m.shape, scenarios)
    if suffix in (".yaml", ".yml"):
        write_ros_yaml(m, p)
    elif suffix == ".map":
        movingai.write_map(p, m.occupancy)
        if scen_lines is not None:
            Path(str(p) + ".scen").write_text("\n".join(scen_lines) + "\n")
    elif suffix == ".npy":
        np.save(p, m.occupancy, allow_pickle=False)
    elif suffix in IMAGE_EXTENSIONS:
        if suffix in (".jpg", ".jpeg", ".gif"):
            raise InvalidOptionError(f"{path}: lossy or palette formats are not written; use .png or .pgm")
        write_image(m, p)
    else:
        raise InvalidOptionError(
            f"{path}: cannot tell the format from the extension {p.suffix!r}; "
            "use .yaml, .png, .pgm, .bmp, .map or .npy"
        )


# --------------------------------------------------------------------------------------------
# A small example map, used by the README and the tests
# --------------------------------------------------------------------------------------------


def example_occupancy() -> tuple[np.ndarray, np.ndarray]:
    """A 60 x 90 two-room floor plan with a doorway, a table and an unmapped corner.

    Returns ``(occupancy, unknown)`` in image order. Deterministic.
    """
    h, w = 60, 90
    occ = np.zeros((h, w), bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True  # outer walls
    occ[:, 44:46] = True  # the wall between the rooms ...
    occ[24:34, 44:46] = False  # ... with a doorway
    occ[10:22, 15:30] = True  # a table
    occ[38:41, 55:80] = True  # a shelf
    for r, c in ((45, 20), (48, 30), (15, 65), (50, 12)):  # chair legs and a bin
        occ[r : r + 3, c : c + 3] = True
    unknown = np.zeros((h, w), bool)
    unknown[2:14, 70:88] = True  # a corner the robot has not mapped
    return occ, unknown


def example_ros_map(directory: str | os.PathLike[str], name: str = "floor") -> Path:
    """Write the example floor plan as ROS map_server ``name.yaml`` + ``name.pgm``; return the YAML path.

    5 cm cells, origin ``(-1.0, -0.5, 0)``, so the map spans x in [-1.0, 3.5] m
    and y in [-0.5, 2.5] m.

    >>> import tempfile
    >>> m = load_map(example_ros_map(tempfile.mkdtemp()))
    >>> m.shape, m.resolution, m.origin
    ((60, 90), 0.05, (-1.0, -0.5, 0.0))
    """
    occ, unknown = example_occupancy()
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"{name}.yaml"
    write_ros_yaml(GridMap(occ | unknown, 0.05, (-1.0, -0.5, 0.0), unknown=unknown), path)
    return path

