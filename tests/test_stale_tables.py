"""Per-grid tables (jps's bit grids, jps_plus's jump table) never outlive the grid they describe.

* ``rmbcore.plan`` keeps a thread's pooled planner, and its tables, while
  the grid's shape and cells are unchanged: a reshape of the same memory
  (same bytes, other shape) or another layout must get its own tables.
* A ``Planner`` plans on its own copy of the grid: changing the array in
  place changes nothing for any algorithm until ``update()``, which takes
  the grid as it is then.

Paths are checked against the scipy oracle (tests/oracle.py) and cell by cell
against the grid.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import rmbcore
from oracle import optimal_costs, random_grid

JUMPERS = ("jps", "jps_plus")


def assert_path_valid(grid: np.ndarray, result) -> None:
    """Every cell the path traverses is free, and every single move keeps the no-corner-cutting rule."""
    cells = result.cells()
    assert not grid[cells[:, 0], cells[:, 1]].any(), "the path enters an obstacle"
    for (r0, c0), (r1, c1) in zip(cells[:-1], cells[1:]):
        assert max(abs(r1 - r0), abs(c1 - c0)) == 1
        if r0 != r1 and c0 != c1:
            assert not grid[r1, c0] and not grid[r0, c1], "the path cuts a corner"


def assert_optimal(grid: np.ndarray, start, goal, result) -> None:
    best = optimal_costs(grid, start, "no_corner_cut")[goal]
    if np.isinf(best):
        assert result.status == "no_path"
    else:
        assert result.found
        assert result.cost == pytest.approx(best, rel=1e-9)
        assert_path_valid(grid, result)


@pytest.mark.parametrize("algorithm", JUMPERS)
def test_an_all_free_grid_and_its_reshape(algorithm):
    a = np.zeros((4, 64), bool)
    first = rmbcore.plan(a, (0, 0), (3, 63), algorithm=algorithm)
    assert first.found
    b = a.reshape(64, 4)  # the same bytes, another shape
    r = rmbcore.plan(b, (0, 0), (63, 3), algorithm=algorithm)
    astar = rmbcore.plan(b, (0, 0), (63, 3), algorithm="astar")
    assert astar.found and r.found and r.cost == pytest.approx(astar.cost)
    assert_optimal(b, (0, 0), (63, 3), r)


@pytest.mark.parametrize("algorithm", JUMPERS)
@pytest.mark.parametrize("seed", range(6))
def test_a_random_grid_and_its_reshape(algorithm, seed):
    rng = np.random.default_rng(seed)
    a = random_grid(rng, (25, 19), 0.3)
    b = a.reshape(19, 25)
    for grid in (a, b, a, b):  # alternating: each time the pooled tables belong to the other shape
        free = np.argwhere(~grid)
        for _ in range(8):
            s, g = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
            assert_optimal(grid, s, g, rmbcore.plan(grid, s, g, algorithm=algorithm))


@pytest.mark.parametrize("algorithm", JUMPERS)
def test_same_cells_in_another_layout_and_same_layout_other_cells(algorithm):
    rng = np.random.default_rng(3)
    wide = np.ones((30, 80), bool)
    dense = random_grid(rng, (30, 40), 0.25)
    wide[:, :40] = dense  # a strided view (row stride 80) holding the same cells
    view = wide[:, :40]
    assert view.strides[0] == 80
    s, g = (0, 0), (29, 39)
    dense[s] = dense[g] = False
    view[s] = view[g] = False
    for grid in (dense, view):
        assert_optimal(grid, s, g, rmbcore.plan(grid, s, g, algorithm=algorithm))
    view[10, :] = True  # same shape and stride, other cells
    view[s] = view[g] = False
    assert_optimal(np.ascontiguousarray(view), s, g, rmbcore.plan(view, s, g, algorithm=algorithm))


@pytest.mark.parametrize("algorithm", JUMPERS)
def test_a_long_thin_grid_then_its_transposed_shape_does_not_crash(algorithm):
    # Once a segfault: tables of a (3, 300) grid read for its (300, 3) reshape.
    # In a subprocess, so a crash fails this test instead of ending the run.
    code = textwrap.dedent(f"""
        import numpy as np, rmbcore
        a = np.zeros((3, 300), bool)
        for _ in range(10):
            assert rmbcore.plan(a, (0, 0), (2, 299), algorithm={algorithm!r}).found
            r = rmbcore.plan(a.reshape(300, 3), (0, 0), (299, 2), algorithm={algorithm!r})
            a_star = rmbcore.plan(a.reshape(300, 3), (0, 0), (299, 2), algorithm="astar")
            assert r.found and abs(r.cost - a_star.cost) < 1e-9, (r.status, r.cost, a_star.cost)
        print("ok")
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"exit {done.returncode}: {done.stderr[-2000:]}"
    assert done.stdout.strip() == "ok"


