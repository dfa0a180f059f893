"""MovingAI grid benchmark formats: ``.map`` and ``.scen`` readers and writers.

N. R. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012.

* ``.map``: ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W
  characters; ``.``, ``G`` and ``S`` are passable, every other character
  (``@ O T W`` ...) is blocked.
* ``.scen``: an optional ``version 1`` (or ``1.0``) line, then one query per
  line: bucket, map, width, height, start x, start y, goal x, goal y, optimal
  length, separated by tabs or spaces. x is the column and y the row; this
  module converts to ``(row, col)``. The map field may be a path: its base name
  is what is matched.

Files are written atomically (a temporary file beside the target, renamed
over it). CRLF line endings are accepted. Malformed files raise
:class:`~rmbcore.errors.MapFormatError` naming the file, the line and the value.
The same rules are implemented natively for ``bench_rmb`` (``rmb/movingai.hpp``).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _checks
from .._files import replacing
from ..errors import MapFormatError

PASSABLE = frozenset(".GS")


@dataclass(frozen=True)
class Scenario:
    """One ``.scen`` query, in ``(row, col)`` coordinates."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    line: int = 0


def _lines(path: str | os.PathLike[str]) -> list[str]:
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise MapFormatError(f"{path}:{line}: not an ASCII text file (byte {data[exc.start]:#04x})") from None
    return [ln[:-1] if ln.endswith("\r") else ln for ln in text.split("\n")]


# The number syntax of bench_rmb's reader (rmb/movingai.hpp: std::stol, std::stod), so both
# readers accept the same files: Python's int() and float() would also take "1_0" and "infinity".
_INT = re.compile(r"[+-]?[0-9]+")
_REAL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
#: The largest integer and length either reader accepts.
INT_MAX = 2**31 - 1
LENGTH_MAX = 1e300


def _int(text: str, path: object, line: int, field: str) -> int:
    if _INT.fullmatch(text) is None or len(text.lstrip("+-").lstrip("0")) > 10 or abs(int(text)) > INT_MAX:
        raise MapFormatError(f"{path}:{line}: {field} is not an integer: {text!r}")
    return int(text)


def read_map(path: str | os.PathLike[str]) -> np.ndarray:
    """Read a ``.map`` file as a bool array (True = blocked)."""
    lines = _lines(path)
    height = width = None
    i = 0
    while True:
        if i >= len(lines):
            raise MapFormatError(f"{path}:{i}: missing 'map' line before the grid")
        fields = lines[i].split()
        i += 1
        if not fields:
            continue
        if fields[0] == "map" and len(fields) == 1:
            break
        if len(fields) != 2:
            raise MapFormatError(f"{path}:{i}: expected 'key value', got {lines[i - 1]!r}")
        key, value = fields
        if key == "type":
            continue
        if key == "height":
            height = _int(value, path, i, "height")
        elif key == "width":
            width = _int(value, path, i, "width")
        else:
            raise MapFormatError(f"{path}:{i}: unknown header key {key!r}")
    if height is None or width is None or height <= 0 or width <= 0:
        raise MapFormatError(
            f"{path}:{i}: header needs positive 'height' and 'width', got height {height}, width {width}"
        )
    rows = lines[i : i + height]
    if len(rows) < height:
        raise MapFormatError(f"{path}:{len(lines)}: the header says {height} rows, the file has {len(rows)}")
    for r, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(
                f"{path}:{i + r + 1}: row {r} has {len(row)} characters, the header says width {width}"
            )
    for j, extra in enumerate(lines[i + height :]):
        if extra.strip():
            raise MapFormatError(f"{path}:{i + height + j + 1}: more rows than the header's height {height}")
    chars = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(height, width)
    passable = np.zeros(256, dtype=bool)
    passable[[ord(c) for c in PASSABLE]] = True
    return ~passable[chars]


def read_scen(
    path: str | os.PathLike[str],
    *,
    map_name: str | None = None,
    shape: tuple[int, int] | None = None,
) -> list[Scenario]:
    """Read a ``.scen`` file. With ``map_name``/``shape`` given, check every line against them."""
    scenarios: list[Scenario] = []
    for number, line in enumerate(_lines(path), start=1):
        f = line.split()
        if not f:
            continue
        if f[0] == "version":
            if number != 1 or len(f) != 2 or f[1] not in ("1", "1.0"):
                raise MapFormatError(f"{path}:{number}: unsupported version line {line!r}")
            continue
        if len(f) != 9:
            raise MapFormatError(
                f"{path}:{number}: expected 9 fields (bucket map width height sx sy gx gy length), got {len(f)}"
            )
        bucket = _int(f[0], path, number, "bucket")
        name = f[1].replace("\\", "/").rsplit("/", 1)[-1]
        width, height = _int(f[2], path, number, "width"), _int(f[3], path, number, "height")
        sx, sy, gx, gy = (_int(v, path, number, k) for v, k in zip(f[4:8], ("start x", "start y", "goal x", "goal y")))
        length = float(f[8]) if _REAL.fullmatch(f[8]) else math.nan
        if not (math.isfinite(length) and 0 <= length <= LENGTH_MAX):
            raise MapFormatError(f"{path}:{number}: optimal length is not a non-negative number: {f[8]!r}")
        if map_name is not None and name != map_name:
            raise MapFormatError(f"{path}:{number}: names map {name!r}, expected {map_name!r}")
        if shape is not None:
            if (height, width) != tuple(shape):
                raise MapFormatError(
                    f"{path}:{number}: gives size {width} x {height}, the map is {shape[1]} x {shape[0]}"
                )
            for what, x, y in (("start", sx, sy), ("goal", gx, gy)):
                if not (0 <= x < width and 0 <= y < height):
                    raise MapFormatError(f"{path}:{number}: {what} (x {x}, y {y}) is outside the map")
        scenarios.append(Scenario(bucket, name, width, height, (sy, sx), (gy, gx), length, number))
    return scenarios


