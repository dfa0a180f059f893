"""JPS+ (``algorithm="jps_plus"``, include/rmb/jps_plus.hpp): jump point
search with the jump distances precomputed once per grid.

Checked against independent answers: hand-drawn grids with costs worked out
by hand, the scipy.sparse.csgraph oracle on random maps and mazes, the
MovingAI optimal lengths; and against online JPS, whose successors it must
reproduce (equal cost on every map, equal expansions). The table belongs to
one grid: planning on another grid of the same shape (the pooled ``plan()``
and ``Planner::rebind``) must give that grid's answer.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from oracle import assert_legal_path, movingai_tolerance, optimal_costs, random_free_cell, random_grid, spread
from rmbcore.maps import movingai
from test_jps import (
    assert_optimal_jump_path,
    assert_straight_segments,
    grid_from,
    random_oracle_cases,
    rooms_and_corridors,
)
from test_movingai import bench_rmb_executable, map_files

SQRT2 = math.sqrt(2.0)


def test_registered_with_a_description() -> None:
    assert "jps_plus" in rmbcore.ALGORITHMS
    assert "JPS+" in rmbcore.ALGORITHMS["jps_plus"]


# --- hand-drawn -------------------------------------------------------------


def test_open_row_and_diagonal() -> None:
    grid = np.zeros((8, 10), bool)
    r = rmbcore.plan(grid, (2, 0), (2, 9), algorithm="jps_plus")
    assert r.path.tolist() == [[2, 0], [2, 9]] and r.cost == 9.0 and r.expanded == 1
    r = rmbcore.plan(grid, (0, 0), (7, 7), algorithm="jps_plus")
    assert r.path.tolist() == [[0, 0], [7, 7]] and r.cost == pytest.approx(7 * SQRT2)


def test_goal_before_a_jump_point_on_the_ray() -> None:
    # Moving east along row 1 from (1, 0): the obstacle at (0, 3) makes (1, 4)
    # a jump point (forced neighbour (0, 4)), 4 steps away in the table. The
    # goal (1, 2) is closer on the same ray: the jump stops there.
    grid = grid_from(
        """
        ...#......
        ..........
        """
    )
    r = rmbcore.plan(grid, (1, 0), (1, 2), algorithm="jps_plus")
    assert r.path.tolist() == [[1, 0], [1, 2]] and r.cost == 2.0


def test_goal_out_of_view_yet_at_octile_distance() -> None:
    # From (0, 0) the octile elbow to the goal (5, 8) runs 5 diagonal steps to
    # (5, 5), then east, into the obstacle at (5, 6): the goal is not in view.
    # The shortest path still has the octile length 5 sqrt 2 + 3: 4 diagonal
    # steps to (4, 4), 3 east to (4, 7), one diagonal to (5, 8).
    grid = np.zeros((8, 10), bool)
    grid[5, 6] = True
    r = rmbcore.plan(grid, (0, 0), (5, 8), algorithm="jps_plus", heuristic="octile")
    assert r.cost == pytest.approx(5 * SQRT2 + 3)
    assert r.expanded > 1
    assert_straight_segments(r.path)
    assert_legal_path(grid, r.cells(), (0, 0), (5, 8), "no_corner_cut")


def test_no_corner_cutting_through_a_diagonal_gap() -> None:
    grid = grid_from(
        """
        .#
        #.
        """
    )
    r = rmbcore.plan(grid, (0, 0), (1, 1), algorithm="jps_plus")
    assert r.status == "no_path" and math.isinf(r.cost) and len(r.path) == 0


def test_start_equals_goal_and_walled_off_goal() -> None:
    r = rmbcore.plan(np.zeros((3, 3)), (1, 1), (1, 1), algorithm="jps_plus")
    assert r.found and r.path.tolist() == [[1, 1]] and r.cost == 0.0 and r.expanded == 0
    grid = np.zeros((7, 7), bool)
    grid[2, 2:5] = grid[4, 2:5] = grid[2:5, 2] = grid[2:5, 4] = True
    assert rmbcore.plan(grid, (0, 0), (3, 3), algorithm="jps_plus").status == "no_path"


@pytest.mark.parametrize("diagonal", ["allow", "never"])
def test_other_diagonal_rules_are_refused(diagonal: str) -> None:
    with pytest.raises(rmbcore.InvalidOptionError,
                       match=rf"jps_plus supports diagonal='no_corner_cut' only.*{diagonal}"):
        rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), algorithm="jps_plus", diagonal=diagonal)
    with pytest.raises(rmbcore.InvalidOptionError, match="jps_plus supports diagonal='no_corner_cut' only"):
        rmbcore.plan_many(np.zeros((4, 4)), [(0, 0)], [(3, 3)], algorithm="jps_plus", diagonal=diagonal)


# --- the same successors as online JPS ---------------------------------------


def jps_and_jps_plus_agree(grid: np.ndarray, pairs, heuristic: str = "euclidean") -> None:
    planner = rmbcore.Planner(grid)
    for s, g in pairs:
        a = planner.plan(s, g, algorithm="jps", heuristic=heuristic)
        b = planner.plan(s, g, algorithm="jps_plus", heuristic=heuristic)
        where = (grid.shape, s, g, heuristic)
        assert a.status == b.status, where
        assert a.cost == b.cost, where
        assert (a.expanded, a.generated) == (b.expanded, b.generated), where
        assert a.path.tolist() == b.path.tolist(), where


@pytest.mark.parametrize("seed", range(3))
def test_random_maps_against_the_oracle_and_jps(seed: int) -> None:
    for trial, grid, start, goals, costs in random_oracle_cases(2000 + seed):
        heuristic = ("euclidean", "octile")[trial % 2]
        for goal in goals:
            r = rmbcore.plan(grid, start, goal, algorithm="jps_plus", heuristic=heuristic)
            assert_optimal_jump_path(r, grid, start, goal, costs[goal], (seed, trial, grid.shape, start, goal))
        jps_and_jps_plus_agree(grid, [(start, g) for g in goals], heuristic)


def test_mazes_and_rooms_against_the_oracle_and_jps() -> None:
    rng = np.random.default_rng(17)
    for _ in range(20):
        grid = rooms_and_corridors(rng)
        start = random_free_cell(rng, grid)
        costs = optimal_costs(grid, start, "no_corner_cut")
        goals = [random_free_cell(rng, grid) for _ in range(5)]
        for goal in goals:
            r = rmbcore.plan(grid, start, goal, algorithm="jps_plus")
            if math.isinf(costs[goal]):
                assert r.status == "no_path"
            else:
                assert r.cost == pytest.approx(costs[goal], abs=1e-9)
                assert_legal_path(grid, r.cells(), start, goal, "no_corner_cut")
        jps_and_jps_plus_agree(grid, [(start, g) for g in goals])


# --- MovingAI ------------------------------------------------------------------

PER_MAP = 50


def test_movingai_optimal_lengths_and_equal_to_jps(movingai_dir: Path) -> None:
    maps = map_files(movingai_dir)
    assert maps
    for map_path in maps:
        grid, scenarios = movingai.read_map_and_scen(map_path)
        sample = spread(scenarios, PER_MAP, offset=0.25)
        assert len(sample) >= 50, map_path.name
        planner = rmbcore.Planner(grid)
        for s in sample:
            for heuristic in ("octile", "euclidean"):
                r = planner.plan(s.start, s.goal, algorithm="jps_plus", heuristic=heuristic)
                j = planner.plan(s.start, s.goal, algorithm="jps", heuristic=heuristic)
                where = f"{map_path.name}:{s.line} {heuristic}"
                assert r.found, where
                assert abs(r.cost - s.optimal_length) <= movingai_tolerance(s.optimal_length), (
                    where, r.cost, s.optimal_length)
                assert r.cost == j.cost and r.expanded == j.expanded, where
            assert_straight_segments(r.path)
        for s in sample[-2:]:
            r = planner.plan(s.start, s.goal, algorithm="jps_plus")
            assert_legal_path(grid, r.cells(), s.start, s.goal, "no_corner_cut")


def test_bench_rmb_check_covers_jps_plus(movingai_dir: Path, tmp_path: Path, tmp_path_factory) -> None:
    exe = bench_rmb_executable(tmp_path_factory)
    proc = subprocess.run([exe, "--maps", str(movingai_dir), "--algorithms", "jps,jps_plus", "--heuristic", "octile",
                           "--limit", "40", "--check", "--out", str(tmp_path / "rows.csv")],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "check passed: 0 mismatches" in proc.stderr
    assert "jps_plus" in proc.stderr and "bytes_per_cell 16" in proc.stderr


# --- one table per grid ----------------------------------------------------------


def test_pooled_plan_on_another_grid_of_the_same_shape_gets_that_grids_answer() -> None:
    # plan() keeps one native planner per grid size and rebinds it to each
    # new grid: the jump table of grid A must not answer for grid B.
    a = np.zeros((20, 20), bool)
    b = np.zeros((20, 20), bool)
    b[10, :19] = True  # a wall with a gap at the right
    first = rmbcore.plan(a, (0, 0), (19, 0), algorithm="jps_plus")
    assert first.cost == 19.0
    second = rmbcore.plan(b, (0, 0), (19, 0), algorithm="jps_plus")
    assert second.cost == pytest.approx(optimal_costs(b, (0, 0), "no_corner_cut")[19, 0])
    assert second.cost > 19.0 + 10
    assert_legal_path(b, second.cells(), (0, 0), (19, 0), "no_corner_cut")
    assert rmbcore.plan(a, (0, 0), (19, 0), algorithm="jps_plus").cost == 19.0


def test_plan_many_shares_one_table_and_equals_one_by_one() -> None:
    rng = np.random.default_rng(3)
    grid = random_grid(rng, (60, 70), 0.25)
    starts = [random_free_cell(rng, grid) for _ in range(40)]
    goals = [random_free_cell(rng, grid) for _ in range(40)]
    batch = rmbcore.plan_many(grid, starts, goals, algorithm="jps_plus", threads=2)
    for s, g, r in zip(starts, goals, batch):
        one = rmbcore.plan(grid, s, g, algorithm="jps_plus")
        assert (r.status, r.cost, r.path.tolist(), r.expanded) == (one.status, one.cost, one.path.tolist(),
                                                                   one.expanded)


CPP_REBIND = r"""
#include <rmb/astar.hpp>
#include <cstdio>
int main() {
    rmb::GridMatrix a = rmb::GridMatrix::Zero(30, 30), b = rmb::GridMatrix::Zero(30, 30);
    b.block(15, 0, 1, 29).setOnes();                        // a wall with a gap at the right
    rmb::Options options;
    options.algorithm = rmb::Algorithm::jps_plus;
    rmb::Planner planner(a);
    const rmb::Result on_a = planner.plan({0, 0}, {29, 0}, options);
    const int south_on_a = planner.jump_table().distance(0, 0);  // from (0, 0), direction 0 = south
    planner.rebind(b);
    const rmb::Result on_b = planner.plan({0, 0}, {29, 0}, options);
    const int south_on_b = planner.jump_table().distance(0, 0);
    const rmb::Result fresh = rmb::Planner(b).plan({0, 0}, {29, 0}, options);
    std::printf("%.9f %.9f %.9f %d %d\n", on_a.cost, on_b.cost, fresh.cost, south_on_a, south_on_b);
    return 0;
}
"""


def test_rebind_rebuilds_the_table(tmp_path: Path, cxx_command: list[str]) -> None:
    source = tmp_path / "rebind.cpp"
    source.write_text(CPP_REBIND)
    exe = tmp_path / "rebind"
    build = subprocess.run([*cxx_command, str(source), "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    on_a, on_b, fresh, south_on_a, south_on_b = run.stdout.split()
    assert float(on_a) == 29.0
    b = np.zeros((30, 30), bool)
    b[15, :29] = True
    assert float(on_b) == pytest.approx(optimal_costs(b, (0, 0), "no_corner_cut")[29, 0], abs=1e-6)
    assert on_b == fresh
    # South from (0, 0): 29 free steps to the edge on A, no jump point; 14 to the wall on B.
    assert (int(south_on_a), int(south_on_b)) == (-29, -14)
