"""A ROS 2 global planner node: ``map`` (or nav2's costmap) in, paths out through GetPlan and nav2's actions.

``rmbcore ros-planner [--ros-args ...]`` runs :class:`~.node.PlannerNode`
(node name ``rmb_planner``). Its topics, services, actions and parameters
are documented in the README's ROS section ("On a ROS 2 robot"). It needs
the ROS 2 wheels (``pip install 'rmbcore[ros]'``); ``import rmbcore`` never
imports this package, and importing this package imports no ROS: its
modules do, as they need it.

- :mod:`.parameters`: the parameters, their descriptors and checks (no ROS);
- :mod:`.messages`: messages to and from maps, cost codes and paths;
- :mod:`.ingest`: a map message made into what the node plans on (no ROS);
- :mod:`.requests`: tolerance, start clearing, smoothing, nav2's error codes (no ROS);
- :mod:`.node`: the lifecycle node, its parameters and ``make_plan``;
- :mod:`.nav2_parameters`: nav2's planner_server section (planner_plugins);
- :mod:`.intake`: the map, costmap and costmap update subscriptions;
- :mod:`.poses`, :mod:`.transforms` (no ROS): tf and the pose topic;
- :mod:`.bond`: nav2's bond heartbeats; :mod:`.qos`: the QoS profiles;
- :mod:`.actions`: nav2's ``compute_path_to_pose``, ``compute_path_through_poses`` and ``is_path_valid``;
- :mod:`.main`: ``rmbcore ros-planner``.
"""

from __future__ import annotations

import importlib
from typing import Any

#: The package's public names and the module of each (imported when first used).
_PUBLIC = {
    "PlannerNode": "node", "NODE_NAME": "node", "MAP_QOS": "qos", "SERVICE_QOS": "qos",
    "PARAMETERS": "parameters", "check_config": "parameters", "search_options": "parameters",
    "occupancy_grid_message": "messages", "gridmap_from_message": "messages",
    "costs_from_costmap_values": "messages", "PreparedMap": "ingest",
    "PlanRefused": "requests", "CANCELLED": "requests", "ERROR_CODES": "requests", "plan_between": "requests",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(f"{__name__}.{_PUBLIC[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
