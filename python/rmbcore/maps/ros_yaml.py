r"""ROS map_server maps: the YAML file and the image it names (docs/design.md §8).

:func:`read_ros_metadata` reads and checks the YAML file alone (what
``map_server`` reads before it opens the image); :func:`read_ros_yaml` reads
the map; :func:`write_ros_yaml` writes both files, as ``map_saver`` does, each
atomically. Numbers are read in every form YAML 1.2 and yaml-cpp (which
map_server uses) accept: ``0.05``, ``5e-2``, ``.5``, ``+1.``, ``-1e1``,
``010`` (ten, not eight); anything else is refused, naming the key.

>>> import tempfile, os
>>> d = tempfile.mkdtemp()
>>> _ = open(os.path.join(d, "m.pgm"), "wb").write(b"P5 2 1 255 " + bytes([0, 254]))
>>> _ = open(os.path.join(d, "m.yaml"), "w").write("image: m.pgm\nresolution: 5e-2\norigin: [-1e1, .5, 0]\n")
>>> meta = read_ros_metadata(os.path.join(d, "m.yaml"))
>>> meta.resolution, meta.origin, meta.mode
(0.05, (-10.0, 0.5, 0.0), 'trinary')
"""

from __future__ import annotations

import functools
import math
import os
import reprlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._files import replacing
from .._grid import number_text
from ..errors import MapFormatError
from .images import grey_levels, open_image, save_image
from .model import GridMap, check_extent, check_unknown_policy, coded_map, from_occupancy_grid, is_coded_map

__all__ = ["ROS_MODES", "RosMapMetadata", "map_server_rule", "read_ros_metadata", "read_ros_yaml", "write_ros_yaml"]

#: The ``mode`` values of a map_server YAML file.
ROS_MODES = ("trinary", "scale", "raw")
# Pixel values the ROS map_saver writes; 205 reads back as unknown in trinary mode.
_ROS_FREE, _ROS_OCCUPIED, _ROS_UNKNOWN = 254, 0, 205
_COSTMAP_KEY = "rmbcore_costmap"
_COSTMAP_PARAMETERS = ("inscribed_radius", "inflation_radius", "cost_scaling_factor")


@dataclass(frozen=True)
class RosMapMetadata:
    """The checked keys of a map_server YAML file.

    ``image`` is the image's path (resolved against the YAML file's folder),
    ``image_text`` the key as written; ``costmap`` holds the parameters of a
    costmap written by :func:`rmbcore.save_map` (``None`` for a plain map).
    """

    path: Path
    image: Path
    image_text: str
    resolution: float
    origin: tuple[float, float, float]
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    negate: bool = False
    mode: str = "trinary"
    costmap: dict[str, float] | None = None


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
    policy = check_unknown_policy(unknown)
    meta = read_ros_metadata(path)
    source = f"{path}: key 'image': {meta.image_text!r}"
    image = open_image(meta.image, source)
    try:
        grey = grey_levels(image, source)
        h, w = grey.shape
        check_extent(meta.resolution, meta.origin, (h, w), f"{path}: key 'resolution'")
        if meta.costmap is not None:  # the pixels are the codes
            codes = grey.apply(lambda v: np.clip(np.rint(v), 0, 255).astype(np.uint8))
            return coded_map(codes, meta.resolution, meta.origin, str(path), **meta.costmap)
        options = (meta.mode, meta.negate, meta.occupied_thresh, meta.free_thresh)
        values = grey.apply(map_server_rule(*options))
        if meta.mode == "scale" and grey.has_alpha:
            translucent = grey.alpha_below(255)
            translucent &= grey.apply(map_server_rule(*options, between=True))
            values[translucent] = -1
            del translucent
    finally:
        image.close()
    return from_occupancy_grid(
        values[::-1], w, h, resolution=meta.resolution, origin=meta.origin,
        threshold=threshold, unknown=policy, source=str(path),
    )


