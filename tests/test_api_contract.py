"""The API contract: every registry entry honours it; bad input gets a typed
error that names the offending value; the grid is viewed, not copied; the GIL
is released while a search runs; the C++ entry header compiles on its own.
"""

from __future__ import annotations

import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rmbcore
from rmbcore import _core

GRID = np.zeros((10, 12), dtype=bool)
GRID[4, 2:10] = True


@pytest.mark.parametrize("algorithm", list(rmbcore.ALGORITHMS))
def test_contract_of_every_registered_planner(algorithm: str) -> None:
    r = rmbcore.plan(GRID, (0, 0), (9, 11), algorithm=algorithm)
    assert isinstance(r, rmbcore.PlanResult)
    assert r.found and bool(r) and r.status == "found"
    assert r.path.dtype == np.int32 and r.path.ndim == 2 and r.path.shape[1] == 2
    assert r.path[0].tolist() == [0, 0] and r.path[-1].tolist() == [9, 11]
    assert r.cost == pytest.approx(rmbcore.path_cost(r.path))
    assert r.expanded >= 1 and r.generated >= r.expanded and r.checked >= r.expanded
    assert r.time_s >= 0 and r.algorithm == algorithm
    cells = r.cells()
    assert cells[0].tolist() == [0, 0] and cells[-1].tolist() == [9, 11]
    assert not GRID[cells[:, 0], cells[:, 1]].any()
    recorded = rmbcore.plan(GRID, (0, 0), (9, 11), algorithm=algorithm, record_expanded=True)
    assert recorded.expanded_cells.shape == (recorded.expanded, 2)
    assert recorded.expanded == r.expanded and r.expanded_cells is None


def test_registry_lists_the_paper_planners() -> None:
    assert {"astar", "dijkstra", "bfs", "dfs", "rmb"} <= set(rmbcore.ALGORITHMS)
    assert all(isinstance(d, str) and d for d in rmbcore.ALGORITHMS.values())


@pytest.mark.parametrize(
    "start, goal, kind, needle",
    [
        ((10, 0), (0, 0), IndexError, "start (10, 0) is outside the grid of shape (10, 12)"),
        ((0, 0), (0, -1), IndexError, "goal (0, -1) is outside the grid of shape (10, 12)"),
        ((0, 0), (3, 10**12), IndexError, "goal (3, 1000000000000) is outside"),
        ((4, 5), (0, 0), ValueError, "start (4, 5) is an obstacle"),
        ((0, 0), (4, 2), ValueError, "goal (4, 2) is an obstacle"),
    ],
)
def test_bad_cells(start, goal, kind, needle) -> None:
    with pytest.raises(kind) as info:
        rmbcore.plan(GRID, start, goal)
    assert needle in str(info.value)
    expected = rmbcore.OutOfGridError if kind is IndexError else rmbcore.BlockedCellError
    assert isinstance(info.value, expected)


@pytest.mark.parametrize(
    "options, kind, needles",
    [
        ({"n": 0}, ValueError, ["n (motion block size)", "got 0"]),
        ({"n": -3}, ValueError, ["got -3"]),
        ({"n": 2.5}, TypeError, ["2.5"]),
        ({"n": True}, TypeError, ["True"]),
        ({"alpha": -0.1}, ValueError, ["alpha", "-0.1"]),
        ({"alpha": float("nan")}, ValueError, ["alpha", "nan"]),
        ({"alpha": float("inf")}, ValueError, ["alpha", "inf"]),
        ({"alpha": "0.1"}, TypeError, ["alpha", "'0.1'"]),
        ({"weight": 0.5}, ValueError, ["weight", "0.5"]),
        ({"algorithm": "astra"}, ValueError, ["'astra'", "astar", "rmb"]),
        ({"algorithm": 3}, TypeError, ["3"]),
        ({"heuristic": "manhattan"}, ValueError, ["'manhattan'", "euclidean", "octile"]),
        ({"diagonal": "sometimes"}, ValueError, ["'sometimes'", "no_corner_cut", "allow", "never"]),
        ({"successors": 3}, TypeError, ["successors", "3", "openings"]),
        ({"successors": "both"}, ValueError, ["'both'", "paper", "openings"]),
        ({"open_list": None}, TypeError, ["open_list", "None", "heap"]),
        ({"open_list": b"heap"}, TypeError, ["open_list", "b'heap'"]),
        ({"open_list": "fibonacci"}, ValueError, ["'fibonacci'", "heap", "radix"]),
    ],
)
def test_bad_options(options, kind, needles) -> None:
    with pytest.raises(kind) as info:
        rmbcore.plan(GRID, (0, 0), (9, 11), **options)
    for needle in needles:
        assert needle in str(info.value)


@pytest.mark.parametrize(
    "grid, kind, needle",
    [
        (np.zeros(5), ValueError, "2-D, got shape (5,)"),
        (np.zeros((2, 2, 2)), ValueError, "2-D, got shape (2, 2, 2)"),
        (np.zeros((0, 4)), ValueError, "empty: shape (0, 4)"),
        (np.array([["a", "b"]]), TypeError, "dtype <U1"),
        (np.array([[None, 1]], dtype=object), TypeError, "dtype object"),
    ],
)
def test_bad_grids(grid, kind, needle) -> None:
    with pytest.raises(kind) as info:
        rmbcore.plan(grid, (0, 0), (0, 1))
    assert needle in str(info.value)


@pytest.mark.parametrize("value", [None, 3, (1,), (1, 2, 3), ("a", 1), (1.5, 2)])
def test_bad_coordinates(value) -> None:
    with pytest.raises(TypeError) as info:
        rmbcore.plan(GRID, value, (0, 0))
    assert "start" in str(info.value) and repr(value) in str(info.value)


