"""What a hostile caller does to the Python side, each ending in a right answer or a typed error.

One test (or a few) per reproducer of the robustness issue that lives in
Python: truncated PNGs (6), OccupancyGrid values beyond int16 (7), two runs on
one output folder (8), dataset images of the wrong size (9), workers outliving
a killed parent (10), exit codes (12), strict JSON (13), huge option values
(14) and the small ones (16).
"""

from __future__ import annotations

import errno
import json
import os
import signal
import sqlite3
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import rmbcore
import rmbcore.paper.experiment as experiment
from rmbcore import maps
from rmbcore.cli import main
from rmbcore.errors import InvalidOptionError, MapFormatError
from rmbcore.maps.movingai import read_map, read_scen
from rmbcore.paper.datasets import load_image, prepared_map
from rmbcore.paper.runner import LOCK_NAME, output_lock

LINUX_PROC = Path("/proc/self/stat").exists()
try:
    import fcntl  # noqa: F401
    HAVE_FCNTL = True
except ImportError:
    HAVE_FCNTL = False


# --------------------------------------------------------------------------- PNG files by hand


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _png(width: int, height: int, raw: bytes, interlace: int = 0) -> bytes:
    """A grey 8-bit PNG whose zlib stream holds ``raw`` (filter bytes included), complete or not."""
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, interlace)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", zlib.compress(raw))
            + _chunk(b"IEND", b""))


def _rows(width: int, count: int, value: int = 255) -> bytes:
    return b"".join(b"\x00" + bytes([value]) * width for _ in range(count))


