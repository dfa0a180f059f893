"""Hostile use of the native core: shared planners, thread limits, huge shapes
and coordinates, options at the edge of their range, memory on huge maps.

Each test reproduces a way the core once crashed or answered wrongly; huge
grids are sparse memory-mapped files (no real memory or disk is used).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from oracle import optimal_costs


def run_threads(work, count: int) -> None:
    """work(0) .. work(count - 1), each on its own thread, all started before any is joined."""
    threads = [threading.Thread(target=work, args=(k,)) for k in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def _shared_planner_queries(seed: int = 3, size: int = 120, count: int = 60):
    grid = np.random.default_rng(seed).random((size, size)) < 0.3
    free = [tuple(int(v) for v in c) for c in np.argwhere(~grid)]
    return grid, [(free[i * 7], free[-1 - i * 5]) for i in range(count)]


@pytest.mark.parametrize("algorithm", ["rmb", "bfs", "astar", "jps", "dfs"])
def test_one_planner_shared_by_threads_gives_the_sequential_answers(algorithm: str) -> None:
    grid, queries = _shared_planner_queries()
    planner = rmbcore.Planner(grid)
    want = [planner.plan(s, g, algorithm=algorithm) for s, g in queries]
    got: dict[tuple[int, int], rmbcore.PlanResult] = {}
    errors: list[BaseException] = []

    def work(k: int) -> None:
        try:
            for rep in range(3):
                for i in range(k, len(queries), 4):
                    got[(i, rep)] = planner.plan(*queries[i], algorithm=algorithm)
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    run_threads(work, 4)
    assert not errors
    assert len(got) == 3 * len(queries)
    for (i, _), r in got.items():
        w = want[i]
        assert (r.status, r.expanded, r.generated, r.checked) == (w.status, w.expanded, w.generated, w.checked)
        assert np.array_equal(r.path, w.path)


def test_shared_planner_paths_are_correct_under_threads() -> None:
    # Independent of the sequential run: each threaded astar answer is the oracle's.
    grid, queries = _shared_planner_queries(seed=4, size=60, count=24)
    planner = rmbcore.Planner(grid)
    results: list = [None] * len(queries)

    def work(k: int) -> None:
        for i in range(k, len(queries), 3):
            results[i] = planner.plan(*queries[i], algorithm="astar")

    run_threads(work, 3)
    for (s, g), r in zip(queries, results):
        best = optimal_costs(grid, s, "no_corner_cut")[g]
        if math.isinf(best):
            assert r.status == "no_path"
        else:
            assert r.cost == pytest.approx(best, rel=1e-9)


def test_plan_many_with_more_threads_than_it_can_start(tmp_path: Path) -> None:
    # Under an address-space limit just above what the interpreter uses, most
    # threads cannot get a stack: plan_many runs on those it could start
    # (at least the calling thread) and returns every result, or raises
    # MemoryError — it never aborts the interpreter.
    script = textwrap.dedent(
        """
        import resource, numpy as np, rmbcore
        grid = np.zeros((40, 40), bool); grid[5:35, 20] = True
        starts = np.array([(0, c) for c in range(40)]); goals = np.array([(39, 39 - c) for c in range(40)])
        want = [rmbcore.plan(grid, tuple(s), tuple(g), algorithm="astar").cost for s, g in zip(starts, goals)]
        used = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
        resource.setrlimit(resource.RLIMIT_AS, (used + (24 << 20), resource.RLIM_INFINITY))
        try:
            got = rmbcore.plan_many(grid, starts, goals, threads=1024, algorithm="astar")
        except MemoryError:
            print("memory error")
        else:
            assert [r.cost for r in got] == want
            print("ok", len(got))
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() in ("ok 40", "memory error")
    assert "terminate called" not in proc.stderr


def test_plan_many_caps_threads_and_equals_plan() -> None:
    grid = np.zeros((30, 30), bool)
    grid[3:27, 15] = True
    starts = np.array([(r, 0) for r in range(30)])
    goals = np.array([(29 - r, 29) for r in range(30)])
    got = rmbcore.plan_many(grid, starts, goals, threads=1024, algorithm="rmb")
    for s, g, r in zip(starts, goals, got):
        w = rmbcore.plan(grid, tuple(s), tuple(g), algorithm="rmb")
        assert (r.status, r.expanded, r.cost) == (w.status, w.expanded, w.cost)


