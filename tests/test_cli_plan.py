"""``rmbcore plan``: output, exit codes, world poses, smoothing, plotting, bad input."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from oracle import optimal_costs
from rmbcore import maps
from rmbcore.cli import main
from rmbcore.cli.plan import parse_cell, parse_point
from rmbcore.errors import InvalidOptionError
from rmbcore.registry import OPTIONS


@pytest.fixture()
def ros_map(tmp_path: Path) -> Path:
    return maps.example_ros_map(tmp_path)


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_text_output_and_exit_zero(capsys, ros_map: Path) -> None:
    code, out, err = run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "29,80", "--algorithm", "astar")
    assert code == 0 and err == ""
    fields = dict(line.split(None, 1) for line in out.strip().splitlines())
    assert fields["status"] == "found"
    expected = rmbcore.plan(rmbcore.load_map(ros_map), (9, 8), (29, 80), algorithm="astar")
    assert fields["cost"].startswith(f"{expected.cost:.3f} cells = {expected.cost * 0.05:.3f} m")
    assert int(fields["expanded"]) == expected.expanded
    assert fields["time"].endswith(" ms")


def test_json_matches_the_library(capsys, ros_map: Path) -> None:
    code, out, _ = run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "29,80", "--n", "4", "--json")
    doc = json.loads(out)
    m = rmbcore.load_map(ros_map)
    expected = rmbcore.plan(m, (9, 8), (29, 80), n=4)
    assert code == 0 and doc["status"] == "found" and doc["found"] is True
    assert doc["cost"] == pytest.approx(expected.cost) and doc["path"] == expected.path.tolist()
    assert np.allclose(doc["path_world"], rmbcore.cell_to_world(m, expected.path))
    assert doc["options"]["n"] == 4 and doc["resolution"] == 0.05 and doc["origin"] == [-1.0, -0.5, 0.0]


def test_world_poses_with_negative_coordinates_radius_smooth_and_plot(capsys, ros_map: Path, tmp_path: Path) -> None:
    png = tmp_path / "out.png"
    code, out, err = run(
        capsys, "plan", ros_map, "--start-world", "-0.6,2.0", "--goal-world", "3.0,1.0",
        "--robot-radius", "0.15", "--smooth", "--plot", png, "--json",
    )
    assert code == 0, err
    doc = json.loads(out)
    m = rmbcore.load_map(ros_map)
    assert tuple(doc["start"]) == rmbcore.world_to_cell(m, (-0.6, 2.0))
    assert tuple(doc["goal"]) == rmbcore.world_to_cell(m, (3.0, 1.0))
    assert doc["cost"] <= doc["cost_before_smoothing"] + 1e-9
    inflated = rmbcore.inflate(m, 0.15)
    cells = rmbcore.PlanResult("found", np.array(doc["path"], np.int32), 0, 0, 0, 0, 0).cells()
    assert not inflated[cells[:, 0], cells[:, 1]].any()
    from PIL import Image

    with Image.open(png) as image:
        assert image.size[0] > 300 and image.size[1] > 200


def test_no_path_exits_one(capsys, tmp_path: Path) -> None:
    grid = np.zeros((10, 10), bool)
    grid[:, 5] = True
    maps.save_map(grid, tmp_path / "wall.map")
    code, out, _ = run(capsys, "plan", tmp_path / "wall.map", "--start", "0,0", "--goal", "0,9")
    assert code == 1 and "no_path" in out
    code, out, _ = run(capsys, "plan", tmp_path / "wall.map", "--start", "0,0", "--goal", "0,9", "--json")
    assert code == 1 and json.loads(out)["cost"] is None


def test_strict_rmb_may_give_up(capsys, tmp_path: Path) -> None:
    # A corridor whose goal is off the n = 4 lattice: --strict is the library's complete=False.
    grid = np.ones((3, 12), bool)
    grid[1, :11] = False
    grid[0, 10] = False
    maps.save_map(grid, tmp_path / "c.npy")
    code_strict, out, _ = run(capsys, "plan", tmp_path / "c.npy", "--start", "1,0", "--goal", "0,10",
                              "--n", "4", "--strict", "--json")
    code_complete, _, _ = run(capsys, "plan", tmp_path / "c.npy", "--start", "1,0", "--goal", "0,10", "--n", "4")
    expected = rmbcore.plan(grid, (1, 0), (0, 10), n=4, complete=False)
    assert code_strict == (0 if expected.found else 1) and json.loads(out)["status"] == expected.status
    assert code_complete == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "9;8", "--goal", "29,80"], "--start: expected R,C (two integers, row then column), got '9;8'"),
        (["--start", "9,8", "--goal", "29,eighty"], "--goal: expected R,C"),
        (["--start", "9,8"], "missing --goal R,C"),
        (["--start", "9,8", "--start-world", "1,1", "--goal", "29,80"], "give --start or --start-world, not both"),
        (["--start", "99,8", "--goal", "29,80"], "start (99, 8) is outside the grid of shape (60, 90)"),
        (["--start", "0,0", "--goal", "29,80"], "start (0, 0) is an obstacle"),
        (["--start", "9,8", "--goal", "29,80", "--algorithm", "warp"], "unknown algorithm 'warp'"),
        (["--start", "9,8", "--goal", "29,80", "--n", "0"], "n (motion block size) must be between"),
        (["--start", "9,8", "--goal", "29,80", "--robot-radius", "0.5"], "within the robot radius 0.5 m"),
        (["--start-world", "9,8", "--goal", "29,80"], "--start-world: point (x 9, y 8) m is outside the map"),
        (["--start-world", "1,nan", "--goal", "29,80"], "--start-world: expected X,Y"),
        (["--start", "9,8", "--goal", "29,80", "--negate"], "--negate: for image maps only"),
        (["--start", "9,8", "--goal", "29,80", "--threshold", "50.5"], "whole percent"),
        (["--start", "9,8", "--goal", "29,80", "--corridor", "-1"],
         "corridor must be between 0 (off) and 1000000, got -1"),
        (["--start", "9,8", "--goal", "29,80", "--corridor", "1000001"], "got 1000001"),
        (["--start", "9,8", "--goal", "29,80", "--open-list", "fifo"], "unknown open list 'fifo'"),
        (["--start", "9,8", "--goal", "29,80", "--open-list", "radix"],
         "open_list='radix' is for astar and dijkstra, not 'rmb'"),
    ],
)
def test_bad_input_exits_two_with_one_line(capsys, ros_map: Path, args: list[str], message: str) -> None:
    code, out, err = run(capsys, "plan", ros_map, *args)
    assert code == 2 and out == ""
    assert err.startswith("rmbcore: error: ") and err.count("\n") == 1, err
    assert message in err, err


def test_corridor_and_open_list_reach_the_planner(capsys, ros_map: Path) -> None:
    """--corridor and --open-list plan as rmbcore.plan with them; the corridor's path is never
    longer than RMB's, and no shorter than the optimum (an independent oracle: scipy's Dijkstra)."""
    m = rmbcore.load_map(ros_map)
    ends = ["--start", "9,8", "--goal", "29,80", "--json"]
    code, out, _ = run(capsys, "plan", ros_map, *ends, "--corridor", "3")
    doc = json.loads(out)
    alone = rmbcore.plan(m, (9, 8), (29, 80))
    expected = rmbcore.plan(m, (9, 8), (29, 80), corridor=3)
    assert code == 0 and doc["status"] == "found" and doc["options"]["corridor"] == 3
    assert doc["path"] == expected.path.tolist() and doc["cost"] == pytest.approx(expected.cost)
    assert doc["cost"] <= alone.cost + 1e-9
    optimum = optimal_costs(m.occupancy, (9, 8), OPTIONS["diagonal"].default)[29, 80]
    assert doc["cost"] >= optimum - 1e-9
    for open_list in OPTIONS["open_list"].choices:
        code, out, _ = run(capsys, "plan", ros_map, *ends, "--algorithm", "dijkstra", "--open-list", open_list)
        doc = json.loads(out)
        assert code == 0 and doc["options"]["open_list"] == open_list
        assert doc["cost"] == pytest.approx(optimum)


def test_bad_map_files_exit_two(capsys, tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text("image: gone.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    code, _, err = run(capsys, "plan", tmp_path / "m.yaml", "--start", "0,0", "--goal", "1,1")
    assert code == 2 and f"{tmp_path / 'm.yaml'}: key 'image': the file 'gone.pgm' does not exist" in err
    code, _, err = run(capsys, "plan", tmp_path / "none.png", "--start", "0,0", "--goal", "1,1")
    assert code == 2 and "none.png" in err


def test_unknown_policy_option(capsys, ros_map: Path) -> None:
    # (5, 75) lies in the example's unmapped corner.
    code, _, err = run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "5,75")
    assert code == 2 and "goal (5, 75) is an obstacle" in err
    code, out, _ = run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "5,75", "--unknown", "free")
    assert code == 0 and "found" in out


def test_parsers() -> None:
    assert parse_cell(" 3 , -4 ") == (3, -4)
    assert parse_point("-1.5e1,+.25") == (-15.0, 0.25)
    for bad in ("", "1", "1,2,3", "1.5,2", "a,b", "1,,2", "1 2", "0x1,2", "1,2\n3"):
        with pytest.raises(InvalidOptionError, match="expected R,C"):
            parse_cell(bad)
    for bad in ("", "1", "inf,0", "1e999,0", "1;2", "--1,2"):
        with pytest.raises(InvalidOptionError, match="--start-world"):
            parse_point(bad)


@pytest.mark.skipif(shutil.which("rmbcore") is None, reason="the rmbcore script is not on PATH")
def test_installed_command(ros_map: Path) -> None:
    ok = subprocess.run(["rmbcore", "plan", str(ros_map), "--start", "9,8", "--goal", "29,80"],
                        capture_output=True, text=True)
    assert ok.returncode == 0 and "found" in ok.stdout
    bad = subprocess.run(["rmbcore", "plan", str(ros_map), "--start", "9", "--goal", "29,80"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "got '9'" in bad.stderr
