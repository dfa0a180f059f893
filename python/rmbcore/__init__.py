"""rmbcore — fast, trustworthy grid path planning for robots.

Robot motion block (RMB) A* (Kabir et al.), conventional A*, Dijkstra, BFS and
DFS on occupancy grids, with a C++17 core. Coordinates are ``(row, col)``;
non-zero cells are obstacles.

>>> import numpy as np, rmbcore
>>> r = rmbcore.plan(np.zeros((50, 50)), (0, 0), (49, 49), algorithm="rmb", n=3)
>>> r.found, r.path[0].tolist(), r.path[-1].tolist()
(True, [0, 0], [49, 49])
"""

from ._planning import (
    ALGORITHMS,
    DIAGONAL_RULES,
    HEURISTICS,
    BlockedCellError,
    InvalidOptionError,
    OutOfGridError,
    Planner,
    PlanResult,
    as_grid,
    path_cost,
    plan,
    segment_free,
)
from .generators import generate

__version__ = "0.1.0"

__all__ = [
    "ALGORITHMS",
    "DIAGONAL_RULES",
    "HEURISTICS",
    "BlockedCellError",
    "InvalidOptionError",
    "OutOfGridError",
    "PlanResult",
    "Planner",
    "as_grid",
    "generate",
    "path_cost",
    "plan",
    "segment_free",
]
