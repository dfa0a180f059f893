"""A ROS 2 global planner node: ``map`` in, the ``make_plan`` service and ``plan`` out.

``rmbcore ros-planner [--ros-args ...]`` runs :class:`PlannerNode` (node name
``rmb_planner``). It needs the ROS 2 wheels (``pip install 'rmbcore[ros]'``);
``import rmbcore`` never imports this module or ROS.

Interfaces (names are relative, so ``--ros-args -r __ns:=/robot1`` or
``-r map:=/slam/map`` work as usual):

* ``map`` (``nav_msgs/msg/OccupancyGrid``) in, with map_server's QoS: reliable,
  transient local, depth 1. The data is viewed with ``np.frombuffer`` and read
  by :func:`rmbcore.from_occupancy_grid`, so the frame conventions of
  :mod:`rmbcore.maps` hold: cell ``(row, col)`` has map index ``(col, height -
  1 - row)`` and its centre is ``origin + (index + 0.5) * resolution``. A new
  map replaces the old one at once; a plan already running finishes on the map
  it started with.
* ``make_plan`` (``nav_msgs/srv/GetPlan``): start and goal poses in the map's
  frame (an empty ``frame_id`` is taken as the map's), metres. A goal on an
  obstacle (or within ``robot_radius`` of one) moves to the nearest free cell
  centre within ``tolerance`` metres, as NavFn does. The answer has a pose at
  every waypoint (``path_poses:=waypoints``) or every traversed cell
  (``cells``): cell centres in metres, each pose facing the next one, the last
  one keeping the goal's orientation, stamped now in the map's frame. Any
  request that cannot be planned (no map yet, another frame, start or goal
  outside the map or blocked, no path) gets an empty path and a warning that
  names the reason: GetPlan has no error field. Requests queue up (reliable,
  keep-all, :data:`SERVICE_QOS`): a burst is answered in full, none dropped.
  A client with many requests in flight should hold its replies too (a
  keep-all QoS): the default keep-last 10 on its side can drop replies.
* ``plan`` (``nav_msgs/msg/Path``): every path found, for RViz.

Parameters (:data:`PARAMETERS`, declared with descriptors and ranges, changed
at runtime through the ROS parameter services; a bad value or combination is
refused with the reason): the planner options of :func:`rmbcore.plan`
(``algorithm``, ``n``, ``alpha``, ``diagonal``, ``heuristic``), the robot's
``robot_radius`` in metres (:func:`rmbcore.inflate`), ``unknown``
(``blocked``/``free``: what ``-1`` cells are), ``smooth``
(:func:`rmbcore.smooth`), ``path_poses``, and the costmap: ``costmap`` (plan
over nav2-style inflation costs, :func:`rmbcore.costmap`; ``robot_radius`` is
then its inscribed radius), ``inflation_radius`` (metres),
``cost_scaling_factor`` (per metre) and ``cost_travel_multiplier``.

Planning runs in its own callback group with the GIL released, the map
subscription in another, on a multi-threaded executor: a large map arriving
does not wait for a plan, and a plan does not wait for a map.
"""

from __future__ import annotations

import array
import math
import signal
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from nav_msgs.srv import GetPlan
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Header

from ._planning import ALGORITHMS, DIAGONAL_RULES, HEURISTICS, Planner, plan
from .costmap import costmap, traversal_costs
from .errors import BlockedCellError, OutOfGridError
from .geometry import cell_to_world, inflate, world_to_cell
from .maps import UNKNOWN_POLICIES, GridMap, from_occupancy_grid, to_occupancy_grid
from .smooth import smooth as smooth_path

NODE_NAME = "rmb_planner"

#: map_server's (and slam_toolbox's) QoS for ``map``: late joiners get the last map.
MAP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: The planning services' QoS: reliable and keep-all, so a burst of requests queues up
#: instead of overwriting the oldest ones (a keep-last history of the default depth 10
#: drops every request past the tenth still waiting, unanswered and unlogged).
SERVICE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

PATH_POSES = ("waypoints", "cells")


