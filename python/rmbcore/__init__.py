"""rmbcore — fast, trustworthy grid path planning for robots.

Robot motion block (RMB) A* (Kabir et al.), conventional A*, Dijkstra, BFS and
DFS on occupancy grids, with a C++17 core. Coordinates are ``(row, col)``;
non-zero cells are obstacles.

>>> import numpy as np, rmbcore
>>> r = rmbcore.plan(np.zeros((50, 50)), (0, 0), (49, 49), algorithm="rmb", n=3)
>>> r.found, r.path[0].tolist(), r.path[-1].tolist()
(True, [0, 0], [49, 49])
"""

import sys

from . import _compat, registry
from .costmaps import Costmap, TraversalCosts, costmap, inflate, traversal_costs
from .errors import BlockedCellError, InvalidOptionError, OutOfGridError
from .maps import GridMap, from_occupancy_grid, load_map, save_map
from .paper.generators import generate
from .planning import (
    ALGORITHMS,
    DIAGONAL_RULES,
    HEURISTICS,
    OPEN_LISTS,
    CancelToken,
    Planner,
    PlanResult,
    as_grid,
    cell_to_world,
    path_cost,
    plan,
    plan_many,
    plan_world,
    segment_free,
    smooth,
    world_to_cell,
)
from .registry import planners

_compat.install(sys.modules[__name__])  # rmbcore 0.1.0's module paths (rmbcore.costmap, ...), one table

__version__ = "0.1.0"


def __getattr__(name: str):  # matplotlib is heavy: rmbcore.plot_result imports it on first use
    if name == "plot_result":
        from .plot import plot_result

        return plot_result
    raise AttributeError(f"module 'rmbcore' has no attribute {name!r}")


__all__ = [
    "ALGORITHMS",
    "DIAGONAL_RULES",
    "HEURISTICS",
    "OPEN_LISTS",
    "BlockedCellError",
    "CancelToken",
    "Costmap",
    "GridMap",
    "TraversalCosts",
    "costmap",
    "traversal_costs",
    "cell_to_world",
    "from_occupancy_grid",
    "inflate",
    "load_map",
    "plan_world",
    "plot_result",
    "save_map",
    "smooth",
    "world_to_cell",
    "InvalidOptionError",
    "OutOfGridError",
    "PlanResult",
    "Planner",
    "as_grid",
    "generate",
    "path_cost",
    "plan",
    "plan_many",
    "planners",
    "registry",
    "segment_free",
]
