"""Image maps (PNG, PGM, BMP, ... through Pillow): the grey-level rule, a PNG's rows checked, metadata in text chunks.

The paper (Kabir et al., Section IV-A) reads its maps from PNG with "pixel <
128 is an obstacle"; the same rule is the default here, and every image reader
of rmbcore (:func:`read_image`, :func:`rmbcore.load_map`, the ROS YAML reader,
:func:`rmbcore.paper.datasets.load_image`) reads pixels through :class:`GreyLevels`.
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .._files import replacing
from ..errors import InvalidOptionError, MapFormatError
from .model import GridMap, check_extent, check_unknown_policy, finite

__all__ = ["IMAGE_EXTENSIONS", "GreyLevels", "grey_levels", "image_occupancy", "open_image", "read_image",
           "save_image", "write_image"]

#: File extensions read as images.
IMAGE_EXTENSIONS = (".png", ".pgm", ".ppm", ".pnm", ".bmp", ".tif", ".tiff", ".gif", ".jpg", ".jpeg")
_PNG_KEYS = ("rmbcore.resolution", "rmbcore.origin")


def open_image(path: Path, source: object) -> Any:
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


class GreyLevels:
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


def grey_levels(image: Any, source: object) -> GreyLevels:
    grey = GreyLevels(image, source)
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
    :func:`rmbcore.paper.datasets.load_image` all read images through this, so a
    pure green pixel (grey 85) is blocked through every one of them.

    >>> import tempfile, os, numpy as np
    >>> from PIL import Image
    >>> path = os.path.join(tempfile.mkdtemp(), "rgb.png")
    >>> Image.fromarray(np.array([[[0, 255, 0], [255, 255, 0]]], np.uint8)).save(path)
    >>> image_occupancy(path)[0].tolist()          # grey 85 and 170
    [[True, False]]
    """
    policy = check_unknown_policy(unknown)
    t = finite(threshold, "threshold")
    image = open_image(Path(path), path)
    info = dict(image.info)
    try:
        grey = grey_levels(image, path)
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
    check_extent(resolution, origin, occupancy.shape, f"{path}: key {_PNG_KEYS[0]!r}")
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

    PNG files also carry the resolution and origin in text chunks. The file
    is written beside the target and renamed over it: a failed write leaves
    the old image as it was.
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
    save_image(image, path, **kwargs)


def save_image(image: Any, path: str | os.PathLike[str], **options: Any) -> None:
    """Save a Pillow image in the format ``path``'s extension names, atomically, every write checked.

    Pillow's encoders write to the file descriptor themselves and do not
    report a short write (a full disk, ``ulimit -f``): the file is encoded in
    memory and written by Python, which raises on any failed write, under a
    temporary name renamed over ``path`` when complete.
    """
    import io

    from PIL import Image

    suffix = Path(path).suffix.lower()
    image_format = Image.registered_extensions().get(suffix)
    if image_format is None:
        raise InvalidOptionError(f"{path}: no image format has the extension {suffix!r}")
    encoded = io.BytesIO()
    image.save(encoded, format=image_format, **options)
    with replacing(path) as (tmp,):
        with open(tmp, "wb") as f:
            f.write(encoded.getbuffer())


