"""JPS with intermediate pruning (``algorithm="jps2"`` and ``"jps2_plus"``, include/rmb/jps.hpp).

A diagonal jump of jps2 does not stop at the cells from which a cardinal jump
finds a jump point: it runs on, and the jump points those cardinal jumps find
become successors of the node expanded. Checked against independent answers
(the scipy.sparse.csgraph oracle on random maps and rooms, the MovingAI
optimal lengths), against jps (the same costs on every map, never more
expansions on the hand-drawn grid) and between the two (jps2_plus answers
jps2's jumps from the table: the same successors, so the same expansions and
paths).
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, movingai_tolerance, optimal_costs, random_free_cell, spread
from rmbcore.maps import movingai
from test_jps import assert_optimal_jump_path, grid_from, random_oracle_cases, rooms_and_corridors
from test_movingai import bench_rmb_executable, map_files

PRUNED = ("jps2", "jps2_plus")


def test_registered_with_a_description() -> None:
    for name in PRUNED:
        assert name in rmbcore.ALGORITHMS
        assert "intermediate pruning" in rmbcore.ALGORITHMS[name]


# --- hand-drawn -------------------------------------------------------------

# A wall in open ground. From (0, 0) the diagonal passes (2, 2), whose row
# scan finds the wall's top corner (2, 7), and (5, 5), whose column scan finds
# the forced neighbour of the wall's foot (7, 5). jps stops at both and
# expands them; jps2 runs on and generates (2, 7) and (7, 5) from the start.
WALL = grid_from("""
..........
..........
..........
......#...
......#...
......#...
......#...
..........
""")


@pytest.mark.parametrize("algorithm", PRUNED)
def test_intermediate_jump_points_are_not_expanded(algorithm: str) -> None:
    start, goal = (0, 0), (7, 9)
    best = optimal_costs(WALL, start, "no_corner_cut")[goal]
    assert best == pytest.approx(5 * math.sqrt(2) + 2 + 4)
    full = rmbcore.plan(WALL, start, goal, algorithm="jps", record_expanded=True)
    pruned = rmbcore.plan(WALL, start, goal, algorithm=algorithm, record_expanded=True)
    assert full.expanded_cells.tolist() == [[0, 0], [2, 2], [5, 5], [7, 5]]
    assert pruned.expanded_cells.tolist() == [[0, 0], [7, 5]]
    assert full.cost == pytest.approx(best, abs=1e-9) and pruned.cost == pytest.approx(best, abs=1e-9)
    # The turn at (5, 5) of the link (0, 0) -> (7, 5) comes back as a waypoint.
    assert pruned.path.tolist() == [[0, 0], [5, 5], [7, 5], [7, 9]]
    assert_optimal_jump_path(pruned, WALL, start, goal, best, algorithm)


@pytest.mark.parametrize("algorithm", PRUNED)
def test_every_goal_around_the_wall_against_the_oracle(algorithm: str) -> None:
    costs = optimal_costs(WALL, (0, 0), "no_corner_cut")
    for goal in zip(*np.nonzero(~WALL)):
        goal = (int(goal[0]), int(goal[1]))
        r = rmbcore.plan(WALL, (0, 0), goal, algorithm=algorithm)
        assert_optimal_jump_path(r, WALL, (0, 0), goal, costs[goal], goal)
        j = rmbcore.plan(WALL, (0, 0), goal, algorithm="jps")
        assert r.expanded <= j.expanded, goal


@pytest.mark.parametrize("algorithm", PRUNED)
def test_start_equals_goal_and_walled_off_goal(algorithm: str) -> None:
    grid = grid_from("""
..#..
..#..
..#..
""")
    r = rmbcore.plan(grid, (1, 1), (1, 1), algorithm=algorithm)
    assert r.found and r.path.tolist() == [[1, 1]] and r.cost == 0.0 and r.expanded == 0
    r = rmbcore.plan(grid, (0, 0), (2, 4), algorithm=algorithm)
    assert r.status == "no_path" and math.isinf(r.cost)


@pytest.mark.parametrize("algorithm", PRUNED)
def test_no_corner_cutting_through_a_diagonal_gap(algorithm: str) -> None:
    grid = grid_from("""
