"""What a planning request does, in plain functions: tolerance, start clearing, smoothing, nav2's error codes.

No ROS import (the node calls these with a :class:`~.ingest.PreparedMap`
and plain coordinates), so all of it is tested without ROS.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..costmaps.codes import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from ..costmaps.inflation import squared_distance_transform
from ..errors import BlockedCellError, OutOfGridError
from ..planning.api import ALGORITHMS, Planner
from ..planning.cancel import CancelToken
from ..planning.smoothing import smooth as smooth_path
from ..planning.world import cell_to_world, world_to_cell
from .ingest import PreparedMap
from .parameters import search_options

#: nav2's planner error codes by name (ComputePathToPose's; ComputePathThroughPoses has the
#: same names at 300 + the same offsets, and NO_VIAPOINTS_GIVEN). GetPlan logs the name.
ERROR_CODES = ("NONE", "UNKNOWN", "INVALID_PLANNER", "TF_ERROR", "START_OUTSIDE_MAP", "GOAL_OUTSIDE_MAP",
               "START_OCCUPIED", "GOAL_OCCUPIED", "TIMEOUT", "NO_VALID_PATH", "NO_VIAPOINTS_GIVEN")
#: planner_id values nav2 configurations use for the one grid planner (besides rmbcore.ALGORITHMS names).
PLANNER_IDS = ("", "GridBased")


class PlanRefused(Exception):
    """A request that gets no path; the message is the reason logged, ``code`` nav2's error code name."""

    def __init__(self, reason: str, code: str = "UNKNOWN") -> None:
        super().__init__(reason)
        self.code = code


def planner_of(planner_id: str) -> str | None:
    """The algorithm a goal's ``planner_id`` names (None: the ``algorithm`` parameter's); INVALID_PLANNER if none."""
    if planner_id in PLANNER_IDS:
        return None
    if planner_id in ALGORITHMS:
        return planner_id
    raise PlanRefused(f"planner_id {planner_id!r} is not one of: {', '.join(repr(p) for p in PLANNER_IDS)} "
                      f"or {', '.join(ALGORITHMS)}", "INVALID_PLANNER")


def _cell_of(state: PreparedMap, xy_frame: tuple[tuple[float, float], str], what: str) -> tuple[int, int]:
    xy, frame = xy_frame
    if frame and frame != state.frame_id:
        raise PlanRefused(f"{what} is in frame {frame!r}, the map is in {state.frame_id!r}", "TF_ERROR")
    try:
        return world_to_cell(state.gridmap, xy)
    except (OutOfGridError, ValueError) as exc:
        raise PlanRefused(f"{what}: {exc}", f"{what.upper()}_OUTSIDE_MAP") from None


def _blocked_reason(state: PreparedMap, cell: tuple[int, int], xy: tuple[float, float], what: str) -> str | None:
    where = f"{what} (x {xy[0]:g}, y {xy[1]:g}) m, cell {cell},"
    if state.gridmap.occupancy[cell]:
        unknown = state.gridmap.unknown is not None and state.gridmap.unknown[cell]
        return f"{where} is {'unknown (unknown:=blocked)' if unknown else 'an obstacle'}"
    if state.grid[cell]:
        if state.is_costmap:
            return f"{where} is inscribed in the costmap"
        return f"{where} is within robot_radius {state.robot_radius:g} m of an obstacle" + (
            " (inscribed in the costmap)" if state.weighted else "")
    return None


def _ring(cell: tuple[int, int], k: int, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray] | None:
    """The cells at Chebyshev distance ``k`` from ``cell`` inside the grid; None once the ring has left it."""
    r0, c0 = cell
    h, w = shape
    if r0 - k < 0 and r0 + k >= h and c0 - k < 0 and c0 + k >= w:
        return None
    if k == 0:
        return np.array([r0]), np.array([c0])
    cols = np.arange(max(c0 - k, 0), min(c0 + k, w - 1) + 1)
    side_rows = np.arange(max(r0 - k + 1, 0), min(r0 + k - 1, h - 1) + 1)
    rows, columns = [], []
    if r0 - k >= 0:
        rows.append(np.full(len(cols), r0 - k))
        columns.append(cols)
    for c in (c0 - k, c0 + k):
        if 0 <= c < w:
            rows.append(side_rows)
            columns.append(np.full(len(side_rows), c))
    if r0 + k < h:
        rows.append(np.full(len(cols), r0 + k))
        columns.append(cols)
    if not rows:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(rows), np.concatenate(columns)


