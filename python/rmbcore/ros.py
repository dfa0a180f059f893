"""A ROS 2 global planner node: ``map`` (or nav2's costmap) in, paths out through GetPlan and nav2's actions.

``rmbcore ros-planner [--ros-args ...]`` runs :class:`PlannerNode` (node name
``rmb_planner``). It needs the ROS 2 wheels (``pip install 'rmbcore[ros]'``);
``import rmbcore`` never imports this module or ROS.

Lifecycle. The node is a managed (lifecycle) node: *configure* reads the
parameters, subscribes to the map and creates the services and action
servers; *activate* starts serving (and publishing); *deactivate* stops
serving — a request then gets a refusal naming the node's state; *cleanup*
drops the subscriptions, the servers and the map. With ``autostart`` (default
true) the node configures and activates itself at start, so it runs alone;
``-p autostart:=false`` leaves it unconfigured for nav2's lifecycle manager
(``lifecycle_manager`` with ``bond_timeout: 0.0``: the node has no bond, no
bond wheel exists). Bad parameters make *configure* fail with the reason (with
``autostart``, the constructor raises ``ValueError``).

Interfaces (relative names, so ``-r __ns:=/robot1`` or ``-r map:=/slam/map``
work as usual; ``~/`` names are the node's own):

* ``map`` (``nav_msgs/msg/OccupancyGrid``) in; ``map_qos`` says its
  durability: ``transient_local`` (map_server's and slam_toolbox's, default:
  the last map reaches a late joiner) or ``volatile`` (a publisher offering
  volatile). The data is viewed with ``np.frombuffer`` and read by
  :func:`rmbcore.from_occupancy_grid` (a value ``>= 100 * occupied_thresh`` is
  an obstacle, ``-1`` unknown), so the frame conventions of :mod:`rmbcore.maps`
  hold: cell ``(row, col)`` has map index ``(col, height - 1 - row)`` and its
  centre is ``origin + (index + 0.5) * resolution``. A new map replaces the old
  one at once; a plan already running finishes on the map it started with.
* ``costmap_topic`` (default empty: off): the ``OccupancyGrid`` nav2's
  costmap publishes (e.g. ``global_costmap/costmap``), in place of ``map``.
  Its values are nav2's costs translated (0 free, 1..98 inflated, 99
  inscribed, 100 lethal, -1 unknown); :func:`costs_from_costmap_values` turns
  them back into cost codes, planned over with ``cost_travel_multiplier``
  by a :meth:`rmbcore.Planner.from_costmap` Planner (one byte per cell; a
  costmap of an unchanged shape and frame updates it in place, nothing is
  rebuilt); unknown cells are passable at the highest inflated cost with
  ``allow_unknown`` (nav2's name and default, true), blocked without.
* ``make_plan`` and ``~/make_plan`` (``nav_msgs/srv/GetPlan``): start and goal
  poses in the map's frame (an empty ``frame_id`` is taken as the map's),
  metres. An answer has a pose at every waypoint (``path_poses:=waypoints``)
  or every traversed cell (``cells``): cell centres in metres (the exact start
  and goal poses at the ends with ``exact_ends``), each pose facing the next
  one, the last one keeping the goal's orientation, stamped now in the map's
  frame. A request that cannot be planned gets an empty path and a warning
  that names the reason and nav2's error code name (GetPlan has no error
  field). Requests queue up (reliable, keep-all, :data:`SERVICE_QOS`): a burst
  is answered in full, none dropped. A client with many requests in flight
  should hold its replies too (a keep-all QoS): the default keep-last 10 on
  its side can drop replies.
* ``compute_path_to_pose`` and ``compute_path_through_poses``
  (``nav2_msgs/action/...``), served when ``nav2_msgs`` is importable, as
  nav2's planner_server serves them: ``planner_id`` (empty, ``GridBased`` or
  an :data:`rmbcore.ALGORITHMS` name, which plans with that algorithm),
  ``use_start`` (false: the robot's pose, the last message on ``pose_topic``,
  ``geometry_msgs/PoseWithCovarianceStamped``, default ``amcl_pose``: there is
  no tf2 wheel), the result's ``path`` (from the exact start pose to the exact
  goal pose), ``planning_time``, ``error_code`` and ``error_msg`` with nav2's
  codes (:data:`ERROR_CODES`). A cancel stops the search in progress within
  1024 expansions (a :class:`rmbcore.CancelToken` per goal); the goal then
  ends cancelled. Shutting the node down (a signal, the lifecycle's shutdown
  or cleanup) cancels every search in progress the same way.
* ``plan`` and ``~/plan`` (``nav_msgs/msg/Path``): every path found, for RViz,
  while active. ``legacy_names:=false`` drops the relative ``make_plan`` and
  ``plan`` (which collide with a planner_server in the same namespace) and
  keeps the private ones.

Goals and starts, as NavFn: with a tolerance (the request's, or the
``tolerance`` parameter when the request gives none; actions use the
parameter) a goal that is blocked or unreachable moves to the reachable free
cell nearest to it within that many metres. With ``clear_start``, a start in
the inflated zone (within ``robot_radius`` of an obstacle, or inscribed in a
costmap; not on an obstacle) leaves it by the shortest way over cells that
are not obstacles, as NavFn clears the robot's cell.

Parameters (:data:`PARAMETERS`, declared with descriptors and ranges from
:mod:`rmbcore.registry`, changed at runtime through the ROS parameter
services; a bad value or combination is refused with the reason): the
planner options of :func:`rmbcore.plan` (``algorithm``, ``n``, ``alpha``,
``diagonal``, ``heuristic``, ``open_list``), nav2's bounds ``max_iterations`` (expansions)
and ``max_planning_time`` (seconds; both 0: no bound; a search stopped by
either is nav2's TIMEOUT), the robot's ``robot_radius`` in metres
(:func:`rmbcore.inflate`), ``unknown`` (``blocked``/``free``: what ``-1`` map
cells are), ``occupied_thresh``, ``trinary_costmap`` and
``lethal_cost_threshold`` (nav2's static layer: false scales map values below
the threshold into costs, :func:`static_layer_codes`), ``smooth`` (:func:`rmbcore.smooth`; over
costs, :func:`smooth_keeping_clearance`: no shortcut comes nearer an obstacle
than the planned path did), ``path_poses``, ``exact_ends``, ``tolerance``,
``clear_start``, and the costmap: ``costmap`` (plan over nav2-style inflation
costs, :func:`rmbcore.costmap`; ``robot_radius`` is then its inscribed
radius), ``inflation_radius`` (metres), ``cost_scaling_factor`` (per metre) and
``cost_travel_multiplier``. The parameters of one ``set_parameters`` call that
change the map are applied in one rebuild, after the call; a request arriving
meanwhile waits for it.

Planning runs in its own callback group with the GIL released, the map
subscription in another, on a multi-threaded executor: a large map arriving
does not wait for a plan, and a plan does not wait for a map.
"""