def read_map_and_scen(map_path: str | os.PathLike[str]) -> tuple[np.ndarray, list[Scenario]]:
    """Read ``X.map`` and its ``X.map.scen``, checking the scenarios against the map."""
    grid = read_map(map_path)
    scen = Path(str(map_path) + ".scen")
    return grid, read_scen(scen, map_name=Path(map_path).name, shape=grid.shape)


def write_map(path: str | os.PathLike[str], grid: np.ndarray, blocked: str = "@") -> None:
    """Write a grid (non-zero = blocked) as a ``.map`` file."""
    g = np.asarray(grid)
    if g.ndim != 2 or g.size == 0:
        raise ValueError(f"the grid must be a non-empty 2-D array, got shape {g.shape}")
    chars = np.where(g != 0, ord(blocked), ord(".")).astype(np.uint8)
    rows = "\n".join(r.tobytes().decode("ascii") for r in chars)
    with replacing(path) as (tmp,):
        tmp.write_text(f"type octile\nheight {g.shape[0]}\nwidth {g.shape[1]}\nmap\n{rows}\n")


def write_scen(
    path: str | os.PathLike[str],
    map_name: str,
    shape: Sequence[int],
    queries: Iterable[tuple[int, tuple[int, int], tuple[int, int], float]],
) -> None:
    """Write ``(bucket, start, goal, optimal_length)`` queries (``(row, col)`` cells) as a ``.scen``.

    The queries are checked first (:func:`scen_lines`): nothing is written
    that :func:`read_scen` or ``bench_rmb`` would refuse.
    """
    lines = scen_lines(map_name, shape, queries)
    with replacing(path) as (tmp,):
        tmp.write_text("\n".join(lines) + "\n")


def scen_lines(
    map_name: str, shape: Sequence[int], queries: Iterable[tuple[int, tuple[int, int], tuple[int, int], float]]
) -> list[str]:
    r"""The lines of a ``.scen`` file, after checking every query; raises ``InvalidOptionError``.

    >>> scen_lines("m.map", (3, 4), [(0, (0, 0), (2, 3), 3.8284)])[1]
    '0\tm.map\t4\t3\t0\t0\t3\t2\t3.82840000'
    >>> scen_lines("m.map", (3, 4), [(0, (0, 0), (3, 3), 1.0)])
    Traceback (most recent call last):
    ...
    rmbcore._core.InvalidOptionError: scenario 0: goal (3, 3) is outside the map of shape (3, 4)
    """
    from ..errors import InvalidOptionError

    height, width = int(shape[0]), int(shape[1])
    if not isinstance(map_name, str) or not map_name or any(c.isspace() for c in map_name) or "/" in map_name:
        raise InvalidOptionError(
            f"the map name {map_name!r} cannot go in a .scen file (it must be a file name without blanks)"
        )
    out = ["version 1"]
    for i, query in enumerate(queries):
        try:
            bucket, start, goal, length = query
        except (TypeError, ValueError):
            raise InvalidOptionError(
                f"scenario {i}: expected (bucket, start, goal, optimal_length), got {query!r}"
            ) from None
        _checks.integer(bucket, f"scenario {i}: the bucket")
        if abs(int(bucket)) > INT_MAX:
            raise InvalidOptionError(f"scenario {i}: the bucket must be an integer, got {bucket!r}")
        cells = []
        for what, cell in (("start", start), ("goal", goal)):
            try:
                row, col = cell
            except (TypeError, ValueError):
                raise InvalidOptionError(f"scenario {i}: {what} must be a (row, col) pair, got {cell!r}") from None
            if not (_is_int(row) and _is_int(col)):
                raise InvalidOptionError(f"scenario {i}: {what} must be a pair of integers, got {cell!r}")
            if not (0 <= row < height and 0 <= col < width):
                raise InvalidOptionError(
                    f"scenario {i}: {what} ({int(row)}, {int(col)}) is outside the map of shape {(height, width)}"
                )
            cells.append((int(row), int(col)))
        _checks.number(length, f"scenario {i}: the optimal length", finite=False)
        try:
            value = float(length)
        except OverflowError:
            value = math.inf
        if not (math.isfinite(value) and 0 <= value <= LENGTH_MAX):
            raise InvalidOptionError(
                f"scenario {i}: the optimal length must be a number in 0..{LENGTH_MAX:g}, got {value:g}"
            )
        (sr, sc), (gr, gc) = cells
        out.append(f"{int(bucket)}\t{map_name}\t{width}\t{height}\t{sc}\t{sr}\t{gc}\t{gr}\t{value:.8f}")
    return out


def _is_int(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