.#
#.
""")
    assert rmbcore.plan(grid, (0, 0), (1, 1), algorithm=algorithm).status == "no_path"


@pytest.mark.parametrize("algorithm", PRUNED)
@pytest.mark.parametrize("diagonal", ["allow", "never"])
def test_other_diagonal_rules_are_refused(algorithm: str, diagonal: str) -> None:
    with pytest.raises(ValueError, match=f"{algorithm} supports diagonal='no_corner_cut' only"):
        rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), algorithm=algorithm, diagonal=diagonal)


def test_cost_grids_are_refused() -> None:
    for algorithm in PRUNED:
        with pytest.raises(ValueError, match="requires uniform costs"):
            rmbcore.Planner(np.zeros((4, 4)), costs=np.ones((4, 4), np.float32)).plan(
                (0, 0), (3, 3), algorithm=algorithm)


# --- against the oracle, jps, and each other ----------------------------------


def pruned_variants_agree(grid: np.ndarray, pairs, heuristic: str = "euclidean") -> None:
    """jps2 and jps2_plus: the same answers; jps: the same costs."""
    planner = rmbcore.Planner(grid)
    for s, g in pairs:
        j = planner.plan(s, g, algorithm="jps", heuristic=heuristic)
        a = planner.plan(s, g, algorithm="jps2", heuristic=heuristic)
        b = planner.plan(s, g, algorithm="jps2_plus", heuristic=heuristic)
        where = (grid.shape, s, g, heuristic)
        assert a.status == b.status == j.status, where
        assert a.cost == b.cost, where
        assert a.cost == pytest.approx(j.cost, abs=1e-9), where
        assert (a.expanded, a.generated) == (b.expanded, b.generated), where
        assert a.path.tolist() == b.path.tolist(), where


@pytest.mark.parametrize("seed", range(3))
def test_random_maps_against_the_oracle_and_jps(seed: int) -> None:
    for trial, grid, start, goals, costs in random_oracle_cases(3000 + seed):
        heuristic = ("euclidean", "octile")[trial % 2]
        for goal in goals:
            for algorithm in PRUNED:
                r = rmbcore.plan(grid, start, goal, algorithm=algorithm, heuristic=heuristic)
                assert_optimal_jump_path(r, grid, start, goal, costs[goal], (algorithm, seed, trial, start, goal))
        pruned_variants_agree(grid, [(start, g) for g in goals], heuristic)


def test_mazes_and_rooms_against_the_oracle_and_jps() -> None:
    rng = np.random.default_rng(27)
    for _ in range(20):
        grid = rooms_and_corridors(rng)
        start = random_free_cell(rng, grid)
        costs = optimal_costs(grid, start, "no_corner_cut")
        goals = [random_free_cell(rng, grid) for _ in range(5)]
        for goal in goals:
            for algorithm in PRUNED:
                r = rmbcore.plan(grid, start, goal, algorithm=algorithm)
                assert_optimal_jump_path(r, grid, start, goal, costs[goal], (algorithm, start, goal))
        pruned_variants_agree(grid, [(start, g) for g in goals])


# --- MovingAI ------------------------------------------------------------------

PER_MAP = 50


def test_movingai_optimal_lengths_equal_to_jps_with_fewer_expansions(movingai_dir: Path) -> None:
    maps = map_files(movingai_dir)
    assert maps
    totals = {"jps": 0, "jps2": 0}
    for map_path in maps:
        grid, scenarios = movingai.read_map_and_scen(map_path)
        sample = spread(scenarios, PER_MAP, offset=0.75)
        assert len(sample) >= 50, map_path.name
        planner = rmbcore.Planner(grid)
        expanded = {"jps": 0, "jps2": 0, "jps2_plus": 0}
        for s in sample:
            j = planner.plan(s.start, s.goal, algorithm="jps", heuristic="octile")
            expanded["jps"] += j.expanded
            for algorithm in PRUNED:
                r = planner.plan(s.start, s.goal, algorithm=algorithm, heuristic="octile")
                where = f"{map_path.name}:{s.line} {algorithm}"
                assert r.found, where
                assert abs(r.cost - s.optimal_length) <= movingai_tolerance(s.optimal_length), (
                    where, r.cost, s.optimal_length)
                assert r.cost == pytest.approx(j.cost, abs=1e-9), where
                expanded[algorithm] += r.expanded
        assert expanded["jps2"] == expanded["jps2_plus"], (map_path.name, expanded)
        # Corridors one cell wide (maze512-1-0) have no diagonal runs to prune.
        assert expanded["jps2"] <= expanded["jps"], (map_path.name, expanded)
        totals["jps"] += expanded["jps"]
        totals["jps2"] += expanded["jps2"]
        for s in sample[-2:]:
            for algorithm in PRUNED:
                r = planner.plan(s.start, s.goal, algorithm=algorithm)
                assert_legal_path(grid, r.cells(), s.start, s.goal, "no_corner_cut")
    assert totals["jps2"] < totals["jps"], totals


def test_bench_rmb_check_covers_jps2(movingai_dir: Path, tmp_path: Path, tmp_path_factory) -> None:
    exe = bench_rmb_executable(tmp_path_factory)
    proc = subprocess.run([exe, "--maps", str(movingai_dir), "--algorithms", "jps2,jps2_plus", "--heuristic",
                           "octile", "--limit", "40", "--check", "--timer", "search", "--out",
                           str(tmp_path / "rows.csv")],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "check passed: 0 mismatches" in proc.stderr
    assert "jps2_plus" in proc.stderr