from __future__ import annotations

import array
import dataclasses
import math
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
from nav_msgs.srv import GetPlan
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import NameValidationException, ParameterException, ParameterNotDeclaredException
from rclpy.executors import MultiThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Header

from . import registry
from ._planning import ALGORITHMS, Planner
from .cancel import CancelToken
from .costmap import costmap
from .errors import BlockedCellError, OutOfGridError
from .geometry import cell_to_world, inflate, world_to_cell
from .maps import UNKNOWN_POLICIES, GridMap, from_occupancy_grid, to_occupancy_grid
from .registry import OPTIONS
from .smooth import smooth as smooth_path

try:  # on a robot with nav2 installed; tests generate the interface from its .action definitions
    from nav2_msgs.action import ComputePathThroughPoses, ComputePathToPose
except ImportError:
    ComputePathToPose = ComputePathThroughPoses = None

NODE_NAME = "rmb_planner"

#: map_server's (and slam_toolbox's) QoS for ``map``: late joiners get the last map.
MAP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
MAP_QOS_CHOICES = ("transient_local", "volatile")

#: The planning services' QoS: reliable and keep-all, so a burst of requests queues up
#: instead of overwriting the oldest ones (a keep-last history of the default depth 10
#: drops every request past the tenth still waiting, unanswered and unlogged).
SERVICE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

PATH_POSES = ("waypoints", "cells")

#: nav2's planner error codes by name (ComputePathToPose's; ComputePathThroughPoses has the
#: same names at 300 + the same offsets, and NO_VIAPOINTS_GIVEN). GetPlan logs the name.
ERROR_CODES = ("NONE", "UNKNOWN", "INVALID_PLANNER", "TF_ERROR", "START_OUTSIDE_MAP", "GOAL_OUTSIDE_MAP",
               "START_OCCUPIED", "GOAL_OCCUPIED", "TIMEOUT", "NO_VALID_PATH", "NO_VIAPOINTS_GIVEN")
#: planner_id values nav2 configurations use for the one grid planner (besides rmbcore.ALGORITHMS names).
PLANNER_IDS = ("", "GridBased")


def _registry_int(name: str, low: int | None = None) -> tuple[int, int]:
    spec = OPTIONS[name]
    return (spec.min if low is None else low), spec.max


def _registry_float(name: str) -> tuple[float, float]:
    spec = OPTIONS[name]
    return float(spec.min), float(spec.max) if math.isfinite(spec.max) else 1e9


@dataclass(frozen=True)
class Parameter:
    """One node parameter: its default, what it means and the values it takes.

    ``stage`` says when a change takes effect: ``"search"`` options are read
    by every request; ``"map"`` options change the grid the node plans on
    (inflation, unknown cells), which is prepared again from the last map
    message when they change; ``"topic"`` options change the subscriptions
    (made again); ``"startup"`` ones are read once, at start.
    """

    name: str
    default: Any
    description: str
    stage: str = "search"
    choices: tuple[str, ...] = ()
    int_range: tuple[int, int] | None = None
    float_range: tuple[float, float] | None = None

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(name=self.name, description=self.description, read_only=self.stage == "startup")
        if self.choices:
            d.additional_constraints = "one of: " + ", ".join(self.choices)
        if self.int_range:
            d.integer_range = [IntegerRange(from_value=self.int_range[0], to_value=self.int_range[1], step=1)]
        if self.float_range:
            d.floating_point_range = [
                FloatingPointRange(from_value=self.float_range[0], to_value=self.float_range[1], step=0.0)
            ]
        return d


#: The node's parameters. A new one is a row here (``stage="map"`` if it changes
#: the prepared grid, then read in :func:`prepare_grid`). Planner options take their
#: defaults, choices and bounds from :mod:`rmbcore.registry`.
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("algorithm", OPTIONS["algorithm"].default, "planner (rmbcore.ALGORITHMS)",
              choices=OPTIONS["algorithm"].choices),
    Parameter("n", OPTIONS["n"].default, "motion block size of RMB A* (cells)", int_range=_registry_int("n")),
    Parameter("alpha", OPTIONS["alpha"].default, "adaptive-cost weight of RMB A*",
              float_range=_registry_float("alpha")),
    Parameter("diagonal", OPTIONS["diagonal"].default, "diagonal move rule", choices=OPTIONS["diagonal"].choices),
    Parameter("heuristic", OPTIONS["heuristic"].default, "A* heuristic", choices=OPTIONS["heuristic"].choices),
    Parameter("open_list", OPTIONS["open_list"].default, "astar, dijkstra: the OPEN list (radix: faster over "
              "costmaps, equal costs; other planners ignore it)", choices=OPTIONS["open_list"].choices),
    Parameter("max_iterations", 0, "most expansions of one search (nav2's name; 0: no bound); reached: TIMEOUT",
              int_range=_registry_int("max_expansions")),
    Parameter("max_planning_time", 0.0, "most seconds of one search (nav2's name; 0: no bound); reached: TIMEOUT",
              float_range=_registry_float("time_limit")),
    Parameter(
        "robot_radius", 0.0, "robot radius in metres: obstacles grow by it", stage="map", float_range=(0.0, 100.0)
    ),
    Parameter("unknown", "blocked", "what unknown (-1) map cells are", stage="map", choices=UNKNOWN_POLICIES),
    Parameter("occupied_thresh", 0.65, "a map value >= 100 x this is an obstacle (map_server's name; 1.0: only "
              "100, as nav2's static layer in trinary mode)", stage="map", float_range=(0.0, 1.0)),
    Parameter("trinary_costmap", True, "map: free, obstacle or unknown by occupied_thresh (nav2's name and default; "
              "false: values below lethal_cost_threshold scaled into costs, as nav2's static layer)", stage="map"),
    Parameter("lethal_cost_threshold", 100, "trinary_costmap false: a map value >= this is lethal (nav2's name and "
              "default)", stage="map", int_range=(0, 100)),
    Parameter("smooth", False, "shortcut the path's waypoints by line of sight (rmbcore.smooth; over costs, "
              "never nearer an obstacle than the planned path)"),
    # nav2-style costmap (rmbcore.costmap): inflation costs that keep paths off walls.
    Parameter("costmap", False, "plan over a costmap of the map: inflation costs keep paths off walls", stage="map"),
    Parameter("inflation_radius", 0.55, "costmap: cells farther than this (metres) from obstacles cost nothing extra",
              stage="map", float_range=(0.0, 100.0)),
    Parameter("cost_scaling_factor", 10.0, "costmap: decay of the inflation cost per metre (nav2's default 10)",
              stage="map", float_range=(0.0, 1000.0)),
    Parameter("cost_travel_multiplier", 2.0, "costmap: a cell of code c costs 1 + m * c / 252 to enter",
              stage="map", float_range=(0.0, 100.0)),
    Parameter("path_poses", "waypoints", "a pose per path waypoint or per traversed cell", choices=PATH_POSES),
    Parameter("exact_ends", False, "make_plan: the path starts and ends on the requested poses, not on their "
              "cells' centres (the actions always do)"),
    Parameter("tolerance", 0.0, "metres a blocked or unreachable goal may move to the nearest reachable cell "
              "(NavFn's; make_plan uses the request's when it gives one)", float_range=(0.0, 1e6)),
    Parameter("clear_start", False, "a start in the inflated zone (not on an obstacle) leaves it by the shortest "
              "way, as NavFn clears the robot's cell"),
    Parameter("costmap_topic", "", "plan on nav2's costmap OccupancyGrid from this topic instead of map "
              "(empty: off)", stage="topic"),
    Parameter("allow_unknown", True, "costmap_topic: unknown cells are passable at the highest inflated cost "
              "(nav2's name and default)", stage="map"),
    Parameter("map_qos", "transient_local", "durability of the map / costmap subscription", stage="topic",
              choices=MAP_QOS_CHOICES),
    Parameter("pose_topic", "amcl_pose", "actions with use_start=false: the robot's pose "
              "(geometry_msgs/PoseWithCovarianceStamped; no tf2)", stage="topic"),
    Parameter("legacy_names", True, "also serve make_plan and publish plan under their relative names "
              "(false: only ~/make_plan and ~/plan)", stage="startup"),
    Parameter("autostart", True, "configure and activate at start (false: wait for a lifecycle manager)",
              stage="startup"),
)
_BY_NAME = {p.name: p for p in PARAMETERS}
_SEARCH_OPTIONS = ("algorithm", "n", "alpha", "diagonal", "heuristic", "open_list")
_RADIX_PLANNERS = ("astar", "dijkstra")