def _adam7_raw(width: int, height: int, value: int = 255) -> bytes:
    raw = b""
    for x0, y0, dx, dy in ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2),
                           (0, 1, 1, 2)):
        pw, ph = -(-(width - x0) // dx), -(-(height - y0) // dy)
        if pw > 0 and ph > 0:
            raw += _rows(pw, ph, value)
    return raw


# --------------------------------------------------------------------------- 6: truncated PNG


def test_png_with_ten_of_its_thousand_rows_is_refused_by_every_loader(tmp_path: Path) -> None:
    path = tmp_path / "short.png"
    path.write_bytes(_png(1000, 1000, _rows(1000, 10)))
    # Pillow itself loads it, the missing rows black: 990,000 cells blocked without a word.
    with Image.open(path) as image:
        image.load()
        assert int((np.asarray(image) == 0).sum()) == 990 * 1000
    for load in (maps.load_map, lambda p: maps.load_map(p, negate=True), load_image):
        with pytest.raises(MapFormatError, match=r"short\.png: truncated image: its data holds 10 of its 1000 rows"):
            load(path)
    (tmp_path / "m.yaml").write_text("image: short.png\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFormatError, match=r"m\.yaml: key 'image'.*truncated image"):
        maps.load_map(tmp_path / "m.yaml")


def test_complete_pngs_still_load_plain_and_interlaced(tmp_path: Path) -> None:
    (tmp_path / "full.png").write_bytes(_png(37, 23, _rows(37, 23)))
    assert not maps.load_map(tmp_path / "full.png").occupancy.any()
    (tmp_path / "adam7.png").write_bytes(_png(37, 23, _adam7_raw(37, 23), interlace=1))
    assert not maps.load_map(tmp_path / "adam7.png").occupancy.any()
    raw = _adam7_raw(37, 23)
    (tmp_path / "adam7_short.png").write_bytes(_png(37, 23, raw[: len(raw) // 2], interlace=1))
    with pytest.raises(MapFormatError, match=r"adam7_short\.png: .*truncated"):
        maps.load_map(tmp_path / "adam7_short.png")


# --------------------------------------------------------------------------- 7: OccupancyGrid values


@pytest.mark.parametrize("value", [65536, 65586, 2**40, -65537])
@pytest.mark.parametrize("dtype", [np.int64, None])
def test_occupancy_values_beyond_int16_are_refused_not_wrapped(value: int, dtype) -> None:
    data = np.array([0, value, 0, 0], dtype=dtype)
    with pytest.raises(InvalidOptionError, match=rf"occupancy value {value} at data index 1 "):
        maps.from_occupancy_grid(data, width=2, height=2)


def test_occupancy_uint64_beyond_int64_is_refused() -> None:
    with pytest.raises(InvalidOptionError, match=r"occupancy value 18446744073709551615 "):
        maps.from_occupancy_grid(np.array([0, 2**64 - 1], np.uint64), width=2, height=1)


# --------------------------------------------------------------------------- 8: one run per output folder


def _reproduce(out: Path, configs: str, maps_per_family: int = 2, workers: int = 1) -> list[str]:
    return [sys.executable, "-m", "rmbcore", "reproduce", "--out", str(out), "--workers", str(workers),
            "--sizes", "261x261", "--families", "mazes", "--maps-per-family", str(maps_per_family),
            "--configs", configs, "--no-report"]


def _env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k != "RMBCORE_DATASET"}


_HOLDER = """
import sys, time
from rmbcore.paper.runner import output_lock
with output_lock(sys.argv[1], "reproduce", {"configs": "somebody else's"}):
    print("locked", flush=True)
    time.sleep(120)
"""


@pytest.mark.skipif(not HAVE_FCNTL, reason="output locks need POSIX fcntl")
def test_a_held_output_folder_is_refused_naming_the_holder_and_a_killed_holder_leaves_no_lock(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", _HOLDER, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        refused = subprocess.run(_reproduce(out, "astar"), env=_env(), capture_output=True, text=True, timeout=120)
        assert refused.returncode == 2, refused.stderr
        [line] = refused.stderr.strip().splitlines()
        assert f"{out} is in use by another reproduce run (pid {holder.pid}," in line
        assert "with other settings (" in line and "use another --out, or wait for it to finish" in line
        assert not (out / "results.sqlite").exists()  # refused before touching anything
    finally:
        holder.kill()
        holder.wait()
    done = subprocess.run(_reproduce(out, "astar"), env=_env(), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr  # SIGKILL released the lock: nothing stale
    assert "2 maps planned now" in done.stdout


def test_the_same_output_folder_twice_in_one_process_is_refused(tmp_path):
    with output_lock(tmp_path, "reproduce", {}):
        with pytest.raises(experiment.OutputInUseError, match="in this process"):
            experiment.run_experiment(tmp_path, families=["mazes"], sizes=["261x261"], maps_per_family=1,
                                      configs=experiment.configs_named(["astar"]))
        assert not (tmp_path / "results.sqlite").exists()


@pytest.mark.skipif(not HAVE_FCNTL, reason="output locks need POSIX fcntl")
def test_a_refused_run_leaves_the_holders_note_for_the_next_one(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", _HOLDER, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        for _ in range(2):
            refused = subprocess.run(_reproduce(out, "astar"), env=_env(), capture_output=True, text=True,
                                     timeout=120)
            assert refused.returncode == 2, refused.stderr
            assert f"in use by another reproduce run (pid {holder.pid}," in refused.stderr
            assert "with other settings (" in refused.stderr
    finally:
        holder.kill()
        holder.wait()


# A run between taking the folder's lock (byte 0 of the lock file) and writing its note, which it
# does holding byte 1: it writes the note when told to (a line on stdin).
_SLOW_NOTE = """
import fcntl, json, os, sys
fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT, 0o644)
fcntl.lockf(fd, fcntl.LOCK_EX, 1, 1)
fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB, 1, 0)
print("locked", flush=True)
sys.stdin.readline()
note = {"pid": os.getpid(), "command": "slow", "started_at": "now", "run": "reproduce",
        "protocol": {"configs": "slow"}}
os.pwrite(fd, json.dumps(note).encode(), 0)
fcntl.lockf(fd, fcntl.LOCK_UN, 1, 1)
print("noted", flush=True)
sys.stdin.readline()
"""


def _waits_for_a_lock(pid: int) -> bool:
    """Is process ``pid`` blocked on a POSIX lock (a ``->`` line of /proc/locks)?"""
    return any("->" in line and f" {pid} " in line for line in Path("/proc/locks").read_text().splitlines())


@pytest.mark.skipif(not HAVE_FCNTL or not Path("/proc/locks").exists(), reason="needs POSIX locks and /proc/locks")
def test_a_run_refused_before_the_holder_wrote_its_note_waits_for_the_note(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", _SLOW_NOTE, str(out / LOCK_NAME)],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        run = subprocess.Popen(_reproduce(out, "astar"), env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
        while run.poll() is None and not _waits_for_a_lock(run.pid):  # until it waits for the note (or ends)
            time.sleep(0.01)
        holder.stdin.write("\n")
        holder.stdin.flush()
        assert holder.stdout.readline().strip() == "noted"
        _, err = run.communicate(timeout=120)
        assert run.returncode == 2, err
        assert f"in use by another reproduce run (pid {holder.pid}," in err  # the note, whole
        assert "with other settings (" in err
    finally:
        holder.kill()
        holder.wait()


@pytest.mark.skipif(not HAVE_FCNTL, reason="output locks need POSIX fcntl")
def test_two_runs_with_different_settings_started_together_never_mix_rows(tmp_path):
    out = tmp_path / "run"
    runs = {configs: subprocess.Popen(_reproduce(out, configs), env=_env(), stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True)
            for configs in ("astar", "dijkstra")}
    results = {configs: (proc.wait(timeout=120), proc.communicate()[1]) for configs, proc in runs.items()}
    codes = sorted(code for code, _ in results.values())
    assert codes == [0, 2], results  # one ran; the other was refused (in use, or other settings)
    winner = next(configs for configs, (code, _) in results.items() if code == 0)
    loser_error = next(err for code, err in results.values() if code == 2)
    assert "in use by another reproduce run" in loser_error or "holds a run with configs=" in loser_error
    con = sqlite3.connect(out / "results.sqlite")
    try:
        assert {c for (c,) in con.execute("SELECT DISTINCT config FROM runs")} == {winner}
    finally:
        con.close()


# --------------------------------------------------------------------------- 9: dataset image size


def test_a_dataset_image_of_the_wrong_size_is_refused_naming_the_file(tmp_path):
    folder = tmp_path / "forest" / "train"
    folder.mkdir(parents=True)
    Image.fromarray(np.full((201, 201), 255, np.uint8)).save(folder / "0.png")
    Image.fromarray(np.full((100, 150), 255, np.uint8)).save(folder / "1.png")
    assert prepared_map(tmp_path, "forest", "261x261", 0).grid.shape == (261, 261)
    with pytest.raises(MapFormatError, match=r"1\.png: the image is 150 x 100 pixels; the dataset's images are "
                                             r"201 x 201"):
        prepared_map(tmp_path, "forest", "261x261", 1)
    with pytest.raises(MapFormatError, match=r"1\.png"):
        prepared_map(tmp_path, "forest", "462x261", 0)


# --------------------------------------------------------------------------- 10: workers die with their parent


def _children_of(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")


@pytest.mark.skipif(not LINUX_PROC, reason="finds the workers through Linux /proc")
def test_workers_exit_when_the_reproduce_parent_is_killed(tmp_path):
    out = tmp_path / "run"
    command = _reproduce(out, "dijkstra,bfs,dfs,astar", maps_per_family=200, workers=2)
    command[command.index("261x261")] = "462x462"
    proc = subprocess.Popen(command, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(workers) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
            workers = _children_of(proc.pid)
        assert len(workers) == 2 and proc.poll() is None, "the run has its two workers"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        deadline = time.monotonic() + 5
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not [w for w in workers if _alive(w)], "workers outlived their killed parent"
    finally:
        for w in workers:
            try:
                os.kill(w, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if proc.poll() is None:
            proc.kill()
            proc.wait()


# --------------------------------------------------------------------------- 12: exit codes


def _yaml_map(tmp_path: Path, resolution: str, shape=(4, 5)) -> Path:
    Image.fromarray(np.full(shape, 254, np.uint8)).save(tmp_path / "i.pgm")
    path = tmp_path / "m.yaml"
    path.write_text(f"image: i.pgm\nresolution: {resolution}\norigin: [0, 0, 0]\n")
    return path


def _one_line(capsys) -> str:
    out, err = capsys.readouterr()
    assert out == "" or not out.startswith("{")
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_a_huge_yaml_integer_resolution_is_bad_input(tmp_path, capsys):
    path = _yaml_map(tmp_path, "1" + "0" * 400)
    assert main(["plan", str(path), "--start", "0,0", "--goal", "1,1"]) == 2
    err = _one_line(capsys)
    assert "key 'resolution': expected a finite number, got an integer of 400+ digits" in err and len(err) < 300


def test_out_of_memory_has_its_own_exit_code(tmp_path, capsys, monkeypatch):
    path = _yaml_map(tmp_path, "0.05")

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(maps, "load_map", no_memory)
    assert main(["plan", str(path), "--start", "0,0", "--goal", "1,1"]) == 3
    assert "rmbcore: out of memory: the computer ran out of memory" in _one_line(capsys)


def test_an_unexpected_exception_is_an_internal_error(tmp_path, capsys, monkeypatch):
    path = _yaml_map(tmp_path, "0.05")

    def bug(*args, **kwargs):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(maps, "load_map", bug)
    assert main(["plan", str(path), "--start", "0,0", "--goal", "1,1"]) == 4
    assert "rmbcore: internal error (a bug; rerun with --debug" in _one_line(capsys)


def test_a_corrupt_results_database_is_bad_input_for_reproduce_export_and_report(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "results.sqlite").write_bytes(np.random.default_rng(1).bytes(8192))
    for argv in (_reproduce(out, "astar")[3:], ["results", "export", "--out", str(out), "--csv", str(tmp_path / "x")],
                 ["report", str(out)]):
        assert main(argv) == 2, argv
        err = _one_line(capsys)
        assert f"{out / 'results.sqlite'}:" in err and "not a" in err, err


def test_disk_full_while_exporting_exits_three_naming_the_error(tmp_path, capsys):
    if not Path("/dev/full").exists():
        pytest.skip("needs /dev/full to fill a disk")
    out = tmp_path / "run"
    experiment.run_experiment(out, families=["mazes"], sizes=["261x261"], maps_per_family=1,
                              configs=experiment.configs_named(["astar"]), workers=1)
    assert main(["results", "export", "--out", str(out), "--csv", "/dev/full"]) == 3
    assert "rmbcore: out of resources: [Errno 28] No space left on device" in _one_line(capsys)


def test_disk_full_during_a_run_is_not_hidden_by_the_bookkeeping_after_it(tmp_path, capsys, monkeypatch):
    disk_full = []

    def write_map(*args, **kwargs):
        disk_full.append(True)
        raise OSError(errno.ENOSPC, "No space left on device", "maps/261x261/mazes/0000.map")

    from rmbcore import results

    real_set_meta = results.set_meta

    def set_meta(con, items):
        if disk_full:  # the database is on the same full disk
            raise sqlite3.OperationalError("database or disk is full")
        real_set_meta(con, items)

    monkeypatch.setattr(experiment, "write_prepared_map", write_map)
    monkeypatch.setattr(results, "set_meta", set_meta)
    assert main(_reproduce(tmp_path / "run", "astar")[3:] + ["--export-maps"]) == 3
    err = _one_line(capsys)
    assert "No space left on device: 'maps/261x261/mazes/0000.map'" in err and "database or disk" not in err


@pytest.mark.skipif(sys.platform.startswith("win"), reason="needs POSIX RLIMIT_FSIZE")
def test_a_real_file_size_limit_during_a_run_exits_three_in_one_line(tmp_path):
    import resource

    def small_files() -> None:  # every file the run writes stops at 60 kB: a full disk, for this process
        resource.setrlimit(resource.RLIMIT_FSIZE, (60_000, 60_000))

    # With the maps exported: a 261 x 261 .map file (68 kB) passes the limit for sure.
    run = subprocess.run(_reproduce(tmp_path / "run", "astar") + ["--export-maps"], env=_env(),
                         capture_output=True, text=True, timeout=120, preexec_fn=small_files)
    assert run.returncode == 3, run.stderr
    [line] = run.stderr.strip().splitlines()
    assert line.startswith("rmbcore: out of resources: "), line


# --------------------------------------------------------------------------- 13: strict JSON


def test_json_output_never_holds_infinity(tmp_path, capsys):
    path = _yaml_map(tmp_path, "1.0e+308")
    assert main(["plan", str(path), "--start", "0,0", "--goal", "1,1", "--json"]) == 2
    assert "a resolution of 1e+308 m/cell" in _one_line(capsys)
    # A finite extent but a path whose length in metres overflows: null, not Infinity.
    pixels = np.full((3, 5), 254, np.uint8)
    pixels[:2, 2] = 0  # a wall to walk around
    Image.fromarray(pixels).save(tmp_path / "w.pgm")
    (tmp_path / "w.yaml").write_text("image: w.pgm\nresolution: 3.0e+307\norigin: [0, 0, 0]\n")
    assert main(["plan", str(tmp_path / "w.yaml"), "--start", "0,0", "--goal", "0,4", "--json",
                 "--algorithm", "astar"]) == 0

    def refuse(name):
        raise AssertionError(f"not JSON: {name}")

    doc = json.loads(capsys.readouterr().out, parse_constant=refuse)
    assert doc["cost"] > 5 and doc["cost_m"] is None


# --------------------------------------------------------------------------- 14: huge option values


@pytest.mark.parametrize("option", ["alpha", "weight"])
@pytest.mark.parametrize("value", [1e301, 1.7976931348623157e308, 10**400], ids=["1e301", "max", "10**400"])
def test_huge_alpha_and_weight_give_a_short_message(option, value):
    with pytest.raises(InvalidOptionError, match=rf"{option} must be a finite number between") as info:
        rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), **{option: value})
    assert len(str(info.value)) < 120, str(info.value)


def test_huge_alpha_on_the_command_line(tmp_path, capsys):
    path = _yaml_map(tmp_path, "0.05")
    assert main(["plan", str(path), "--start", "0,0", "--goal", "1,1", "--alpha", "1e301"]) == 2
    assert "got 1e+301" in _one_line(capsys)


# --------------------------------------------------------------------------- 16: the small ones


@pytest.mark.parametrize("option, value", [("complete", "no"), ("complete", 1), ("record_expanded", "yes"),
                                           ("n", True), ("n", 3.0), ("alpha", True), ("heuristic", 3),
                                           ("algorithm", None), ("diagonal", b"allow")])
def test_every_option_has_one_type_rule(option, value):
    with pytest.raises(TypeError, match=option):
        rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), **{option: value})
    with pytest.raises(TypeError, match=option):
        rmbcore.plan_many(np.zeros((4, 4)), [(0, 0)], [(3, 3)], **{option: value})


def test_numpy_scalars_of_the_right_kind_are_accepted():
    r = rmbcore.plan(np.zeros((4, 4)), (0, 0), (3, 3), n=np.int64(2), alpha=np.float32(0.5),
                     complete=np.bool_(False), weight=np.int32(2))
    assert r.found and r.options["n"] == 2 and r.options["complete"] is False


@pytest.mark.parametrize("threads, error", [(2**63, InvalidOptionError), (-1, InvalidOptionError),
                                            (1025, InvalidOptionError), (2.0, TypeError), (True, TypeError)])
def test_plan_many_threads_are_checked_in_python(threads, error):
    with pytest.raises(error, match=r"threads must be (an integer )?in 0\.\.1024") as info:
        rmbcore.plan_many(np.zeros((4, 4)), [(0, 0)], [(3, 3)], threads=threads)
    assert "incompatible function arguments" not in str(info.value)


def test_plan_many_messages_give_the_coordinates_as_given():
    grid = np.zeros((10, 10), bool)
    with pytest.raises(IndexError, match=r"query 0: start \(9223372036854775808, 0\) is outside"):
        rmbcore.plan_many(grid, np.array([[2**63, 0]], np.uint64), [(9, 9)])
    with pytest.raises(IndexError, match=r"query 1: goal \(3, 100000000000000000000\) is outside"):
        rmbcore.plan_many(grid, [(0, 0), (1, 1)], np.array([[9.0, 9.0], [3.0, 1e20]]))
    with pytest.raises(IndexError, match=r"query 0: start \(-18446744073709551616, 0\) is outside"):
        rmbcore.plan_many(grid, np.array([[-2.0**64, 0.0]]), [(9, 9)])


def test_plan_many_refuses_ragged_dict_and_masked_queries():
    grid = np.zeros((10, 10), bool)
    with pytest.raises(InvalidOptionError, match=r"starts is ragged .*query 1 is \[1\], not a \(row, col\) pair"):
        rmbcore.plan_many(grid, [[0, 0], [1]], [(9, 9), (9, 9)])
    with pytest.raises(TypeError, match=r"starts must be a \(K, 2\) array-like .*got a dict"):
        rmbcore.plan_many(grid, {0: (0, 0)}, [(9, 9)])
    masked = np.ma.array([[0, 0], [5, 5]], mask=[[0, 0], [1, 1]])
    with pytest.raises(TypeError, match=r"goals is a masked array"):
        rmbcore.plan_many(grid, [(0, 0), (1, 1)], masked)
    with pytest.raises(TypeError, match=r"the grid is a masked array"):
        rmbcore.plan(np.ma.array(grid, mask=~grid), (0, 0), (9, 9))


def test_yaml_sexagesimal_resolution_is_not_ninety(tmp_path):
    path = _yaml_map(tmp_path, "1:30")
    with pytest.raises(MapFormatError, match=r"m\.yaml: key 'resolution': expected a number, got '1:30'"):
        maps.load_map(path)
    assert maps.load_map(_yaml_map(tmp_path, "0.05")).resolution == 0.05
    assert maps.load_map(_yaml_map(tmp_path, "2")).resolution == 2.0


@pytest.mark.parametrize("header, field", [("height 1_0", "height"), ("width +1_0", "width"),
                                           ("height ١٠", None), ("width 0x10", "width")])
def test_movingai_numbers_follow_bench_rmbs_syntax(tmp_path, header, field):
    rows = "\n".join(["." * 10] * 10)
    other = "width 10" if header.startswith("height") else "height 10"
    path = tmp_path / "m.map"
    path.write_text(f"type octile\n{header}\n{other}\nmap\n{rows}\n", encoding="utf-8")
    with pytest.raises(MapFormatError, match=rf"m\.map:2: {field or ''}"):
        read_map(path)
    scen = tmp_path / "m.map.scen"
    for bad in ("1_0", "1e400", "infinity"):
        scen.write_text(f"version 1\n0\tm.map\t10\t10\t0\t0\t9\t9\t{bad}\n")
        with pytest.raises(MapFormatError, match="optimal length"):
            read_scen(scen)
    scen.write_text("version 1\n0\tm.map\t10\t10\t0\t0\t9\t1_0\t9.0\n")
    with pytest.raises(MapFormatError, match="goal y is not an integer: '1_0'"):
        read_scen(scen)


@pytest.mark.parametrize("scenarios, match", [
    ([(0, (0, 0), (9, 9), 12.7)], r"scenarios are written only beside a \.map file"),
])
def test_save_map_png_with_scenarios_writes_nothing(tmp_path, scenarios, match):
    with pytest.raises(InvalidOptionError, match=match):
        maps.save_map(np.zeros((10, 10), bool), tmp_path / "x.png", scenarios=scenarios)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name, scenario, match", [
    ("m.map", (0, (0, 0), (10, 9), 1.0), r"scenario 0: goal \(10, 9\) is outside the map of shape \(10, 10\)"),
    ("m.map", (0, (0, 0), (9, 9), float("nan")), r"optimal length must be a number in 0\.\.1e\+300, got nan"),
    ("m.map", (0, (0, 0), (9, 9), -1.0), r"optimal length"),
    ("m.map", (0, (0, 0), (9, 9), 1e301), r"optimal length"),
    ("m.map", (1.5, (0, 0), (9, 9), 1.0), r"bucket must be an integer"),
    ("m.map", (0, (0.5, 0), (9, 9), 1.0), r"start must be a pair of integers"),
    ("m.map", (0, (True, 0), (9, 9), 1.0), r"start must be a pair of integers"),
    ("my map.map", (0, (0, 0), (9, 9), 1.0), r"the map name 'my map\.map' cannot go in a \.scen file"),
])
def test_save_map_never_writes_scenarios_the_reader_refuses(tmp_path, name, scenario, match):
    with pytest.raises(InvalidOptionError, match=match):
        maps.save_map(np.zeros((10, 10), bool), tmp_path / name, scenarios=[scenario])
    assert list(tmp_path.iterdir()) == []


def test_save_map_scenarios_round_trip_through_the_reader(tmp_path):
    maps.save_map(np.zeros((10, 12), bool), tmp_path / "m.map", scenarios=[(3, (0, 1), (9, 11), 14.5)])
    [s] = read_scen(tmp_path / "m.map.scen", map_name="m.map", shape=(10, 12))
    assert (s.bucket, s.start, s.goal, s.optimal_length) == (3, (0, 1), (9, 11), 14.5)


@pytest.mark.parametrize("rgb, blocked", [((0, 255, 0), True), ((255, 0, 255), False), ((255, 255, 0), False),
                                          ((0, 0, 255), True), ((128, 128, 128), False)])
def test_one_image_rule_for_load_map_and_the_dataset_loader(tmp_path, rgb, blocked):
    # The rule (grey = mean of the channels, blocked below 128), worked out by hand:
    assert (sum(rgb) / 3 < 128) == blocked
    path = tmp_path / "c.png"
    Image.fromarray(np.full((3, 4, 3), rgb, np.uint8), mode="RGB").save(path)
    assert maps.load_map(path).occupancy.tolist() == [[blocked] * 4] * 3
    assert load_image(path).tolist() == [[blocked] * 4] * 3
    ros = tmp_path / "m.yaml"
    ros.write_text("image: c.png\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.5\nfree_thresh: 0.4999\n")
    assert maps.load_map(ros).occupancy.tolist() == [[blocked] * 4] * 3  # map_server's rule: p = (255 - mean) / 255


def test_palette_and_sixteen_bit_images_follow_the_same_rule(tmp_path):
    colours = np.array([[[0, 255, 0], [255, 0, 255], [10, 10, 10], [250, 250, 250]]], np.uint8)
    Image.fromarray(colours, mode="RGB").convert("P", palette=Image.Palette.ADAPTIVE).save(tmp_path / "p.png")
    assert maps.load_map(tmp_path / "p.png").occupancy.tolist() == [[True, False, True, False]]
    assert load_image(tmp_path / "p.png").tolist() == [[True, False, True, False]]
    Image.fromarray(np.array([[0, 32767, 32896, 65535]], np.uint16)).save(tmp_path / "w.png")
    # 16-bit grey v reads as v * 255 / 65535: 32767 -> 127.498 (blocked), 32896 -> 128.0 (free)
    assert maps.load_map(tmp_path / "w.png").occupancy.tolist() == [[True, True, False, False]]