def nearest_free_cell(
    state: PreparedMap, xy: tuple[float, float], cell: tuple[int, int], tolerance: float,
    allowed: np.ndarray | None = None,
) -> tuple[int, int] | None:
    """The free cell (and ``allowed``, when given) whose centre is nearest to ``xy``, at most ``tolerance`` m away.

    ``cell`` is the cell of ``xy``. The search goes outward from it ring by
    ring and stops at the first ring that cannot hold a nearer cell (a cell
    ``k`` rings out is at least ``k - 0.5`` cells away), so its cost follows
    the distance to the cell found, not the tolerance. Ties go to the first
    cell in row-major order; None when no such cell is that close.
    """
    res = state.gridmap.resolution
    rings = int(math.ceil(tolerance / res)) + 1
    best: tuple[float, int] | None = None  # (distance, row-major index)
    w = state.grid.shape[1]
    for k in range(rings + 1):
        if best is not None and (k - 0.5) * res > best[0] + 1e-9:
            break
        ring = _ring(cell, k, state.grid.shape)
        if ring is None:
            break
        rows, cols = ring
        ok = ~state.grid[rows, cols]
        if allowed is not None:
            ok &= allowed[rows, cols]
        if not ok.any():
            continue
        rows, cols = rows[ok], cols[ok]
        d = np.hypot(*(cell_to_world(state.gridmap, np.stack([rows, cols], axis=1)) - np.asarray(xy)).T)
        inside = d <= tolerance + 1e-9
        if not inside.any():
            continue
        d, index = d[inside], rows[inside] * w + cols[inside]
        i = np.lexsort((index, d))[0]
        if best is None or (float(d[i]), int(index[i])) < best:
            best = (float(d[i]), int(index[i]))
    if best is None:
        return None
    r, c = divmod(best[1], w)
    return int(r), int(c)