@dataclass(frozen=True)
class Parameter:
    """One node parameter: its default, what it means and the values it takes.

    ``stage`` says when a change takes effect: ``"search"`` options are read
    by every request; ``"map"`` options change the grid the node plans on
    (inflation, unknown cells), which is prepared again from the last map
    message when they change.
    """

    name: str
    default: Any
    description: str
    stage: str = "search"
    choices: tuple[str, ...] = ()
    int_range: tuple[int, int] | None = None
    float_range: tuple[float, float] | None = None

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(name=self.name, description=self.description)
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
#: the prepared grid, then read in :func:`prepare_grid`).
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("algorithm", "rmb", "planner (rmbcore.ALGORITHMS)", choices=tuple(ALGORITHMS)),
    Parameter("n", 3, "motion block size of RMB A* (cells)", int_range=(1, 1000)),
    Parameter("alpha", 0.007, "adaptive-cost weight of RMB A*", float_range=(0.0, 10.0)),
    Parameter("diagonal", "no_corner_cut", "diagonal move rule", choices=DIAGONAL_RULES),
    Parameter("heuristic", "euclidean", "A* heuristic", choices=HEURISTICS),
    Parameter(
        "robot_radius", 0.0, "robot radius in metres: obstacles grow by it", stage="map", float_range=(0.0, 100.0)
    ),
    Parameter("unknown", "blocked", "what unknown (-1) map cells are", stage="map", choices=UNKNOWN_POLICIES),
    Parameter("smooth", False, "shortcut the path's waypoints by line of sight (rmbcore.smooth)"),
    # nav2-style costmap (rmbcore.costmap): inflation costs that keep paths off walls.
    Parameter("costmap", False, "plan over a costmap of the map: inflation costs keep paths off walls", stage="map"),
    Parameter("inflation_radius", 0.55, "costmap: cells farther than this (metres) from obstacles cost nothing extra",
              stage="map", float_range=(0.0, 100.0)),
    Parameter("cost_scaling_factor", 10.0, "costmap: decay of the inflation cost per metre (nav2's default 10)",
              stage="map", float_range=(0.0, 1000.0)),
    Parameter("cost_travel_multiplier", 2.0, "costmap: a cell of code c costs 1 + m * c / 252 to enter",
              stage="map", float_range=(0.0, 100.0)),
    Parameter("path_poses", "waypoints", "a pose per path waypoint or per traversed cell", choices=PATH_POSES),
)
_BY_NAME = {p.name: p for p in PARAMETERS}
_SEARCH_OPTIONS = ("algorithm", "n", "alpha", "diagonal", "heuristic")
_TWO_CELLS = np.zeros((1, 2), dtype=bool)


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
        costs = np.ones(_TWO_CELLS.shape, np.float32) if config["costmap"] else None
        plan(_TWO_CELLS, (0, 0), (0, 1), costs=costs, **{k: config[k] for k in _SEARCH_OPTIONS})
    except (ValueError, TypeError) as exc:
        return str(exc)
    return None


# --------------------------------------------------------------------------------------------
# Messages <-> GridMap
# --------------------------------------------------------------------------------------------


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def gridmap_from_message(msg: OccupancyGrid, *, unknown: str = "blocked", threshold: int = 65) -> GridMap:
    """The :class:`~rmbcore.GridMap` of an ``OccupancyGrid`` message (no per-cell Python loop).

    The origin's yaw is taken from its quaternion, the resolution (a float32
    in the message) is read as its shortest decimal (0.05, not 0.0500000007). Malformed data raises
    :class:`~rmbcore.errors.InvalidOptionError` naming the value.
    """
    info = msg.info
    data = np.frombuffer(msg.data, dtype=np.int8)
    origin = (info.origin.position.x, info.origin.position.y, _yaw(info.origin.orientation))
    # The message's resolution is a float32 (0.05 arrives as 0.0500000007); its shortest decimal
    # is the value the map's YAML gave, so cells here are those rmbcore.load_map gives.
    resolution = float(str(np.float32(info.resolution)))
    return from_occupancy_grid(
        data, int(info.width), int(info.height), resolution=resolution, origin=origin,
        threshold=threshold, unknown=unknown, source=f"OccupancyGrid in frame {msg.header.frame_id!r}",
    )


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
    """One map as the node plans on it; never changed once made, replaced whole.

    ``gridmap`` is the map as received (``unknown`` policy applied), ``grid``
    the bool grid searched (``gridmap`` grown by ``robot_radius``). The
    search buffers (16 bytes per cell) are made on the first plan, by the
    planning callback group alone.
    """

    def __init__(self, message: OccupancyGrid, config: dict[str, Any]) -> None:
        self.message = message
        self.frame_id = message.header.frame_id
        self.gridmap = gridmap_from_message(message, unknown=config["unknown"])
        radius = config["robot_radius"]
        self.robot_radius = radius
        self.costs: np.ndarray | None = None
        if config["costmap"]:
            # The robot's radius is the costmap's inscribed radius (253, blocked), as in nav2.
            codes = costmap(self.gridmap, inscribed_radius=radius,
                            inflation_radius=max(config["inflation_radius"], radius),
                            cost_scaling_factor=config["cost_scaling_factor"])
            self.grid, self.costs = traversal_costs(
                codes, cost_travel_multiplier=config["cost_travel_multiplier"], unknown=config["unknown"])
        else:
            self.grid = inflate(self.gridmap, radius) if radius > 0 else self.gridmap.occupancy
        self._planner: Planner | None = None

    def planner(self) -> Planner:
        if self._planner is None:
            self._planner = Planner(self.grid, costs=self.costs)
        return self._planner