def _bench_rmb() -> str | None:
    found = shutil.which("bench_rmb")
    if found:
        return found
    candidate = Path(sys.executable).with_name("bench_rmb")
    return str(candidate) if candidate.exists() else None


def test_bench_rmb_refuses_a_huge_block_range(tmp_path: Path) -> None:
    exe = _bench_rmb()
    if exe is None:
        pytest.skip("bench_rmb is not installed next to this interpreter")
    (tmp_path / "a.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    (tmp_path / "a.map.scen").write_text("version 1\n0\ta.map\t2\t2\t0\t0\t1\t1\t1.41421356\n")
    proc = subprocess.run([exe, "--maps", str(tmp_path), "--n", "1..2147483647"], capture_output=True, text=True,
                          timeout=30)
    assert proc.returncode == 2
    assert "2147483647" in proc.stderr


def test_bench_rmb_without_scenarios_fails_instead_of_passing(tmp_path: Path) -> None:
    exe = _bench_rmb()
    if exe is None:
        pytest.skip("bench_rmb is not installed next to this interpreter")
    (tmp_path / "a.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    proc = subprocess.run([exe, "--maps", str(tmp_path), "--check", "--out", str(tmp_path / "o.csv")],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert "passed" not in proc.stderr and "no scenarios" in proc.stderr


def _sparse_grid(tmp_path: Path, rows: int, cols: int = 1) -> np.memmap:
    path = tmp_path / f"grid_{rows}x{cols}.bin"
    with open(path, "wb") as f:
        f.truncate(rows * cols)  # a sparse file: reads as zeros, uses no disk
    return np.memmap(path, dtype=np.bool_, mode="r+", shape=(rows, cols))


def test_a_side_beyond_32_bits_is_refused_not_wrapped(tmp_path: Path) -> None:
    grid = _sparse_grid(tmp_path, 2**32 + 5)
    with pytest.raises(rmbcore.InvalidOptionError, match="4294967301"):
        rmbcore.plan(grid, (0, 0), (3, 0), algorithm="astar")
    with pytest.raises(rmbcore.InvalidOptionError, match="4294967301"):
        rmbcore.Planner(grid)


def test_coordinates_above_2_30_are_not_clamped(tmp_path: Path) -> None:
    rows = 2**30 + 16
    grid = _sparse_grid(tmp_path, rows)
    base = 2**30
    grid[base, 0] = grid[base + 5, 0] = grid[base + 12, 0] = True  # two pockets: rows +1..+4 and +6..+11
    a, b = (base + 1, 0), (base + 10, 0)
    assert rmbcore.segment_free(grid, a, b) is False  # through the obstacle at +5
    assert rmbcore.segment_free(grid, (base + 6, 0), b) is True
    planner = rmbcore.Planner(grid)
    r = planner.plan((base + 6, 0), (base + 11, 0), algorithm="astar")
    assert r.found and r.path[0].tolist() == [base + 6, 0] and r.path[-1].tolist() == [base + 11, 0]
    assert r.cost == 5.0
    assert planner.plan(a, b, algorithm="astar").status == "no_path"
    with pytest.raises(rmbcore.BlockedCellError, match=str(base + 5)):
        planner.plan((base + 5, 0), b, algorithm="astar")
    # Queries on a 2^30-cell grid touch a few tiles of search state, not 16 GiB.
    assert planner._native.state_allocated_bytes < 64 << 20


def test_memory_grows_with_the_search_not_the_map(tmp_path: Path) -> None:
    grid = _sparse_grid(tmp_path, 20000, 20000)
    planner = rmbcore.Planner(grid)
    r = planner.plan((10000, 10000), (10000, 10040), algorithm="astar", heuristic="octile")
    assert r.found and r.cost == 40.0
    # 20000^2 cells at 16 bytes would be 6.4 GB; the tile table is 3 MB and the
    # query touches a few 16 KiB tiles.
    assert planner._native.state_allocated_bytes < 8 << 20


@pytest.mark.parametrize("name, value", [("alpha", 1e299), ("weight", 1.7e308), ("alpha", 1e7)])
def test_huge_factors_are_refused_with_a_short_message(name: str, value: float) -> None:
    with pytest.raises(rmbcore.InvalidOptionError) as info:
        rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), **{name: value})
    message = str(info.value)
    assert name in message and len(message) < 120


