"""``rmbcore plan --plot``: a failed write is exit 3 with nothing left behind; the path reported is the one written."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")
resource = pytest.importorskip("resource", reason="file size limits (ulimit -f) are POSIX")

from rmbcore.cli import main  # noqa: E402
from rmbcore.maps import example_ros_map  # noqa: E402


@pytest.fixture()
def floor(tmp_path: Path) -> Path:
    return example_ros_map(tmp_path / "floor")


def _plan(floor: Path, plot: str) -> list[str]:
    return ["plan", str(floor), "--start", "9,8", "--goal", "29,80", "--plot", plot]


def test_plot_under_a_file_size_limit_exits_three_and_leaves_no_file(tmp_path, floor):
    out = tmp_path / "pictures"
    out.mkdir()

    def small_files() -> None:  # a picture of this map is ~20 kB; nothing over 4 kB may be written
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    run = subprocess.run([sys.executable, "-m", "rmbcore", *_plan(floor, str(out / "p.png"))],
                         capture_output=True, text=True, timeout=120, preexec_fn=small_files)
    assert run.returncode == 3, run.stderr
    [line] = run.stderr.strip().splitlines()
    assert line.startswith("rmbcore: out of resources: ") and "--plot" in line, line
    assert list(out.iterdir()) == []  # no 0-byte picture, no temporary file


def test_plot_over_an_old_picture_that_fails_keeps_the_old_one(tmp_path, floor):
    picture = tmp_path / "p.png"
    assert main(_plan(floor, str(picture))) == 0
    old = picture.read_bytes()

    def small_files() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    run = subprocess.run([sys.executable, "-m", "rmbcore", *_plan(floor, str(picture)), "--smooth"],
                         capture_output=True, text=True, timeout=120, preexec_fn=small_files)
    assert run.returncode == 3, run.stderr
    assert picture.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["floor", "p.png"]


def test_plot_to_dev_full_fails(floor, capsys):
    if not Path("/dev/full").exists():
        pytest.skip("needs /dev/full")
    assert main(_plan(floor, "/dev/full")) == 3
    assert "No space left on device" in capsys.readouterr().err
    assert not Path("/dev/full.png").exists()


def test_plot_without_an_extension_reports_the_path_written(tmp_path, floor, capsys):
    assert main(_plan(floor, str(tmp_path / "picture")) + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["plot"] == str(tmp_path / "picture.png")
    assert (tmp_path / "picture.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "picture").exists()
    assert main(_plan(floor, str(tmp_path / "picture"))) == 0
    assert f"plot       {tmp_path / 'picture.png'}" in capsys.readouterr().out


def test_plot_in_an_unknown_format_is_bad_input(tmp_path, floor, capsys):
    assert main(_plan(floor, str(tmp_path / "p.xyz"))) == 2
    assert "matplotlib cannot write 'xyz' pictures" in capsys.readouterr().err
    assert list(p.name for p in tmp_path.iterdir()) == ["floor"]


def test_plot_svg_is_written_as_svg(tmp_path, floor):
    assert main(_plan(floor, str(tmp_path / "p.svg"))) == 0
    assert b"<svg" in (tmp_path / "p.svg").read_bytes()[:1000]
    assert os.path.getsize(tmp_path / "p.svg") > 1000