def _escape(state: PreparedMap, start: tuple[int, int], diagonal: str) -> np.ndarray | None:
    """The cells from a start in the inflated zone to the nearest cell free for planning.

    A breadth-first walk over cells that are not obstacles (for a costmap:
    not lethal), with the planner's diagonal rule, within a window around the
    start as wide as the inflation; None when it cannot leave.
    """
    res = state.gridmap.resolution
    reach = state.robot_radius if not state.is_costmap else 0.0
    k = max(int(math.ceil(reach / res)) + 2, 8)
    h, w = state.grid.shape
    r0, c0 = start
    top, left = max(r0 - k, 0), max(c0 - k, 0)
    window = (slice(top, min(r0 + k + 1, h)), slice(left, min(c0 + k + 1, w)))
    passable = ~state.gridmap.occupancy[window]
    goal = ~state.grid[window]
    wh, ww = passable.shape
    s = (r0 - top, c0 - left)
    parent = {s: s}
    queue = deque([s])
    steps = [(-1, 0), (1, 0), (0, -1), (0, 1)]
    if diagonal != "never":
        steps += [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    while queue:
        cur = queue.popleft()
        if goal[cur]:
            cells = [cur]
            while cells[-1] != s:
                cells.append(parent[cells[-1]])
            return np.array(cells[::-1]) + (top, left)
        for dr, dc in steps:
            r, c = cur[0] + dr, cur[1] + dc
            if not (0 <= r < wh and 0 <= c < ww) or (r, c) in parent or not passable[r, c]:
                continue
            if dr and dc and diagonal == "no_corner_cut" and not (passable[cur[0], c] and passable[r, cur[1]]):
                continue
            parent[(r, c)] = cur
            queue.append((r, c))
    return None


@dataclass
class Planned:
    """A planned path in cells, and where it was asked to go in metres."""

    cells: np.ndarray
    start_xy: tuple[float, float]
    goal_xy: tuple[float, float]
    goal_moved: bool


#: The reason of a request whose search was cancelled (a goal's cancel, or the node shutting down).
CANCELLED = "search cancelled"

_LIMIT_REASONS = {"expansion_limit": "max_iterations", "time_limit": "max_planning_time"}


def plan_between(
    state: PreparedMap, config: dict[str, Any], start: tuple[tuple[float, float], str],
    goal: tuple[tuple[float, float], str], tolerance: float, algorithm: str | None = None, log: Any = None,
    cancel: CancelToken | None = None,
) -> Planned:
    """Plan on ``state`` between two points ``((x, y), frame_id)``; :class:`PlanRefused` says why not.

    ``cancel`` stops the searches (a cancelled one is refused with ``"search cancelled"``).
    """
    if not (math.isfinite(tolerance) and tolerance >= 0):
        raise PlanRefused(f"tolerance must be a finite number >= 0 metres, got {tolerance!r}")
    start_cell = _cell_of(state, start, "start")
    goal_cell = _cell_of(state, goal, "goal")
    options = search_options(config, algorithm)
    planner = state.planner()
    prefix = None
    reason = _blocked_reason(state, start_cell, start[0], "start")
    if reason:
        on_obstacle = state.gridmap.occupancy[start_cell]
        if on_obstacle or not config["clear_start"]:
            raise PlanRefused(reason, "START_OCCUPIED")
        prefix = _escape(state, start_cell, config["diagonal"])
        if prefix is None:
            raise PlanRefused(f"{reason}, and no way out of the inflated zone", "START_OCCUPIED")
        if log:
            log(f"{reason}: leaving it through {len(prefix) - 1} cells (clear_start)")
        start_cell = (int(prefix[-1, 0]), int(prefix[-1, 1]))

    def search(target: tuple[int, int]) -> Any:
        try:
            result = planner.plan(start_cell, target, cancel=cancel, **options)
        except (BlockedCellError, OutOfGridError) as exc:  # checked above; kept for safety
            raise PlanRefused(str(exc), "NO_VALID_PATH") from None
        if result.status == "cancelled":
            raise PlanRefused(CANCELLED, "UNKNOWN")
        if result.status in _LIMIT_REASONS:
            raise PlanRefused(f"no path from start cell {start_cell} to goal cell {target} within "
                              f"{_LIMIT_REASONS[result.status]} ({result.status})", "TIMEOUT")
        return result

    moved = False
    reason = _blocked_reason(state, goal_cell, goal[0], "goal")
    result = None if reason else search(goal_cell)
    if result is None or not result.found:
        if tolerance <= 0:
            if reason:
                raise PlanRefused(f"{reason}, and no free cell is within tolerance {tolerance:g} m", "GOAL_OCCUPIED")
            raise PlanRefused(f"no path from start cell {start_cell} to goal cell {goal_cell} ({result.status})",
                              "NO_VALID_PATH")
        found = _nearest_reachable(state, planner, start_cell, goal[0], goal_cell, tolerance, config["diagonal"],
                                   result is not None, search, options.get("time_limit"), cancel)
        if found is None:
            what = reason or f"goal cell {goal_cell} is not reachable from start cell {start_cell}"
            raise PlanRefused(f"{what}, and no free cell is within tolerance {tolerance:g} m that is reachable",
                              "GOAL_OCCUPIED" if reason else "NO_VALID_PATH")
        if log:
            log(f"{reason or f'goal cell {goal_cell} is not reachable'}: planning to cell {found[0]}, "
                f"within tolerance {tolerance:g} m")
        target, result = found
        if not result.found:
            raise PlanRefused(f"no path from start cell {start_cell} to goal cell {target} ({result.status})",
                              "NO_VALID_PATH")
        moved = target != goal_cell
    if config["smooth"]:
        result = smooth_path(result, state.grid) if not state.weighted else smooth_keeping_clearance(
            result, state.gridmap.occupancy, state.grid, config["diagonal"])
    cells = result.cells() if config["path_poses"] == "cells" else result.path
    if prefix is not None:
        head = prefix if config["path_poses"] == "cells" else prefix[[0, -1]] if len(prefix) > 1 else prefix
        cells = np.concatenate([head[:-1], cells])
    return Planned(np.asarray(cells), start[0], goal[0], moved)


def smooth_keeping_clearance(result: Any, obstacles: np.ndarray, grid: np.ndarray, diagonal: str,
                             reach: int = 32) -> Any:
    """:func:`rmbcore.smooth` that never brings the path nearer the obstacles than the planned path came.

    Over costs a plain shortcut may cut into the inflation the costs kept the
    path out of. Here a shortcut may only cross cells at least as far (centre
    to centre) from every obstacle as the planned path's nearest cell, so the
    smoothed path's clearance is never below the planned one's. The distances
    are those of a window around the path (its bounding box grown by
    ``reach`` cells): a shortcut stays inside the bounding box, and a nearer
    threshold than ``reach`` is exact there; beyond it, ``reach`` is used.
    """
    if not result.found or len(result.path) < 3:
        return result
    cells = result.cells()
    (r0, c0), (r1, c1) = cells.min(axis=0), cells.max(axis=0)
    h, w = grid.shape
    top, left = max(int(r0) - reach, 0), max(int(c0) - reach, 0)
    window = (slice(top, min(int(r1) + reach + 1, h)), slice(left, min(int(c1) + reach + 1, w)))
    sq = squared_distance_transform(obstacles[window])
    local = cells - (top, left)
    threshold = min(float(sq[local[:, 0], local[:, 1]].min()), float(reach) ** 2)
    blocked = grid[window] | (sq < threshold)
    shorter = smooth_path(result.path - (top, left), blocked, diagonal) + (top, left)
    length = float(np.hypot(*np.diff(shorter, axis=0).T).sum())
    return dataclasses.replace(result, path=shorter.astype(result.path.dtype), cost=length, weighted_cost=math.nan)


def _nearest_reachable(
    state: PreparedMap, planner: Planner, start_cell: tuple[int, int], goal_xy: tuple[float, float],
    goal_cell: tuple[int, int], tolerance: float, diagonal: str, goal_unreachable: bool, search: Any,
    time_limit: float | None = None, cancel: CancelToken | None = None,
) -> tuple[tuple[int, int], Any] | None:
    """The free cell reachable from the start nearest to the goal point within ``tolerance`` (NavFn's), and its plan.

    First the plan to the nearest free cell (the usual case: a goal on or
    beside an obstacle), with the request's own search and bounds. When that
    cell cannot be reached (the search ended with no path, having expanded
    every cell reachable from the start), a breadth-first flood from the
    start marks those cells, and the nearest of them is planned to. The
    flood is bounded by the map alone (and ``max_planning_time``), not by
    ``max_iterations``: it visits the start's connected part, as the search
    that failed did. None when no reachable cell is that close.
    """
    first = nearest_free_cell(state, goal_xy, goal_cell, tolerance)
    if first is None:
        return None
    if not (goal_unreachable and first == goal_cell):
        result = search(first)
        if result.found:
            return first, result
    bounds = {"time_limit": time_limit} if time_limit else {}
    flood = planner.plan(start_cell, first, algorithm="bfs", diagonal=diagonal, record_expanded=True,
                         cancel=cancel, **bounds)
    if flood.status == "cancelled":
        raise PlanRefused(CANCELLED, "UNKNOWN")
    if flood.status != "no_path":
        raise PlanRefused(f"no reachable cell near the goal found within max_planning_time ({flood.status})",
                          "TIMEOUT")
    reached = np.zeros(state.grid.shape, bool)
    reached[flood.expanded_cells[:, 0], flood.expanded_cells[:, 1]] = True
    target = nearest_free_cell(state, goal_xy, goal_cell, tolerance, allowed=reached)
    return None if target is None else (target, search(target))


def first_invalid_pose(state: PreparedMap, xy: np.ndarray, first: int = 0, max_cost: int = LETHAL_OBSTACLE,
                       unknown_is_obstacle: bool = False) -> int | None:
    """The index of the first pose from ``first`` on that planner_server's ``is_path_valid`` finds invalid.

    As nav2's ``PlannerServer::isPathValid`` with a robot radius: a pose is
    invalid on a lethal (254) or inscribed (253) cell, at or above ``max_cost``,
    outside the map, or on an unknown cell (255) when ``unknown_is_obstacle``
    (else unknown counts as free). A map without cost codes gives its cells
    the codes nav2's costmap would: 254 on an obstacle, 253 within
    ``robot_radius`` of one, 255 unknown. None when every pose is valid.
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    for i in range(first, len(xy)):
        try:
            cell = world_to_cell(state.gridmap, xy[i])
        except (OutOfGridError, ValueError):
            return i  # outside the map: lethal, as nav2's worldToMap failing
        if state.codes is not None:
            code = int(state.codes[cell])
        elif state.gridmap.unknown is not None and state.gridmap.unknown[cell]:
            code = NO_INFORMATION
        else:
            code = (LETHAL_OBSTACLE if state.gridmap.occupancy[cell] else
                    INSCRIBED_INFLATED_OBSTACLE if state.grid[cell] else 0)
        if code == NO_INFORMATION:
            code = LETHAL_OBSTACLE if unknown_is_obstacle else 0
        if code >= max_cost or code in (INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE):
            return i
    return None
