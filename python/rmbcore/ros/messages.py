"""Conversion between ROS messages and rmbcore's maps, cost codes and paths.

Reading a message needs only numpy (the messages are read by their fields),
so these functions are tested without ROS; building one imports the message
class (``nav_msgs``) when called.
"""

from __future__ import annotations

import array
import math
from typing import Any

import numpy as np

from ..costmaps.codes import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, MAX_NON_OBSTACLE, NO_INFORMATION
from ..maps import GridMap, from_occupancy_grid, to_occupancy_grid
from ..planning.world import cell_to_world


def yaw_of(q: Any) -> float:
    """The yaw (radians) of a quaternion message."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def frame_of(msg: Any) -> tuple[float, tuple[float, float, float]]:
    """(resolution, origin ``(x, y, yaw)``) of an ``OccupancyGrid``."""
    info = msg.info
    origin = (info.origin.position.x, info.origin.position.y, yaw_of(info.origin.orientation))
    # The message's resolution is a float32 (0.05 arrives as 0.0500000007); its shortest decimal
    # is the value the map's YAML gave, so cells here are those rmbcore.load_map gives.
    return float(str(np.float32(info.resolution))), origin


def gridmap_from_message(msg: Any, *, unknown: str = "blocked", threshold: int = 65) -> GridMap:
    """The :class:`~rmbcore.GridMap` of an ``OccupancyGrid`` message (no per-cell Python loop).

    The origin's yaw is taken from its quaternion, the resolution (a float32
    in the message) is read as its shortest decimal (0.05, not 0.0500000007). Malformed data raises
    :class:`~rmbcore.errors.InvalidOptionError` naming the value.
    """
    info = msg.info
    data = np.frombuffer(msg.data, dtype=np.int8)
    resolution, origin = frame_of(msg)
    return from_occupancy_grid(
        data, int(info.width), int(info.height), resolution=resolution, origin=origin,
        threshold=threshold, unknown=unknown, source=f"OccupancyGrid in frame {msg.header.frame_id!r}",
    )


def _costmap_value_table() -> np.ndarray:
    """Cost code for each OccupancyGrid value of nav2's published costmap, indexed by ``value & 0xFF``.

    nav2 publishes code ``c`` in 1..252 as ``1 + 97 * (c - 1) // 251`` (1..98),
    253 (inscribed) as 99, 254 (lethal) as 100 and 255 (unknown) as -1; each
    value 1..98 reads back as the lowest code that publishes as it, so that
    publishing the code read back gives the same value again.
    """
    table = np.full(256, LETHAL_OBSTACLE, np.uint8)  # values nav2 never sends (101..127, -128..-2): lethal
    table[0] = 0
    for code in range(MAX_NON_OBSTACLE, 0, -1):  # downwards: the lowest code of each value is written last
        table[1 + 97 * (code - 1) // 251] = code
    table[99], table[100] = INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE
    table[255] = NO_INFORMATION  # 255: -1 as an unsigned byte
    return table


COSTMAP_VALUE_TABLE = _costmap_value_table()


def costs_from_costmap_values(values: Any) -> np.ndarray:
    """nav2 cost codes (uint8: 0 free .. 252 inflated, 253 inscribed, 254 lethal, 255 unknown)
    of the ``int8`` values of a costmap ``OccupancyGrid`` (:data:`COSTMAP_VALUE_TABLE`).

    >>> costs_from_costmap_values(np.array([0, 1, 50, 98, 99, 100, -1], np.int8)).tolist()
    [0, 1, 128, 252, 253, 254, 255]
    """
    # np.take: one pass (and a C-contiguous result) even over a flipped view, the GIL released.
    return np.take(COSTMAP_VALUE_TABLE, np.asarray(values, dtype=np.int8).view(np.uint8))



def occupancy_grid_message(gridmap: GridMap, frame_id: str = "map", stamp: Any = None) -> Any:
    """An ``OccupancyGrid`` message of a :class:`~rmbcore.GridMap` (100 blocked, 0 free, -1 unknown).

    ``stamp`` is a ``builtin_interfaces/Time`` (default zero).
    """
    from nav_msgs.msg import OccupancyGrid

    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    h, w = gridmap.shape
    msg.info.resolution = float(gridmap.resolution)
    msg.info.width, msg.info.height = w, h
    ox, oy, yaw = gridmap.origin
    msg.info.origin.position.x, msg.info.origin.position.y = float(ox), float(oy)
    msg.info.origin.orientation.z, msg.info.origin.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    values = array.array("b")
    values.frombytes(to_occupancy_grid(gridmap).tobytes())  # an array.array is taken without a per-value check
    msg.data = values
    return msg


def path_message(
    gridmap: GridMap, cells: np.ndarray, goal_orientation: Any, header: Any,
    ends: tuple[tuple[float, float], tuple[float, float] | None] | None = None,
) -> Any:
    """The ``nav_msgs/Path`` of ``cells`` (cell centres of ``gridmap``), each pose facing the next, the last
    with ``goal_orientation``; ``ends`` = (start xy or None, goal xy or None) puts exact points at its ends."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    xy = cell_to_world(gridmap, cells).reshape(-1, 2)
    if ends is not None:  # a None end stays on its cell's centre
        start_xy, goal_xy = ends
        if len(xy) == 1 and goal_xy is not None:
            xy = np.array([xy[0] if start_xy is None else start_xy, goal_xy], dtype=float)
        else:
            if start_xy is not None:
                xy[0] = start_xy
            if goal_xy is not None:
                xy[-1] = goal_xy
    step = np.diff(xy, axis=0)
    yaw = np.arctan2(step[:, 1], step[:, 0])
    qz, qw = np.sin(yaw / 2).tolist(), np.cos(yaw / 2).tolist()
    path = Path(header=header)
    poses = []
    for i, (x, y) in enumerate(xy.tolist()):
        pose = PoseStamped()
        pose.header = header
        pose.pose.position.x = x
        pose.pose.position.y = y
        if i < len(qz):
            pose.pose.orientation.z = qz[i]
            pose.pose.orientation.w = qw[i]
        else:
            pose.pose.orientation = goal_orientation
        poses.append(pose)
    path.poses = poses
    return path


def xy_frame(pose: Any) -> tuple[tuple[float, float], str]:
    """``((x, y), frame_id)`` of a ``PoseStamped``."""
    return (pose.pose.position.x, pose.pose.position.y), pose.header.frame_id
