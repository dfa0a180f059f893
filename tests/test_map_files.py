"""Map files: a failed save loses nothing, ROS YAML numbers in every form map_server reads."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from rmbcore.errors import MapFormatError
from rmbcore.maps import GridMap, load_map, read_ros_metadata, save_map

resource = pytest.importorskip("resource", reason="file size limits (ulimit -f) are POSIX")

# ------------------------------------------------------------------ atomic saves


def _save_limited(path: Path, limit_bytes: int, seed: int = 1) -> subprocess.CompletedProcess:
    """Save a random 200 x 300 map to ``path`` in a process whose files may not grow past ``limit_bytes``."""
    code = textwrap.dedent(f"""
        import numpy as np, rmbcore
        grid = np.random.default_rng({seed}).random((200, 300)) < 0.3
        scenarios = [(0, (0, 0), (1, 1), 1.0)] if {str(path)!r}.endswith(".map") else None
        rmbcore.save_map(rmbcore.GridMap(grid, resolution=0.1), {str(path)!r}, **({{"scenarios": scenarios}}
                         if scenarios else {{}}))
    """)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          preexec_fn=limit)


@pytest.mark.parametrize("name", ["m.yaml", "m.png", "m.pgm", "m.map", "m.npy"])
def test_a_save_over_the_file_size_limit_leaves_the_old_map_loadable(tmp_path, name):
    old = np.zeros((12, 17), bool)
    old[3, 4:9] = True
    target = tmp_path / name
    save_map(GridMap(old, resolution=0.05), target, **({"scenarios": [(0, (0, 0), (11, 16), 20.0)]}
                                                       if name.endswith(".map") else {}))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    done = _save_limited(target, 2048)
    assert done.returncode != 0, done.stdout
    assert "OSError" in done.stderr, done.stderr  # "File too large", or numpy's "N requested and M written"
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert after == before  # the old files, byte for byte, and no temporary or empty file beside them
    assert (load_map(target).occupancy == old).all()


def test_a_failed_save_of_a_new_map_leaves_no_file(tmp_path):
    done = _save_limited(tmp_path / "new.yaml", 2048)
    assert done.returncode != 0
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_save_within_the_limit_replaces_the_map(tmp_path):
    target = tmp_path / "m.yaml"
    save_map(np.zeros((5, 5), bool), target)
    done = _save_limited(target, 10**7, seed=2)
    assert done.returncode == 0, done.stderr
    expected = np.random.default_rng(2).random((200, 300)) < 0.3
    assert (load_map(target).occupancy == expected).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pgm", "m.yaml"]


def test_a_save_keeps_the_permissions_a_new_file_gets(tmp_path):
    mask = os.umask(0o022)
    os.umask(mask)
    save_map(np.zeros((5, 5), bool), tmp_path / "m.npy")
    assert (tmp_path / "m.npy").stat().st_mode & 0o777 == 0o666 & ~mask


# ------------------------------------------------------------------ ROS YAML numbers


def _ros_map(tmp_path: Path, resolution: str, origin: str = "[0, 0, 0]", extra: str = "") -> Path:
    save_map(GridMap(np.zeros((4, 6), bool)), tmp_path / "base.yaml")
    path = tmp_path / "m.yaml"
    path.write_text(f"image: base.pgm\nresolution: {resolution}\norigin: {origin}\n{extra}")
    return path


@pytest.mark.parametrize("text, value", [
    ("5e-2", 0.05), ("5E-2", 0.05), ("5e+0", 5.0), ("1e1", 10.0), (".5", 0.5), ("+.5", 0.5), ("+1.", 1.0),
    ("1.", 1.0), ("0.05", 0.05), ("2", 2.0), ("+2", 2.0), ("1.5e-1", 0.15), (".5e1", 5.0), ("010", 10.0),
    ("0o10", 8.0), ("0x10", 16.0),
])
def test_ros_yaml_numbers_in_every_yaml_1_2_form(tmp_path, text, value):
    m = load_map(_ros_map(tmp_path, text))
    assert m.resolution == pytest.approx(value, rel=1e-15)


def test_ros_yaml_origin_and_thresholds_in_exponent_form(tmp_path):
    path = _ros_map(tmp_path, "5e-2", "[-1e1, +2.5E1, -.5]", "occupied_thresh: 6.5e-1\nfree_thresh: 1.96e-1\n")
    meta = read_ros_metadata(path)
    assert meta.origin == (-10.0, 25.0, -0.5)
    assert (meta.occupied_thresh, meta.free_thresh) == (0.65, 0.196)
    m = rmbcore.load_map(path)
    assert m.origin == (-10.0, 25.0, -0.5) and m.resolution == 0.05


@pytest.mark.parametrize("text", ["1:30", "5e", "e5", ".", "1.2.3", "5e-", "0x", "1e5x", "--1", "'5e-2'", "five"])
def test_ros_yaml_still_refuses_what_is_not_a_number(tmp_path, text):
    with pytest.raises(MapFormatError, match=r"m\.yaml: .*resolution|m\.yaml: not valid YAML"):
        load_map(_ros_map(tmp_path, text))


def test_negate_stays_an_integer_flag(tmp_path):
    assert read_ros_metadata(_ros_map(tmp_path, "5e-2", extra="negate: 1\n")).negate is True
    with pytest.raises(MapFormatError, match=r"key 'negate': expected 0 or 1, got 1\.0"):
        read_ros_metadata(_ros_map(tmp_path, "5e-2", extra="negate: 1e0\n"))
