"""The planner registry (rmbcore.registry, include/rmb/registry.hpp): every row's claims hold.

Each claim a row makes is checked against the planners themselves and an independent oracle
(scipy's shortest paths): optimal planners match it, unsupported diagonal rules and refused costs
raise, ignored costs change nothing, options a planner does not read change nothing, the defaults
are plan()'s, and the bounds are where the errors start.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

import rmbcore
from oracle import optimal_costs, random_costs, random_free_cell, random_grid
from rmbcore import registry
from rmbcore.errors import InvalidOptionError

PLANNERS = registry.PLANNERS
RULES = registry.OPTIONS["diagonal"].choices
# The search bounds: the core's 0 ("no bound") is None in the Python API, which refuses 0.
NONE_IS_NO_BOUND = ("max_expansions", "time_limit")


def _cases(count: int = 6, shape=(24, 31)):
    rng = np.random.default_rng(15)
    for _ in range(count):
        grid = random_grid(rng, shape, 0.25)
        yield grid, random_free_cell(rng, grid), random_free_cell(rng, grid), random_costs(rng, shape)


def test_registry_lists_every_algorithm_once_with_its_description() -> None:
    assert list(PLANNERS) == list(rmbcore.ALGORITHMS)
    assert {name: p.description for name, p in PLANNERS.items()} == rmbcore.ALGORITHMS
    assert rmbcore.planners() is PLANNERS and rmbcore.registry is registry
    assert registry.OPTIONS["algorithm"].choices == tuple(PLANNERS)
    for spec in PLANNERS.values():
        assert spec.diagonal and set(spec.diagonal) <= set(RULES)
        assert spec.costs in ("minimised", "ignored", "refused")
        assert set(spec.options) <= set(registry.OPTIONS)
    assert set(registry.EVERY_PLANNER_READS) <= set(registry.OPTIONS)


def test_defaults_are_plans_and_make_options_defaults() -> None:
    for function in (rmbcore.plan, rmbcore.planning.options.make_options):
        signature = inspect.signature(function).parameters
        for name, spec in registry.OPTIONS.items():
            expected = None if name in NONE_IS_NO_BOUND else spec.default
            assert signature[name].default == expected, (function.__name__, name)
    made = rmbcore.planning.options.make_options()
    assert (made.max_expansions, made.time_limit_s) == (registry.defaults()["max_expansions"],
                                                        registry.defaults()["time_limit"]) == (0, 0.0)
    names = [name for name in registry.OPTIONS if name not in NONE_IS_NO_BOUND]
    assert {name: getattr(made, name) for name in names} == {name: registry.defaults()[name] for name in names}


@pytest.mark.parametrize("name", [n for n, s in registry.OPTIONS.items()
                                  if s.kind in ("integer", "number") and n not in NONE_IS_NO_BOUND])
def test_bounds_are_where_the_errors_start(name: str) -> None:
    spec = registry.OPTIONS[name]
    grid = np.zeros((3, 4), bool)
    for value in (spec.min, spec.max):
        registry.check(**{name: value})
        assert rmbcore.plan(grid, (0, 0), (2, 3), algorithm="rmb", **{name: value}).found
    step = 1 if spec.kind == "integer" else max(1e-9, abs(spec.max) * 1e-9)
    for value in (spec.min - step, spec.max + (step if spec.kind == "integer" else spec.max)):
        with pytest.raises(rmbcore.InvalidOptionError, match=str(value) if spec.kind == "integer" else name):
            registry.check(**{name: value})
        with pytest.raises(rmbcore.InvalidOptionError):
            rmbcore.plan(grid, (0, 0), (2, 3), **{name: value})


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_plans_under_its_rules_and_refuses_the_others(name: str) -> None:
    spec = PLANNERS[name]
    grid = np.zeros((5, 6), bool)
    grid[1:4, 2] = True
    for rule in RULES:
        if rule in spec.diagonal:
            registry.check(algorithm=name, diagonal=rule)
            r = rmbcore.plan(grid, (2, 0), (2, 5), algorithm=name, diagonal=rule)
            assert r.found and r.algorithm == name
        else:
            with pytest.raises(rmbcore.InvalidOptionError, match=f"{name} supports diagonal=.*got diagonal='{rule}'"):
                registry.check(algorithm=name, diagonal=rule)
            with pytest.raises(rmbcore.InvalidOptionError, match=f"got diagonal='{rule}'"):
                rmbcore.plan(grid, (2, 0), (2, 5), algorithm=name, diagonal=rule)


@pytest.mark.parametrize("name", list(PLANNERS))
def test_cost_support_holds(name: str) -> None:
    spec = PLANNERS[name]
    rule = spec.diagonal[0]
    for grid, start, goal, costs in _cases(3):
        if spec.costs == "refused":
            with pytest.raises(rmbcore.InvalidOptionError, match=f"{name} requires uniform costs"):
                registry.check(algorithm=name, has_costs=True)
            with pytest.raises(rmbcore.InvalidOptionError, match="uniform costs"):
                rmbcore.plan(grid, start, goal, algorithm=name, diagonal=rule, costs=costs)
            continue
        registry.check(algorithm=name, has_costs=True)
        plain = rmbcore.plan(grid, start, goal, algorithm=name, diagonal=rule)
        weighted = rmbcore.plan(grid, start, goal, algorithm=name, diagonal=rule, costs=costs)
        assert weighted.found == plain.found
        if spec.costs == "ignored":
            assert np.array_equal(weighted.path, plain.path) and weighted.expanded == plain.expanded
        elif spec.optimal and weighted.found:
            best = optimal_costs(grid, start, rule, costs)[goal]
            assert math.isclose(weighted.weighted_cost, best, rel_tol=1e-5), (name, weighted.weighted_cost, best)


@pytest.mark.parametrize("name", list(PLANNERS))
def test_optimal_means_the_oracles_length_and_the_others_are_never_shorter(name: str) -> None:
    spec = PLANNERS[name]
    for rule in spec.diagonal:
        for grid, start, goal, _ in _cases():
            best = optimal_costs(grid, start, rule)[goal]
            r = rmbcore.plan(grid, start, goal, algorithm=name, diagonal=rule)
            assert r.found == math.isfinite(best)
            if not r.found:
                continue
            if spec.optimal:
                assert math.isclose(r.cost, best, rel_tol=1e-6), (name, rule, start, goal, r.cost, best)
            else:
                assert r.cost >= best - 1e-6


# A value of each option unlike its default (numbers in bounds, choices the other choice).
_OTHER_VALUES = {"n": 5, "alpha": 0.5, "weight": 2.5, "heuristic": "octile", "complete": False, "successors": "paper"}


@pytest.mark.parametrize("name", list(PLANNERS))
def test_options_a_planner_does_not_read_change_nothing(name: str) -> None:
    spec = PLANNERS[name]
    unused = {k: v for k, v in _OTHER_VALUES.items() if not spec.uses(k)}
    used = {k: v for k, v in _OTHER_VALUES.items() if spec.uses(k)}
    changed_by_used = False
    for grid, start, goal, _ in _cases():
        base = rmbcore.plan(grid, start, goal, algorithm=name)
        other = rmbcore.plan(grid, start, goal, algorithm=name, **unused)
        assert np.array_equal(base.path, other.path) and (base.expanded, base.generated, base.checked) == (
            other.expanded, other.generated, other.checked), (name, unused)
        for option, value in used.items():
            alt = rmbcore.plan(grid, start, goal, algorithm=name, **{option: value})
            changed_by_used |= (alt.expanded, alt.generated, alt.checked) != (base.expanded, base.generated,
                                                                              base.checked)
    # The options a row says its planner reads do reach it (one of them changes a search at least).
    assert changed_by_used or not used, name


def test_check_names_the_value_and_the_type() -> None:
    with pytest.raises(rmbcore.InvalidOptionError, match="'walk'"):
        registry.check(algorithm="walk")
    with pytest.raises(TypeError, match="n .*integer"):
        registry.check(n=2.5)
    with pytest.raises(TypeError):
        registry.check(colour="red")


def test_readme_table_is_the_registry() -> None:
    from pathlib import Path

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    rows = {}
    for line in readme.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("| ") and cells[0] in PLANNERS and len(cells) == 6:
            rows[cells[0]] = cells[1:]
    assert set(rows) == set(PLANNERS)
    for name, spec in PLANNERS.items():
        assert rows[name] == ["yes" if spec.optimal else "no", ", ".join(spec.diagonal), spec.costs,
                              "yes" if spec.per_grid_table else "no", ", ".join(spec.options) or "–"], name


def test_the_core_says_which_options_every_planner_reads_and_which_planners_take_radix() -> None:
    assert registry.EVERY_PLANNER_READS == ("algorithm", "diagonal", "record_expanded", "max_expansions", "time_limit")
    assert registry.RADIX_ALGORITHMS == ("astar", "dijkstra")
    grid = np.zeros((3, 3), bool)
    for name, spec in registry.PLANNERS.items():
        assert not set(spec.options) & set(registry.EVERY_PLANNER_READS), name
        diagonal = spec.diagonal[0]
        if name in registry.RADIX_ALGORITHMS:
            assert rmbcore.plan(grid, (0, 0), (2, 2), algorithm=name, open_list="radix", diagonal=diagonal).found
        else:
            with pytest.raises(InvalidOptionError, match=f"open_list='radix' is for astar and dijkstra, not '{name}'"):
                rmbcore.plan(grid, (0, 0), (2, 2), algorithm=name, open_list="radix", diagonal=diagonal)
