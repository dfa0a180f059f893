"""The planner options: their defaults, bounds and choices are the registry's rows
(include/rmb/registry.hpp, read through ``rmbcore._core``); :func:`make_options` checks the
values it is given by rmbcore._checks' type rule (docs/design.md §9) and the core's
``Options`` checks the rules between options (docs/design.md §4). A new option is a registry
row, its line in :func:`make_options` and its documentation.
"""

from __future__ import annotations

import math
from typing import Any

from .. import _checks, _core
from .._grid import number_text
from ..errors import InvalidOptionError

__all__ = ["ALGORITHMS", "DIAGONAL_RULES", "HEURISTICS", "MAX_EXPANSIONS", "OPEN_LISTS", "OPTION_MAX",
           "SUCCESSOR_RULES", "make_options"]

# The core's option table (include/rmb/registry.hpp; rmbcore.registry is its public reader):
# every default, bound and choice below comes from it.
_OPTIONS: dict[str, dict[str, Any]] = {row["name"]: row for row in _core.OPTIONS}
_D = {name: row["default"] for name, row in _OPTIONS.items()}

#: The planners of the registry (:mod:`rmbcore.registry`): ``name -> one-line description``.
ALGORITHMS: dict[str, str] = dict(_core.ALGORITHMS)
HEURISTICS: tuple[str, ...] = _OPTIONS["heuristic"]["choices"]
DIAGONAL_RULES: tuple[str, ...] = _OPTIONS["diagonal"]["choices"]
#: RMB's successor rules: ``"paper"`` (the paper's reading, docs/design.md §3) and
#: ``"openings"`` (beyond the paper: doors and corridors without the global fallback).
SUCCESSOR_RULES: tuple[str, ...] = _OPTIONS["successors"]["choices"]
#: The OPEN lists of astar and dijkstra: ``"heap"`` (the binary heap the paper's configurations
#: run), ``"radix"`` (beyond the paper: a radix heap, faster over costmaps), ``"indexed"``
#: (beyond the paper: a binary heap with decrease-key, the heap's results) and ``"auto"`` (the
#: default: over costs the fastest exact search, jps_cost or the cost search; else indexed).

OPEN_LISTS: tuple[str, ...] = _OPTIONS["open_list"]["choices"]

# Validated options by their exact arguments (values and types): the same
# options, planned with again and again, are validated once. Bounded, so odd
# callers cannot grow it without limit.
_OPTIONS_CACHE: dict[tuple[Any, ...], _core.Options] = {}
_OPTIONS_CACHE_SIZE = 256


def make_options(
    *,
    algorithm: str = _D["algorithm"],
    n: int = _D["n"],
    alpha: float = _D["alpha"],
    heuristic: str = _D["heuristic"],
    diagonal: str = _D["diagonal"],
    complete: bool = _D["complete"],
    weight: float = _D["weight"],
    record_expanded: bool = _D["record_expanded"],
    successors: str = _D["successors"],
    max_expansions: int | None = None,
    time_limit: float | None = None,
    open_list: str = _D["open_list"],
    corridor: int = _D["corridor"],
) -> _core.Options:
    """Validate planner options; errors name the value and the allowed ones.

    >>> make_options(algorithm="astar", n=1).algorithm
    'astar'
    >>> make_options(max_expansions=1000).max_expansions
    1000
    """
    values = (algorithm, n, alpha, heuristic, diagonal, complete, weight, record_expanded, successors,
              max_expansions, time_limit, open_list, corridor)
    key = values + tuple(map(type, values))
    try:
        return _OPTIONS_CACHE[key]
    except KeyError:
        pass
    except TypeError:  # an unhashable value; validation names it
        key = None
    options = _validated_options(*values)
    if key is not None and len(_OPTIONS_CACHE) < _OPTIONS_CACHE_SIZE:
        _OPTIONS_CACHE[key] = options
    return options


#: Largest ``alpha`` and ``weight`` (the core's bound: beyond it g and f overflow to infinity on large maps).
OPTION_MAX: float = _OPTIONS["alpha"]["max"]


#: Largest ``max_expansions`` (the core counts expansions in a signed 64-bit integer).
MAX_EXPANSIONS: int = _OPTIONS["max_expansions"]["max"]


