"""The node's parameters: their defaults, descriptors and checks, read from :mod:`rmbcore.registry`.

No ROS import here (the descriptors import ``rcl_interfaces`` when asked for),
so the checks run on plain values, without ROS. What each parameter means is
documented once, in the README's ROS section ("On a ROS 2 robot").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .. import registry
from ..costmaps.codes import NAV2_DEFAULTS as NAV2
from ..maps import UNKNOWN_POLICIES

OPTIONS = registry.OPTIONS
MAP_QOS_CHOICES = ("transient_local", "volatile")
PATH_POSES = ("waypoints", "cells")
#: The parameters that name topics, checked with ROS's name rules (see :func:`check_config`).
TOPIC_PARAMETERS = ("costmap_topic", "pose_topic")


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

    def descriptor(self) -> Any:
        """The ``rcl_interfaces/ParameterDescriptor`` rclpy declares the parameter with."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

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
    Parameter("open_list", OPTIONS["open_list"].default, "astar, dijkstra: the OPEN list (auto: over the "
              "costmap the fastest exact search, jps_cost or the cost search; other planners ignore it)",
              choices=OPTIONS["open_list"].choices),
    Parameter("corridor", OPTIONS["corridor"].default, "rmb: then an optimal search over the cells within this "
              "many of RMB's path (never worse than RMB's path; 0: RMB alone; other planners ignore it)",
              int_range=_registry_int("corridor")),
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
    Parameter("trinary_costmap", NAV2["trinary_costmap"], "map: free, obstacle or unknown by occupied_thresh "
              "(nav2's name and default; false: values below lethal_cost_threshold scaled into costs, as nav2's "
              "static layer)", stage="map"),
    Parameter("lethal_cost_threshold", NAV2["lethal_cost_threshold"], "trinary_costmap false: a map value >= "
              "this is lethal (nav2's name and default)", stage="map", int_range=(0, 100)),
    Parameter("smooth", False, "shortcut the path's waypoints by line of sight (rmbcore.smooth; over costs, "
              "never nearer an obstacle than the planned path)"),
    # nav2-style costmap (rmbcore.costmap): inflation costs that keep paths off walls.
    Parameter("costmap", False, "plan over a costmap of the map: inflation costs keep paths off walls", stage="map"),
    Parameter("inflation_radius", NAV2["inflation_radius"], "costmap: cells farther than this (metres) from "
              "obstacles cost nothing extra (nav2's default)", stage="map", float_range=(0.0, 100.0)),
    Parameter("cost_scaling_factor", NAV2["cost_scaling_factor"], "costmap: decay of the inflation cost per "
              "metre (nav2's default)", stage="map", float_range=(0.0, 1000.0)),
    Parameter("cost_travel_multiplier", NAV2["cost_travel_multiplier"], "costmap: a cell of code c costs "
              "1 + m * c / 252 to enter", stage="map", float_range=(0.0, 100.0)),
    Parameter("path_poses", "waypoints", "a pose per path waypoint or per traversed cell", choices=PATH_POSES),
    Parameter("exact_goal", True, "make_plan: the path ends on the requested goal pose, not its cell's centre, "
              "as ROS's navfn make_plan (unless tolerance moved the goal)"),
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
    Parameter("pose_topic", "amcl_pose", "use_start false: the robot's pose when tf has none "
              "(geometry_msgs/PoseWithCovarianceStamped; empty: tf only)", stage="topic"),
    Parameter("pose_qos", "transient_local", "durability of the pose_topic subscription (transient_local: AMCL's "
              "latched amcl_pose arrives; volatile: a volatile publisher's)", stage="topic", choices=MAP_QOS_CHOICES),
    Parameter("robot_base_frame", "base_link", "use_start false: the robot's frame, looked up in tf from the map's "
              "frame (nav2's name and default)"),
    Parameter("legacy_names", True, "also serve make_plan and publish plan under their relative names "
              "(false: only ~/make_plan and ~/plan)", stage="startup"),
    Parameter("autostart", True, "configure and activate at start (false: wait for a lifecycle manager; the "
              "default is false when the node is named planner_server, as every nav2 node)", stage="startup"),
    # nav2's planner_server parameters, read as a robot's nav2_params.yaml has them.
    Parameter("planner_plugins", ["GridBased"], "nav2's: the planner_id names served; each NAME's NAME.tolerance, "
              "NAME.use_astar (true: astar) and NAME.allow_unknown apply to goals naming it (or the first, for an "
              "empty planner_id); NAME.plugin is read and logged", stage="startup"),
    Parameter("expected_planner_frequency", 1.0, "nav2's: a goal planned slower than this rate (Hz) is warned "
              "about, as planner_server does (0: never)", float_range=(0.0, 1e6)),
    Parameter("bond_heartbeat_period", 0.1, "nav2's: seconds between the bond heartbeats on bond while active "
              "(0: no bond)", stage="startup", float_range=(0.0, 1e6)),
    Parameter("costmap_update_timeout", 1.0, "nav2's: seconds a request waits for the first map or costmap "
              "before it is refused", float_range=(0.0, 1e6)),
)
#: nav2 planner_server parameters read and ignored (they change nothing here), so not warned about.
IGNORED_NAV2_PARAMETERS = ("service_introspection_mode", "use_sim_time", "introspection_mode")
#: What a planner_plugins entry NAME reads: NAME.<field> and its default (NavFn's).
PLUGIN_FIELDS = {"plugin": "nav2_navfn_planner::NavfnPlanner", "tolerance": 0.5, "use_astar": False,
                 "allow_unknown": True}


