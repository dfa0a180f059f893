"""bench_rmb never passes a lost row for a complete run: a failed write is exit 3 naming where."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def _bench_rmb() -> str:
    found = shutil.which("bench_rmb") or str(Path(sys.executable).with_name("bench_rmb"))
    if not Path(found).exists():
        pytest.skip("bench_rmb is not installed next to this interpreter")
    return found


@pytest.fixture
def maps(tmp_path: Path) -> Path:
    (tmp_path / "a.map").write_text("type octile\nheight 3\nwidth 3\nmap\n...\n.@.\n...\n")
    (tmp_path / "a.map.scen").write_text("version 1\n0\ta.map\t3\t3\t0\t0\t2\t2\t4\n")
    return tmp_path


needs_dev_full = pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")


def test_bench_rmb_writes_its_rows(maps: Path) -> None:
    out = maps / "rows.csv"
    proc = subprocess.run([_bench_rmb(), "--maps", str(maps), "--check", "--out", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    lines = out.read_text().splitlines()
    assert lines[0].startswith("map,id,bucket") and len(lines) > 1


@needs_dev_full
def test_a_failed_write_to_the_out_file_is_an_error_naming_it(maps: Path) -> None:
    proc = subprocess.run([_bench_rmb(), "--maps", str(maps), "--out", "/dev/full"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 3, proc.stderr
    assert "'/dev/full'" in proc.stderr


@needs_dev_full
def test_a_failed_write_to_standard_output_is_an_error(maps: Path) -> None:
    with open("/dev/full", "w") as full:
        proc = subprocess.run([_bench_rmb(), "--maps", str(maps)], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=60)
    assert proc.returncode == 3, proc.stderr
    assert "standard output" in proc.stderr
