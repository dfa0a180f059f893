"""The robot planning API: plan one query, many queries, cancel, smooth, and plan in world coordinates.

* :mod:`rmbcore.planning.options` — the planner options, checked by the registry's rules;
* :mod:`rmbcore.planning.api` — :func:`plan`, :class:`Planner`, :class:`PlanResult`;
* :mod:`rmbcore.planning.batch` — :func:`plan_many`;
* :mod:`rmbcore.planning.cancel` — :class:`CancelToken`;
* :mod:`rmbcore.planning.smoothing` — :func:`smooth`;
* :mod:`rmbcore.planning.world` — cell <-> world coordinates and :func:`plan_world`.

Map preparation (:mod:`rmbcore.costmaps`) runs first and hands this package a grid
(docs/design.md §1).
"""

from .api import (
    ALGORITHMS,
    DIAGONAL_RULES,
    HEURISTICS,
    OPEN_LISTS,
    Planner,
    PlanResult,
    as_grid,
    path_cost,
    plan,
    segment_free,
)
from .batch import plan_many
from .cancel import CancelToken
from .smoothing import smooth
from .world import WorldPlan, cell_to_world, plan_world, world_to_cell

__all__ = [
    "ALGORITHMS", "DIAGONAL_RULES", "HEURISTICS", "OPEN_LISTS", "CancelToken", "PlanResult", "Planner", "WorldPlan",
    "as_grid", "cell_to_world", "path_cost", "plan", "plan_many", "plan_world", "segment_free", "smooth",
    "world_to_cell",
]
