"""Costmaps the way ROS navigation makes them: nav2's codes, its static and inflation layers, Costmap.

One module per concern, each below the next:

* :mod:`rmbcore.costmaps.codes` — nav2's codes (0 free, 1..252 inflated, 253
  inscribed, 254 lethal, 255 unknown) and nav2's default parameters, written once;
* :mod:`rmbcore.costmaps.static_layer` — nav2's ``StaticLayer::interpretValue``
  (:func:`static_layer_codes`), the one static-layer rule;
* :mod:`rmbcore.costmaps.inflation` — the exact distance transform, obstacle
  inflation for a robot's radius, and the start/goal checks of ``robot_radius``;
* :mod:`rmbcore.costmaps.model` — :class:`Costmap`, :func:`costmap` (the layers
  combined), :func:`traversal_costs` (what the planners minimise).

This package builds on :mod:`rmbcore.maps` (a Costmap is a GridMap); maps never
imports it. A Costmap is saved and loaded by :func:`rmbcore.save_map` and
:func:`rmbcore.load_map` (docs/design.md §6).
"""

from .codes import (
    COST_SCALING_FACTOR,
    COST_TRAVEL_MULTIPLIER,
    FREE_SPACE,
    INFLATION_RADIUS,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    NAV2_DEFAULTS,
    NO_INFORMATION,
)
from .inflation import InflatedCellError, distance_transform, inflate, squared_distance_transform
from .model import UNKNOWN_COST_POLICIES, Costmap, TraversalCosts, check_cells, costmap, inflation_cost, traversal_costs
from .static_layer import static_layer_codes, static_layer_table

__all__ = [
    "COST_SCALING_FACTOR", "COST_TRAVEL_MULTIPLIER", "FREE_SPACE", "INFLATION_RADIUS", "INSCRIBED_INFLATED_OBSTACLE",
    "LETHAL_OBSTACLE", "MAX_NON_OBSTACLE", "NAV2_DEFAULTS", "NO_INFORMATION", "UNKNOWN_COST_POLICIES", "Costmap",
    "InflatedCellError", "TraversalCosts", "check_cells", "costmap", "distance_transform", "inflate",
    "inflation_cost", "squared_distance_transform", "static_layer_codes", "static_layer_table", "traversal_costs",
]
