"""Procedural maps of the five ``motion_planning_datasets`` families, at any size.

The paper's experiment (Kabir et al., Section IV-A) uses five families of the
``motion_planning_datasets`` images. These generators draw maps that look like
them, from a seed, deterministically, so the experiment runs without the
dataset (``rmbcore reproduce`` with no ``--dataset``) and planners can be tried
on unlimited maps of any shape. Feature sizes are the dataset's, in cells (as
measured on its 201 x 201 train images); the number of features grows with the
map's area. Obstacle densities (fraction of blocked cells) of the 800 train
images and of 300 generated 201 x 201 maps (seeds 0..299), mean (min-max):

================  ==================================================  ===================  ===================
family            what it is                                          dataset              generated
================  ==================================================  ===================  ===================
alternating_gaps  41-cell-thick walls, each with an 18-cell gap; the  0.185 (0.185-0.185)  0.186 (0.186-0.186)
                  gaps of neighbouring walls alternate between the
                  upper and lower half
forest            21 x 21 blocks in a few clusters, and two 11-cell   0.165 (0.127-0.216)  0.158 (0.101-0.206)
                  bars from the left and right edges
bugtrap_forest    a U-shaped trap (121 x 71, 10 thick, any of four    0.153 (0.078-0.235)  0.144 (0.057-0.229)
                  orientations) and scattered 21 x 21 blocks
gaps_and_forest   31-cell-thick walls 80 cells apart, each with a     0.357 (0.296-0.434)  0.342 (0.298-0.396)
                  19-cell gap, and scattered 21 x 21 blocks
mazes             5-cell-thick corridor walls on a 66-cell lattice,   0.076 (0.070-0.076)  0.080 (0.068-0.094)
                  with gaps, and walls across the corridors
================  ==================================================  ===================  ===================

A grid is a bool array, ``True`` = obstacle, indexed ``(row, col)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Callable

import numpy as np

from .. import _checks
from ..errors import InvalidOptionError

#: Side of the dataset's images; feature counts are scaled by area relative to it.
_REFERENCE_AREA = 201 * 201
_BLOCK = 21  # side of a forest block, in cells


def _scaled_count(rng: np.random.Generator, shape: tuple[int, int], low: int, high: int) -> int:
    """A count drawn in [low, high] for a 201 x 201 map, scaled by area for other shapes."""
    scale = shape[0] * shape[1] / _REFERENCE_AREA
    return int(round(rng.integers(low, high + 1) * scale))


def _fill(grid: np.ndarray, top: int, left: int, height: int, width: int) -> None:
    """Set a rectangle, clipped to the grid (features may run off the edges, as in the dataset)."""
    r0, c0 = max(top, 0), max(left, 0)
    r1, c1 = min(top + height, grid.shape[0]), min(left + width, grid.shape[1])
    if r0 < r1 and c0 < c1:
        grid[r0:r1, c0:c1] = True


def _scatter_blocks(grid: np.ndarray, rng: np.random.Generator, count: int) -> None:
    h, w = grid.shape
    for _ in range(count):
        _fill(grid, int(rng.integers(-_BLOCK // 2, h - _BLOCK // 2)),
              int(rng.integers(-_BLOCK // 2, w - _BLOCK // 2)), _BLOCK, _BLOCK)


def _alternating_gaps(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    grid = np.zeros(shape, bool)
    thickness, gap = 41, 18
    walls = max(1, int(round(w / 201)))
    band = w / walls
    for j in range(walls):
        left = int(round(band * (j + 0.5))) - thickness // 2
        _fill(grid, 0, left, h, thickness)
        if walls == 1:  # one wall: the gap anywhere, as in the dataset (rows 11..171 of 201)
            low, high = round(0.055 * h), round(0.85 * h)
        elif j % 2 == 0:  # upper half
            low, high = round(0.055 * h), max(round(0.055 * h), h // 2 - gap)
        else:  # lower half
            low, high = h // 2, max(h // 2, round(0.85 * h))
        top = int(rng.integers(low, high + 1))
        grid[max(top, 0):min(top + gap, h), max(left, 0):min(left + thickness, w)] = False
    return grid


def _forest(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    grid = np.zeros(shape, bool)
    bar_thickness, bar_length = 11, int(round(0.35 * w))
    _fill(grid, int(round(0.2 * h)), 0, bar_thickness, bar_length)
    _fill(grid, int(round(0.7 * h)), w - bar_length, bar_thickness, bar_length)
    blocks = _scaled_count(rng, shape, 12, 19)
    clusters = max(1, _scaled_count(rng, shape, 2, 3))
    centres = np.column_stack(
        [rng.uniform(0.15 * h, 0.85 * h, clusters), rng.uniform(0.1 * w, 0.9 * w, clusters)]
    )
    for _ in range(blocks):
        row, col = centres[rng.integers(clusters)] + rng.normal(0.0, 20.0, 2)
        _fill(grid, int(row) - _BLOCK // 2, int(col) - _BLOCK // 2, _BLOCK, _BLOCK)
    return grid


def _bugtrap_forest(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    grid = np.zeros(shape, bool)
    traps = max(1, _scaled_count(rng, shape, 1, 1))
    for _ in range(traps):
        long_side, short_side, thickness = 121, 71, 10
        trap = np.zeros((long_side, short_side), bool)
        trap[:thickness, :] = trap[-thickness:, :] = True
        trap[:, -thickness:] = True  # "]": open towards the left
        trap = np.rot90(trap, int(rng.integers(4)))
        top = int(rng.integers(-trap.shape[0] // 4, max(1, h - 3 * trap.shape[0] // 4)))
        left = int(rng.integers(-trap.shape[1] // 4, max(1, w - 3 * trap.shape[1] // 4)))
        rows = slice(max(top, 0), min(top + trap.shape[0], h))
        cols = slice(max(left, 0), min(left + trap.shape[1], w))
        grid[rows, cols] |= trap[rows.start - top:rows.stop - top, cols.start - left:cols.stop - left]
    _scatter_blocks(grid, rng, _scaled_count(rng, shape, 3, 17))
    return grid


def _gaps_and_forest(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    grid = np.zeros(shape, bool)
    thickness, gap, spacing = 31, 19, 80
    walls = max(1, int(round((w - 2 * 45 + spacing - thickness) / spacing)))
    first = (w - (walls - 1) * spacing - thickness) // 2
    for j in range(walls):
        left = first + j * spacing + int(rng.integers(-4, 5))
        _fill(grid, 0, left, h, thickness)
        top = int(rng.integers(0, max(1, h - gap)))
        grid[top:top + gap, max(left, 0):left + thickness] = False
    _scatter_blocks(grid, rng, _scaled_count(rng, shape, 5, 13))
    return grid


def _mazes(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    grid = np.zeros(shape, bool)
    thickness, cell, gap = 5, 66, 22
    # Vertical walls on the lattice, each broken by one gap per 201 rows.
    lines = list(range(cell - 1, w - thickness, cell))
    for col in lines:
        grid[:, col:col + thickness] = True
        for _ in range(max(1, int(round(h / 201)))):
            top = int(rng.integers(0, max(1, h - gap)))
            grid[top:top + gap, col:col + thickness] = False
    # Horizontal walls across each band between two vertical lines (or an edge).
    edges = [-thickness] + lines + [w]
    for left, right in zip(edges[:-1], edges[1:]):
        for _ in range(_scaled_count(rng, (h, cell * 3), 1, 2)):
            row = int(rng.integers(thickness, max(thickness + 1, h - 2 * thickness)))
            grid[row:row + thickness, max(left, 0):min(right + thickness, w)] = True
    return grid


_GENERATORS: dict[str, Callable[[tuple[int, int], np.random.Generator], np.ndarray]] = {
    "alternating_gaps": _alternating_gaps,
    "forest": _forest,
    "bugtrap_forest": _bugtrap_forest,
    "gaps_and_forest": _gaps_and_forest,
    "mazes": _mazes,
}


def generate(family: str, shape: Sequence[int] = (201, 201), seed: int = 0) -> np.ndarray:
    """Draw a map of a ``motion_planning_datasets`` family.

    Parameters
    ----------
    family : str
        ``"alternating_gaps"``, ``"forest"``, ``"bugtrap_forest"``,
        ``"gaps_and_forest"`` or ``"mazes"``.
    shape : (rows, cols)
        Any size of at least 32 x 32; the dataset's images are 201 x 201.
    seed : int
        The same ``(family, shape, seed)`` always gives the same map.

    Returns
    -------
    numpy.ndarray
        A C-contiguous bool grid, ``True`` = obstacle.

    Examples
    --------
    >>> import rmbcore
    >>> grid = rmbcore.generate("alternating_gaps", (201, 201), seed=3)
    >>> grid.shape, grid.dtype.name, bool(0.15 < grid.mean() < 0.22)
    ((201, 201), 'bool', True)
    >>> bool((grid == rmbcore.generate("alternating_gaps", (201, 201), seed=3)).all())
    True
    """
    if family not in _GENERATORS:
        raise InvalidOptionError(f"unknown family {family!r}; expected one of: {', '.join(_GENERATORS)}")
    try:
        rows, cols = (int(v) for v in shape)
    except (TypeError, ValueError):
        raise TypeError(f"shape must be a (rows, cols) pair of integers, got {shape!r}") from None
    if rows < 32 or cols < 32:
        raise InvalidOptionError(f"shape must be at least (32, 32), got {(rows, cols)}")
    rng = np.random.default_rng(_checks.seed(seed))
    return np.ascontiguousarray(_GENERATORS[family]((rows, cols), rng))


__all__ = ["generate"]