def search_options(config: dict[str, Any], algorithm: str | None = None) -> dict[str, Any]:
    """The :func:`rmbcore.plan` options of a parameter set (nav2's bounds mapped onto the core's)."""
    options = {k: config[k] for k in _SEARCH_OPTIONS}
    if algorithm:
        options["algorithm"] = algorithm
    if options["algorithm"] not in _RADIX_PLANNERS:
        options.pop("open_list")  # the other planners have one OPEN list each
    if config.get("max_iterations", 0) > 0:
        options["max_expansions"] = int(config["max_iterations"])
    if config.get("max_planning_time", 0.0) > 0:
        options["time_limit"] = float(config["max_planning_time"])
    return options


def check_config(config: dict[str, Any]) -> str | None:
    """Why a full set of parameter values cannot be planned with, or None when it can.

    Ranges and types are rclpy's to check (from the descriptors); this checks
    the choices, and the combination of planner options by planning once on a
    two-cell grid, so the core's own checks decide (e.g. jps needs
    ``diagonal="no_corner_cut"``).

    >>> config = {p.name: p.default for p in PARAMETERS}
    >>> check_config(config) is None
    True
    >>> check_config({**config, "unknown": "maybe"})
    "unknown must be one of: blocked, free; got 'maybe'"
    >>> check_config({**config, "algorithm": "jps", "diagonal": "allow"})
    "jps supports diagonal='no_corner_cut' only, got diagonal='allow'"
    """
    for p in PARAMETERS:
        if p.choices and config[p.name] not in p.choices:
            return f"{p.name} must be one of: {', '.join(p.choices)}; got {config[p.name]!r}"
    try:
        weighted = config["costmap"] or bool(config.get("costmap_topic")) or not config.get("trinary_costmap", True)
        registry.check(has_costs=weighted, **search_options(config))
    except (ValueError, TypeError) as exc:
        return str(exc)
    for name in ("costmap_topic", "pose_topic"):
        if config.get(name) and any(c.isspace() for c in config[name]):
            return f"{name} must be a topic name, got {config[name]!r}"
    return None


# --------------------------------------------------------------------------------------------
# Messages <-> GridMap
# --------------------------------------------------------------------------------------------


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _frame_of(msg: OccupancyGrid) -> tuple[float, tuple[float, float, float]]:
    info = msg.info
    origin = (info.origin.position.x, info.origin.position.y, _yaw(info.origin.orientation))
    # The message's resolution is a float32 (0.05 arrives as 0.0500000007); its shortest decimal
    # is the value the map's YAML gave, so cells here are those rmbcore.load_map gives.
    return float(str(np.float32(info.resolution))), origin