def plugin_overrides(fields: dict[str, Any]) -> dict[str, Any]:
    """The per-request parameter values a planner_plugins entry gives (its ``tolerance``, ``use_astar``).

    >>> plugin_overrides({"plugin": "nav2_navfn_planner::NavfnPlanner", "tolerance": 0.25, "use_astar": True})
    {'tolerance': 0.25, 'algorithm': 'astar'}
    """
    out: dict[str, Any] = {}
    if "tolerance" in fields:
        out["tolerance"] = float(fields["tolerance"])
    if fields.get("use_astar"):
        out["algorithm"] = "astar"
    return out


BY_NAME = {p.name: p for p in PARAMETERS}
SEARCH_OPTIONS = ("algorithm", "n", "alpha", "diagonal", "heuristic", "open_list", "corridor")
_RADIX_PLANNERS = ("astar", "dijkstra")


def search_options(config: dict[str, Any], algorithm: str | None = None) -> dict[str, Any]:
    """The :func:`rmbcore.plan` options of a parameter set (nav2's bounds mapped onto the core's)."""
    options = {k: config[k] for k in SEARCH_OPTIONS}
    if algorithm:
        options["algorithm"] = algorithm
    if options["algorithm"] not in _RADIX_PLANNERS:
        options.pop("open_list")  # the other planners have one OPEN list each
    if options["algorithm"] != "rmb":
        options.pop("corridor")  # RMB's path is what the corridor follows
    if config.get("max_iterations", 0) > 0:
        options["max_expansions"] = int(config["max_iterations"])
    if config.get("max_planning_time", 0.0) > 0:
        options["time_limit"] = float(config["max_planning_time"])
    return options


def check_config(config: dict[str, Any], topic_error: Callable[[str], str | None] | None = None) -> str | None:
    """Why a full set of parameter values cannot be planned with, or None when it can.

    Ranges and types are rclpy's to check (from the descriptors); this checks
    the choices, and the combination of planner options by planning once on a
    two-cell grid, so the core's own checks decide (e.g. jps needs
    ``diagonal="no_corner_cut"``). ``topic_error(name)`` says why ROS refuses
    a topic name (the node passes ROS's own rules, expanded with its name and
    namespace); without it a name with white space is refused.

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
    for name in TOPIC_PARAMETERS:
        value = config.get(name)
        if not value:
            continue  # empty: off
        why = topic_error(value) if topic_error else ("white space" if any(c.isspace() for c in value) else None)
        if why:
            return f"{name} must be a topic name ROS accepts, got {value!r}: {why}"
    return None
