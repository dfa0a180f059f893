"""nav2's planner actions, ``compute_path_to_pose`` and ``compute_path_through_poses``, as planner_server.

A mixin of :class:`~.node.PlannerNode`: the servers are made on configure
when ``nav2_msgs`` is importable (on a robot with nav2; the tests generate
it from nav2's ``.action`` files).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from std_msgs.msg import Header

from .messages import path_message, xy_frame
from .qos import SERVICE_QOS
from .requests import PlanRefused, first_invalid_pose, plan_between

try:  # on a robot with nav2 installed; tests generate the interface from its .action definitions
    from nav2_msgs.action import ComputePathThroughPoses, ComputePathToPose
except ImportError:
    ComputePathToPose = ComputePathThroughPoses = None
try:
    from nav2_msgs.srv import IsPathValid
except ImportError:
    IsPathValid = None


class Nav2Actions:
    """The action servers and their goals' cancels."""

    def _init_actions(self) -> None:
        self._action_servers: list[Any] = []
        self._is_path_valid = None
        self._goals_running = 0
        self._slots: dict[str, dict[str, Any]] = {}  # per action: the goal running and the one waiting
        self.goals_preempted = 0  # goal executions in progress (they run outside the callback group)

    def _create_action_servers(self) -> None:
        if ComputePathToPose is None:
            return
        from rclpy.action import ActionServer

        for kind, name, execute in ((ComputePathToPose, "compute_path_to_pose", self._execute_to_pose),
                                    (ComputePathThroughPoses, "compute_path_through_poses",
                                     self._execute_through_poses)):
            self._slots[name] = {"running": None, "pending": None, "kind": kind}
            self._action_servers.append(ActionServer(
                self, kind, name, execute, goal_callback=self._on_goal, cancel_callback=self._on_cancel,
                handle_accepted_callback=functools.partial(self._on_accepted, name, kind),
                callback_group=self._plan_group, goal_service_qos_profile=SERVICE_QOS,
                result_service_qos_profile=SERVICE_QOS, cancel_service_qos_profile=SERVICE_QOS))

    # ---- preemption, as nav2's SimpleActionServer: one goal runs, one waits; a newer one replaces it ----

    def _on_accepted(self, name: str, kind: Any, goal_handle: Any) -> None:
        with self._searches_lock:
            slot = self._slots.setdefault(name, {"running": None, "pending": None, "kind": kind})
            if slot["running"] is None:
                slot["running"], dropped, run = goal_handle, None, goal_handle
            else:
                dropped, slot["pending"], run = slot["pending"], goal_handle, None
        if dropped is not None:
            dropped.execute(functools.partial(self._drop, kind))
        if run is not None:
            run.execute()

    def _drop(self, kind: Any, goal_handle: Any) -> Any:
        """A waiting goal a newer one replaced: aborted with an empty result, as nav2's server terminates it."""
        result = kind.Result()
        if hasattr(result, "error_msg"):
            result.error_msg = "preempted by a newer goal"
        self.goals_preempted += 1
        self.get_logger().info(f"goal {_goal_key(goal_handle).hex()[:8]}: preempted by a newer goal")
        goal_handle.abort()
        return result

    def _drop_waiting(self) -> None:
        """End the waiting goals (deactivate, cleanup, shutdown), as a newer goal would."""
        with self._searches_lock:
            waiting = [(s["pending"], s["kind"]) for s in self._slots.values() if s["pending"] is not None]
            for s in self._slots.values():
                s["pending"] = None
        for goal_handle, kind in waiting:
            goal_handle.execute(functools.partial(self._drop, kind))

    def _next_goal(self, goal_handle: Any) -> None:
        """The running goal of its action has ended: the waiting one (if any) runs."""
        with self._searches_lock:
            slot = next((s for s in self._slots.values() if s["running"] is goal_handle), None)
            if slot is None:
                return
            slot["running"], slot["pending"] = slot["pending"], None
            run = slot["running"]
        if run is not None:
            run.execute()

    def _goals_settled(self) -> bool:
        """No goal executing, and every goal's result set (so a result request already made is answered)."""
        return self._goals_running == 0 and all(
            f.done() for server in self._action_servers for f in getattr(server, "_result_futures", {}).values())

    def _destroy_action_servers(self) -> None:
        for server in self._action_servers:
            server.destroy()
        self._action_servers = []
        if self._is_path_valid is not None:
            self.destroy_service(self._is_path_valid)
        self._is_path_valid = None

    def _create_is_path_valid(self) -> None:
        if IsPathValid is not None:
            self._is_path_valid = self.create_service(IsPathValid, "is_path_valid", self._on_is_path_valid,
                                                      qos_profile=SERVICE_QOS, callback_group=self._plan_group)

    def _on_is_path_valid(self, request: Any, response: Any) -> Any:
        """nav2's is_path_valid: the path from the pose nearest the robot on, checked on the current map.

        Fields a release lacks take their Kilted defaults (``max_cost`` 254,
        ``consider_unknown_as_obstacle`` false). Without a map the path is
        invalid; without the robot's pose the check starts at the first pose
        (planner_server then answers valid without checking).
        """
        response.is_valid = False
        if hasattr(response, "success"):
            response.success = True
        try:
            state, _ = self._ready()
            poses = list(request.path.poses)
            if not poses:
                return response
            frame = request.path.header.frame_id
            moved = [self.in_frame(p if p.header.frame_id or not frame else _with_frame(p, frame), state.frame_id,
                                   "a path pose") for p in poses]
            xy = np.array([(p.pose.position.x, p.pose.position.y) for p in moved], float)
            first = 0
            try:
                robot = self.robot_start(state.frame_id).pose.position
                first = int(np.argmin(np.hypot(xy[:, 0] - robot.x, xy[:, 1] - robot.y)))
            except PlanRefused:
                pass
            bad = first_invalid_pose(state, xy, first, int(getattr(request, "max_cost", 254)),
                                     bool(getattr(request, "consider_unknown_as_obstacle", False)))
            response.is_valid = bad is None
            response.invalid_pose_indices = [] if bad is None else [bad]
        except PlanRefused as exc:
            if hasattr(response, "success"):
                response.success = False
            self.get_logger().warning(f"is_path_valid: {exc} [{exc.code}]; answering invalid")
        return response

    def _on_goal(self, goal_request: Any) -> Any:
        from rclpy.action import GoalResponse

        if not self._active:
            self.get_logger().warning(f"goal rejected: {self.get_name()} is not active")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_cancel(self, goal_handle: Any) -> Any:
        from rclpy.action import CancelResponse

        key = _goal_key(goal_handle)
        waiting = None
        with self._searches_lock:
            for slot in self._slots.values():  # a waiting goal runs now, and ends at once (cancelled)
                if slot["pending"] is goal_handle:
                    waiting, slot["pending"] = goal_handle, None
            token = self._searches.get(key)
            if token is None:
                # The goal's execution has not registered its token yet (and may read
                # is_cancel_requested before this cancel is recorded on the handle):
                # _search_token cancels the token it makes for this goal.
                self._cancelled_early[key] = None
                while len(self._cancelled_early) > 1024:  # cancels of goals that had already ended
                    del self._cancelled_early[next(iter(self._cancelled_early))]
        if token is not None:
            token.cancel()  # the search in progress stops at its next checkpoint
        if waiting is not None:
            waiting.execute()
        return CancelResponse.ACCEPT

    def _run_goal(self, goal_handle: Any, kind: Any, goals: Sequence[PoseStamped], through: bool) -> Any:
        result = kind.Result()
        t0 = time.perf_counter()
        request = goal_handle.request
        key = _goal_key(goal_handle)
        token = self._search_token(key)
        if goal_handle.is_cancel_requested:
            token.cancel()  # cancelled between acceptance and now
        message = ""
        try:
            if through and not goals:
                raise PlanRefused("no goals given", "NO_VIAPOINTS_GIVEN")
            state, config = self._ready()
            config = {**config, **self.request_overrides(request.planner_id)}  # planner_plugins' or an algorithm
            start = request.start if request.use_start else self.robot_start(state.frame_id)
            start = self.in_frame(start, state.frame_id, "start")
            tolerance = config["tolerance"]
            header = Header(stamp=self.get_clock().now().to_msg(), frame_id=state.frame_id)
            from_xy, poses = xy_frame(start), []
            for goal in goals:
                goal = self.in_frame(goal, state.frame_id, "goal")
                planned = plan_between(state, config, from_xy, xy_frame(goal), tolerance,
                                       log=self.get_logger().info, cancel=token)
                ends = (planned.start_xy, None if planned.goal_moved else planned.goal_xy)
                leg = path_message(state.gridmap, planned.cells, goal.pose.orientation, header, ends).poses
                poses.extend(leg if not poses else leg[1:])
                from_xy = ((leg[-1].pose.position.x, leg[-1].pose.position.y), state.frame_id)
                if goal_handle.is_cancel_requested:
                    break
            result.path = Path(header=header, poses=poses)
            code = "NONE"
        except PlanRefused as exc:
            code, message = exc.code, str(exc)
        except Exception as exc:  # noqa: BLE001 - a goal never takes the node down
            code, message = "UNKNOWN", f"{type(exc).__name__}: {exc}"
        finally:
            self._search_done(key)
        elapsed = time.perf_counter() - t0
        result.planning_time.sec = int(elapsed)
        result.planning_time.nanosec = int((elapsed - int(elapsed)) * 1e9)
        if through:
            if hasattr(result, "last_reached_index"):  # nav2 main's
                result.last_reached_index = kind.Result.ALL_GOALS if code == "NONE" else -1
        if goal_handle.is_cancel_requested:
            result.path = Path()
            _report(result, kind, "UNKNOWN", "cancelled")
            goal_handle.canceled()
            self.get_logger().info("goal cancelled")
            return result
        _report(result, kind, code, message)
        if code == "NONE":
            self._publish(result.path)
            goal_handle.succeed()
            rate = self._config["expected_planner_frequency"]
            if rate > 0 and elapsed > 1.0 / rate:  # planner_server's warning
                self.get_logger().warning(f"Planner loop missed its desired rate of {rate:.4f} Hz. Current loop "
                                          f"rate is {1.0 / elapsed:.4f} Hz")
        else:
            self.get_logger().warning(f"{'compute_path_through_poses' if through else 'compute_path_to_pose'}: "
                                      f"{message} [{code}]")
            goal_handle.abort()
        return result

    def _execute_to_pose(self, goal_handle: Any) -> Any:
        return self._counted(goal_handle, ComputePathToPose, [goal_handle.request.goal], through=False)

    def _execute_through_poses(self, goal_handle: Any) -> Any:
        return self._counted(goal_handle, ComputePathThroughPoses, _goal_list(goal_handle.request.goals), through=True)

    def _counted(self, goal_handle: Any, kind: Any, goals: Sequence[PoseStamped], through: bool) -> Any:
        with self._searches_lock:
            self._goals_running += 1
        try:
            return self._run_goal(goal_handle, kind, goals, through)
        finally:
            with self._searches_lock:
                self._goals_running -= 1
            self._next_goal(goal_handle)


def _goal_list(goals: Any) -> list[PoseStamped]:
    """ComputePathThroughPoses' goals: nav_msgs/Goals (Kilted and later) or PoseStamped[] (Humble, Jazzy)."""
    return list(goals.goals) if hasattr(goals, "goals") else list(goals)


def _report(result: Any, kind: Any, code: str, message: str) -> None:
    """nav2's error code and message, in the fields the release has (Humble's results have neither)."""
    if hasattr(result, "error_code"):
        result.error_code = getattr(kind.Result, code, getattr(kind.Result, "UNKNOWN", 0))
    if hasattr(result, "error_msg"):
        result.error_msg = message


def _with_frame(pose: PoseStamped, frame: str) -> PoseStamped:
    out = PoseStamped(header=type(pose.header)(stamp=pose.header.stamp, frame_id=frame))
    out.pose = pose.pose
    return out


def _goal_key(goal_handle: Any) -> bytes:
    return bytes(goal_handle.goal_id.uuid)

