"""The experiment runner: results rows, resume after SIGKILL, Dask, CSV export, protocol guard, CLI."""

from __future__ import annotations

import concurrent.futures as cf
import csv
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import rmbcore.paper.experiment as experiment
from rmbcore.cli import main
from rmbcore.maps.movingai import read_map_and_scen
from rmbcore.paper.datasets import PreparedMap, prepared_map
from rmbcore.paper.experiment import (
    CONFIGS,
    ExperimentError,
    ProtocolMismatchError,
    configs_named,
    export_csv,
    run_experiment,
)
from rmbcore.paper.results import COLUMNS

TINY = dict(families=["forest", "mazes"], sizes=["261x261"], maps_per_family=2,
            configs=configs_named(["dijkstra", "astar", "rmb_n3", "rmb_n3_a0"]))
DETERMINISTIC = [c for c in COLUMNS if c != "time_s"]


def _rows(db, columns=("*",)):
    con = sqlite3.connect(db)
    con.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in con.execute(f"SELECT {', '.join(columns)} FROM runs ORDER BY map_id, config")]
    finally:
        con.close()


def _meta(db):
    con = sqlite3.connect(db)
    try:
        return dict(con.execute("SELECT key, value FROM meta"))
    finally:
        con.close()


def test_configurations_are_the_papers_plus_alpha_zero():
    names = [c.name for c in CONFIGS]
    assert names[:4] == ["dijkstra", "bfs", "dfs", "astar"]
    assert names[4:10] == [f"rmb_n{n}" for n in range(1, 7)]
    assert names[10:] == [f"rmb_n{n}_a0" for n in range(1, 7)]
    assert {(c.n, c.alpha) for c in CONFIGS[4:10]} == {(n, 0.007) for n in range(1, 7)}
    assert {(c.n, c.alpha) for c in CONFIGS[10:]} == {(n, 0.0) for n in range(1, 7)}
    with pytest.raises(ValueError, match="'rmb_n9'"):
        configs_named(["astar", "rmb_n9"])


def test_tiny_run_end_to_end(tmp_path):
    summary = run_experiment(tmp_path, workers=1, export_maps=True, **TINY)
    assert (summary.cases_total, summary.cases_run, summary.cases_skipped, summary.rows) == (4, 4, 0, 16)
    rows = _rows(tmp_path / "results.sqlite")
    assert len(rows) == 16
    assert {r["map_id"] for r in rows} == {f"261x261/{f}/000{i}" for f in ("forest", "mazes") for i in (0, 1)}
    for r in rows:
        m = prepared_map(None, r["family"], r["size"], int(r["map_id"][-4:]))
        assert (r["start_row"], r["start_col"], r["goal_row"], r["goal_col"]) == (*m.start, *m.goal)
        assert r["direction"] == m.direction and r["query"] == 0 and r["diagonal"] == "no_corner_cut"
        assert r["status"] == "found" and r["expanded"] > 0 and r["time_s"] > 0
        # Dijkstra and A* are optimal; RMB never beats the optimum.
        if r["algorithm"] in ("dijkstra", "astar"):
            assert r["cost"] == pytest.approx(r["optimal_cost"], rel=1e-9)
        else:
            assert r["cost"] >= r["optimal_cost"] - 1e-9
        grid, [scen] = read_map_and_scen(tmp_path / "maps" / f"{r['map_id']}.map")
        assert np.array_equal(grid, m.grid)
        assert scen.optimal_length == pytest.approx(r["optimal_cost"], abs=1e-6)
    by_config = {r["config"]: r for r in rows if r["map_id"] == "261x261/mazes/0000"}
    assert (by_config["rmb_n3"]["n"], by_config["rmb_n3"]["alpha"]) == (3, 0.007)
    assert (by_config["rmb_n3_a0"]["n"], by_config["rmb_n3_a0"]["alpha"]) == (3, 0.0)
    meta = _meta(tmp_path / "results.sqlite")
    assert meta["dataset"] == "procedural:0"
    assert json.loads(meta["protocol"])["diagonal"] == "no_corner_cut"
    assert {"machine", "versions", "started_at", "finished_at"} <= set(meta)
    assert json.loads(meta["versions"])["rmbcore"]

    # A rerun of a finished run computes nothing and changes nothing.
    before = _rows(tmp_path / "results.sqlite", ("rowid", "*"))
    again = run_experiment(tmp_path, workers=1, **TINY)
    assert (again.cases_run, again.cases_skipped) == (0, 4)
    assert _rows(tmp_path / "results.sqlite", ("rowid", "*")) == before


