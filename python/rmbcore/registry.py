"""What each planner is and can do, and every option's default and bounds.

This is the core's registry (``include/rmb/registry.hpp``), read once from the
native module: one :class:`PlannerSpec` per planner and one :class:`OptionSpec`
per option. :func:`rmbcore.plan`, the command line, ``select-n`` and the ROS
node take their defaults, bounds and choices from here, and :func:`check`
refuses options a planner cannot plan with, with the same typed errors as
:func:`rmbcore.plan`, before any map is read.

>>> import rmbcore
>>> jps = rmbcore.planners()["jps"]
>>> jps.optimal, jps.diagonal, jps.costs, jps.per_grid_table, jps.options
(True, ('no_corner_cut',), 'refused', True, ('heuristic',))
>>> [name for name, spec in rmbcore.planners().items() if spec.optimal]
['astar', 'dijkstra', 'jps', 'jps_plus', 'jps2', 'jps2_plus', 'jps_cost']
>>> rmbcore.planners()["rmb"].uses("n"), rmbcore.planners()["astar"].uses("n")
(True, False)
>>> n = OPTIONS["n"]
>>> n.kind, n.default, n.min, n.max
('integer', 3, 1, 1000000)
>>> OPTIONS["time_limit"].default, OPTIONS["time_limit"].description   # rmbcore.plan spells "no bound" None
(0.0, 'most seconds one search runs; 0: no bound')
>>> OPTIONS["diagonal"].choices
('no_corner_cut', 'allow', 'never')
>>> check(algorithm="astar", diagonal="allow")          # None: astar plans with that
>>> check(algorithm="jps", diagonal="allow")
Traceback (most recent call last):
    ...
rmbcore._core.InvalidOptionError: jps supports diagonal='no_corner_cut' only, got diagonal='allow'
>>> check(algorithm="jps_plus", has_costs=True)  # doctest: +ELLIPSIS
Traceback (most recent call last):
    ...
rmbcore._core.InvalidOptionError: jps_plus requires uniform costs; plan with astar, dijkstra, ... over a cost grid
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from . import _core

__all__ = ["EVERY_PLANNER_READS", "OPTIONS", "PLANNERS", "RADIX_ALGORITHMS", "OptionSpec", "PlannerSpec", "check",
           "defaults", "planners"]


#: The options every planner reads (a row's ``options`` lists the others it reads): the core's
#: ``every_planner_reads`` (include/rmb/registry.hpp).
EVERY_PLANNER_READS: tuple[str, ...] = tuple(_core.EVERY_PLANNER_READS)
#: The planners that take ``open_list="radix"`` (the core's ``takes_radix``; astar only with weight 1).
RADIX_ALGORITHMS: tuple[str, ...] = tuple(_core.RADIX_ALGORITHMS)


@dataclass(frozen=True)
class PlannerSpec:
    """One planner's row of the registry.

    ``optimal``: returns a shortest path whenever one exists (the least
    weighted cost over cell costs it minimises), under every diagonal rule it
    supports, with ``weight=1``. ``diagonal``: the diagonal rules it supports.
    ``costs``: what it does with cell costs — ``"minimised"`` (searches over
    them), ``"ignored"`` (plans as if there were none) or ``"refused"``
    (raises :class:`~rmbcore.InvalidOptionError`). ``per_grid_table``: it
    builds a table per grid on its first query, which a :class:`~rmbcore.Planner`
    keeps. ``options``: the options it reads beyond those every planner
    reads (:data:`EVERY_PLANNER_READS`).
    """

    name: str
    description: str
    optimal: bool
    diagonal: tuple[str, ...]
    costs: str
    per_grid_table: bool
    options: tuple[str, ...]

    def uses(self, option: str) -> bool:
        """Does this planner read ``option``?"""
        return option in self.options or option in EVERY_PLANNER_READS


@dataclass(frozen=True)
class OptionSpec:
    """One option's row: ``kind`` is ``"choice"``, ``"integer"``, ``"number"``
    or ``"flag"``; ``min`` and ``max`` bound integers and numbers (inclusive,
    ``None`` for the others); ``choices`` lists a choice's values."""

    name: str
    kind: str
    default: Any
    min: Any
    max: Any
    choices: tuple[str, ...]
    description: str


#: The planners by name, in the core's order.
PLANNERS: Mapping[str, PlannerSpec] = MappingProxyType({row["name"]: PlannerSpec(**row) for row in _core.PLANNERS})
#: The options by name, in the core's order.
OPTIONS: Mapping[str, OptionSpec] = MappingProxyType({row["name"]: OptionSpec(**row) for row in _core.OPTIONS})


def planners() -> Mapping[str, PlannerSpec]:
    """The planners by name (read-only): what each one is and can do."""
    return PLANNERS


def defaults() -> dict[str, Any]:
    """Every option's default, by name.

    >>> defaults()["alpha"], defaults()["algorithm"]
    (0.007, 'rmb')
    """
    return {name: spec.default for name, spec in OPTIONS.items()}


def check(*, has_costs: bool = False, **options: Any) -> None:
    """Raise if :func:`rmbcore.plan` would refuse these options; return None if it would plan with them.

    ``options`` are :func:`rmbcore.plan`'s planner options (any omitted take
    their defaults); ``has_costs`` says the grid comes with cell costs. A
    value of the wrong type raises ``TypeError``, one out of its bounds or a
    combination the planner cannot plan with (its diagonal rules, its cost
    support) :class:`~rmbcore.InvalidOptionError`; both name the value.
    """
    from .planning.options import make_options

    _core.check(make_options(**options), bool(has_costs))
