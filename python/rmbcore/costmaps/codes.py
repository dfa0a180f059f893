"""nav2's costmap codes and nav2's default costmap parameters: the one place rmbcore writes them.

The codes are nav2_costmap_2d's ``cost_values.hpp`` (docs/design.md §6); the
defaults are those of nav2's ``Costmap2DROS``, ``StaticLayer``,
``InflationLayer`` and Smac's ``cost_travel_multiplier``. Everything else
(:mod:`rmbcore.costmaps`, the plotter, the command line) imports them from here.
"""

from __future__ import annotations

__all__ = [
    "COST_SCALING_FACTOR", "COST_TRAVEL_MULTIPLIER", "FREE_SPACE", "INFLATION_RADIUS",
    "INSCRIBED_INFLATED_OBSTACLE", "INSCRIBED_OBSTACLE_COST_VALUE", "LETHAL_COST_THRESHOLD", "LETHAL_OBSTACLE",
    "MAX_NON_OBSTACLE", "NAV2_DEFAULTS", "NO_INFORMATION", "UNKNOWN_COST_VALUE",
]

#: Free space, the highest inflated code, inscribed, lethal and unknown (``cost_values.hpp``).
FREE_SPACE = 0
MAX_NON_OBSTACLE = 252
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255

#: InflationLayer: ``inflation_radius`` (metres) and ``cost_scaling_factor`` (per metre).
INFLATION_RADIUS = 0.55
COST_SCALING_FACTOR = 10.0
#: Smac planners: a cell of code ``c`` costs ``1 + m * c / 252`` to enter.
COST_TRAVEL_MULTIPLIER = 2.0
#: StaticLayer (``Costmap2DROS`` parameters): map values at or above this are lethal.
LETHAL_COST_THRESHOLD = 100
#: StaticLayer: the map value read as unknown (nav2 declares 0xff; -1 as an OccupancyGrid int8).
UNKNOWN_COST_VALUE = -1
#: StaticLayer: the map value read as inscribed (253).
INSCRIBED_OBSTACLE_COST_VALUE = 99

#: The defaults by nav2's parameter names.
NAV2_DEFAULTS = {
    "inflation_radius": INFLATION_RADIUS,
    "cost_scaling_factor": COST_SCALING_FACTOR,
    "cost_travel_multiplier": COST_TRAVEL_MULTIPLIER,
    "lethal_cost_threshold": LETHAL_COST_THRESHOLD,
    "unknown_cost_value": UNKNOWN_COST_VALUE,
    "inscribed_obstacle_cost_value": INSCRIBED_OBSTACLE_COST_VALUE,
}