def gridmap_from_message(msg: OccupancyGrid, *, unknown: str = "blocked", threshold: int = 65) -> GridMap:
    """The :class:`~rmbcore.GridMap` of an ``OccupancyGrid`` message (no per-cell Python loop).

    The origin's yaw is taken from its quaternion, the resolution (a float32
    in the message) is read as its shortest decimal (0.05, not 0.0500000007). Malformed data raises
    :class:`~rmbcore.errors.InvalidOptionError` naming the value.
    """
    info = msg.info
    data = np.frombuffer(msg.data, dtype=np.int8)
    resolution, origin = _frame_of(msg)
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
    table = np.full(256, 254, np.uint8)  # values nav2 never sends (101..127, -128..-2) read as lethal
    table[0] = 0
    for code in range(252, 0, -1):  # downwards: the lowest code of each value is written last
        table[1 + 97 * (code - 1) // 251] = code
    table[99], table[100], table[255] = 253, 254, 255  # 255: -1 as an unsigned byte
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


def occupancy_grid_message(gridmap: GridMap, frame_id: str = "map", stamp: Any = None) -> OccupancyGrid:
    """An ``OccupancyGrid`` message of a :class:`~rmbcore.GridMap` (100 blocked, 0 free, -1 unknown).

    ``stamp`` is a ``builtin_interfaces/Time`` (default zero).
    """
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


# --------------------------------------------------------------------------------------------
# The grid the node plans on
# --------------------------------------------------------------------------------------------


class PreparedMap:
    """One map as the node plans on it; replaced whole when a map arrives.

    ``gridmap`` is the map as received (``unknown`` policy applied; its
    ``occupancy`` the obstacles), ``grid`` the bool grid searched (``gridmap``
    grown by ``robot_radius``, or the costmap's blocked cells: inscribed,
    lethal, and unknown unless passable), ``codes`` the nav2 cost codes planned
    over (None for plain occupancy), ``weighted`` whether they are. A map
    with codes is planned by a :meth:`rmbcore.Planner.from_costmap` Planner,
    made at once; over ``costmap_topic`` a costmap of the previous one's
    shape, frame and cost model goes into the previous Planner with
    :meth:`~rmbcore.Planner.update_costmap` (no Planner rebuilt) when no
    search is running on it; while one runs, the costmap gets a new Planner,
    so taking it in never waits for a search. An
    occupancy map's Planner (its search buffers, 16 bytes per cell) is made
    on the first plan, by the planning callback group alone. ``is_costmap``
    says the message was nav2's costmap (``costmap_topic``).
    """

    def __init__(self, message: OccupancyGrid, config: dict[str, Any], is_costmap: bool = False,
                 previous: PreparedMap | None = None, attach: bool = True) -> None:
        self._attach = attach
        self.message = message
        self.frame_id = message.header.frame_id
        self.is_costmap = is_costmap
        radius = config["robot_radius"]
        self.robot_radius = radius
        self.codes: np.ndarray | None = None
        self._planner: Planner | None = None
        self._model: tuple[Any, ...] | None = None
        if is_costmap:
            info = message.info
            w, h = int(info.width), int(info.height)
            data = np.frombuffer(message.data, dtype=np.int8)
            if w < 1 or h < 1 or data.size != w * h:
                raise ValueError(f"costmap data has {data.size} values, width x height is {w} x {h}")
            codes = costs_from_costmap_values(data.reshape(h, w)[::-1])  # row 0 at the top, C-contiguous
            unknown = codes == 255
            resolution, origin = _frame_of(message)
            obstacles = codes == 254
            if not config["allow_unknown"]:
                obstacles |= unknown
            self.gridmap = GridMap(obstacles, resolution=resolution, origin=origin, unknown=unknown)
            self._over_codes(codes, config, 252 if config["allow_unknown"] else "blocked", previous)
            return
        trinary = config["trinary_costmap"]
        threshold = (int(math.ceil(100 * config["occupied_thresh"] - 1e-9)) if trinary
                     else int(config["lethal_cost_threshold"]))
        self.gridmap = gridmap_from_message(message, unknown=config["unknown"], threshold=threshold)
        static = None if trinary else static_layer_codes(
            np.frombuffer(message.data, dtype=np.int8).reshape(self.gridmap.shape[0], -1)[::-1], threshold,
            track_unknown=config["unknown"] == "blocked")
        if config["costmap"]:
            # The robot's radius is the costmap's inscribed radius (253, blocked), as in nav2.
            codes = np.asarray(costmap(self.gridmap, inscribed_radius=radius,
                                       inflation_radius=max(config["inflation_radius"], radius),
                                       cost_scaling_factor=config["cost_scaling_factor"]).values)
            if static is not None:  # nav2's layers combine by the maximum (unknown stays unknown)
                codes = np.where(static == 255, 255, np.maximum(codes, static)).astype(np.uint8)
            self._over_codes(codes, config, config["unknown"], None)
        elif static is not None:
            if radius > 0:  # within the robot's radius of an obstacle: inscribed
                static = np.where(inflate(self.gridmap, radius) & (static < 253), np.uint8(253), static)
            self._over_codes(np.ascontiguousarray(static), config, config["unknown"], None)
        else:
            self.grid = inflate(self.gridmap, radius) if radius > 0 else self.gridmap.occupancy

    def _over_codes(self, codes: np.ndarray, config: dict[str, Any], unknown: Any,
                    previous: PreparedMap | None) -> None:
        """Plan over nav2 cost codes: the blocked grid as traversal_costs makes it, a from_costmap Planner."""
        self.codes = codes
        blocked = codes >= 253  # inscribed, lethal, unknown
        if unknown != "blocked":
            blocked &= codes != 255
        self.grid = blocked
        multiplier = config["cost_travel_multiplier"]
        self._model = (codes.shape, self.frame_id, self.gridmap.resolution, self.gridmap.origin, multiplier, unknown)
        if self._attach:
            self.attach_planner(previous)

    def attach_planner(self, previous: PreparedMap | None = None) -> None:
        """Give a map with codes its Planner: ``previous``'s, updated in place, if it fits, else a new one.

        Updating waits for the searches running on that Planner; the node
        passes ``previous`` only when none runs (see ``PlannerNode._install``).
        """
        if previous is not None and previous._model == self._model and previous._planner is not None:
            self._planner = previous._planner
            self._planner.update_costmap(self.codes)  # the same Planner, the new codes
        else:
            multiplier, unknown = self._model[4], self._model[5]
            self._planner = Planner.from_costmap(self.codes, cost_travel_multiplier=multiplier, unknown=unknown)

    @property
    def weighted(self) -> bool:
        return self.codes is not None

    def planner(self) -> Planner:
        if self._planner is None:
            self._planner = Planner(self.grid)
        return self._planner


def static_layer_codes(values: Any, lethal_cost_threshold: int = 100, track_unknown: bool = True) -> np.ndarray:
    """The cost codes nav2's static layer makes of ``OccupancyGrid`` values with ``trinary_costmap`` false.

    Read as unsigned bytes (``-1`` is 255): 255 is unknown (255 with
    ``track_unknown``, else free, 0), 99 inscribed (253), a value at or above
    ``lethal_cost_threshold`` lethal (254), and a value ``v`` below it costs
    ``v / lethal_cost_threshold * 254``, truncated.

    >>> static_layer_codes(np.array([0, 1, 50, 98, 99, 100, -1], np.int8)).tolist()
    [0, 2, 127, 248, 253, 254, 255]
    """
    v = np.asarray(values, dtype=np.int8).view(np.uint8)
    table = np.zeros(256, np.uint8)
    below = np.arange(max(lethal_cost_threshold, 0))
    if lethal_cost_threshold > 0:
        table[below] = (below.astype(np.float64) / lethal_cost_threshold * 254.0).astype(np.uint8)
    table[lethal_cost_threshold:] = 254
    table[99] = 253
    table[255] = 255 if track_unknown else 0
    return table[v]


def prepare_grid(message: OccupancyGrid, config: dict[str, Any], is_costmap: bool = False,
                 previous: PreparedMap | None = None) -> PreparedMap:
    """Read a map message with the ``stage="map"`` parameters of ``config``.

    ``previous``, the map planned on until now, lends its costmap Planner to
    a costmap of the same shape, frame and cost model (see :class:`PreparedMap`).
    """
    return PreparedMap(message, config, is_costmap, previous)


class PlanRefused(Exception):
    """A request that gets no path; the message is the reason logged, ``code`` nav2's error code name."""

    def __init__(self, reason: str, code: str = "UNKNOWN") -> None:
        super().__init__(reason)
        self.code = code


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


def _cells_near(state: PreparedMap, xy: tuple[float, float], cell: tuple[int, int], tolerance: float) -> np.ndarray:
    """The free cells whose centres are at most ``tolerance`` metres from ``xy``, nearest first."""
    k = int(math.ceil(tolerance / state.gridmap.resolution)) + 1
    r0, c0 = cell
    h, w = state.grid.shape
    top, left = max(r0 - k, 0), max(c0 - k, 0)
    free = np.argwhere(~state.grid[top : min(r0 + k + 1, h), left : min(c0 + k + 1, w)]) + (top, left)
    if len(free) == 0:
        return free
    d = np.hypot(*(cell_to_world(state.gridmap, free) - np.asarray(xy)).T)
    order = np.argsort(d, kind="stable")  # ties: row-major order
    return free[order][d[order] <= tolerance + 1e-9]


def nearest_free_cell(
    state: PreparedMap, xy: tuple[float, float], cell: tuple[int, int], tolerance: float
) -> tuple[int, int] | None:
    """The free cell whose centre is nearest to ``xy`` and at most ``tolerance`` metres from it.

    Ties go to the first cell in row-major order; None when no free cell is that close.
    """
    near = _cells_near(state, xy, cell, tolerance)
    return (int(near[0, 0]), int(near[0, 1])) if len(near) else None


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
        target = _nearest_reachable(state, planner, start_cell, goal[0], goal_cell, tolerance, config, options,
                                    cancel)
        if target is None:
            what = reason or f"goal cell {goal_cell} is not reachable from start cell {start_cell}"
            raise PlanRefused(f"{what}, and no free cell is within tolerance {tolerance:g} m that is reachable",
                              "GOAL_OCCUPIED" if reason else "NO_VALID_PATH")
        if log:
            log(f"{reason or f'goal cell {goal_cell} is not reachable'}: planning to cell {target}, "
                f"within tolerance {tolerance:g} m")
        result = search(target)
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
    from .inflation import squared_distance_transform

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
    goal_cell: tuple[int, int], tolerance: float, config: dict[str, Any], options: dict[str, Any],
    cancel: CancelToken | None = None,
) -> tuple[int, int] | None:
    """The free cell reachable from the start nearest to the goal point, within ``tolerance`` (NavFn's).

    One breadth-first search from the start to the nearest candidate: if it
    reaches it, that is the answer; if not, it has expanded every cell
    reachable from the start, and the nearest candidate among them is.
    """
    near = _cells_near(state, goal_xy, goal_cell, tolerance)
    if len(near) == 0:
        return None
    first = (int(near[0, 0]), int(near[0, 1]))
    bounds = {k: options[k] for k in ("max_expansions", "time_limit") if k in options}
    flood = planner.plan(start_cell, first, algorithm="bfs", diagonal=config["diagonal"], record_expanded=True,
                         cancel=cancel, **bounds)
    if flood.found:
        return first
    if flood.status == "cancelled":
        raise PlanRefused(CANCELLED, "UNKNOWN")
    if flood.status != "no_path":
        raise PlanRefused(f"no reachable cell near the goal found within {_LIMIT_REASONS.get(flood.status, '')} "
                          f"({flood.status})", "TIMEOUT")
    reached = np.zeros(state.grid.shape, bool)
    reached[flood.expanded_cells[:, 0], flood.expanded_cells[:, 1]] = True
    inside = reached[near[:, 0], near[:, 1]]
    if not inside.any():
        return None
    best = near[np.argmax(inside)]
    return (int(best[0]), int(best[1]))


