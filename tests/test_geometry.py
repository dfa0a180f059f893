"""Inflation against scipy's exact distance transform; cell <-> world conventions; planning with a robot radius."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmbcore
from rmbcore import cell_to_world, inflate, plan_world, world_to_cell
from rmbcore.costmaps.inflation import InflatedCellError, nearest_obstacle_distance
from rmbcore.errors import BlockedCellError, InvalidOptionError, OutOfGridError
from rmbcore.maps import GridMap

ndimage = pytest.importorskip("scipy.ndimage")


def oracle_inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """Blocked where the exact Euclidean distance to the nearest blocked cell centre is <= radius."""
    if not blocked.any():
        return blocked.copy()
    return ndimage.distance_transform_edt(~blocked) <= radius_cells + 1e-9


@pytest.mark.parametrize("seed", range(12))
def test_inflate_matches_exact_distance_transform(seed: int) -> None:
    rng = np.random.default_rng(seed)
    shape = tuple(rng.integers(1, 60, size=2))
    blocked = rng.random(shape) < rng.choice([0.002, 0.02, 0.1])
    for radius in (0.0, 0.5, 1.0, 1.5, math.sqrt(2), 2.2, 3.0, 4.7, 7.0):
        assert np.array_equal(inflate(blocked, radius), oracle_inflate(blocked, radius)), (shape, radius)


def test_inflate_in_metres_with_resolution_and_gridmap() -> None:
    rng = np.random.default_rng(3)
    blocked = rng.random((40, 50)) < 0.03
    expected = oracle_inflate(blocked, 0.35 / 0.05)
    assert np.array_equal(inflate(blocked, 0.35, resolution=0.05), expected)
    assert np.array_equal(inflate(GridMap(blocked, resolution=0.05), 0.35), expected)
    with pytest.raises(InvalidOptionError, match="carries its resolution"):
        inflate(GridMap(blocked, resolution=0.05), 0.35, resolution=0.1)
    with pytest.raises(InvalidOptionError, match="-1"):
        inflate(blocked, -1)
    with pytest.raises(TypeError, match="'wide'"):
        inflate(blocked, "wide")


def test_inflate_does_not_modify_its_input() -> None:
    grid = np.zeros((5, 5), np.uint8)
    grid[2, 2] = 1
    before = grid.copy()
    inflate(grid, 2)
    assert np.array_equal(grid, before)


def test_nearest_obstacle_distance() -> None:
    blocked = np.zeros((9, 9), bool)
    blocked[0, 8] = True
    assert nearest_obstacle_distance(blocked, (4, 4), 10) == pytest.approx(math.hypot(4, 4))
    assert nearest_obstacle_distance(blocked, (4, 4), 5) == math.inf


# ------------------------------------------------------------------ coordinates


def test_ros_cell_centre_convention() -> None:
    m = GridMap(np.zeros((3, 5), bool), resolution=0.2, origin=(1.0, -2.0, 0.0))
    # Map index (i, j) = (col, H - 1 - row); centre = origin + (index + 0.5) * resolution.
    for row in range(3):
        for col in range(5):
            i, j = col, 2 - row
            assert cell_to_world(m, (row, col)) == pytest.approx([1.0 + (i + 0.5) * 0.2, -2.0 + (j + 0.5) * 0.2])
    assert world_to_cell(m, (1.0, -2.0)) == (2, 0)  # the origin corner belongs to the bottom-left cell
    assert world_to_cell(m, (1.999, -1.401)) == (0, 4)
    for xy in ((2.0, -1.5), (1.5, -1.4), (0.99, -1.5), (1.5, -2.01)):
        with pytest.raises(OutOfGridError, match="outside the map"):
            world_to_cell(m, xy)
    assert world_to_cell(m, (2.0, -1.7), check=False) == (1, 5)  # one column past the right edge


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, math.pi / 2])
def test_world_cell_round_trip(yaw: float) -> None:
    rng = np.random.default_rng(int(yaw * 100) % 7)
    m = GridMap(np.zeros((17, 23), bool), resolution=0.07, origin=(-3.0, 4.0, yaw))
    cells = np.stack([rng.integers(0, 17, 200), rng.integers(0, 23, 200)], axis=1)
    xy = cell_to_world(m, cells)
    assert np.array_equal(world_to_cell(m, xy), cells)
    # Any point within half a cell of a centre (along the map's own axes) is in that cell.
    c, s = math.cos(yaw), math.sin(yaw)
    jitter = rng.uniform(-0.49, 0.49, size=(200, 2)) * 0.07
    shifted = xy + np.stack([c * jitter[:, 0] - s * jitter[:, 1], s * jitter[:, 0] + c * jitter[:, 1]], axis=1)
    assert np.array_equal(world_to_cell(m, shifted), cells)


def test_quarter_turn_yaw_puts_columns_along_y() -> None:
    m = GridMap(np.zeros((2, 3), bool), resolution=1.0, origin=(0.0, 0.0, math.pi / 2))
    # Unrotated, cell (1, 0) would be centred at (0.5, 0.5); a quarter turn maps (x, y) to (-y, x).
    assert cell_to_world(m, (1, 0)) == pytest.approx([-0.5, 0.5])
    assert cell_to_world(m, (1, 2)) == pytest.approx([-0.5, 2.5])


def test_world_to_cell_bad_points() -> None:
    m = GridMap(np.zeros((2, 2), bool))
    with pytest.raises(InvalidOptionError, match="not finite"):
        world_to_cell(m, (math.nan, 0.0))
    with pytest.raises(TypeError, match="shape"):
        world_to_cell(m, (1.0, 2.0, 3.0))


# ------------------------------------------------------------------ planning with a radius


@pytest.mark.parametrize("seed", range(8))
def test_robot_radius_paths_keep_clearance(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    blocked = rng.random((45, 45)) < 0.04
    radius = float(rng.choice([1.0, 1.5, 2.5]))
    clearance = ndimage.distance_transform_edt(~blocked)
    free = np.argwhere(clearance > radius)
    start, goal = map(tuple, free[rng.choice(len(free), 2, replace=False)])
    for algorithm, n in (("astar", 1), ("rmb", 3), ("rmb", 5)):
        r = rmbcore.plan(blocked, start, goal, algorithm=algorithm, n=n, robot_radius=radius)
        reference = rmbcore.plan(oracle_inflate(blocked, radius), start, goal, algorithm=algorithm, n=n)
        assert r.status == reference.status
        if r.found:
            cells = r.cells()
            assert (clearance[cells[:, 0], cells[:, 1]] > radius).all()


def test_gridmap_radius_is_in_metres() -> None:
    blocked = np.zeros((30, 30), bool)
    blocked[5:25, 15] = True
    m = GridMap(blocked, resolution=0.1)
    in_metres = rmbcore.plan(m, (15, 2), (15, 28), algorithm="astar", robot_radius=0.3)
    in_cells = rmbcore.plan(blocked, (15, 2), (15, 28), algorithm="astar", robot_radius=3)
    assert in_metres.cost == in_cells.cost and np.array_equal(in_metres.path, in_cells.path)
    # The detour must clear the wall's ends by 3 cells.
    assert in_metres.cost > rmbcore.plan(blocked, (15, 2), (15, 28), algorithm="astar").cost


def test_start_or_goal_inside_inflation_is_a_typed_error() -> None:
    blocked = np.zeros((20, 20), bool)
    blocked[10, 10] = True
    with pytest.raises(InflatedCellError) as info:
        rmbcore.plan(blocked, (10, 12), (0, 0), robot_radius=2.5)
    assert isinstance(info.value, BlockedCellError) and isinstance(info.value, ValueError)
    message = str(info.value)
    assert "start (10, 12)" in message and "robot radius 2.5" in message and "2 cells away" in message
    assert info.value.distance == pytest.approx(2.0)
    with pytest.raises(InflatedCellError, match=r"goal \(11, 11\).*0.141 m away"):
        rmbcore.plan(GridMap(blocked, resolution=0.1), (0, 0), (11, 11), robot_radius=0.2)
    # Errors of the original grid still come first.
    with pytest.raises(BlockedCellError, match="is an obstacle"):
        rmbcore.plan(blocked, (10, 10), (0, 0), robot_radius=2)
    with pytest.raises(OutOfGridError):
        rmbcore.plan(blocked, (30, 0), (0, 0), robot_radius=2)
    with pytest.raises(InvalidOptionError, match="robot_radius"):
        rmbcore.plan(blocked, (0, 0), (1, 1), robot_radius=-1.0)


def test_plan_world_returns_metres() -> None:
    blocked = np.zeros((20, 40), bool)
    blocked[3:, 20] = True
    m = GridMap(blocked, resolution=0.05, origin=(-1.0, 2.0, 0.0))
    wp = plan_world(m, (-0.9, 2.1), (0.9, 2.1), robot_radius=0.1, algorithm="astar")
    assert wp.result.found
    assert wp.start_cell == world_to_cell(m, (-0.9, 2.1)) and wp.goal_cell == world_to_cell(m, (0.9, 2.1))
    assert np.allclose(wp.path_xy, cell_to_world(m, wp.result.path))
    length = float(np.hypot(*np.diff(wp.path_xy, axis=0).T).sum())
    assert wp.cost_m == pytest.approx(length)
    assert wp.cost_m == pytest.approx(wp.result.cost * 0.05)
    with pytest.raises(OutOfGridError):
        plan_world(m, (-5.0, 2.1), (0.9, 2.1))
    with pytest.raises(TypeError, match="GridMap"):
        plan_world(blocked, (0, 0), (1, 1))


def test_plan_world_no_path() -> None:
    blocked = np.zeros((10, 10), bool)
    blocked[:, 5] = True
    wp = plan_world(GridMap(blocked), (1.5, 1.5), (8.5, 1.5))
    assert wp.result.status == "no_path" and wp.cost_m == math.inf and wp.path_xy.shape == (0, 2)