def prepare_grid(message: OccupancyGrid, config: dict[str, Any]) -> PreparedMap:
    """Read a map message with the ``stage="map"`` parameters of ``config``."""
    return PreparedMap(message, config)


class PlanRefused(Exception):
    """A request that gets an empty path; the message is the reason logged."""


def _cell_of(state: PreparedMap, pose: PoseStamped, what: str) -> tuple[tuple[float, float], tuple[int, int]]:
    frame = pose.header.frame_id
    if frame and frame != state.frame_id:
        raise PlanRefused(f"{what} is in frame {frame!r}, the map is in {state.frame_id!r}")
    xy = (pose.pose.position.x, pose.pose.position.y)
    try:
        return xy, world_to_cell(state.gridmap, xy)
    except (OutOfGridError, ValueError) as exc:
        raise PlanRefused(f"{what}: {exc}") from None


def _blocked_reason(state: PreparedMap, cell: tuple[int, int], xy: tuple[float, float], what: str) -> str | None:
    where = f"{what} (x {xy[0]:g}, y {xy[1]:g}) m, cell {cell},"
    if state.gridmap.occupancy[cell]:
        unknown = state.gridmap.unknown is not None and state.gridmap.unknown[cell]
        return f"{where} is {'unknown (unknown:=blocked)' if unknown else 'an obstacle'}"
    if state.grid[cell]:
        return f"{where} is within robot_radius {state.robot_radius:g} m of an obstacle" + (
            " (inscribed in the costmap)" if state.costs is not None else "")
    return None


def nearest_free_cell(
    state: PreparedMap, xy: tuple[float, float], cell: tuple[int, int], tolerance: float
) -> tuple[int, int] | None:
    """The free cell whose centre is nearest to ``xy`` and at most ``tolerance`` metres from it.

    NavFn's goal tolerance: a blocked goal moves there. Ties go to the first
    cell in row-major order; None when no free cell is that close.
    """
    k = int(math.ceil(tolerance / state.gridmap.resolution)) + 1
    r0, c0 = cell
    h, w = state.grid.shape
    top, left = max(r0 - k, 0), max(c0 - k, 0)
    free = np.argwhere(~state.grid[top : min(r0 + k + 1, h), left : min(c0 + k + 1, w)]) + (top, left)
    if len(free) == 0:
        return None
    d = np.hypot(*(cell_to_world(state.gridmap, free) - np.asarray(xy)).T)
    best = int(np.argmin(d))
    return (int(free[best, 0]), int(free[best, 1])) if d[best] <= tolerance + 1e-9 else None


def _path_message(
    state: PreparedMap, cells: np.ndarray, goal_orientation: Any, header: Header
) -> Path:
    xy = cell_to_world(state.gridmap, cells)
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


# --------------------------------------------------------------------------------------------
# The node
# --------------------------------------------------------------------------------------------