def test_maps_are_exported_only_on_request_and_the_report_rebuilds_the_ones_it_draws(tmp_path):
    from rmbcore.paper.report import write_report
    from rmbcore.paper.report_data import load_results
    from rmbcore.paper.report_figures import _Replanner

    exported, plain = tmp_path / "exported", tmp_path / "plain"
    run_experiment(exported, workers=1, export_maps=True, **TINY)
    run_experiment(plain, workers=1, **TINY)
    assert not (plain / "maps").exists()
    assert len(list((exported / "maps").rglob("*.map"))) == 4
    # The export changes no row.
    strip = [{k: r[k] for k in DETERMINISTIC} for r in _rows(plain / "results.sqlite")]
    assert strip == [{k: r[k] for k in DETERMINISTIC} for r in _rows(exported / "results.sqlite")]
    assert json.loads(_meta(plain / "results.sqlite")["map_source"]) == {"source": None, "split": "train",
                                                                          "seed": 0}
    # The report draws a map it rebuilt from the recorded source: the one the exported run wrote.
    replanner = _Replanner(load_results(plain))
    for map_id in {r["map_id"] for r in _rows(plain / "results.sqlite")}:
        grid, _ = read_map_and_scen(exported / "maps" / f"{map_id}.map")
        assert np.array_equal(replanner.grid(map_id), grid)
    text = write_report(plain).read_text()
    assert (plain / "figures" / "fig08_rmb_sizes.png").is_file()
    assert (plain / "figures" / "fig13_algorithms.png").is_file()
    assert "needs the map files" not in text and "disagreed with the database" not in text


def test_real_dataset_rows(paper_dataset_dir, tmp_path):
    run_experiment(tmp_path, dataset=paper_dataset_dir, families=["bugtrap_forest"], sizes=["462x261"],
                   maps_per_family=1, configs=configs_named(["astar", "bfs"]), workers=1)
    rows = _rows(tmp_path / "results.sqlite")
    assert [r["config"] for r in rows] == ["astar", "bfs"]
    assert all(r["status"] == "found" for r in rows)
    assert _meta(tmp_path / "results.sqlite")["dataset"] == str(Path(paper_dataset_dir).resolve())


def test_protocol_mismatch_names_the_key(tmp_path):
    run_experiment(tmp_path, workers=1, **{**TINY, "maps_per_family": 1})
    with pytest.raises(ProtocolMismatchError, match="diagonal='no_corner_cut'.*diagonal='allow'"):
        run_experiment(tmp_path, workers=1, diagonal="allow", **{**TINY, "maps_per_family": 1})
    with pytest.raises(ProtocolMismatchError, match="maps_per_family"):
        run_experiment(tmp_path, workers=1, **TINY)
    with pytest.raises(ProtocolMismatchError, match="dataset"):
        run_experiment(tmp_path, workers=1, seed=4, **{**TINY, "maps_per_family": 1})
    # The command line reports it as a one-line error with exit code 2.
    code = main(["reproduce", "--out", str(tmp_path), "--families", "forest,mazes", "--sizes", "261x261",
                 "--maps-per-family", "1", "--configs", "dijkstra,astar,rmb_n3,rmb_n3_a0",
                 "--diagonal", "never", "--no-report"])
    assert code == 2


