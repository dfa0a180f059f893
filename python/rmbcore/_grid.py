"""The bottom layer: grids, cells and cost arrays as the core takes them, validated.

Everything above (map preparation in :mod:`rmbcore.costmaps.inflation` and
:mod:`rmbcore.costmaps`, planning in :mod:`rmbcore.planning.api` and
:mod:`rmbcore.planning.batch`, coordinates in :mod:`rmbcore.planning.world`) imports from
here; this module imports only the native core and the errors. So the flow is
one way: a map is prepared, then handed to the planner as a grid and costs.

Conventions: a grid is a 2-D array, non-zero = obstacle; cells are
``(row, col)``; a cost array has the grid's shape, one traversal cost per cell,
every cost of a free cell finite and ``>= 1`` (values at obstacle cells are
ignored).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .errors import BlockedCellError, InvalidOptionError, OutOfGridError

_NATIVE_DTYPES = (np.dtype(np.bool_), np.dtype(np.uint8), np.dtype(np.int8))
_FLOAT32_MAX = float(np.finfo(np.float32).max)


def number_text(value: Any) -> str:
    """A value for an error message: ``repr`` of a float (``1e+301``), never hundreds of digits.

    >>> number_text(2**63), number_text(10**400), number_text(1e301), number_text("no")
    ('9.22337e+18', 'an integer of 400+ digits', '1e+301', "'no'")
    """
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        if abs(int(value)) < 10**15:
            return str(int(value))
        try:
            return f"{float(value):g}"
        except OverflowError:
            digits = int(math.log10(2) * (abs(int(value)).bit_length() - 1)) + 1
            return f"an integer of {digits}+ digits"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def as_grid(grid: Any) -> np.ndarray:
    """Return ``grid`` as a 2-D one-byte array the core can view without a copy.

    bool, uint8 and int8 arrays with unit column stride are used as they are
    (no copy); anything else numeric is converted with ``grid != 0`` (a copy).

    >>> as_grid([[0, 2], [0, 0]]).tolist()
    [[False, True], [False, False]]
    """
    if isinstance(grid, np.ma.MaskedArray):
        # np.asarray would drop the mask and plan on whatever the masked cells hold.
        raise TypeError("the grid is a masked array; fill it first (grid.filled(True) blocks the masked cells)")
    array = np.asarray(grid)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.number) or array.dtype == np.bool_
    ):
        raise TypeError(f"the grid must be a numeric or bool array, got dtype {array.dtype}")
    if array.ndim != 2:
        raise InvalidOptionError(f"the grid must be 2-D, got shape {array.shape}")
    if array.shape[0] == 0 or array.shape[1] == 0:
        raise InvalidOptionError(f"the grid is empty: shape {array.shape}")
    if array.dtype in _NATIVE_DTYPES and array.strides[1] == 1 and array.strides[0] >= array.shape[1]:
        return array
    return np.ascontiguousarray(array != 0)


def as_cell(value: Any, what: str) -> tuple[int, int]:
    """``value`` as a ``(row, col)`` pair of Python ints; ``TypeError`` naming ``what`` otherwise."""
    try:
        row, col = value
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be a (row, col) pair, got {value!r}") from None
    for v in (row, col):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            if isinstance(v, (float, np.floating)) and float(v).is_integer():
                continue
            raise TypeError(f"{what} must be a (row, col) pair of integers, got {value!r}")
    return int(row), int(col)


def check_inside(shape: tuple[int, int], cell: tuple[int, int], what: str, where: str = "grid") -> None:
    """Raise :class:`OutOfGridError` naming ``what`` and ``cell`` (Python ints, as given) outside ``shape``."""
    row, col = cell
    if not (0 <= row < shape[0] and 0 <= col < shape[1]):
        raise OutOfGridError(f"{what} {cell} is outside the {where} of shape {tuple(shape)}")


def check_cell(grid: np.ndarray, cell: tuple[int, int], what: str) -> None:
    """Raise :class:`OutOfGridError` / :class:`BlockedCellError` naming ``what`` and ``cell``."""
    check_inside(grid.shape, cell, what)
    row, col = cell
    if grid[row, col]:
        raise BlockedCellError(f"{what} {cell} is an obstacle")


def as_costs(costs: Any, grid: np.ndarray) -> np.ndarray | None:
    """Validate a per-cell traversal cost array for ``grid``; return it as the core views it.

    The result is a float32 array of the grid's shape with unit column
    stride: a float32 array with that layout is returned as it is (the core
    views it, so do not modify it while planning); any other numeric dtype
    (uint8, int, float64, ...) is converted into a new float32 array.

    Every cost of a *free* cell must be a finite number ``>= 1`` (so the
    Euclidean heuristic stays admissible); values at obstacle cells are
    ignored and may be anything, ``inf`` included (pyastar2d's convention).

    Raises
    ------
    TypeError
        ``costs`` is not a numeric array (bool, object, strings).
    InvalidOptionError (a ValueError)
        Wrong shape, or a free cell whose cost is NaN, infinite, beyond the
        float32 range or below 1; the message names the first such cell and
        its value.

    Examples
    --------
    >>> import numpy as np
    >>> grid = np.array([[0, 1], [0, 0]], bool)
    >>> as_costs(np.array([[1, 0], [2, 3]], np.uint8), grid).dtype     # the obstacle's 0 is ignored
    dtype('float32')
    >>> as_costs([[1.0, 1.0], [0.5, 1.0]], grid)
    Traceback (most recent call last):
    ...
    rmbcore._core.InvalidOptionError: costs[1, 0] is 0.5, below 1: every free cell's cost must be a finite number >= 1
    """
    if costs is None:
        return None
    array = np.asarray(costs)
    if array.dtype == object or array.dtype == np.bool_ or not np.issubdtype(array.dtype, np.number):
        raise TypeError(f"costs must be a numeric array (float32 is viewed without a copy), got dtype {array.dtype}")
    if np.issubdtype(array.dtype, np.complexfloating):
        raise TypeError(f"costs must be real numbers, got dtype {array.dtype}")
    if array.shape != grid.shape:
        raise InvalidOptionError(f"costs has shape {array.shape}, the grid has shape {grid.shape}")
    ok = (array >= 1) & (array <= _FLOAT32_MAX)  # NaN fails both tests
    bad = ~ok
    bad &= grid == 0
    if bad.any():
        r, c = (int(v) for v in np.unravel_index(int(np.argmax(bad)), bad.shape))
        value = array[r, c]
        text = str(int(value)) if np.issubdtype(array.dtype, np.integer) else repr(float(value))
        if np.isnan(value):
            why = "NaN"
        elif value < 1:
            why = f"{text}, below 1"
            if array.dtype == np.uint8:
                why += " (a nav2 costmap of 0..255 codes? rmbcore.traversal_costs turns it into costs)"
        else:
            why = f"{text}, not finite in float32"
        raise InvalidOptionError(
            f"costs[{r}, {c}] is {why}: every free cell's cost must be a finite number >= 1"
        )
    if array.dtype == np.float32 and array.strides[1] == 4 and array.strides[0] >= 4 * array.shape[1]:
        return array
    return np.ascontiguousarray(array, dtype=np.float32)


def costmap_codes(codes: Any, what: str = "costmap") -> np.ndarray:
    """An array of nav2 costmap codes as the core reads them: 2-D uint8 with unit column stride (viewed if it is).

    Integers outside 0..255 and non-integer dtypes are refused, naming the cell or the dtype.
    """
    costmap = codes
    codes = np.asarray(costmap)
    if codes.dtype != np.uint8:
        if codes.dtype == object or codes.dtype == np.bool_ or not np.issubdtype(codes.dtype, np.integer):
            raise TypeError(f"{what} codes must be uint8 (0..255), got dtype {codes.dtype}")
        bad = (codes < 0) | (codes > 255)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise InvalidOptionError(f"{what}[{r}, {c}] is {int(codes[r, c])}, not a code 0..255")
        codes = codes.astype(np.uint8)
    if codes.ndim != 2 or codes.size == 0:
        raise InvalidOptionError(f"a {what} must be a non-empty 2-D array, got shape {codes.shape}")
    if codes.strides[1] != 1 or codes.strides[0] < codes.shape[1]:
        codes = np.ascontiguousarray(codes)
    return codes


def unknown_code(unknown: Any) -> int | None:
    """The code unknown (255) cells cost as under the policy ``unknown``; None when they are blocked.

    >>> unknown_code("blocked"), unknown_code("free"), unknown_code(126)
    (None, 0, 126)
    """
    if isinstance(unknown, str):
        if unknown not in ("blocked", "free"):
            raise InvalidOptionError(f"unknown= must be 'blocked', 'free' or a code 0..252, got {unknown!r}")
        return None if unknown == "blocked" else 0
    if isinstance(unknown, (bool, np.bool_)) or not isinstance(unknown, (int, np.integer)):
        raise TypeError(f"unknown= must be 'blocked', 'free' or an integer code 0..252, got {unknown!r}")
    if not 0 <= unknown <= 252:
        raise InvalidOptionError(f"unknown= as a code must be in 0..252, got {unknown}")
    return int(unknown)