def _path_message(
    state: PreparedMap, cells: np.ndarray, goal_orientation: Any, header: Header,
    ends: tuple[tuple[float, float], tuple[float, float] | None] | None = None,
) -> Path:
    """The Path of ``cells`` (cell centres); ``ends`` = (start xy, goal xy or None) puts exact points at its ends."""
    xy = cell_to_world(state.gridmap, cells).reshape(-1, 2)
    if ends is not None:
        start_xy, goal_xy = ends
        if len(xy) == 1 and goal_xy is not None:
            xy = np.array([start_xy, goal_xy], dtype=float)
        else:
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


def _xy_frame(pose: PoseStamped) -> tuple[tuple[float, float], str]:
    return (pose.pose.position.x, pose.pose.position.y), pose.header.frame_id


# --------------------------------------------------------------------------------------------
# The node
# --------------------------------------------------------------------------------------------


class PlannerNode(LifecycleNode):
    """The ``rmb_planner`` lifecycle node; see the module notes for its topics, services, actions and parameters.

    Run it on a :class:`rclpy.executors.MultiThreadedExecutor` (as
    :func:`main` does) so that maps and plans do not wait for each other.
    ``wait_for_map(count, timeout)`` blocks until ``count`` maps have been
    taken in (for tests and tools in the same process); ``map_builds`` counts
    the grids prepared (from a map message or a parameter change).
    """

    def __init__(self, node_name: str = NODE_NAME, **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        try:
            for p in PARAMETERS:
                self.declare_parameter(p.name, p.default, p.descriptor())
        except BaseException:  # a value out of its descriptor's range: not left to the garbage collector
            self.destroy_node()
            raise
        self._config = {p.name: self.get_parameter(p.name).value for p in PARAMETERS}  # replaced whole
        self._state: PreparedMap | None = None
        self._initial_map: OccupancyGrid | None = None
        self._active = False
        self._configured = False
        self._prepare_lock = threading.Lock()  # map and parameter updates, one at a time
        self._maps = threading.Condition()
        self.maps_received = 0
        self.map_builds = 0
        self.planner_builds = 0  # costmap Planners made (a costmap of an unchanged shape updates the last one)
        self._pending: set[str] = set()  # changed map/topic parameters not yet applied
        self._rebuilding = False
        self._robot_pose: PoseWithCovarianceStamped | None = None
        self._entities: list[Any] = []
        self._plan_publishers: list[Any] = []
        self._map_subscription = None
        self._pose_subscription = None
        self._action_servers: list[Any] = []
        # The searches in progress, each with its token: a goal's cancel sets its own, shutdown all.
        self._searches_lock = threading.Lock()
        self._searches: dict[Any, CancelToken] = {}
        self._stopping = False
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._map_group = MutuallyExclusiveCallbackGroup()
        self._plan_group = MutuallyExclusiveCallbackGroup()
        # Applies the map parameters of one set_parameters call after it: the parameter services
        # run in the default (mutually exclusive) group, and so does this.
        self._rebuild_guard = self.create_guard_condition(self._rebuild, callback_group=self.default_callback_group)
        # The initial map (--map) is taken in by the executor too, so a signal is never kept waiting by it.
        self._initial_guard = self.create_guard_condition(self._take_initial, callback_group=self._map_group)
        if self._config["autostart"]:
            reason = check_config(self._config)
            if reason:
                self.destroy_node()  # not left to the garbage collector (see destroy_node)
                raise ValueError(f"{node_name}: bad parameters: {reason}")
            self.trigger_configure()
            self.trigger_activate()

    def destroy_node(self) -> None:
        """Destroy the node and its lifecycle state machine at once.

        rclpy leaves the state machine (which holds the node's handle) to the
        garbage collector; collected later, it finalises the node then, and with
        it the ``/rosout`` logger of any newer node of the same name in this process.
        """
        self._active = False
        self.cancel_searches()
        super().destroy_node()
        machine = getattr(self, "_state_machine", None)
        if machine is not None:
            machine.destroy_when_not_in_use()

    # ---- lifecycle ---------------------------------------------------------------------------

    @property
    def active(self) -> bool:
        return self._active

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        reason = check_config(self._config)
        if reason:
            self.get_logger().error(f"configure failed: bad parameters: {reason}")
            return TransitionCallbackReturn.FAILURE
        config = self._config
        names = ("make_plan", "~/make_plan") if config["legacy_names"] else ("~/make_plan",)
        for name in names:
            self._entities.append(self.create_service(GetPlan, name, self._on_make_plan, qos_profile=SERVICE_QOS,
                                                      callback_group=self._plan_group))
        topics = ("plan", "~/plan") if config["legacy_names"] else ("~/plan",)
        self._plan_publishers = [self.create_lifecycle_publisher(Path, t, 1) for t in topics]
        self._subscribe(config)
        if ComputePathToPose is not None:
            from rclpy.action import ActionServer

            for kind, name, execute in ((ComputePathToPose, "compute_path_to_pose", self._execute_to_pose),
                                        (ComputePathThroughPoses, "compute_path_through_poses",
                                         self._execute_through_poses)):
                self._action_servers.append(ActionServer(
                    self, kind, name, execute, goal_callback=self._on_goal, cancel_callback=self._on_cancel,
                    callback_group=self._plan_group, goal_service_qos_profile=SERVICE_QOS,
                    result_service_qos_profile=SERVICE_QOS, cancel_service_qos_profile=SERVICE_QOS))
        self._configured = True
        if self._initial_map is not None and self._state is None:
            self._initial_guard.trigger()
        actions = "compute_path_to_pose, compute_path_through_poses" if self._action_servers else (
            "no actions (nav2_msgs is not importable)")
        source = config["costmap_topic"] or "map"
        self.get_logger().info(
            f"configured: map on {self.resolve_topic_name(source)}, service "
            f"{', '.join(self.resolve_service_name(n) for n in names)}, {actions}, algorithm {config['algorithm']}"
            + ("; smoothing over costs keeps the planned path's clearance" if config["smooth"] and (
                config["costmap"] or config["costmap_topic"]) else ""))
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = True
        self.get_logger().info("active: serving")
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        self.get_logger().info("inactive: requests are refused until activated")
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.cancel_searches(stop=False)
        self._teardown()
        self.get_logger().info("cleaned up: map freed, services and subscriptions gone")
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        self.cancel_searches()
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def _teardown(self) -> None:
        for server in self._action_servers:
            server.destroy()
        for entity in self._entities:
            self.destroy_service(entity)
        for pub in self._plan_publishers:
            self.destroy_lifecycle_publisher(pub)
        self._action_servers, self._entities, self._plan_publishers = [], [], []
        self._unsubscribe()
        self._configured = False
        self._state = None

    def _subscribe(self, config: dict[str, Any]) -> None:
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if config["map_qos"] == "transient_local"
                         else DurabilityPolicy.VOLATILE)
        if config["costmap_topic"]:
            self._map_subscription = self.create_subscription(
                OccupancyGrid, config["costmap_topic"], self._on_costmap, qos, callback_group=self._map_group)
        else:
            self._map_subscription = self.create_subscription(
                OccupancyGrid, "map", self._on_map, qos, callback_group=self._map_group)
        if ComputePathToPose is not None and config["pose_topic"]:
            self._pose_subscription = self.create_subscription(
                PoseWithCovarianceStamped, config["pose_topic"], self._on_pose, 1, callback_group=self._map_group)

    def _unsubscribe(self) -> None:
        for sub in (self._map_subscription, self._pose_subscription):
            if sub is not None:
                self.destroy_subscription(sub)
        self._map_subscription = self._pose_subscription = None

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        self._robot_pose = msg

    # ---- parameters --------------------------------------------------------------------------

    def set_parameters_atomically(self, parameter_list: Sequence[Any]) -> SetParametersResult:
        """rclpy's, refusing an undeclared name with the name (rclpy's own message lists none)."""
        unknown = [p.name for p in parameter_list if not self.has_parameter(p.name)]
        if unknown:
            raise ParameterNotDeclaredException(unknown)
        return super().set_parameters_atomically(parameter_list)

    def _check_parameters(self, params: Sequence[Any]) -> SetParametersResult:
        proposed = dict(self._config)
        proposed.update({p.name: p.value for p in params if p.name in _BY_NAME})
        reason = check_config(proposed)
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply_parameters(self, params: Sequence[Any]) -> None:
        changed = [p.name for p in params if p.name in _BY_NAME]
        if not changed:
            return
        with self._prepare_lock:
            config = dict(self._config)
            config.update({name: self.get_parameter(name).value for name in changed})
            self._config = config
            staged = {n for n in changed if _BY_NAME[n].stage in ("map", "topic")}
            if staged and self._configured:
                with self._maps:
                    self._pending |= staged
                self._rebuild_guard.trigger()
        self.get_logger().info("parameters set: " + ", ".join(f"{n}={self._config[n]!r}" for n in changed))

    def _rebuild(self) -> None:
        """One rebuild for every map/topic parameter changed since the last one."""
        with self._prepare_lock:
            with self._maps:
                pending, self._pending = self._pending, set()
                self._rebuilding = True
            if not pending:
                with self._maps:
                    self._rebuilding = False
                return
            try:
                if any(_BY_NAME[n].stage == "topic" for n in pending) and self._configured:
                    self._unsubscribe()
                    self._state = None
                    self._subscribe(self._config)
                elif self._state is not None:
                    self._install(self._state.message, self._config, self._state.is_costmap)
            finally:
                with self._maps:
                    self._rebuilding = False
                    self._maps.notify_all()

    def _wait_for_parameters(self, timeout: float = 60.0) -> None:
        with self._maps:
            self._maps.wait_for(lambda: not self._pending and not self._rebuilding, timeout)

    # ---- map ---------------------------------------------------------------------------------

    def _on_map(self, msg: OccupancyGrid) -> None:
        self._take_in(msg, is_costmap=False)

    def _on_costmap(self, msg: OccupancyGrid) -> None:
        self._take_in(msg, is_costmap=True)

    def set_initial_map(self, msg: OccupancyGrid) -> None:
        """Plan on ``msg`` until a map arrives (taken in by the executor once configured)."""
        self._initial_map = msg
        if self._configured:
            self._initial_guard.trigger()

    def _take_initial(self) -> None:
        if self._initial_map is not None and self._state is None and self._configured:
            self._on_map(self._initial_map)

    @property
    def busy(self) -> bool:
        """Is a map being taken in (or the grid rebuilt) now?"""
        return self._prepare_lock.locked()

    def _take_in(self, msg: OccupancyGrid, is_costmap: bool) -> None:
        t0 = time.perf_counter()
        try:
            with self._prepare_lock:
                self._install(msg, self._config, is_costmap)
        except (ValueError, TypeError) as exc:
            self.get_logger().warning(f"{'costmap' if is_costmap else 'map'} ignored, the previous one is kept: {exc}")
            return
        info = msg.info
        self.get_logger().info(
            f"{'costmap' if is_costmap else 'map'} {info.width} x {info.height} cells at {info.resolution:g} m in "
            f"frame {msg.header.frame_id!r} (taken in in {(time.perf_counter() - t0) * 1e3:.1f} ms)"
        )

    def _install(self, msg: OccupancyGrid, config: dict[str, Any], is_costmap: bool = False) -> None:
        state = PreparedMap(msg, config, is_costmap, attach=False)
        previous = self._state if is_costmap else None  # its costmap Planner takes a costmap of its shape ...
        if state.weighted:
            with self._searches_lock:  # ... unless a search runs on it: a new one then, never waiting for it
                state.attach_planner(previous if not self._searches else None)
        self._state = state  # one reference swap: a plan already running keeps the map it read
        with self._maps:
            self.maps_received += 1
            self.map_builds += 1
            if state.weighted and (previous is None or state._planner is not previous._planner):
                self.planner_builds += 1
            self._maps.notify_all()

    def wait_for_map(self, count: int = 1, timeout: float = 30.0) -> bool:
        """True once ``count`` maps have been taken in; False after ``timeout`` seconds."""
        with self._maps:
            return self._maps.wait_for(lambda: self.maps_received >= count, timeout)

    # ---- plans -------------------------------------------------------------------------------

    def cancel_searches(self, stop: bool = True) -> int:
        """Cancel every search in progress (each returns within 1024 expansions); how many were running.

        With ``stop`` (shutdown), searches that start afterwards are cancelled at once too.
        """
        with self._searches_lock:
            self._stopping = self._stopping or stop
            tokens = list(self._searches.values())
        for token in tokens:
            token.cancel()
        return len(tokens)

    def _search_token(self, key: Any) -> CancelToken:
        token = CancelToken()
        with self._searches_lock:
            if self._stopping:
                token.cancel()
            self._searches[key] = token
        return token

    def _search_done(self, key: Any) -> None:
        with self._searches_lock:
            self._searches.pop(key, None)

    def _ready(self) -> tuple[PreparedMap, dict[str, Any]]:
        if not self._active:
            raise PlanRefused(f"{self.get_name()} is not active (lifecycle state "
                              f"{'inactive' if self._configured else 'unconfigured'}): request refused")
        if self._pending or self._rebuilding:
            self._wait_for_parameters()
        state, config = self._state, self._config  # this request's map and options, whatever arrives meanwhile
        if state is None:
            source = config["costmap_topic"] or "map"
            raise PlanRefused(f"no valid map: no {'costmap' if config['costmap_topic'] else 'map'} received yet on "
                              f"{self.resolve_topic_name(source)}")
        return state, config

    def _publish(self, path: Path) -> None:
        for pub in self._plan_publishers:
            if pub.get_subscription_count():  # a Path costs ~3 µs a pose to send
                pub.publish(path)

    def _on_make_plan(self, request: GetPlan.Request, response: GetPlan.Response) -> GetPlan.Response:
        try:
            response.plan = self.make_plan(request.start, request.goal, request.tolerance)
            self._publish(response.plan)
        except PlanRefused as exc:
            self.get_logger().warning(f"make_plan: {exc} [{exc.code}]; answering an empty path")
            response.plan = self._empty_path()
        except Exception as exc:  # noqa: BLE001 - a request never takes the node down
            self.get_logger().error(f"make_plan failed: {type(exc).__name__}: {exc}; answering an empty path")
            response.plan = self._empty_path()
        return response

    def _empty_path(self) -> Path:
        state = self._state
        return Path(header=Header(stamp=self.get_clock().now().to_msg(), frame_id=state.frame_id if state else ""))

    def make_plan(self, start: PoseStamped, goal: PoseStamped, tolerance: float = 0.0) -> Path:
        """Plan from ``start`` to ``goal`` on the current map; :class:`PlanRefused` says why not."""
        state, config = self._ready()
        if tolerance == 0.0:
            tolerance = config["tolerance"]
        key = object()
        token = self._search_token(key)
        try:
            planned = plan_between(state, config, _xy_frame(start), _xy_frame(goal), tolerance,
                                   log=self.get_logger().info, cancel=token)
        finally:
            self._search_done(key)
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=state.frame_id)
        ends = (planned.start_xy, None if planned.goal_moved else planned.goal_xy) if config["exact_ends"] else None
        return _path_message(state, planned.cells, goal.pose.orientation, header, ends)

    # ---- nav2's actions ----------------------------------------------------------------------

    def _on_goal(self, goal_request: Any) -> Any:
        from rclpy.action import GoalResponse

        if not self._active:
            self.get_logger().warning(f"goal rejected: {self.get_name()} is not active")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_cancel(self, goal_handle: Any) -> Any:
        from rclpy.action import CancelResponse

        with self._searches_lock:
            token = self._searches.get(_goal_key(goal_handle))
        if token is not None:
            token.cancel()  # the search in progress stops at its next checkpoint
        return CancelResponse.ACCEPT

    def _start_of(self, goal: Any) -> PoseStamped:
        if goal.use_start:
            return goal.start
        pose = self._robot_pose
        if pose is None:
            raise PlanRefused(f"use_start is false and no robot pose has arrived on "
                              f"{self.resolve_topic_name(self._config['pose_topic'])} (no tf2 here)", "TF_ERROR")
        start = PoseStamped(header=pose.header)
        start.pose = pose.pose.pose
        return start

    def _planner_of(self, planner_id: str) -> str | None:
        if planner_id in PLANNER_IDS:
            return None
        if planner_id in ALGORITHMS:
            return planner_id
        raise PlanRefused(f"planner_id {planner_id!r} is not one of: {', '.join(repr(p) for p in PLANNER_IDS)} "
                          f"or {', '.join(ALGORITHMS)}", "INVALID_PLANNER")

    def _run_goal(self, goal_handle: Any, kind: Any, goals: Sequence[PoseStamped], through: bool) -> Any:
        result = kind.Result()
        t0 = time.perf_counter()
        request = goal_handle.request
        key = _goal_key(goal_handle)
        token = self._search_token(key)
        if goal_handle.is_cancel_requested:
            token.cancel()  # cancelled between acceptance and now
        try:
            if through and not goals:
                raise PlanRefused("no goals given", "NO_VIAPOINTS_GIVEN")
            state, config = self._ready()
            algorithm = self._planner_of(request.planner_id)
            start = self._start_of(request)
            tolerance = config["tolerance"]
            header = Header(stamp=self.get_clock().now().to_msg(), frame_id=state.frame_id)
            from_xy, poses = _xy_frame(start), []
            for goal in goals:
                planned = plan_between(state, config, from_xy, _xy_frame(goal), tolerance, algorithm,
                                       log=self.get_logger().info, cancel=token)
                ends = (planned.start_xy, None if planned.goal_moved else planned.goal_xy)
                leg = _path_message(state, planned.cells, goal.pose.orientation, header, ends).poses
                poses.extend(leg if not poses else leg[1:])
                from_xy = ((leg[-1].pose.position.x, leg[-1].pose.position.y), state.frame_id)
                if goal_handle.is_cancel_requested:
                    break
            result.path = Path(header=header, poses=poses)
            code = "NONE"
        except PlanRefused as exc:
            code = exc.code
            result.error_msg = str(exc)
        except Exception as exc:  # noqa: BLE001 - a goal never takes the node down
            code, result.error_msg = "UNKNOWN", f"{type(exc).__name__}: {exc}"
        finally:
            self._search_done(key)
        elapsed = time.perf_counter() - t0
        result.planning_time.sec = int(elapsed)
        result.planning_time.nanosec = int((elapsed - int(elapsed)) * 1e9)
        if through:
            result.last_reached_index = kind.Result.ALL_GOALS if code == "NONE" else -1
        if goal_handle.is_cancel_requested:
            result.path = Path()
            result.error_code, result.error_msg = kind.Result.UNKNOWN, "cancelled"
            goal_handle.canceled()
            self.get_logger().info("goal cancelled")
            return result
        result.error_code = getattr(kind.Result, code)
        if code == "NONE":
            self._publish(result.path)
            goal_handle.succeed()
        else:
            self.get_logger().warning(f"{'compute_path_through_poses' if through else 'compute_path_to_pose'}: "
                                      f"{result.error_msg} [{code}]")
            goal_handle.abort()
        return result

    def _execute_to_pose(self, goal_handle: Any) -> Any:
        return self._run_goal(goal_handle, ComputePathToPose, [goal_handle.request.goal], through=False)

    def _execute_through_poses(self, goal_handle: Any) -> Any:
        return self._run_goal(goal_handle, ComputePathThroughPoses, list(goal_handle.request.goals.goals),
                              through=True)


