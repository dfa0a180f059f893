"""The bond nav2's lifecycle manager forms with each node it activates: ``bond/msg/Status`` heartbeats on ``bond``.

As ``nav2_util::LifecycleNode::createBond`` does: on activate, heartbeats
every ``bond_heartbeat_period`` seconds (nav2's name and default, 0.1; 0: no
bond) with the node's name as the bond id, a heartbeat timeout of 4 s and
``active`` true; on deactivate (and cleanup, shutdown) a last status with
``active`` false, and the heartbeats stop. Where ``bond`` is not importable
(the ROS 2 wheels have no bond package) there is no bond, and the manager
needs ``bond_timeout: 0.0``. A mixin of :class:`~.node.PlannerNode`.
"""

from __future__ import annotations

import uuid

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

try:  # on a robot with ROS 2 installed; the tests generate it from its .msg file
    from bond.msg import Status
except ImportError:
    Status = None

HEARTBEAT_TIMEOUT = 4.0  # seconds, nav2's
#: bondcpp's publisher: reliable, volatile, keep last 5.
BOND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


class Bond:
    """Heartbeats while active."""

    def _init_bond(self) -> None:
        self._bond_publisher = self._bond_timer = None
        self._bond_instance = str(uuid.uuid4())

    def _create_bond(self) -> None:
        period = float(self._config["bond_heartbeat_period"])
        if Status is None or period <= 0 or self._bond_publisher is not None:
            return
        self.get_logger().info(f"Creating bond ({self.get_name()}) to lifecycle manager.")
        self._bond_publisher = self.create_publisher(Status, "bond", BOND_QOS)
        self._bond_timer = self.create_timer(period, self._heartbeat)
        self._heartbeat()

    def _heartbeat(self, active: bool = True) -> None:
        if self._bond_publisher is None:
            return
        msg = Status(id=self.get_name(), instance_id=self._bond_instance, active=active,
                     heartbeat_timeout=HEARTBEAT_TIMEOUT, heartbeat_period=float(self._config["bond_heartbeat_period"]))
        msg.header.stamp = self.get_clock().now().to_msg()
        self._bond_publisher.publish(msg)

    def _destroy_bond(self) -> None:
        if self._bond_publisher is None:
            return
        self.get_logger().info(f"Destroying bond ({self.get_name()}) to lifecycle manager.")
        if self._bond_timer is not None:
            self.destroy_timer(self._bond_timer)
        self._heartbeat(active=False)  # the bond is broken, not timed out
        self.destroy_publisher(self._bond_publisher)
        self._bond_publisher = self._bond_timer = None