def test_dask_cluster_gives_the_rows_of_the_local_pool(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    local = tmp_path / "local"
    run_experiment(local, workers=2, **TINY)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        summary = run_experiment(tmp_path / "dask", scheduler=cluster.scheduler_address, **TINY)
    assert summary.cases_run == 4
    assert _rows(tmp_path / "dask" / "results.sqlite", DETERMINISTIC) == _rows(local / "results.sqlite",
                                                                              DETERMINISTIC)
    meta = _meta(tmp_path / "dask" / "results.sqlite")
    assert "distributed" in json.loads(meta["versions"])


def test_csv_export_and_no_path_rows(tmp_path, monkeypatch):
    def walled_in(source, family, size, index, split="train", seed=0):
        m = prepared_map(source, family, size, index, split=split, seed=seed)
        grid = m.grid.copy()
        r, c = m.goal
        grid[r - 1:r + 2, c - 1:c + 2] = True
        grid[r, c] = False  # the goal is free but enclosed
        return PreparedMap(m.map_id, family, size, index, grid, m.start, m.goal, m.direction)

    # A thread pool runs the cases in this process, so the patched map is the one planned.
    monkeypatch.setattr(experiment, "prepared_map", walled_in)
    with cf.ThreadPoolExecutor(1) as pool:
        run_experiment(tmp_path, executor=pool, families=["forest"], sizes=["261x261"], maps_per_family=2,
                       configs=configs_named(["astar", "rmb_n2"]), export_maps=True)
    rows = _rows(tmp_path / "results.sqlite")
    assert [r["status"] for r in rows] == ["no_path"] * 4
    assert all(r["cost"] is None and r["optimal_cost"] is None for r in rows)
    count = export_csv(tmp_path / "results.sqlite", tmp_path / "rows.csv")
    with open(tmp_path / "rows.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert count == len(table) == 4
    assert list(table[0]) == list(COLUMNS)
    assert table[0]["status"] == "no_path" and table[0]["cost"] == ""
    # MovingAI has no notation for "unreachable": the scenario file holds no query.
    _, scenarios = read_map_and_scen(tmp_path / "maps" / "261x261" / "forest" / "0000.map")
    assert scenarios == []


def test_a_failing_case_stops_the_run_and_keeps_the_finished_ones(tmp_path, monkeypatch):
    real = experiment.prepared_map

    def broken_for_mazes(source, family, *args, **kwargs):
        if family == "mazes":
            raise RuntimeError("simulated crash")
        return real(source, family, *args, **kwargs)

    monkeypatch.setattr(experiment, "prepared_map", broken_for_mazes)
    with cf.ThreadPoolExecutor(1) as pool, pytest.raises(ExperimentError, match="261x261/mazes/0000.*rerun"):
        run_experiment(tmp_path, executor=pool, **TINY)
    assert {r["map_id"] for r in _rows(tmp_path / "results.sqlite")} == {"261x261/forest/0000",
                                                                         "261x261/forest/0001"}
    monkeypatch.setattr(experiment, "prepared_map", real)
    summary = run_experiment(tmp_path, workers=1, **TINY)
    assert (summary.cases_skipped, summary.cases_run, summary.rows) == (2, 2, 16)


def _count_maps(db):
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1)
        try:
            return con.execute("SELECT COUNT(DISTINCT map_id) FROM runs").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def _reproduce_command(out, maps_per_family, configs):
    """A run of a few seconds on one worker: procedural 462 x 462 mazes and forests."""
    return [sys.executable, "-m", "rmbcore", "reproduce", "--out", str(out), "--workers", "1",
            "--sizes", "462x462", "--families", "mazes,forest", "--maps-per-family", str(maps_per_family),
            "--configs", configs, "--no-report"]


def _procedural_env():
    return {k: v for k, v in os.environ.items() if k != "RMBCORE_DATASET"}


def test_resume_after_sigkill_recomputes_nothing_and_loses_nothing(tmp_path):
    out = tmp_path / "run"
    db = out / "results.sqlite"
    # With the maps exported, to check that an interrupted export leaves no half file either.
    command = _reproduce_command(out, maps_per_family=8, configs="dijkstra,bfs,astar,rmb_n1") + ["--export-maps"]
    env = _procedural_env()
    total = 2 * 8
    proc = subprocess.Popen(command, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while _count_maps(db) < 3 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)  # the parent and its worker, mid-run
    finally:
        proc.wait(timeout=30)
    before = _rows(db, ("rowid", "config", "map_id", "time_s", "expanded"))
    maps_before = {r["map_id"] for r in before}
    assert 3 <= len(maps_before) < total, "the run was killed midway"
    assert len(before) == 4 * len(maps_before), "each finished map has all its rows (one transaction per map)"

    result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert f"{total - len(maps_before)} maps planned now, {len(maps_before)} already done" in result.stdout
    after = {(r["config"], r["map_id"]): r for r in _rows(db, ("rowid", "config", "map_id", "time_s",
                                                               "expanded"))}
    assert len(after) == 4 * total
    for row in before:  # untouched: same rowid and the same measured time
        assert after[(row["config"], row["map_id"])] == row
    assert "finished_at" in _meta(db)
    files = sorted(p.relative_to(out / "maps").as_posix() for p in (out / "maps").rglob("*.map"))
    assert len(files) == total and not list(out.rglob("*.tmp"))


def test_command_line_reproduce_export_and_report(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("RMBCORE_DATASET", raising=False)
    out = tmp_path / "out"
    code = main(["reproduce", "--out", str(out), "--families", "alternating_gaps", "--sizes", "261x261",
                 "--maps-per-family", "2", "--configs", "astar,rmb_n4", "--workers", "1", "--no-report"])
    text = capsys.readouterr().out
    assert code == 0
    assert "procedural maps" in text and "2 maps planned now" in text
    assert not (out / "maps").exists(), "maps are written only with --export-maps"
    assert main(["results", "export", "--out", str(out), "--csv", str(tmp_path / "r.csv")]) == 0
    assert "Wrote 4 rows" in capsys.readouterr().out
    assert len((tmp_path / "r.csv").read_text().splitlines()) == 5
    assert main(["report", str(tmp_path / "nothing")]) == 2
    assert "nothing/results.sqlite" in capsys.readouterr().err
    assert main(["results", "export", "--out", str(tmp_path / "nothing"), "--csv", str(tmp_path / "x.csv")]) == 2
    assert main(["reproduce", "--dataset", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert "missing" in capsys.readouterr().err
    assert main(["reproduce", "--seed", "-3", "--out", str(tmp_path / "neg")]) == 2
    assert "seed must be an integer >= 0, got -3" in capsys.readouterr().err
    assert main(["results"]) == 2


def test_command_line_prepare(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RMBCORE_DATASET", "")
    code = main(["prepare", "--out", str(tmp_path), "--families", "mazes,forest", "--sizes", "462x261",
                 "--maps-per-family", "2", "--workers", "1"])
    assert code == 0
    assert "procedural maps" in capsys.readouterr().out
    files = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.map*"))
    assert files == [f"maps/462x261/{f}/000{i}.map{e}" for f in ("forest", "mazes") for i in (0, 1)
                     for e in ("", ".scen")]


def _children(pid):
    path = Path(f"/proc/{pid}/task/{pid}/children")
    try:
        return [int(p) for p in path.read_text().split()]
    except OSError:
        return []


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc to find the worker")
def test_killed_worker_stops_the_run_cleanly_and_a_rerun_completes(tmp_path):
    out = tmp_path / "run"
    db = out / "results.sqlite"
    command = _reproduce_command(out, maps_per_family=6, configs="dijkstra,bfs,astar")
    env = _procedural_env()
    proc = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while _count_maps(db) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    workers = _children(proc.pid)
    assert workers, "the run has a worker process"
    for pid in workers:
        os.kill(pid, signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 1, (stdout, stderr)
    assert "worker process died" in stderr and "rerun the same command to resume" in stderr
    saved = _count_maps(db)
    assert 2 <= saved < 12
    result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert f"{12 - saved} maps planned now, {saved} already done" in result.stdout
    assert _count_maps(db) == 12
