"""Path post-processing: line-of-sight shortcutting of waypoints.

RMB A* (Kabir et al., Section III) moves in the 8 directions of its motion
block, so its paths zig-zag between lattice points, the more so the larger the
block size n. :func:`smooth` removes waypoints whose neighbours can see each
other: a shortcut ``a -> b`` is taken only when :func:`rmbcore.segment_free`
says the straight segment between the two cell centres is collision-free under
the same diagonal rule, cell by cell along its supercover line.

Two properties hold for every input path whose own segments are collision-free
(every planner's output is): the result is never longer (each shortcut replaces
a polyline by the straight segment between its ends: the triangle inequality)
and never collides (each of its segments was checked, or is a segment of the
input path). Waypoints are cell indices; lengths are in cells.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .. import _core
from ..errors import InvalidOptionError
from .api import DIAGONAL_RULES, PlanResult, as_grid, path_cost


def smooth(path: Any, grid: Any, diagonal: str | None = None) -> Any:
    """Shortcut a path's waypoints wherever the straight segment is collision-free.

    Greedy from the start: from the current waypoint, jump to the farthest
    later waypoint it can see; the input's own segments are kept where no
    shortcut exists, so a valid path stays valid.

    Parameters
    ----------
    path : (N, 2) array-like of (row, col), or PlanResult
        Waypoints, start first. A :class:`~rmbcore.PlanResult` gives back a
        copy with the shorter ``path`` and its ``cost`` (and its diagonal rule
        is the default).
    grid : array-like or GridMap
        The grid the path was planned on (non-zero = blocked; inflated, if the
        plan used a robot radius).
    diagonal : {"no_corner_cut", "allow", "never"}, optional
        The rule a shortcut must keep (default ``"no_corner_cut"``, or the
        result's own rule).

    Returns
    -------
    (M, 2) int32 array with M <= N, or PlanResult

    Examples
    --------
    >>> import numpy as np
    >>> grid = np.zeros((6, 6), bool); grid[2:4, 2:4] = True
    >>> staircase = [(0, 0), (1, 1), (1, 4), (4, 4), (5, 5)]
    >>> smooth(staircase, grid).tolist()
    [[0, 0], [1, 4], [5, 5]]
    >>> smooth([(0, 0), (0, 5)], grid).tolist()      # already straight
    [[0, 0], [0, 5]]
    """
    if isinstance(path, PlanResult):
        rule = diagonal or str(path.options.get("diagonal", "no_corner_cut"))
        if not path.found or len(path.path) < 3:
            return path
        shorter = smooth(path.path, grid, rule)
        # Shortcuts ignore cell costs: a plan over costs no longer knows its weighted cost.
        length = path_cost(shorter)
        return dataclasses.replace(path, path=shorter, cost=length,
                                   weighted_cost=math.nan if path.weighted else length)
    rule = diagonal or "no_corner_cut"
    if rule not in DIAGONAL_RULES:
        raise InvalidOptionError(f"unknown diagonal rule {rule!r}; expected one of {DIAGONAL_RULES}")
    points = np.asarray(path)
    if points.size == 0:
        return np.zeros((0, 2), np.int32)
    if points.ndim != 2 or points.shape[1] != 2 or not np.issubdtype(points.dtype, np.integer):
        shape = points.shape
        raise TypeError(f"path must be an (N, 2) integer array of (row, col), got {shape} {points.dtype}")
    points = points.astype(np.int32)
    blocked = as_grid(grid)
    h, w = blocked.shape
    outside = (points[:, 0] < 0) | (points[:, 0] >= h) | (points[:, 1] < 0) | (points[:, 1] >= w)
    if outside.any():
        raise InvalidOptionError(
            f"path waypoint {tuple(points[np.argmax(outside)].tolist())} is outside the grid of shape {h, w}"
        )
    last = len(points) - 1
    kept = [0]
    i = 0
    while i < last:
        # Farthest visible waypoint; j = i + 1 is the input's own segment, kept as it is.
        j = last
        while j > i + 1 and not _core.segment_free(
            blocked, (int(points[i, 0]), int(points[i, 1])), (int(points[j, 0]), int(points[j, 1])), rule
        ):
            j -= 1
        kept.append(j)
        i = j
    return points[kept]
