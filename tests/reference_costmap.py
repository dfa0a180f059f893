"""Numpy reference implementations of rmbcore's costmap rules, for the tests (and bench/inflation.py).

Each is an independent check of the C++ core's: the exact Euclidean distance
transform in strips (Felzenszwalb & Huttenlocher), the disc inflation as
row runs, and the layers combined on whole arrays (``strip_codes``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from rmbcore.costmaps.codes import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from rmbcore.costmaps.inflation import _lower_envelope
from rmbcore.costmaps.model import _TOUCH, inflation_cost
from rmbcore.costmaps.static_layer import static_layer_table

__all__ = ["inflate_by_runs", "squared_distance_strips", "strip_codes"]


#: Cells of one block of rows of the column pass of :func:`squared_distance_strips`.
_STRIP_CELLS = 1 << 22


#: Maps of more cells than this are done in :data:`_STRIPS` strips (smaller maps in one: a few MB at most).
_ONE_STRIP_CELLS = 1 << 20


#: Strips of a large map: the envelope's temporaries (about 40 bytes a cell of a strip) are 1/8 of the map's.
_STRIPS = 8


def squared_distance_strips(blocked: np.ndarray) -> Iterator[tuple[Any, np.ndarray]]:
    """:func:`squared_distance_transform` of a 2-D bool array in numpy, a strip at a time: ``(index, values)`` pairs.

    ``blocked[index]`` is the strip and ``values`` its squared distances
    (float64, the same numbers as the whole transform gives). The strips cover
    the grid. What is held at once is the column pass (2 or 4 bytes a cell)
    and one strip's envelope (about 40 bytes per cell of the strip, a strip
    being 1/8 of a map of over 2^20 cells). The same algorithm as the C++
    core's, in numpy (about 50 times slower): an independent check of it.
    """
    h, w = blocked.shape
    if w > h:  # the envelope loops over columns: run it along the shorter side
        for index, values in squared_distance_strips(blocked.T):
            yield (slice(None), index[0]), values.T
        return
    if not blocked.any():
        step = max(1, _STRIP_CELLS // max(w, 1))
        for r in range(0, h, step):
            yield (slice(r, min(h, r + step)), slice(None)), np.full((min(h, r + step) - r, w), np.inf)
        return
    far = 2 * (h + w) + 2
    dy = np.empty((h, w), np.uint16 if far < 2**16 else np.uint32)
    step = max(1, min(_STRIP_CELLS // w, -(-h // _STRIPS)))  # a block's temporaries: ~40 bytes a cell of it
    # Pass 1, down and up each column, a block of rows at a time: distance to the nearest blocked
    # cell above or below (capped at far: a column without obstacles).
    last = np.full(w, -far, np.int64)
    for r in range(0, h, step):
        end = min(h, r + step)
        index = np.arange(r, end)[:, None]
        above = np.maximum(np.maximum.accumulate(np.where(blocked[r:end], index, -far), axis=0), last)
        last = above[-1].copy()
        dy[r:end] = np.minimum(index - above, far)
    last = np.full(w, far + h, np.int64)
    for end in range(h, 0, -step):
        r = max(0, end - step)
        index = np.arange(r, end)[:, None]
        below = np.minimum(np.minimum.accumulate(np.where(blocked[r:end], index, far + h)[::-1], axis=0)[::-1], last)
        last = below[0].copy()
        np.minimum(dy[r:end], np.minimum(below - index, far), out=dy[r:end], casting="unsafe")
    # Pass 2, along each row of a strip: the lower envelope of parabolas.
    rows = -(-h // _STRIPS) if h * w > _ONE_STRIP_CELLS else h
    for r in range(0, h, rows):
        end = min(h, r + rows)
        d = dy[r:end].astype(np.float64)
        f = np.where(d >= far - h, float(far) ** 2, d * d)
        del d
        yield (slice(r, end), slice(None)), _lower_envelope(f)


def inflate_by_runs(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """The disc as a stack of horizontal runs: row offset dr covers the columns within half_width(dr).

    rmbcore's earlier inflation in numpy, exact, its cost growing with the radius; an
    independent check of :func:`inflate` (and bench/inflation.py's baseline).
    """
    h, w = blocked.shape
    k = min(int(math.floor(radius_cells + 1e-9)), h - 1)  # rows farther than the grid reach nothing
    # Each run is a sliding-window "any" done with a cumulative sum: O((2k + 1) * H * W).
    csum = np.zeros((h, w + 1), dtype=np.int32)
    np.cumsum(blocked, axis=1, out=csum[:, 1:])
    cols = np.arange(w)
    runs: dict[int, np.ndarray] = {}
    out = np.zeros_like(blocked)
    for dr in range(-k, k + 1):
        half = int(math.floor(math.sqrt(max(radius_cells * radius_cells - dr * dr, 0.0)) + 1e-9))
        if half not in runs:
            hi = np.minimum(cols + half + 1, w)
            lo = np.maximum(cols - half, 0)
            runs[half] = (csum[:, hi] - csum[:, lo]) > 0
        run = runs[half]
        # out[row] |= run[row + dr]: a blocked cell at row + dr reaches row.
        if dr >= 0:
            out[: h - dr] |= run[dr:]
        else:
            out[-dr:] |= run[: h + dr]
    return out


def strip_codes(
    squared: np.ndarray, lethal: np.ndarray, unknown: np.ndarray, static: np.ndarray | None, resolution: float,
    inscribed: float, inflation: float, scaling: float, inflate_unknown: bool,
) -> np.ndarray:
    """The codes of a strip of a map from its squared distances (cells) to the nearest lethal cell.

    The cost rule on numpy arrays: :func:`rmbcore.costmap` combines the layers in the C++ core
    the same way, cell by cell.
    """
    d = np.sqrt(squared) * resolution  # metres (cells for a bare grid)
    codes = inflation_cost(d, inscribed, scaling)
    codes[d > inflation + _TOUCH] = 0
    del d
    if static is not None:
        # nav2's static layer (trinary off); the map's own masks decide lethal and unknown cells
        scaled = static_layer_table(trinary=False, track_unknown=False)[np.asarray(static).astype(np.int64) & 0xFF]
        np.maximum(codes, np.where(lethal | unknown, 0, scaled).astype(np.uint8), out=codes)
    keep_unknown = unknown & (codes < (1 if inflate_unknown else INSCRIBED_INFLATED_OBSTACLE))
    codes[keep_unknown] = NO_INFORMATION
    codes[lethal] = LETHAL_OBSTACLE
    return codes