def test_shared_planner_thread_safety_reproducer_from_the_report() -> None:
    # The reproducer as reported: 4 threads x 300 queries on one Planner over a
    # 300 x 300 grid; before, rmb crashed and astar returned paths through walls.
    grid = np.random.default_rng(3).random((300, 300)) < 0.3
    free = [tuple(int(v) for v in c) for c in np.argwhere(~grid)]
    planner = rmbcore.Planner(grid)
    bad: list = []

    def work(k: int) -> None:
        for i in range(0, 300, 6):
            s, g = free[i * 7 + k], free[-1 - i * 5]
            r = planner.plan(s, g, algorithm="astar")
            if r.found:
                cells = r.cells()
                if grid[cells[:, 0], cells[:, 1]].any() or tuple(cells[0]) != s or tuple(cells[-1]) != g:
                    bad.append((s, g))

    run_threads(work, 4)
    assert not bad


if os.name != "posix":  # pragma: no cover
    pytestmark = pytest.mark.skip(reason="sparse files and rlimits are POSIX")


@pytest.mark.parametrize("algorithm", ["jps", "jps_plus", "jps2", "jps2_plus"])
def test_one_off_jump_point_plans_see_a_grid_changed_in_place(algorithm: str) -> None:
    # plan() keeps jps's tables for a grid whose cells did not change; a grid
    # changed in place (same array, same memory) must be planned on as it is now.
    grid = np.zeros((40, 40), bool)
    first = rmbcore.plan(grid, (20, 0), (20, 39), algorithm=algorithm)
    assert first.cost == 39.0
    again = rmbcore.plan(grid, (20, 0), (20, 39), algorithm=algorithm)  # tables kept
    assert again.cost == 39.0 and again.expanded == first.expanded
    grid[5:40, 20] = True  # a wall across the straight line, in place
    want = optimal_costs(grid, (20, 0), "no_corner_cut")[(20, 39)]
    changed = rmbcore.plan(grid, (20, 0), (20, 39), algorithm=algorithm)
    assert changed.cost == pytest.approx(want, rel=1e-9) and changed.cost > 39.0
    cells = changed.cells()
    assert not grid[cells[:, 0], cells[:, 1]].any()


def test_the_buffers_a_planner_accounts_for_include_open_list_positions_and_the_corridor() -> None:
    # What the per-thread pool weighs against its 64 MiB release rule: every buffer that grows with
    # the searches, not only the 16-byte search state.
    grid = np.zeros((600, 600), bool)
    indexed, heap = rmbcore.Planner(grid), rmbcore.Planner(grid)
    assert indexed.plan((0, 0), (599, 599), algorithm="dijkstra", open_list="indexed").found
    assert heap.plan((0, 0), (599, 599), algorithm="dijkstra", open_list="heap").found
    # The indexed OPEN list keeps a 4-byte heap position for every cell it pushed.
    assert indexed._native.state_allocated_bytes >= heap._native.state_allocated_bytes + 3.5 * grid.size
    big = np.zeros((2000, 2000), bool)
    plain, corridor = rmbcore.Planner(big), rmbcore.Planner(big)
    assert plain.plan((5, 5), (5, 40), algorithm="rmb").found
    assert corridor.plan((5, 5), (5, 40), algorithm="rmb", corridor=1).found
    # The corridor search's byte grid has the map's shape.
    assert corridor._native.state_allocated_bytes >= plain._native.state_allocated_bytes + big.size


def test_past_2_19_cells_the_indexed_open_list_runs_the_heap_with_the_same_results() -> None:
    grid = np.random.default_rng(3).random((800, 800)) < 0.2  # 640,000 cells
    grid[0, 0] = grid[-1, -1] = False
    results, planners = {}, {}
    for open_list in ("indexed", "heap"):
        planners[open_list] = rmbcore.Planner(grid)
        results[open_list] = planners[open_list].plan((0, 0), (799, 799), algorithm="dijkstra", open_list=open_list)
    a, b = results["indexed"], results["heap"]
    assert a.found and (a.path == b.path).all() and (a.expanded, a.generated) == (b.expanded, b.generated)
    # No heap positions were kept: the heap ran.
    assert planners["indexed"]._native.state_allocated_bytes == planners["heap"]._native.state_allocated_bytes
