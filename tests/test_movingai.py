"""Golden scenarios from outside (tier 2): MovingAI `.scen` optimal lengths.

For every map in ../shared/datasets/movingai, the optimal planners (no corner
cutting, octile and Euclidean heuristics) match the published optimal length
on at least 50 scenarios per map, spread over the buckets; `bench_rmb --check`
passes on the same folder. Tolerance: max(1e-3 * ref, 0.006), which fits the
files' printed precision (2 decimals for bg512, ~6 significant digits for the
2011 files).
"""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import rmbcore
from oracle import movingai_tolerance, spread
from rmbcore.maps import movingai

PER_MAP = 60


def map_files(directory: Path):
    return sorted(p for p in directory.glob("*.map") if Path(str(p) + ".scen").exists())


def test_every_map_matches_published_optimal_lengths(movingai_dir: Path) -> None:
    maps = map_files(movingai_dir)
    assert len(maps) >= 5
    optimal = [a for a in ("astar", "dijkstra", "jps", "jps_plus", "jps2", "jps2_plus") if a in rmbcore.ALGORITHMS]
    for map_path in maps:
        grid, scenarios = movingai.read_map_and_scen(map_path)
        sample = spread(scenarios, PER_MAP)
        assert len(sample) >= 50
        assert len({s.bucket for s in sample}) >= min(10, len({s.bucket for s in scenarios}))
        planner = rmbcore.Planner(grid)
        for s in sample:
            for algorithm in optimal:
                heuristics = ("octile", "euclidean") if algorithm == "astar" else ("euclidean",)
                for heuristic in heuristics:
                    r = planner.plan(s.start, s.goal, algorithm=algorithm, heuristic=heuristic)
                    where = f"{map_path.name}:{s.line} {algorithm}/{heuristic}"
                    assert r.found, where
                    assert abs(r.cost - s.optimal_length) <= movingai_tolerance(s.optimal_length), (
                        where, r.cost, s.optimal_length)


def test_rmb_on_movingai_is_valid_and_never_below_optimal(movingai_dir: Path) -> None:
    for map_path in map_files(movingai_dir)[:4]:
        grid, scenarios = movingai.read_map_and_scen(map_path)
        planner = rmbcore.Planner(grid)
        for s in spread(scenarios, 15):
            for n in (2, 3, 6):
                r = planner.plan(s.start, s.goal, algorithm="rmb", n=n)
                assert r.found, (map_path.name, s.line, n)
                assert r.cost >= s.optimal_length - movingai_tolerance(s.optimal_length)


def bench_rmb_executable(tmp_path_factory) -> str:
    found = shutil.which("bench_rmb")
    if found:
        return found
    cmake = shutil.which("cmake")
    if not cmake:
        pytest.fail("bench_rmb is not on PATH (pip install . puts it there) and cmake is not available")
    root = Path(__file__).resolve().parent.parent
    build = tmp_path_factory.mktemp("build")
    subprocess.run([cmake, "-S", str(root), "-B", str(build), f"-DPython_EXECUTABLE={sys.executable}"],
                   check=True, capture_output=True)
    subprocess.run([cmake, "--build", str(build), "--target", "bench_rmb"], check=True, capture_output=True)
    return str(build / "bench_rmb")


def test_bench_rmb_check_passes(movingai_dir: Path, tmp_path: Path, tmp_path_factory) -> None:
    exe = bench_rmb_executable(tmp_path_factory)
    out = tmp_path / "rows.csv"
    proc = subprocess.run(
        [exe, "--maps", str(movingai_dir), "--algorithms", "astar,dijkstra,rmb", "--n", "3",
         "--limit", "50", "--check", "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "check passed" in proc.stderr
    rows = list(csv.DictReader(out.open()))
    assert set(rows[0]) == {"map", "id", "bucket", "algorithm", "n", "status", "cost", "ref_cost", "expanded",
                            "generated", "checked", "time_ns", "fallbacks"}
    n_maps = len(map_files(movingai_dir))
    assert len(rows) == n_maps * 50 * 3
    for row in rows:
        if row["algorithm"] in ("astar", "dijkstra"):
            assert abs(float(row["cost"]) - float(row["ref_cost"])) <= movingai_tolerance(float(row["ref_cost"]))


def test_bench_rmb_check_catches_a_wrong_reference(tmp_path: Path, tmp_path_factory) -> None:
    exe = bench_rmb_executable(tmp_path_factory)
    grid = [[False] * 5 for _ in range(3)]
    movingai.write_map(tmp_path / "open.map", grid)
    movingai.write_scen(tmp_path / "open.map.scen", "open.map", (3, 5),
                        [(0, (0, 0), (0, 4), 4.0), (0, (0, 0), (2, 4), 3.5)])  # truth: 2 + 2*sqrt(2)
    proc = subprocess.run([exe, "--maps", str(tmp_path), "--algorithms", "astar", "--check"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert "MISMATCH" in proc.stderr and "open.map.scen:3" in proc.stderr


@pytest.mark.parametrize(
    "content, message",
    [
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "row 1 has 2 characters"),
        ("type octile\nheight x\nwidth 3\nmap\n...\n", "height is not an integer: 'x'"),
        ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "the header says 3 rows"),
    ],
)
def test_bench_rmb_names_file_and_line_of_bad_maps(tmp_path, tmp_path_factory, content, message) -> None:
    exe = bench_rmb_executable(tmp_path_factory)
    (tmp_path / "bad.map").write_text(content)
    (tmp_path / "bad.map.scen").write_text("version 1\n")
    proc = subprocess.run([exe, "--maps", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "bad.map:" in proc.stderr and message in proc.stderr
    with pytest.raises(rmbcore.errors.MapFormatError, match="bad.map:"):
        movingai.read_map(tmp_path / "bad.map")


def test_bench_rmb_rejects_scen_outside_map(tmp_path, tmp_path_factory) -> None:
    exe = bench_rmb_executable(tmp_path_factory)
    movingai.write_map(tmp_path / "m.map", [[0, 0], [0, 0]])
    (tmp_path / "m.map.scen").write_text("version 1\r\n0 maps/x/m.map 2 2 0 0 5 1 1.0\r\n")
    proc = subprocess.run([exe, "--maps", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "m.map.scen:2" in proc.stderr and "goal (x 5, y 1) is outside the map" in proc.stderr
    with pytest.raises(rmbcore.errors.MapFormatError, match=r"m.map.scen:2: goal \(x 5, y 1\)"):
        movingai.read_map_and_scen(tmp_path / "m.map")
