"""One entry for every map format: :func:`load_map` by extension (else by content), :func:`save_map` back."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from .._files import replacing
from ..errors import InvalidOptionError, MapFormatError
from . import movingai
from .images import IMAGE_EXTENSIONS, read_image, write_image
from .model import GridMap, is_coded_map
from .npy import read_npy, write_npy
from .ros_yaml import read_ros_yaml, write_ros_yaml

__all__ = ["load_map", "map_format", "save_map"]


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
    (resolution, origin and unknown cells kept; a :class:`~rmbcore.costmaps.Costmap` is written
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

    Every file is written under a temporary name beside its target and
    renamed over it when complete (docs/design.md §8): a save that fails (a
    full disk, a file size limit) raises and leaves the old files loadable,
    with no empty or partial file behind.
    """
    m = gridmap if isinstance(gridmap, GridMap) else GridMap(np.asarray(gridmap))
    p = Path(path)
    suffix = p.suffix.lower()
    if is_coded_map(m) and suffix not in (".yaml", ".yml"):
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
        if scen_lines is None:
            movingai.write_map(p, m.occupancy)
        else:
            with replacing(p, str(p) + ".scen") as (map_tmp, scen_tmp):
                movingai.write_map(map_tmp, m.occupancy)
                scen_tmp.write_text("\n".join(scen_lines) + "\n")
    elif suffix == ".npy":
        write_npy(m, p)
    elif suffix in IMAGE_EXTENSIONS:
        if suffix in (".jpg", ".jpeg", ".gif"):
            raise InvalidOptionError(f"{path}: lossy or palette formats are not written; use .png or .pgm")
        write_image(m, p)
    else:
        raise InvalidOptionError(
            f"{path}: cannot tell the format from the extension {p.suffix!r}; "
            "use .yaml, .png, .pgm, .bmp, .map or .npy"
        )