class PlannerNode(Node):
    """The ``rmb_planner`` node; see the module notes for its topics, service and parameters.

    Run it on a :class:`rclpy.executors.MultiThreadedExecutor` (as
    :func:`main` does) so that maps and plans do not wait for each other.
    ``wait_for_map(count, timeout)`` blocks until ``count`` maps have been
    taken in (for tests and tools in the same process).
    """

    def __init__(self, node_name: str = NODE_NAME, **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        for p in PARAMETERS:
            self.declare_parameter(p.name, p.default, p.descriptor())
        config = {p.name: self.get_parameter(p.name).value for p in PARAMETERS}
        reason = check_config(config)
        if reason:
            raise ValueError(f"{node_name}: bad parameters: {reason}")
        self._config = config  # replaced whole, never changed in place
        self._state: PreparedMap | None = None
        self._prepare_lock = threading.Lock()  # map and parameter updates, one at a time
        self._maps = threading.Condition()
        self.maps_received = 0
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._map_group = MutuallyExclusiveCallbackGroup()
        self._plan_group = MutuallyExclusiveCallbackGroup()
        self.create_subscription(OccupancyGrid, "map", self._on_map, MAP_QOS, callback_group=self._map_group)
        self.create_service(GetPlan, "make_plan", self._on_make_plan, qos_profile=SERVICE_QOS,
                            callback_group=self._plan_group)
        self._plan_publisher = self.create_publisher(Path, "plan", 1)
        self.get_logger().info(
            f"ready: map on {self.resolve_topic_name('map')}, service {self.resolve_service_name('make_plan')}, "
            f"algorithm {config['algorithm']}"
        )

    # ---- parameters --------------------------------------------------------------------------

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
            if self._state is not None and any(_BY_NAME[n].stage == "map" for n in changed):
                self._install(self._state.message, config)
        self.get_logger().info("parameters set: " + ", ".join(f"{n}={self._config[n]!r}" for n in changed))

    # ---- map ---------------------------------------------------------------------------------

    def _on_map(self, msg: OccupancyGrid) -> None:
        t0 = time.perf_counter()
        try:
            with self._prepare_lock:
                self._install(msg, self._config)
        except (ValueError, TypeError) as exc:
            self.get_logger().warning(f"map ignored, the previous one is kept: {exc}")
            return
        info = msg.info
        self.get_logger().info(
            f"map {info.width} x {info.height} cells at {info.resolution:g} m in frame {msg.header.frame_id!r} "
            f"(taken in in {(time.perf_counter() - t0) * 1e3:.1f} ms)"
        )

    def _install(self, msg: OccupancyGrid, config: dict[str, Any]) -> None:
        state = prepare_grid(msg, config)
        self._state = state  # one reference swap: a plan already running keeps the map it read
        with self._maps:
            self.maps_received += 1
            self._maps.notify_all()

    def wait_for_map(self, count: int = 1, timeout: float = 30.0) -> bool:
        """True once ``count`` maps have been taken in; False after ``timeout`` seconds."""
        with self._maps:
            return self._maps.wait_for(lambda: self.maps_received >= count, timeout)

    # ---- plans -------------------------------------------------------------------------------

    def _on_make_plan(self, request: GetPlan.Request, response: GetPlan.Response) -> GetPlan.Response:
        try:
            response.plan = self.make_plan(request.start, request.goal, request.tolerance)
            if self._plan_publisher.get_subscription_count():  # a Path costs ~3 µs a pose to send
                self._plan_publisher.publish(response.plan)
        except PlanRefused as exc:
            self.get_logger().warning(f"make_plan: {exc}; answering an empty path")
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
        state, config = self._state, self._config  # this request's map and options, whatever arrives meanwhile
        if state is None:
            raise PlanRefused(f"no map received yet on {self.resolve_topic_name('map')}")
        if not (math.isfinite(tolerance) and tolerance >= 0):
            raise PlanRefused(f"tolerance must be a finite number >= 0 metres, got {tolerance!r}")
        start_xy, start_cell = _cell_of(state, start, "start")
        goal_xy, goal_cell = _cell_of(state, goal, "goal")
        reason = _blocked_reason(state, start_cell, start_xy, "start")
        if reason:
            raise PlanRefused(reason)
        reason = _blocked_reason(state, goal_cell, goal_xy, "goal")
        if reason:
            moved = nearest_free_cell(state, goal_xy, goal_cell, tolerance) if tolerance > 0 else None
            if moved is None:
                raise PlanRefused(f"{reason}, and no free cell is within tolerance {tolerance:g} m")
            self.get_logger().info(f"{reason}: planning to cell {moved}, within tolerance {tolerance:g} m")
            goal_cell = moved
        try:
            result = state.planner().plan(start_cell, goal_cell, **{k: config[k] for k in _SEARCH_OPTIONS})
        except (BlockedCellError, OutOfGridError) as exc:  # checked above; kept for safety
            raise PlanRefused(str(exc)) from None
        if not result.found:
            raise PlanRefused(f"no path from start cell {start_cell} to goal cell {goal_cell} ({result.status})")
        if config["smooth"]:
            result = smooth_path(result, state.grid)
        cells = result.cells() if config["path_poses"] == "cells" else result.path
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=state.frame_id)
        return _path_message(state, cells, goal.pose.orientation, header)


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


def main(ros_args: Sequence[str] = (), threads: int = 3, map_file: str | None = None, frame_id: str = "map") -> int:
    """Run the node until Ctrl-C or SIGTERM; ``ros_args`` are what follows ``--ros-args``.

    ``map_file`` (anything :func:`rmbcore.load_map` reads) is planned on until
    a map arrives on ``map``, for machines without a map_server.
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
            node._on_map(initial)
        executor = MultiThreadedExecutor(num_threads=threads)
        executor.add_node(node)
        spinner = threading.Thread(target=executor.spin, name="rmb_planner executor", daemon=True)
        spinner.start()
        while spinner.is_alive() and not stop.wait(0.5):
            pass
        executor.shutdown(timeout_sec=10)
        spinner.join(10)
        node.destroy_node()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        rclpy.try_shutdown()
    return 0
