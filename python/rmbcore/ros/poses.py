"""Where the robot is, and poses in other frames: tf, or a pose topic.

The start of a goal with ``use_start: false`` is the transform
``<map frame> <- robot_base_frame`` (nav2's parameter name and default), as
planner_server reads it; a start or goal in another frame (e.g. ``odom``) is
transformed into the map's frame, as ``Costmap2DROS::transformPoseToGlobalFrame``
does. Where ``tf2_ros`` is importable its Buffer and TransformListener give
the transforms; where it is not (the ROS 2 wheels) the node reads ``/tf`` and
``/tf_static`` (``tf2_msgs/TFMessage``) and composes the chain in 2-D
(:mod:`.transforms`: position and heading, the latest transform of each frame).
The last pose on ``pose_topic`` (``geometry_msgs/PoseWithCovarianceStamped``,
``pose_qos`` transient local by default, so AMCL's latched ``amcl_pose``
arrives) is the start when tf has none. A mixin of :class:`~.node.PlannerNode`.
"""

from __future__ import annotations

import math
from typing import Any

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .messages import yaw_of
from .requests import PlanRefused
from .transforms import Transform2D, TransformTree

try:  # on a robot with ROS 2 installed
    import tf2_ros
except ImportError:
    tf2_ros = None
try:  # a wheel-only install has no tf2_msgs either; the tests generate it from its .msg file
    from tf2_msgs.msg import TFMessage
except ImportError:
    TFMessage = None

#: tf2's listener QoS for /tf (keep last 100, volatile) and /tf_static (keep last 100, transient local).
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _pose_of(t: Transform2D, header: Any) -> PoseStamped:
    pose = PoseStamped(header=header)
    pose.pose.position.x, pose.pose.position.y = float(t.x), float(t.y)
    pose.pose.orientation.z, pose.pose.orientation.w = math.sin(t.yaw / 2), math.cos(t.yaw / 2)
    return pose


class RobotPose:
    """tf (tf2_ros, or /tf and /tf_static) and ``pose_topic``."""

    def _init_poses(self) -> None:
        self._robot_pose: PoseWithCovarianceStamped | None = None
        self._pose_subscriptions: list[Any] = []
        self._tree = TransformTree()
        self._tf_buffer = self._tf_listener = None

    @property
    def tf_source(self) -> str:
        if tf2_ros is not None:
            return "tf2_ros"
        return "/tf and /tf_static, composed in 2-D" if TFMessage is not None else "no tf (tf2_msgs is not importable)"

    def _subscribe_poses(self, config: dict[str, Any]) -> None:
        if tf2_ros is not None:
            self._tf_buffer = tf2_ros.Buffer()
            self._tf_listener = tf2_ros.TransformListener(self._tf_buffer, self, spin_thread=False)
        elif TFMessage is not None:
            for topic, qos in (("/tf", TF_QOS), ("/tf_static", TF_STATIC_QOS)):
                self._pose_subscriptions.append(self.create_subscription(
                    TFMessage, topic, self._on_tf, qos, callback_group=self._map_group))
        if config["pose_topic"]:
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if config["pose_qos"] == "transient_local"
                             else DurabilityPolicy.VOLATILE)
            self._pose_subscriptions.append(self.create_subscription(
                PoseWithCovarianceStamped, config["pose_topic"], self._on_pose, qos, callback_group=self._map_group))

    def _unsubscribe_poses(self) -> None:
        for sub in self._pose_subscriptions:
            self.destroy_subscription(sub)
        self._pose_subscriptions = []
        if self._tf_listener is not None:
            self._tf_listener.unregister()
        self._tf_buffer = self._tf_listener = None

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        self._robot_pose = msg

    def _on_tf(self, msg: Any) -> None:
        for t in msg.transforms:
            tr = t.transform.translation
            self._tree.set(t.header.frame_id, t.child_frame_id, Transform2D(tr.x, tr.y, yaw_of(t.transform.rotation)))

    def lookup(self, target: str, source: str) -> Transform2D:
        """The pose of frame ``source`` in frame ``target`` (latest); ``LookupError`` says why there is none."""
        if self._tf_buffer is not None:
            from rclpy.time import Time

            try:
                t = self._tf_buffer.lookup_transform(target, source, Time())
            except Exception as exc:  # noqa: BLE001 - tf2's LookupException, ConnectivityException, ...
                raise LookupError(str(exc)) from None
            tr = t.transform.translation
            return Transform2D(tr.x, tr.y, yaw_of(t.transform.rotation))
        if TFMessage is None:
            raise LookupError("no tf here: neither tf2_ros nor tf2_msgs is importable")
        return self._tree.lookup(target, source)

    def in_frame(self, pose: PoseStamped, frame: str, what: str) -> PoseStamped:
        """``pose`` in ``frame`` (an empty frame_id is taken as ``frame``); TF_ERROR names the frames and why."""
        source = pose.header.frame_id.lstrip("/")
        if not source or source == frame.lstrip("/"):
            return pose
        try:
            t = self.lookup(frame, source)
        except LookupError as exc:
            raise PlanRefused(f"{what} is in frame {source!r}, the map is in {frame!r}, and there is no transform "
                              f"{frame} <- {source} ({self.tf_source}: {exc})", "TF_ERROR") from None
        p = pose.pose
        moved = t.then(Transform2D(p.position.x, p.position.y, yaw_of(p.orientation)))
        header = type(pose.header)(stamp=pose.header.stamp, frame_id=frame)
        return _pose_of(moved, header)

    def robot_start(self, frame: str) -> PoseStamped:
        """The robot's pose in ``frame``: tf's ``frame <- robot_base_frame``, else the last pose on pose_topic."""
        base = self._config["robot_base_frame"]
        try:
            t = self.lookup(frame, base)
            return _pose_of(t, type(PoseStamped().header)(stamp=self.get_clock().now().to_msg(), frame_id=frame))
        except LookupError as exc:
            why = f"no transform {frame} <- {base} ({self.tf_source}: {exc})"
        pose = self._robot_pose
        topic = self._config["pose_topic"]
        if pose is None:
            heard = f"no pose on {self.resolve_topic_name(topic)}" if topic else "no pose_topic"
            raise PlanRefused(f"use_start is false and the robot's pose is unknown: {why}, and {heard}", "TF_ERROR")
        start = PoseStamped(header=pose.header)
        start.pose = pose.pose.pose
        return self.in_frame(start, frame, "the robot's pose")
