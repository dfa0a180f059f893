"""nav2's planner_server parameters, read as a robot's nav2_params.yaml has them.

``planner_plugins`` and each entry's ``NAME.plugin``, ``NAME.tolerance``,
``NAME.use_astar`` and ``NAME.allow_unknown`` (only those the file gives are
declared); a goal's planner_id selects an entry (an empty one: the first).
Parameters the node does not know are warned about by name. A mixin of
:class:`~.node.PlannerNode`.
"""

from __future__ import annotations

from typing import Any

from rclpy.parameter import Parameter as RosParameter

from .parameters import IGNORED_NAV2_PARAMETERS, PLUGIN_FIELDS, plugin_overrides
from .requests import planner_of


class Nav2Parameters:
    """planner_plugins and the unknown-parameter warning."""

    def _declare_plugins(self) -> dict[str, dict[str, Any]]:
        """nav2's ``planner_plugins`` and each one's NAME.plugin, .tolerance, .use_astar, .allow_unknown."""
        plugins = {}
        for name in self.get_parameter("planner_plugins").value or []:
            fields = {}
            for field, default in PLUGIN_FIELDS.items():
                key = f"{name}.{field}"
                if key in self._parameter_overrides:  # only what the robot's file gives: the rest stays ours
                    fields[field] = self.declare_parameter(key, default).value
            plugins[name] = fields
            if fields:
                self.get_logger().info(f"planner_plugins {name}: {fields} (planner_id {name!r}: "
                                       f"{plugin_overrides(fields) or 'the node parameters'})")
            if "allow_unknown" in fields:  # one grid for every plugin: the first one's say
                allow = bool(fields["allow_unknown"])
                self.set_parameters([RosParameter("allow_unknown", value=allow),
                                     RosParameter("unknown", value="free" if allow else "blocked")])
        return plugins

    def _warn_unknown_parameters(self) -> None:
        for name in sorted(self._parameter_overrides):
            if not self.has_parameter(name) and name not in IGNORED_NAV2_PARAMETERS:
                self.get_logger().warning(f"parameter {name!r} is not one of this node's: ignored")

    def request_overrides(self, planner_id: str) -> dict[str, Any]:
        """The parameter values a goal's planner_id selects (a planner_plugins entry's, or an algorithm)."""
        plugins = self._plugins
        if planner_id in plugins or (planner_id == "" and plugins):
            return plugin_overrides(plugins[planner_id or next(iter(plugins))])
        algorithm = planner_of(planner_id)
        return {"algorithm": algorithm} if algorithm else {}