def test_grid_dtypes_and_layouts() -> None:
    base = np.zeros((6, 7), dtype=np.uint8)
    base[2, :6] = 7  # any non-zero value is an obstacle
    want = rmbcore.plan(base, (0, 0), (5, 0), algorithm="astar").cost
    for grid in (base.astype(bool), base.astype(np.int8), base.astype(np.float32), base.astype(np.int64),
                 base.tolist(), np.asfortranarray(base), base.T.copy().T, base[:, ::-1][:, ::-1]):
        assert rmbcore.plan(grid, (0, 0), (5, 0), algorithm="astar").cost == want
    # bool / uint8 / int8 row-major arrays are used as they are, even as strided row views
    for grid in (base, base.astype(bool), np.zeros((12, 7), np.uint8)[::2]):
        assert rmbcore.as_grid(grid) is grid
    assert rmbcore.as_grid(base.astype(np.float64)) is not base
    nan_grid = np.zeros((2, 3))
    nan_grid[0, 1] = np.nan  # NaN is non-zero: an obstacle
    # around it without cutting its corners: down, two steps along, up
    assert rmbcore.plan(nan_grid, (0, 0), (0, 2), algorithm="astar").cost == 4.0


def test_native_layer_rejects_what_it_cannot_view() -> None:
    with pytest.raises(ValueError, match="bool, uint8 or int8, got dtype float64"):
        _core.Planner(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="unit column stride"):
        _core.Planner(np.zeros((3, 6), np.uint8)[:, ::2])
    with pytest.raises(ValueError, match="unknown algorithm 'x'"):
        _core.Options("x")


@settings(max_examples=300, deadline=None)
@given(
    shape=st.tuples(st.integers(1, 6), st.integers(1, 6)),
    seed=st.integers(0, 2**32 - 1),
    start=st.tuples(st.integers(-3, 8), st.integers(-3, 8)),
    goal=st.tuples(st.integers(-3, 8), st.integers(-3, 8)),
    algorithm=st.sampled_from(sorted(rmbcore.ALGORITHMS)),
    n=st.integers(-1, 8),
    alpha=st.sampled_from([0.0, 0.007, -1.0, float("nan"), 1e308]),
    diagonal=st.sampled_from(["no_corner_cut", "allow", "never", "bad"]),
    complete=st.booleans(),
)
def test_no_input_crashes(shape, seed, start, goal, algorithm, n, alpha, diagonal, complete) -> None:
    grid = np.random.default_rng(seed).random(shape) < 0.3
    try:
        r = rmbcore.plan(grid, start, goal, algorithm=algorithm, n=n, alpha=alpha, diagonal=diagonal,
                         complete=complete)
    except (ValueError, IndexError, TypeError) as exc:
        assert str(exc)
        return
    assert r.status in ("found", "no_path", "not_found")
    if r.found:
        assert r.path[0].tolist() == list(start) and r.path[-1].tolist() == list(goal)


def test_gil_is_released_during_a_search() -> None:
    # A large open grid with the goal walled off: Dijkstra floods every cell.
    grid = np.zeros((1500, 1500), dtype=bool)
    grid[1497, :] = True
    window: dict[str, float] = {}

    def search() -> None:
        window["enter"] = time.perf_counter()
        rmbcore.plan(grid, (0, 0), (1499, 1499), algorithm="dijkstra")
        window["leave"] = time.perf_counter()

    worker = threading.Thread(target=search)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    start, end = window["enter"], window["leave"]
    span = end - start
    assert span > 0
    # With the GIL held, this thread could not run at all in the middle of the search.
    middle = [t for t in ticks if start + 0.25 * span < t < end - 0.25 * span]
    assert middle, f"no progress during a {span:.3f} s search"


CPP_EXAMPLE = r"""
#include <rmb/astar.hpp>
#include <cstdio>
int main() {
    rmb::GridMatrix grid = rmb::GridMatrix::Zero(20, 30);   // non-zero = obstacle
    grid.block(5, 0, 1, 25).setOnes();                       // a wall with a gap at the right
    rmb::Options options;                                    // RMB A*, n = 3, alpha = 0.007
    rmb::Result r = rmb::plan(grid, {0, 0}, {19, 0}, options);
    options.algorithm = rmb::from_string<rmb::Algorithm>("astar");
    rmb::Planner planner(grid);                              // reuses its buffers across queries
    rmb::Result a = planner.plan({0, 0}, {19, 0}, options);
    std::printf("%s %s %.6f %.6f %d\n", rmb::to_string(r.status).c_str(), rmb::to_string(a.status).c_str(),
                r.cost, a.cost, r.expanded < a.expanded);
    try {
        planner.plan({5, 3}, {0, 0}, options);
    } catch (const rmb::BlockedCell& e) {
        std::printf("%s\n", e.what());
    }
    return r && a ? 0 : 1;
}
"""


def test_cpp_entry_header_compiles_warning_free_and_plans(tmp_path: Path, cxx_command: list[str]) -> None:
    source = tmp_path / "example.cpp"
    source.write_text(CPP_EXAMPLE)
    exe = tmp_path / "example"
    build = subprocess.run([*cxx_command, str(source), "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    status_rmb, status_astar, cost_rmb, cost_astar, fewer = run.stdout.split("\n")[0].split()
    assert (status_rmb, status_astar, fewer) == ("found", "found", "1")
    grid = np.zeros((20, 30), bool)
    grid[5, :25] = True
    assert float(cost_astar) == pytest.approx(rmbcore.plan(grid, (0, 0), (19, 0), algorithm="astar").cost,
                                              abs=1e-6)
    assert float(cost_rmb) >= float(cost_astar) - 1e-9
    assert "start (5, 3) is an obstacle" in run.stdout