def map_server_rule(mode: str, negate: bool, occupied_thresh: float, free_thresh: float, between: bool = False) -> Any:
    """map_server's rule as a function grey level -> OccupancyGrid value (int8, -1 unknown).

    With ``between``, the function tells instead which grey levels fall between
    the thresholds (scale mode makes those unknown when not opaque).

    >>> map_server_rule("trinary", False, 0.65, 0.196)(np.array([[0.0, 254, 205, 128]])).tolist()
    [[100, 0, -1, -1]]
    >>> map_server_rule("scale", False, 0.65, 0.196)(np.array([[0.0, 254, 128]])).tolist()
    [[100, 0, 67]]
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


# Numbers as YAML 1.2's core schema and yaml-cpp (map_server's parser) read them, not as
# YAML 1.1 (PyYAML's default): "5e-2", "-1e1", ".5" and "+1." are numbers there and "010" is
# ten, while "1:30" (YAML 1.1's base-60 ninety) is no number, so such a value stays a string
# and is refused. PyYAML's underscores ("1_000") and 0b/0x integers are still read.
_YAML_INT = r"^[-+]?(?:0b[0-1_]+|0o[0-7_]+|0x[0-9a-fA-F_]+|[0-9][0-9_]*)$"
_YAML_FLOAT = (
    r"^(?:[-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)


def _construct_int(loader: Any, node: Any) -> int:
    """An integer of YAML 1.2 and yaml-cpp: decimal unless 0x / 0o / 0b says otherwise (010 is ten)."""
    text = str(loader.construct_scalar(node)).replace("_", "")
    sign = -1 if text.startswith("-") else 1
    digits = text.lstrip("+-")
    for prefix, base in (("0x", 16), ("0o", 8), ("0b", 2)):
        if digits[:2].lower() == prefix:
            return sign * int(digits[2:], base)
    return sign * int(digits, 10)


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
    Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
    return Loader


def read_ros_metadata(path: str | os.PathLike[str]) -> RosMapMetadata:
    """Read and check a map_server YAML file (not the image): every key map_server reads.

    Required: ``image`` (relative to the YAML file's folder; the file must
    exist), ``resolution`` (> 0 m/cell), ``origin`` ([x, y, yaw]). Optional:
    ``occupied_thresh`` (0.65), ``free_thresh`` (0.196), ``negate`` (0/1),
    ``mode`` (trinary, scale, raw), and rmbcore's ``rmbcore_costmap``. Other
    keys are ignored, as map_server does. A missing or malformed key is a
    :class:`~rmbcore.errors.MapFormatError` naming the file, the key and the value.
    """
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
    x, y, yaw = (float(v) for v in origin)
    return RosMapMetadata(
        Path(path), image_path, image, resolution, (x, y, yaw), occupied, free, bool(negate), mode.lower(), costmap,
    )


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
    """Write ``path`` (YAML) and the PGM image beside it, as ROS map_saver does; return the image path.

    Free cells are 254, blocked 0, unknown 205 (read back as -1 in trinary
    mode); a :class:`~rmbcore.costmaps.Costmap` is written in raw mode with its
    codes and its parameters under ``rmbcore_costmap``. Both files are
    written beside their targets and renamed over them, the image first: a
    failed write leaves the old map as it was.
    """
    import yaml
    from PIL import Image

    yaml_path = Path(path)
    image_name = image_name or yaml_path.with_suffix(".pgm").name
    if is_coded_map(gridmap):
        pixels = gridmap.values.copy()
    else:
        pixels = np.where(gridmap.occupancy, _ROS_OCCUPIED, _ROS_FREE).astype(np.uint8)
        if gridmap.unknown is not None:
            pixels[gridmap.unknown] = _ROS_UNKNOWN
    doc: dict[str, Any] = {
        "image": image_name,
        "mode": "trinary",
        "resolution": gridmap.resolution,
        "origin": [float(v) for v in gridmap.origin],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    if is_coded_map(gridmap):
        doc["mode"] = "raw"
        doc[_COSTMAP_KEY] = {k: (None if math.isnan(v) else v) for k, v in gridmap.parameters.items()}
    image_path = yaml_path.parent / image_name
    with replacing(image_path, yaml_path) as (image_tmp, yaml_tmp):
        # The image in the format its name says (PGM by default); the YAML names it, so it goes last.
        save_image(Image.fromarray(pixels, mode="L"), image_tmp)
        yaml_tmp.write_text(yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
    return image_path
