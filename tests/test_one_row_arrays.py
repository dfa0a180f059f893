"""Arrays numpy calls contiguous are taken whatever the stride of a dimension of length 1.

A 1-row array may carry any row stride (a flipped one, as ``from_occupancy_grid`` gives a
1-row ROS map, has a negative one), and a 1-column array any column stride; the core once
refused them as "not row-major".
"""

from __future__ import annotations

import numpy as np
import pytest

import rmbcore
from rmbcore.costmaps.codes import LETHAL_OBSTACLE
from rmbcore.maps import from_occupancy_grid


@pytest.mark.parametrize("flip", ["rows", "cols", "none"])
def test_plans_on_one_row_and_one_column_views(flip: str) -> None:
    row = np.zeros((1, 9), bool)
    col = np.zeros((9, 1), bool)
    row_view, col_view = (row[::-1], col[::-1]) if flip == "rows" else (row[:, ::-1], col[:, ::-1]) \
        if flip == "cols" else (row, col)
    assert rmbcore.plan(row_view, (0, 0), (0, 8), algorithm="astar").cost == 8
    assert rmbcore.plan(col_view, (0, 0), (8, 0), algorithm="astar").cost == 8
    costs = np.full((1, 9), 2, np.float32)[::-1]
    assert rmbcore.plan(row_view, (0, 0), (0, 8), algorithm="astar", costs=costs).weighted_cost == 16


def test_costmap_of_a_one_row_ros_map() -> None:
    grid_map = from_occupancy_grid(np.array([0, 0, 100, 0, 0, 0, 0, 0, 0], np.int8), 9, 1)
    layers = rmbcore.costmap(grid_map, inscribed_radius=0, inflation_radius=1, cost_scaling_factor=1)
    assert int((layers.values == LETHAL_OBSTACLE).sum()) == 1
    planner = rmbcore.Planner.from_costmap(np.zeros((1, 9), np.uint8)[::-1])
    assert planner.plan((0, 0), (0, 8), algorithm="astar").found


def test_a_program_sigint_handler_that_does_not_raise_leaves_the_search_whole() -> None:
    """Ctrl-C stops a search only for Python's default handler (KeyboardInterrupt); a handler of
    the program's own runs after the search, which ends as it would have."""
    import os
    import signal
    import threading

    heard: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: heard.append(signum))
    try:
        timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        grid = np.zeros((1500, 1500), bool)
        result = rmbcore.plan(grid, (0, 0), (1499, 1499), algorithm="dijkstra", open_list="heap")
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert heard == [signal.SIGINT]
    assert result.status == "found"
