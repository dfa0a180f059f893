"""Jump Point Search (``algorithm="jps"``, include/rmb/jps.hpp).

JPS is optimal on 8-connected grids without corner cutting. Checked against
independent answers: hand-drawn grids with costs worked out by hand, the
scipy.sparse.csgraph shortest-path oracle on random maps, and the MovingAI
optimal lengths. Every path must be a chain of legal moves whose waypoints
are joined by straight cardinal or diagonal segments.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, movingai_tolerance, optimal_costs, random_free_cell, random_grid, spread
from rmbcore.maps import movingai

SQRT2 = math.sqrt(2.0)


def assert_straight_segments(path: np.ndarray) -> None:
    """Consecutive waypoints lie on one row, column or diagonal."""
    steps = np.diff(np.asarray(path), axis=0)
    for dr, dc in steps:
        assert (dr, dc) != (0, 0), path
        assert dr == 0 or dc == 0 or abs(dr) == abs(dc), f"not a straight segment: {(dr, dc)} in {path}"


def grid_from(text: str) -> np.ndarray:
    rows = [line.strip() for line in text.strip().splitlines()]
    return np.array([[ch == "#" for ch in row] for row in rows], dtype=bool)


# --- hand-drawn -------------------------------------------------------------


def test_open_row_is_one_jump() -> None:
    grid = np.zeros((5, 10), bool)
    r = rmbcore.plan(grid, (2, 0), (2, 9), algorithm="jps")
    assert r.found and r.algorithm == "jps"
    assert r.path.tolist() == [[2, 0], [2, 9]]
    assert r.cost == 9.0
    assert r.expanded == 1  # only the start is expanded; the goal ends the search


def test_goal_settled_on_a_straight_line_ends_the_search() -> None:
    # The goal lies east of the start, a direction the start expands, so the
    # start first looks for it along the octile path (here the row itself):
    # 9 cells stepped onto, the goal reached with g = 9, equal to the start's
    # f = h = 9, so no shorter path can exist and no direction is scanned.
    grid = np.zeros((5, 10), bool)
    r = rmbcore.plan(grid, (2, 0), (2, 9), algorithm="jps")
    assert r.path.tolist() == [[2, 0], [2, 9]]
    assert (r.expanded, r.generated, r.checked) == (1, 2, 9)


def test_goal_in_view_along_an_octile_elbow() -> None:
    # From (0, 0) the goal (3, 7) is seen along 3 diagonal steps to (3, 3),
    # then 4 east: the goal is the start's only successor, the turn a
    # waypoint; 3 + 4 cells checked, cost 3 sqrt 2 + 4.
    grid = np.zeros((6, 9), bool)
    r = rmbcore.plan(grid, (0, 0), (3, 7), algorithm="jps", heuristic="octile")
    assert r.path.tolist() == [[0, 0], [3, 3], [3, 7]]
    assert (r.expanded, r.generated, r.checked) == (1, 2, 7)
    assert r.cost == pytest.approx(3 * SQRT2 + 4)


def test_goal_out_of_view_behind_a_wall_on_the_elbow() -> None:
    # An obstacle on the cardinal run of the octile elbow: the goal is not in
    # view from the start and must be reached through jump points.
    grid = np.zeros((6, 9), bool)
    grid[3, 5] = True
    r = rmbcore.plan(grid, (0, 0), (3, 7), algorithm="jps", heuristic="octile")
    assert r.found and r.expanded > 1
    costs = optimal_costs(grid, (0, 0), "no_corner_cut")
    assert r.cost == pytest.approx(costs[3, 7])
    assert_straight_segments(r.path)
    assert_legal_path(grid, r.cells(), (0, 0), (3, 7), "no_corner_cut")


def test_open_diagonal_is_one_jump() -> None:
    grid = np.zeros((8, 8), bool)
    r = rmbcore.plan(grid, (0, 0), (7, 7), algorithm="jps")
    assert r.path.tolist() == [[0, 0], [7, 7]]
    assert r.cost == pytest.approx(7 * SQRT2)


def test_forced_neighbour_behind_a_corner() -> None:
    # Moving east along row 1, the obstacle at (0, 1) forbids the diagonal
    # (1, 1) -> (0, 2) (no corner cutting), so (1, 2) is a jump point with the
    # forced neighbour (0, 2). Shortest: 4 cardinal moves and 1 diagonal.
    grid = grid_from(
        """
        .#....
        ......
        ......
        """
    )
    r = rmbcore.plan(grid, (1, 0), (0, 5), algorithm="jps")
    assert r.found
    assert r.cost == pytest.approx(4 + SQRT2)
    assert_straight_segments(r.path)
    assert_legal_path(grid, r.cells(), (1, 0), (0, 5), "no_corner_cut")


def test_no_corner_cutting_through_a_diagonal_gap() -> None:
    grid = grid_from(
        """
        .#
        #.
        """
    )
    r = rmbcore.plan(grid, (0, 0), (1, 1), algorithm="jps")
    assert r.status == "no_path" and not r and r.cost == math.inf and len(r.path) == 0


def test_around_a_wall() -> None:
    # A wall in column 4, rows 0..3; the way round passes below it through row 4.
    grid = grid_from(
        """
        ....#....
        ....#....
        ....#....
        ....#....
        .........
        """
    )
    r = rmbcore.plan(grid, (0, 0), (0, 8), algorithm="jps")
    # Down to row 4 and back: 4 diagonals each way would meet at (4, 4);
    # a diagonal may not cut the wall's corner at (3, 4), so: (0,0) -> (3,3)
    # 3 diagonals, (3,3) -> (4,3) 1, (4,3) -> (4,5) 2, (4,5) -> (3,5) 1,
    # (3,5) -> (0,8) 3 diagonals.
    assert r.cost == pytest.approx(6 * SQRT2 + 4)
    assert_straight_segments(r.path)
    assert_legal_path(grid, r.cells(), (0, 0), (0, 8), "no_corner_cut")


def test_start_equals_goal() -> None:
    r = rmbcore.plan(np.zeros((3, 3)), (1, 1), (1, 1), algorithm="jps")
    assert r.found and r.path.tolist() == [[1, 1]] and r.cost == 0.0 and r.expanded == 0


def test_walled_off_goal_has_no_path() -> None:
    grid = np.zeros((7, 7), bool)
    grid[2, 2:5] = grid[4, 2:5] = grid[2:5, 2] = grid[2:5, 4] = True  # a closed box around (3, 3)
    r = rmbcore.plan(grid, (0, 0), (3, 3), algorithm="jps")
    assert r.status == "no_path"


def test_metrics_and_recorded_jump_points() -> None:
    rng = np.random.default_rng(5)
    grid = random_grid(rng, (60, 60), 0.15)
    grid[0, 0] = grid[59, 59] = False
    jps = rmbcore.plan(grid, (0, 0), (59, 59), algorithm="jps", record_expanded=True)
    astar = rmbcore.plan(grid, (0, 0), (59, 59), algorithm="astar")
    assert jps.found == astar.found
    if jps.found:
        assert jps.cost == pytest.approx(astar.cost)
    assert jps.expanded_cells.shape == (jps.expanded, 2)
    assert jps.generated >= jps.expanded >= 1
    assert jps.checked > jps.expanded
    assert jps.expanded < astar.expanded  # only jump points enter OPEN
    # Every recorded jump point is a free cell.
    assert not grid[jps.expanded_cells[:, 0], jps.expanded_cells[:, 1]].any()


@pytest.mark.parametrize("diagonal", ["allow", "never"])
def test_other_diagonal_rules_are_refused(diagonal: str) -> None:
    with pytest.raises(rmbcore.InvalidOptionError, match=rf"jps supports diagonal='no_corner_cut' only.*{diagonal}"):
        rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), algorithm="jps", diagonal=diagonal)


def test_planner_reuse_gives_the_same_answers() -> None:
    rng = np.random.default_rng(11)
    grid = random_grid(rng, (40, 50), 0.2)
    planner = rmbcore.Planner(grid)
    for _ in range(30):
        s, g = random_free_cell(rng, grid), random_free_cell(rng, grid)
        a = planner.plan(s, g, algorithm="jps")
        b = rmbcore.plan(grid, s, g, algorithm="jps")
        assert (a.status, a.path.tolist(), a.expanded, a.generated, a.checked) == (
            b.status, b.path.tolist(), b.expanded, b.generated, b.checked)


# --- random maps against the scipy oracle -------------------------------------


def random_oracle_cases(seed: int, trials: int = 60, goals: int = 3):
    """Seeded random maps (2..44 per side, up to 45 % blocked) with a start, `goals` goals and the scipy
    optimum from the start (no corner cutting): yields (trial, grid, start, goals, costs)."""
    rng = np.random.default_rng(seed)
    for trial in range(trials):
        shape = tuple(int(v) for v in rng.integers(2, 45, size=2))
        grid = random_grid(rng, shape, float(rng.uniform(0.0, 0.45)))
        if grid.all():
            continue
        start = random_free_cell(rng, grid)
        costs = optimal_costs(grid, start, "no_corner_cut")
        yield trial, grid, start, [random_free_cell(rng, grid) for _ in range(goals)], costs


def assert_optimal_jump_path(r, grid: np.ndarray, start, goal, best: float, where) -> None:
    """A jps / jps_plus answer: no_path iff the oracle says so, else optimal, straight runs, legal moves."""
    if math.isinf(best):
        assert r.status == "no_path", where
        return
    assert r.found, where
    assert r.cost == pytest.approx(best, abs=1e-9), where
    assert_straight_segments(r.path)
    assert_legal_path(grid, r.cells(), start, goal, "no_corner_cut")


@pytest.mark.parametrize("seed", range(4))
def test_random_maps_against_the_oracle(seed: int) -> None:
    for trial, grid, start, goals, costs in random_oracle_cases(1000 + seed):
        heuristic = ("euclidean", "octile")[trial % 2]
        for goal in goals:
            r = rmbcore.plan(grid, start, goal, algorithm="jps", heuristic=heuristic)
            assert_optimal_jump_path(r, grid, start, goal, costs[goal], (seed, trial, grid.shape, start, goal))


def rooms_and_corridors(rng: np.random.Generator) -> np.ndarray:
    """Walls every 4 rows with two doors each, broken walls every 5 columns: many forced neighbours."""
    h, w = (int(v) for v in rng.integers(10, 40, size=2))
    grid = np.zeros((h, w), bool)
    for r in range(2, h, 4):
        grid[r, :] = True
        grid[r, rng.integers(0, w, size=2)] = False  # doors
    for c in range(3, w, 5):
        grid[:, c] |= rng.random(h) < 0.5
    return grid


def test_mazes_and_rooms_against_the_oracle() -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        grid = rooms_and_corridors(rng)
        start = random_free_cell(rng, grid)
        costs = optimal_costs(grid, start, "no_corner_cut")
        for _ in range(5):
            goal = random_free_cell(rng, grid)
            r = rmbcore.plan(grid, start, goal, algorithm="jps")
            if math.isinf(costs[goal]):
                assert r.status == "no_path"
            else:
                assert r.cost == pytest.approx(costs[goal], abs=1e-9)
                assert_legal_path(grid, r.cells(), start, goal, "no_corner_cut")


# --- MovingAI optimal lengths -------------------------------------------------

PER_MAP = 50


def test_movingai_optimal_lengths(movingai_dir: Path) -> None:
    maps = sorted(p for p in movingai_dir.glob("*.map") if Path(f"{p}.scen").exists())
    assert maps
    for map_path in maps:
        grid, scenarios = movingai.read_map_and_scen(map_path)
        sample = spread(scenarios, PER_MAP, offset=0.5)  # other lines than test_movingai's
        assert len(sample) >= 50, map_path.name
        assert len({s.bucket for s in sample}) >= min(10, len({s.bucket for s in scenarios}))
        planner = rmbcore.Planner(grid)
        for s in sample:
            r = planner.plan(s.start, s.goal, algorithm="jps")
            where = f"{map_path.name}:{s.line}"
            assert r.found, where
            error = abs(r.cost - s.optimal_length)
            assert error <= movingai_tolerance(s.optimal_length), (where, r.cost, s.optimal_length)
            assert_straight_segments(r.path)
        # The legality check is slow in Python: do it for a few long queries per map.
        for s in sample[-3:]:
            r = planner.plan(s.start, s.goal, algorithm="jps")
            assert_legal_path(grid, r.cells(), s.start, s.goal, "no_corner_cut")