def _validated_options(
    algorithm: Any, n: Any, alpha: Any, heuristic: Any, diagonal: Any, complete: Any, weight: Any,
    record_expanded: Any, successors: Any, max_expansions: Any = None, time_limit: Any = None,
    open_list: Any = _D["open_list"], corridor: Any = _D["corridor"],
) -> _core.Options:
    # The defaults and bounds are the registry's; this checks the values it was given. One rule for
    # every option (rmbcore._checks' types): a value of the wrong type is a TypeError (bool is not an
    # integer, "no" is not a bool), a value of the right type out of range an InvalidOptionError; both
    # name the value. The rules between options (open_list 'radix' for astar and dijkstra only,
    # diagonal rules, costs) are the registry's, which the core's Options checks.
    choices = (("algorithm", "algorithm", algorithm, tuple(ALGORITHMS)),
               ("heuristic", "heuristic", heuristic, HEURISTICS),
               ("diagonal", "diagonal rule", diagonal, DIAGONAL_RULES),
               ("successors", "successor rule", successors, SUCCESSOR_RULES),
               ("open_list", "open list", open_list, OPEN_LISTS))
    for name, _, value, allowed in choices:
        if not isinstance(value, str):
            raise TypeError(f"{name} must be a string, one of: {', '.join(allowed)}; got {number_text(value)}")
    for _, what, value, allowed in choices:
        if value not in allowed:
            raise InvalidOptionError(f"unknown {what} {value!r}; expected one of: {', '.join(allowed)}")
    if not _checks.is_integer(corridor):
        raise TypeError(f"corridor must be an integer >= 0 (0: off), got {number_text(corridor)}")
    c_low, c_high = _OPTIONS["corridor"]["min"], _OPTIONS["corridor"]["max"]
    if corridor < c_low or corridor > c_high:
        raise InvalidOptionError(f"corridor must be between {c_low} (off) and {c_high}, got {number_text(corridor)}")
    if not _checks.is_integer(n):
        raise TypeError(f"n (motion block size) must be an integer >= 1, got {number_text(n)}")
    n_low, n_high = _OPTIONS["n"]["min"], _OPTIONS["n"]["max"]
    if n < n_low or n > n_high:
        raise InvalidOptionError(f"n (motion block size) must be between {n_low} and {n_high}, got {number_text(n)}")
    for name, value in (("alpha", alpha), ("weight", weight)):
        low, high = _OPTIONS[name]["min"], _OPTIONS[name]["max"]
        if not _checks.is_number(value):
            raise TypeError(f"{name} must be a number, got {number_text(value)}")
        try:
            number = float(value)
        except OverflowError:  # an int beyond the float range
            number = math.inf
        if not (low <= number <= high):
            raise InvalidOptionError(
                f"{name} must be a finite number between {low:g} and {high:g}, got {number_text(value)}"
            )
    for name, value in (("complete", complete), ("record_expanded", record_expanded)):
        if not _checks.is_flag(value):
            raise TypeError(f"{name} must be True or False, got {number_text(value)}")
    # The bounds of one search: None is no bound (the core's 0).
    expansions = 0
    if max_expansions is not None:
        if not _checks.is_integer(max_expansions):
            raise TypeError(f"max_expansions must be an integer >= 1 or None, got {number_text(max_expansions)}")
        if not 1 <= max_expansions <= MAX_EXPANSIONS:
            raise InvalidOptionError(
                f"max_expansions must be between 1 and {MAX_EXPANSIONS} (None: no bound), "
                f"got {number_text(max_expansions)}"
            )
        expansions = int(max_expansions)
    seconds = 0.0
    if time_limit is not None:
        if not _checks.is_number(time_limit):
            raise TypeError(f"time_limit must be a number of seconds > 0 or None, got {number_text(time_limit)}")
        try:
            seconds = float(time_limit)
        except OverflowError:  # an int beyond the float range: no bound in practice
            seconds = math.inf
        if not seconds > 0.0:
            raise InvalidOptionError(
                f"time_limit must be a number of seconds > 0 (None: no bound), got {number_text(time_limit)}"
            )
    return _core.Options(
        algorithm, int(n), float(alpha), heuristic, diagonal, bool(complete), float(weight), bool(record_expanded),
        successors, expansions, seconds, open_list, int(corridor),
    )
