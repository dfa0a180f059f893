"""Invariants over many seeded random maps (tier 3 of the test plan).

* every returned path is a chain of legal moves over free cells, start to goal;
* optimal planners' cost = the scipy.sparse.csgraph oracle's;
* bfs / dfs / rmb cost >= optimal; every planner finds a path iff one exists
  (strict RMB may say not_found, never found-when-unreachable);
* RMB (n = 1, alpha = 0) expands exactly what astar expands;
* the C++ core agrees with the pure-Python reference on status, cost and
  expansions for n = 1..6.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import reference_rmb as ref
import rmbcore
from oracle import assert_legal_path, optimal_costs, random_free_cell, random_grid

JUMP_POINT_SEARCHES = ("jps", "jps_plus", "jps2", "jps2_plus")
OPTIMAL = {"astar", "dijkstra", *JUMP_POINT_SEARCHES}
RULES = ("no_corner_cut", "allow", "never")


def supports(algorithm: str, diagonal: str) -> bool:
    return algorithm not in JUMP_POINT_SEARCHES or diagonal == "no_corner_cut"


def cases(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for i in range(count):
        h, w = int(rng.integers(3, 40)), int(rng.integers(3, 40))
        density = float(rng.choice([0.0, 0.1, 0.2, 0.3, 0.45]))
        grid = random_grid(rng, (h, w), density)
        if (~grid).sum() < 2:
            continue
        start = random_free_cell(rng, grid)
        goal = random_free_cell(rng, grid)
        yield i, grid, start, goal, RULES[i % 3]


@pytest.mark.parametrize("chunk", range(4))
def test_every_planner_against_the_oracle(chunk: int) -> None:
    checked = unreachable = 0
    for _, grid, start, goal, diagonal in cases(75, seed=100 + chunk):
        best = optimal_costs(grid, start, diagonal)[goal]
        for algorithm in rmbcore.ALGORITHMS:
            if not supports(algorithm, diagonal):
                continue
            configs = [{}] if algorithm != "rmb" else [{"n": n} for n in (1, 2, 3, 5)]
            for extra in configs:
                r = rmbcore.plan(grid, start, goal, algorithm=algorithm, diagonal=diagonal, **extra)
                where = f"{algorithm} {extra} {diagonal} {start}->{goal} on {grid.shape}"
                if math.isinf(best):
                    assert r.status == "no_path", where
                    assert len(r.path) == 0 and math.isinf(r.cost), where
                    unreachable += 1
                    continue
                assert r.status == "found", where
                assert_legal_path(grid, r.cells(), start, goal, diagonal)
                assert r.cost == pytest.approx(rmbcore.path_cost(r.path), abs=1e-9)
                if algorithm in OPTIMAL:
                    assert r.cost == pytest.approx(best, rel=1e-9, abs=1e-9), where
                else:
                    assert r.cost >= best - 1e-9, where
                checked += 1
    assert checked > 300 and unreachable > 0


@pytest.mark.parametrize("successors", ["paper", "openings"])
def test_strict_rmb_never_claims_a_missing_path(successors: str) -> None:
    seen = {"found": 0, "not_found": 0, "no_path": 0}
    for _, grid, start, goal, diagonal in cases(150, seed=7):
        reachable = math.isfinite(optimal_costs(grid, start, diagonal)[goal])
        for n in (2, 4, 6):
            r = rmbcore.plan(grid, start, goal, n=n, diagonal=diagonal, complete=False, successors=successors)
            seen[r.status] += 1
            if r.status == "found":
                assert reachable
                assert_legal_path(grid, r.cells(), start, goal, diagonal)
            else:
                assert r.status == ("not_found" if reachable else "no_path")
    # The strict planner does give up on some reachable goals: the fallback matters.
    assert seen["not_found"] > 0 and seen["found"] > 0


@pytest.mark.parametrize("heuristic", ["euclidean", "octile"])
def test_rmb_n1_alpha0_is_astar(heuristic: str) -> None:
    for _, grid, start, goal, diagonal in cases(120, seed=11):
        a = rmbcore.plan(grid, start, goal, algorithm="astar", heuristic=heuristic, diagonal=diagonal)
        r = rmbcore.plan(grid, start, goal, algorithm="rmb", n=1, alpha=0.0, heuristic=heuristic,
                         diagonal=diagonal)
        assert (r.status, r.expanded, r.generated) == (a.status, a.expanded, a.generated)
        assert np.array_equal(r.path, a.path)


@pytest.mark.parametrize("successors", ["paper", "openings"])
@pytest.mark.parametrize("n", range(1, 7))
def test_core_agrees_with_python_reference(n: int, successors: str) -> None:
    agreed = 0
    for i, grid, start, goal, diagonal in cases(40, seed=1000 + n):
        for alpha, complete in ((0.007, True), (0.0, True), (0.007, False)):
            heuristic = "octile" if i % 4 == 0 else "euclidean"
            got = rmbcore.plan(grid, start, goal, n=n, alpha=alpha, complete=complete, diagonal=diagonal,
                               heuristic=heuristic, successors=successors)
            want = ref.rmb_astar(grid, start, goal, n=n, alpha=alpha, complete=complete, diagonal=diagonal,
                                 heuristic=heuristic, successors=successors)
            where = f"n={n} alpha={alpha} complete={complete} {diagonal} {successors} {start}->{goal}"
            ref.assert_agrees(got, want, where)
            agreed += 1
    assert agreed >= 100


def test_reference_dijkstra_matches_oracle() -> None:
    """The reference itself is checked against scipy, so agreement with it means something."""
    for _, grid, start, goal, diagonal in cases(40, seed=3):
        best = optimal_costs(grid, start, diagonal)[goal]
        got = ref.dijkstra(grid, start, goal, diagonal=diagonal)
        if math.isinf(best):
            assert got["status"] == "no_path"
        else:
            assert got["cost"] == pytest.approx(best, abs=1e-9)


def test_segment_walk_agrees_with_reference() -> None:
    rng = np.random.default_rng(5)
    for _ in range(300):
        grid = random_grid(rng, (12, 12), 0.15)
        a, b = random_free_cell(rng, grid), random_free_cell(rng, grid)
        for rule in RULES:
            ok, _ = ref.segment_free(grid, a, b, rule)
            assert rmbcore.segment_free(grid, a, b, rule) == ok, (a, b, rule)
        cells = rmbcore.plan(np.zeros((1, 1)), (0, 0), (0, 0)).cells()
        assert cells.tolist() == [[0, 0]]
