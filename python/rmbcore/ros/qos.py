"""The QoS profiles of the node's map subscription and services."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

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
