"""The ``rmb_planner`` lifecycle node: its lifecycle, parameters, map subscription and ``make_plan`` service.

The topics, services, actions and parameters are documented once, in the
README's ROS section ("On a ROS 2 robot"); nav2's actions are served by
:class:`~.actions.Nav2Actions`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from typing import Any

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from nav_msgs.srv import GetPlan
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import NameValidationException, ParameterNotDeclaredException
from rclpy.expand_topic_name import expand_topic_name
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.validate_full_topic_name import validate_full_topic_name
from std_msgs.msg import Header

from ..planning.cancel import CancelToken
from .actions import Nav2Actions
from .bond import Bond
from .ingest import PreparedMap
from .intake import MapIntake
from .messages import path_message, xy_frame
from .nav2_parameters import Nav2Parameters
from .parameters import BY_NAME, PARAMETERS, check_config
from .poses import RobotPose
from .qos import SERVICE_QOS
from .requests import PlanRefused, plan_between

NODE_NAME = "rmb_planner"

class PlannerNode(Nav2Actions, Nav2Parameters, MapIntake, RobotPose, Bond, LifecycleNode):
    """The ``rmb_planner`` lifecycle node (its topics, services, actions and parameters: the README's ROS section).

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
                default = p.default if p.name != "autostart" else self.get_name() != "planner_server"
                self.declare_parameter(p.name, default, p.descriptor())
            self._plugins = self._declare_plugins()
        except BaseException:  # a value out of its descriptor's range: not left to the garbage collector
            self.destroy_node()
            raise
        self._config = {p.name: self.get_parameter(p.name).value for p in PARAMETERS}  # replaced whole
        self._warn_unknown_parameters()
        self._state: PreparedMap | None = None
        self._initial_map: OccupancyGrid | None = None
        self._active = False
        self._configured = False
        self._prepare_lock = threading.Lock()  # map and parameter updates, one at a time
        self._maps = threading.Condition()
        self.maps_received = 0
        self.map_builds = 0
        self.planner_builds = 0  # costmap Planners made (a costmap of an unchanged shape updates the last one)
        self.updates_applied = self.updates_refused = 0  # costmap_updates windows
        self._awaiting_full = False  # a window did not fit: the next full costmap first
        self._pending: set[str] = set()  # changed map/topic parameters not yet applied
        self._rebuilding = False
        self._entities: list[Any] = []
        self._plan_publishers: list[Any] = []
        self._map_subscription = self._update_subscription = None
        self._init_actions()
        self._init_poses()
        self._init_bond()
        # The searches in progress, each with its token: a goal's cancel sets its own, shutdown all.
        self._searches_lock = threading.Lock()
        self._searches: dict[Any, CancelToken] = {}
        # Goals whose cancel came before their search registered its token (see _on_cancel).
        self._cancelled_early: dict[Any, None] = {}  # insertion-ordered: the oldest go first
        self._stopping = False
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._map_group = MutuallyExclusiveCallbackGroup()
        self._plan_group = MutuallyExclusiveCallbackGroup()
        # Never triggered: the member of the planning group that _hold_plan_group holds it by.
        self._plan_group_holder = self.create_guard_condition(lambda: None, callback_group=self._plan_group)
        # Applies the map parameters of one set_parameters call after it: the parameter services
        # run in the default (mutually exclusive) group, and so does this.
        self._rebuild_guard = self.create_guard_condition(self._rebuild, callback_group=self.default_callback_group)
        # The initial map (--map) is taken in by the executor too, so a signal is never kept waiting by it.
        self._initial_guard = self.create_guard_condition(self._take_initial, callback_group=self._map_group)
        if self._config["autostart"]:
            reason = check_config(self._config, self._topic_error)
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

    def _topic_error(self, name: str) -> str | None:
        """Why ROS refuses the topic name ``name`` for this node (its name and namespace), or None."""
        try:
            validate_full_topic_name(expand_topic_name(name, self.get_name(), self.get_namespace()))
        except (ValueError, NameValidationException) as exc:
            return str(exc).split(", at /")[0].strip()  # rcl's message without its source location
        return None

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        reason = check_config(self._config, self._topic_error)
        if reason:
            self.get_logger().error(f"configure failed: bad parameters: {reason}")
            return TransitionCallbackReturn.FAILURE
        try:
            return self._configure(self._config)
        except Exception as exc:  # noqa: BLE001 - the transition fails with the reason, the node stays up
            self._teardown()
            self.get_logger().error(f"configure failed: {type(exc).__name__}: {exc}")
            return TransitionCallbackReturn.FAILURE

    def _configure(self, config: dict[str, Any]) -> TransitionCallbackReturn:
        names = ("make_plan", "~/make_plan") if config["legacy_names"] else ("~/make_plan",)
        for name in names:
            self._entities.append(self.create_service(GetPlan, name, self._on_make_plan, qos_profile=SERVICE_QOS,
                                                      callback_group=self._plan_group))
        # nav2's planner_server publishes on plan: so does the node under its name, whatever legacy_names.
        topics = ("plan", "~/plan") if config["legacy_names"] or self.get_name() == "planner_server" else ("~/plan",)
        self._plan_publishers = [self.create_lifecycle_publisher(Path, t, 1) for t in topics]
        self._subscribe(config)
        self._create_action_servers()
        self._create_is_path_valid()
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
        self._create_bond()
        self.get_logger().info("active: serving")
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        self._destroy_bond()
        self.cancel_searches(stop=False)  # the searches in progress end cancelled; activate serves again
        self.get_logger().info("inactive: requests are refused until activated")
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._teardown("cleanup", stop=False)
        self.get_logger().info("cleaned up: map freed, services and subscriptions gone")
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        self._teardown("shutdown", stop=True)
        return TransitionCallbackReturn.SUCCESS

    def _teardown(self, why: str = "", stop: bool = True, timeout: float = 30.0) -> None:
        """Cancel the searches, answer the requests in flight, then destroy the services and servers.

        A service's reply is sent by the executor after its callback returns,
        inside the callback group: holding the planning group (no callback of
        it running, none starting) before destroying them means every request
        taken has been answered (cancelled), and none meets a destroyed handle.
        """
        self._destroy_bond()
        running = self.cancel_searches(stop=stop)
        if why and running:
            self.get_logger().info(f"{why}: {running} search(es) cancelled; answering them before the services go")
        held = self._hold_plan_group(timeout)
        try:
            self._destroy_action_servers()
            for entity in self._entities:
                self.destroy_service(entity)
            for pub in self._plan_publishers:
                self.destroy_lifecycle_publisher(pub)
            self._entities, self._plan_publishers = [], []
            self._unsubscribe()
            self._configured = False
            self._state = None
        finally:
            if held:
                self._plan_group.ending_execution(self._plan_group_holder)

    def _hold_plan_group(self, timeout: float) -> bool:
        """Wait until no planning callback runs and no goal executes, and keep new ones from starting."""
        deadline = time.monotonic() + timeout
        while not self._plan_group.beginning_execution(self._plan_group_holder):
            if time.monotonic() > deadline:
                self.get_logger().warning("a request is still being planned; its service goes anyway")
                return False
            time.sleep(0.002)
        while not self._goals_settled() and time.monotonic() < deadline:
            time.sleep(0.002)
        return True

    # ---- parameters --------------------------------------------------------------------------

    def set_parameters_atomically(self, parameter_list: Sequence[Any]) -> SetParametersResult:
        """rclpy's, refusing an undeclared name with the name (rclpy's own message lists none)."""
        unknown = [p.name for p in parameter_list if not self.has_parameter(p.name)]
        if unknown:
            raise ParameterNotDeclaredException(unknown)
        return super().set_parameters_atomically(parameter_list)

    def _check_parameters(self, params: Sequence[Any]) -> SetParametersResult:
        proposed = dict(self._config)
        proposed.update({p.name: p.value for p in params if p.name in BY_NAME})
        reason = check_config(proposed, self._topic_error)
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply_parameters(self, params: Sequence[Any]) -> None:
        changed = [p.name for p in params if p.name in BY_NAME]
        if not changed:
            return
        with self._prepare_lock:
            config = dict(self._config)
            config.update({name: self.get_parameter(name).value for name in changed})
            self._config = config
            staged = {n for n in changed if BY_NAME[n].stage in ("map", "topic")}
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
                if any(BY_NAME[n].stage == "topic" for n in pending) and self._configured:
                    self._unsubscribe()
                    self._state = None
                    self._subscribe(self._config)
                elif self._state is not None:
                    self._install(self._state.message, self._config, self._state.is_costmap)
            except Exception as exc:  # noqa: BLE001 - never out into the executor: the node keeps answering
                self.get_logger().error(f"applying {', '.join(sorted(pending))} failed: {type(exc).__name__}: {exc}")
            finally:
                with self._maps:
                    self._rebuilding = False
                    self._maps.notify_all()

    def _wait_for_parameters(self, timeout: float = 60.0) -> None:
        with self._maps:
            self._maps.wait_for(lambda: not self._pending and not self._rebuilding, timeout)

    # ---- map ---------------------------------------------------------------------------------

    # ---- plans -------------------------------------------------------------------------------

    def cancel_searches(self, stop: bool = True) -> int:
        """Cancel every search in progress (each returns within 1024 expansions); how many were running.

        With ``stop`` (shutdown), searches that start afterwards are cancelled at once too.
        """
        self._drop_waiting()
        with self._searches_lock:
            self._stopping = self._stopping or stop
            tokens = list(self._searches.values())
        for token in tokens:
            token.cancel()
        return len(tokens)

    def _search_token(self, key: Any) -> CancelToken:
        token = CancelToken()
        with self._searches_lock:
            if self._stopping or key in self._cancelled_early:
                token.cancel()
            self._searches[key] = token
        return token

    def _search_done(self, key: Any) -> None:
        with self._searches_lock:
            self._searches.pop(key, None)
            self._cancelled_early.pop(key, None)

    def _ready(self) -> tuple[PreparedMap, dict[str, Any]]:
        if not self._active:
            raise PlanRefused(f"{self.get_name()} is not active (lifecycle state "
                              f"{'inactive' if self._configured else 'unconfigured'}): request refused")
        if self._pending or self._rebuilding:
            self._wait_for_parameters()
        if self._state is None and self._config["costmap_update_timeout"] > 0:  # nav2's: wait for the costmap
            self.wait_for(lambda: self._state is not None, self._config["costmap_update_timeout"])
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
        start, goal = self.in_frame(start, state.frame_id, "start"), self.in_frame(goal, state.frame_id, "goal")
        if tolerance == 0.0:
            tolerance = config["tolerance"]
        key = object()
        token = self._search_token(key)
        try:
            planned = plan_between(state, config, xy_frame(start), xy_frame(goal), tolerance,
                                   log=self.get_logger().info, cancel=token)
        finally:
            self._search_done(key)
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=state.frame_id)
        goal_xy = None if planned.goal_moved else planned.goal_xy
        ends = ((planned.start_xy, goal_xy) if config["exact_ends"] else
                (None, goal_xy) if config["exact_goal"] and goal_xy is not None else None)
        return path_message(state.gridmap, planned.cells, goal.pose.orientation, header, ends)

    # ---- nav2's actions ----------------------------------------------------------------------