@pytest.mark.parametrize("algorithm", JUMPERS)
def test_a_wall_built_in_place_behind_a_planner(algorithm):
    grid = np.zeros((40, 40), bool)
    start, goal = (20, 0), (20, 39)
    planner = rmbcore.Planner(grid)
    before = planner.plan(start, goal, algorithm=algorithm)  # builds the tables
    assert before.found and before.cost == pytest.approx(39.0)
    grid[:, 20] = True  # a wall across the grid, built in the caller's array
    # The Planner's own copy is unchanged: every algorithm still plans on it, alike.
    assert not planner.grid.any()
    for name in ("astar", algorithm):
        r = planner.plan(start, goal, algorithm=name)
        assert r.found and r.cost == pytest.approx(39.0)
        assert_path_valid(planner.grid, r)
    with pytest.raises(ValueError, match="read-only"):
        planner.grid[0, 0] = True
    # After update() the wall is seen by every algorithm: never a path through it.
    planner.update()
    for name in ("astar", "dijkstra", "rmb", "bfs", algorithm):
        assert planner.plan(start, goal, algorithm=name).status == "no_path"
    grid[33, 20] = False  # a door
    planner.update()
    r = planner.plan(start, goal, algorithm=algorithm)
    assert_optimal(grid, start, goal, r)
    assert [33, 20] in r.cells().tolist()
    astar = planner.plan(start, goal, algorithm="astar")
    assert astar.cost == pytest.approx(r.cost)
    # update(other) takes another array, even of another shape.
    planner.update(np.zeros((5, 7), bool))
    assert planner.shape == (5, 7)
    assert planner.plan((0, 0), (4, 6), algorithm=algorithm).cost == pytest.approx(
        planner.plan((0, 0), (4, 6), algorithm="astar").cost
    )


def test_update_validates_the_costs_again():
    grid = np.zeros((6, 6), bool)
    costs = np.ones((6, 6), np.float32)
    planner = rmbcore.Planner(grid, costs)
    assert planner.plan((0, 0), (0, 5), algorithm="astar").weighted_cost == pytest.approx(5.0)
    costs[0, 3] = -1.0
    with pytest.raises(rmbcore.InvalidOptionError, match=r"costs\[0, 3\] is -1"):
        planner.update()
    costs[0, 3] = 3.0
    planner.update()
    assert planner.plan((0, 0), (0, 5), algorithm="astar").weighted_cost == pytest.approx(1 + 2 * 2**0.5 + 2)
    with pytest.raises(rmbcore.InvalidOptionError, match="shape"):
        planner.update(np.zeros((3, 3), bool))
    assert planner.shape == (6, 6)  # a refused update changes nothing


def test_update_while_threads_plan():
    # Threads plan on one Planner while the grid is swapped under them: every
    # answer is the right one for one of the two grids, never a mix.
    import threading

    open_grid = np.zeros((60, 60), bool)
    walled = open_grid.copy()
    walled[:, 30] = True
    walled[45, 30] = False  # a door
    start, goal = (10, 0), (10, 59)
    expected = {
        name: {round(rmbcore.Planner(g).plan(start, goal, algorithm="astar").cost, 9) for g in (open_grid, walled)}
        for name in ("jps", "jps_plus", "astar")
    }
    planner = rmbcore.Planner(open_grid)
    wrong: list[str] = []
    stop = threading.Event()

    def work(name: str) -> None:
        while not stop.is_set():
            r = planner.plan(start, goal, algorithm=name)
            if not r.found or round(r.cost, 9) not in expected[name]:
                wrong.append(f"{name}: {r.status} {r.cost}")

    threads = [threading.Thread(target=work, args=(name,)) for name in ("jps", "jps_plus", "astar")]
    for t in threads:
        t.start()
    for i in range(200):
        planner.update(walled if i % 2 == 0 else open_grid)
    stop.set()
    for t in threads:
        t.join()
    assert not wrong, wrong[:5]