def _goal_key(goal_handle: Any) -> bytes:
    return bytes(goal_handle.goal_id.uuid)


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


def main(ros_args: Sequence[str] = (), threads: int = 3, map_file: str | None = None, frame_id: str = "map") -> int:
    """Run the node until Ctrl-C or SIGTERM; ``ros_args`` are what follows ``--ros-args``.

    ``map_file`` (anything :func:`rmbcore.load_map` reads) is planned on until
    a map arrives on ``map``, for machines without a map_server. A signal
    stops the node within half a second, even during a map's ingestion (the
    process then exits without waiting for it).
    """
    initial = None
    if map_file is not None:
        from .maps import load_map

        initial = occupancy_grid_message(load_map(map_file), frame_id)  # unknown cells stay -1
    argv = ["rmbcore", "--ros-args", *ros_args] if ros_args else ["rmbcore"]
    # Our own SIGINT/SIGTERM handling: the executor spins in a thread and the main thread waits
    # for a signal, so a signal always stops the node (rclpy's handlers could leave the
    # main thread asleep in the middleware's wait now and then).
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        try:
            node = PlannerNode()
        except (ValueError, TypeError, ParameterException, NameValidationException) as exc:
            print(f"rmbcore ros-planner: error: {exc}", file=sys.stderr)
            return 2
        if initial is not None:
            initial.header.stamp = node.get_clock().now().to_msg()
            node.set_initial_map(initial)
        executor = MultiThreadedExecutor(num_threads=threads)
        executor.add_node(node)
        spinner = threading.Thread(target=executor.spin, name="rmb_planner executor", daemon=True)
        spinner.start()
        while spinner.is_alive() and not stop.wait(0.1):
            pass
        node.cancel_searches()  # a plan in progress returns within 1024 expansions
        executor.shutdown(timeout_sec=0.3, wait_for_threads=False)
        deadline = time.monotonic() + 0.3
        while node.busy and time.monotonic() < deadline:
            time.sleep(0.01)
        if node.busy:
            # A map is still being taken in (seconds on a large map): leave without waiting for it.
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(0)
        spinner.join(1)
        node.destroy_node()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        rclpy.try_shutdown()
    return 0
