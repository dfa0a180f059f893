"""Out-of-range coordinates in every entry point: a typed error naming the value as given.

``plan``, ``Planner.plan`` (over a grid and over a costmap), ``Planner.update_costmap``'s origin,
``plan_many`` and the world coordinates of ``world_to_cell`` / ``plan_world``: a cell beyond the grid
(beyond int32 and int64 included) is an ``OutOfGridError`` whose message holds the value the caller
gave (never a clamped 2147483647 nor pybind's "incompatible function arguments"); a value that is not
an integer is a ``TypeError``.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

import rmbcore
from rmbcore.errors import OutOfGridError
from rmbcore.planning.world import world_to_cell

FAR = [2**31, 2**32 + 3, 2**40, 2**63 - 1, 2**63, 2**64 - 1, 2**64, 2**70, -(2**31) - 1, -(2**63) - 1, -(2**70),
       10**30, np.int64(2**62), np.uint64(2**64 - 1), 1e20, -1e20]
NOT_INTEGERS = [2.5, float("nan"), float("inf"), "7", None, 1j]
SHAPE = (5, 6)


def _given(value) -> str:
    return str(int(value))


def _assert_names(info: pytest.ExceptionInfo, text: str) -> None:
    message = str(info.value)
    assert "incompatible function arguments" not in message, message
    assert re.search(rf"(?<!\d){re.escape(text)}(?!\d)", message), (text, message)


def _planners():
    grid = np.zeros(SHAPE, bool)
    codes = np.zeros(SHAPE, np.uint8)
    return {
        "plan": lambda s, g: rmbcore.plan(grid, s, g),
        "plan with robot_radius": lambda s, g: rmbcore.plan(grid, s, g, robot_radius=0.5),
        "Planner.plan": rmbcore.Planner(grid).plan,
        "Planner.plan over costs": rmbcore.Planner(grid, np.ones(SHAPE)).plan,
        "costmap Planner.plan": rmbcore.Planner.from_costmap(codes).plan,
        "plan_many": lambda s, g: rmbcore.plan_many(grid, [s], [g]),
        "plan_many, an array": lambda s, g: rmbcore.plan_many(grid, np.array([s], dtype=object), [g]),
    }


@pytest.mark.parametrize("name", list(_planners()))
@pytest.mark.parametrize("value", FAR, ids=repr)
def test_a_cell_beyond_the_grid_is_named_as_given(name, value) -> None:
    planner = _planners()[name]
    for start, goal, what in (((value, 0), (0, 0), "start"), ((0, 0), (1, value), "goal")):
        with pytest.raises(OutOfGridError) as info:
            planner(start, goal)
        _assert_names(info, _given(value))
        assert what in str(info.value)
        if abs(int(value)) != 2**31 - 1:
            assert "2147483647" not in str(info.value)


@pytest.mark.parametrize("name", ["plan", "Planner.plan", "costmap Planner.plan", "plan_many"])
@pytest.mark.parametrize("value", NOT_INTEGERS, ids=repr)
def test_a_cell_that_is_not_an_integer_is_a_type_error(name, value) -> None:
    with pytest.raises(TypeError) as info:
        _planners()[name]((value, 0), (0, 0))
    assert "incompatible function arguments" not in str(info.value)
    assert "start" in str(info.value)


def test_a_costmap_planner_checks_its_cells_as_a_grid_planner_does() -> None:
    # Same messages, with no grid array behind the costmap Planner.
    grid, codes = np.zeros(SHAPE, bool), np.zeros(SHAPE, np.uint8)
    for cell in ((5, 0), (0, 6), (-1, 0), (0, -1)):
        with pytest.raises(OutOfGridError) as a:
            rmbcore.Planner(grid).plan(cell, (0, 0))
        with pytest.raises(OutOfGridError) as b:
            rmbcore.Planner.from_costmap(codes).plan(cell, (0, 0))
        assert str(a.value) == str(b.value)


@pytest.mark.parametrize("value", FAR + [6, -1], ids=repr)
def test_an_update_window_origin_outside_the_costmap_is_named_as_given(value) -> None:
    planner = rmbcore.Planner.from_costmap(np.zeros(SHAPE, np.uint8))
    window = np.zeros((1, 1), np.uint8)
    for origin in ((value, 0), (0, value)):
        with pytest.raises(OutOfGridError) as info:
            planner.update_costmap(window, origin=origin)
        _assert_names(info, _given(value))
        assert "origin" in str(info.value)
    for value in NOT_INTEGERS:
        with pytest.raises(TypeError, match="origin"):
            planner.update_costmap(window, origin=(value, 0))
    planner.update_costmap(window, origin=(4, 5))  # the last cell: fits


@pytest.mark.parametrize("x, text", [(1e300, "1e+300"), (-1e300, "-1e+300"), (2.0**63, "9.223372036854776e+18"),
                                     (12345678.9, "12345678.9"), (10**400, "an integer of 400+ digits"),
                                     (7, "7"), (-0.1, "-0.1")], ids=repr)
def test_a_world_point_outside_the_map_is_named_as_given(x, text) -> None:
    gridmap = rmbcore.GridMap(np.zeros(SHAPE, bool), resolution=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "invalid value encountered in cast" on the way
        with pytest.raises(OutOfGridError) as info:
            world_to_cell(gridmap, (x, 0.1))
        _assert_names(info, f"x {text}")
        with pytest.raises(OutOfGridError) as info:
            rmbcore.plan_world(gridmap, (0.1, 0.1), (0.1, x))
        _assert_names(info, f"y {text}")
        if isinstance(x, int) and abs(x) > 10**308:  # beyond float: no cell to give, checked or not
            with pytest.raises(OutOfGridError):
                world_to_cell(gridmap, [(x, 0.1)], check=False)
            return
        far = world_to_cell(gridmap, [(x, 0.1)], check=False)  # unchecked: a cell outside, not a wrapped one
        assert not (0 <= far[0, 1] < SHAPE[1])


@pytest.mark.parametrize("value", FAR, ids=repr)
def test_segment_free_with_an_end_beyond_the_grid_is_false(value) -> None:
    from rmbcore import segment_free

    grid = np.zeros(SHAPE, bool)
    assert segment_free(grid, (value, 0), (0, 0)) is False
    assert segment_free(grid, (0, 0), (0, value)) is False
    assert segment_free(grid, (0, 0), (4, 5)) is True
