"""Tests of rmbcore.paper.selection: Eqs. 5-7 by hand, ``select_n`` on small folders, and ``rmbcore select-n``.

The expected selections are computed here from the equations' definitions
(Eq. 5: ``R (A_j - min A) / (max A - min A)``, 0 when max = min; Eq. 6: the
mean over the p parameters; Eq. 7: the argmin over n of the mean over the q
map types), on means taken here from independent ``rmbcore.plan`` calls, not
from the selection code.
"""

from __future__ import annotations

import csv
import inspect
import json
import math
from pathlib import Path

import numpy as np
import pytest

import rmbcore
import rmbcore.cli
from rmbcore.errors import InvalidOptionError
from rmbcore.maps.movingai import write_map, write_scen
from rmbcore.paper import select_n as select_n_module
from rmbcore.paper import selection


def eq5(values):
    low, high = min(values), max(values)
    return [0.0 if high == low else 1000.0 * (v - low) / (high - low) for v in values]


def eq6(*ranged_rows):
    return [sum(column) / len(column) for column in zip(*ranged_rows)]


def eq7(per_type_rows, n_values):
    scores = [sum(column) / len(column) for column in zip(*per_type_rows)]
    return n_values[scores.index(min(scores))], scores


def _row(map_type, query, n, expanded, cost, time_s):
    return {"map_type": map_type, "map": map_type, "query": query, "n": n,
            "status": "found" if cost is not None else "not_found", "expanded": expanded, "cost": cost,
            "time_s": time_s}


#: (map type, query) -> per n = 1, 2, 3: (expanded, cost, time_s); None cost = not found.
HAND = {
    ("A", 0): [(120, 10.0, 0.4), (50, 10.0, 0.2), (10, 12.0, 0.1)],
    ("A", 1): [(80, 10.0, 0.2), (30, 11.0, 0.2), (10, 12.0, 0.1)],
    ("B", 0): [(60, 20.0, 0.5), (30, 20.0, 0.4), (20, 20.0, 0.5)],
    ("B", 1): [(40, 21.0, 0.5), (30, 22.0, 0.4), (20, None, 0.4)],
}


def _hand_rows():
    return [_row(t, q, n, *values) for (t, q), per_n in HAND.items() for n, values in zip((1, 2, 3), per_n)]


def test_eqs_5_to_7_on_a_table_computed_by_hand():
    # Every mean is over the queries that every n found: A both, B only query 0 (query 1 fails at n = 3).
    # A: cells 100, 40, 10 -> Ra 1000, 333.33, 0; cost 10, 10.5, 12 -> 0, 250, 1000; time .3 .2 .1 -> 1000, 500, 0
    #    Ra' = 666.67, 361.11, 333.33.
    # B: cells 60, 30, 20 -> 1000, 250, 0; cost 20, 20, 20 -> 0, 0, 0 (max = min); time .5 .4 .5 -> 1000, 0, 1000.
    #    Ra' = 666.67, 83.33, 333.33.
    # Eq. 7: 666.67, 222.22, 333.33 -> n = 2.
    table, chosen, excluded = selection.select_from_rows(_hand_rows(), (1, 2, 3))
    assert excluded == []
    assert chosen.n == 2
    assert [chosen.scores[n] for n in (1, 2, 3)] == pytest.approx([2000 / 3, 222.2222, 1000 / 3], abs=1e-3)
    by_key = {(r["map_type"], r["n"]): r for r in table}
    assert (by_key[("B", 3)]["found"], by_key[("B", 3)]["compared"], by_key[("B", 2)]["found"]) == (1, 1, 2)
    assert by_key[("B", 1)]["expanded"] == 60 and by_key[("A", 1)]["expanded"] == 100
    assert [by_key[("A", n)]["Ra'"] for n in (1, 2, 3)] == pytest.approx([666.667, 361.111, 333.333], abs=1e-3)
    assert [by_key[("B", n)]["Ra time_s"] for n in (1, 2, 3)] == pytest.approx([1000, 0, 1000])
    # Without the path cost, the same runs select n = 3: A 1000, 416.67, 0; B 1000, 125, 500.
    _, chosen, _ = selection.select_from_rows(_hand_rows(), (1, 2, 3), ("expanded", "time_s"))
    assert chosen.n == 3
    assert [chosen.scores[n] for n in (1, 2, 3)] == pytest.approx([1000, 270.833, 250], abs=1e-3)


def test_a_spread_at_rounding_level_ranges_to_zero():
    # One path's length summed over other waypoints differs in the last bits; Eq. 5 must not blow that up.
    rows = [_row("A", 0, n, e, c, t) for n, e, c, t in ((1, 30, 46.899, 0.3), (2, 20, 46.899 + 1e-13, 0.2),
                                                       (3, 10, 46.899, 0.1))]
    table, _, _ = selection.select_from_rows(rows, (1, 2, 3))
    assert [r["Ra cost"] for r in table] == [0.0, 0.0, 0.0]
    assert [r["Ra expanded"] for r in table] == [1000.0, 500.0, 0.0]


def test_a_map_type_with_no_query_found_by_every_n_is_left_out():
    rows = _hand_rows() + [_row("C", 0, 1, 5, 3.0, 0.1), _row("C", 0, 2, 5, None, 0.1), _row("C", 0, 3, 5, 3.0, 0.1)]
    _, chosen, excluded = selection.select_from_rows(rows, (1, 2, 3))
    assert excluded == ["C"] and chosen.n == 2
    only_c = [r for r in rows if r["map_type"] == "C"]
    with pytest.raises(InvalidOptionError, match=r"no map type has a query that every n = 1, 2, 3 found, so no n"):
        selection.select_from_rows(only_c, (1, 2, 3))


# ---------------------------------------------------------------------------------------------
# select_n on small folders of maps
# ---------------------------------------------------------------------------------------------


def _maze(shape, seed):
    rng = np.random.default_rng(seed)
    grid = rng.random(shape) < 0.18
    grid[2:-2, shape[1] // 3] = True  # a wall with a door, so that long motion blocks have to find it
    grid[shape[0] // 2, shape[1] // 3] = False
    return grid


def _free_pairs(grid, count, seed):
    rng = np.random.default_rng(seed)
    free = np.argwhere(~grid)
    pairs = []
    while len(pairs) < count:
        a, b = (tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2))
        r = rmbcore.plan(grid, a, b, algorithm="astar")
        if a != b and r.found:
            pairs.append((a, b, r.cost))
    return pairs


def _write_folder(folder: Path, maps=(("a.map", (18, 24), 1), ("b.map", (24, 20), 2)), queries=4):
    folder.mkdir(parents=True, exist_ok=True)
    written = {}
    for name, shape, seed in maps:
        grid = _maze(shape, seed)
        pairs = _free_pairs(grid, queries, seed)
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        write_map(path, grid)
        write_scen(str(path) + ".scen", path.name, shape, [(i % 2, s, g, c) for i, (s, g, c) in enumerate(pairs)])
        written[name] = (grid, pairs)
    return written


def _by_hand(written, n_values, parameters):
    """Means from plain rmbcore.plan, then Eqs. 5-7 by hand; time is not used (it is measured, not computed)."""
    assert "time_s" not in parameters
    per_type, means = [], {}
    for name, (grid, pairs) in written.items():
        results = [[rmbcore.plan(grid, s, g, algorithm="rmb", n=n) for n in n_values] for s, g, _ in pairs]
        means[name] = {
            "expanded": [np.mean([q[j].expanded for q in results]) for j in range(len(n_values))],
            "cost": [np.mean([q[j].cost for q in results]) for j in range(len(n_values))],
        }
        assert all(r.found for q in results for r in q)
        per_type.append(eq6(*(eq5(means[name][p]) for p in parameters)))
    n, scores = eq7(per_type, n_values)
    return n, scores, means


def test_select_n_on_a_folder_gives_the_selection_computed_by_hand(tmp_path):
    written = _write_folder(tmp_path / "maps")
    parameters = ("expanded", "cost")
    got = select_n_module.select_n(tmp_path / "maps", max_n=4, scenarios=None, parameters=parameters, workers=1)
    n, scores, means = _by_hand(written, (1, 2, 3, 4), parameters)
    assert got.n == n
    assert [got.scores[k] for k in (1, 2, 3, 4)] == pytest.approx(scores)
    for row in got.rows:
        j = row["n"] - 1
        assert row["queries"] == row["found"] == row["compared"] == 4
        assert row["expanded"] == pytest.approx(means[row["map_type"]]["expanded"][j])
        assert row["cost"] == pytest.approx(means[row["map_type"]]["cost"][j])
    assert got.settings["maps"] == ["a.map", "b.map"] and got.settings["queries"] == 8
    assert len(got.runs) == 8 * 4


def test_with_time_the_selection_follows_from_the_table_by_hand(tmp_path):
    _write_folder(tmp_path / "maps")
    got = select_n_module.select_n(tmp_path / "maps", max_n=3, scenarios=None, workers=1)
    per_type = []
    for name in ("a.map", "b.map"):
        rows = sorted((r for r in got.rows if r["map_type"] == name), key=lambda r: r["n"])
        ranged = [eq5([r[p] for r in rows]) for p in ("expanded", "cost", "time_s")]
        assert [r["Ra time_s"] for r in rows] == pytest.approx(ranged[2])
        per_type.append(eq6(*ranged))
    n, scores = eq7(per_type, (1, 2, 3))
    assert got.n == n and [got.scores[k] for k in (1, 2, 3)] == pytest.approx(scores)


def test_the_command_and_the_function_agree(tmp_path, capsys):
    _write_folder(tmp_path / "maps")
    got = select_n_module.select_n(tmp_path / "maps", max_n=3, scenarios=3, seed=5, parameters=("expanded", "cost"),
                             workers=1)
    out = tmp_path / "sel.json"
    code = rmbcore.cli.main(["select-n", str(tmp_path / "maps"), "--max-n", "3", "--scenarios", "3", "--seed", "5",
                             "--parameters", "expanded,cost", "--workers", "1", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert f"Selected motion block: n = {got.n}" in printed
    assert "2 maps, 6 queries, RMB A* n = 1..3" in printed
    saved = json.loads(out.read_text())
    assert saved["selected_n"] == got.n
    assert saved["scores"] == pytest.approx({str(k): v for k, v in got.scores.items()})
    # JSON keeps a float's shortest repr, so the values round-trip exactly.
    assert [(r["map_type"], r["n"], r["expanded"], r["cost"]) for r in saved["rows"]] == [
        (r["map_type"], r["n"], r["expanded"], r["cost"]) for r in got.rows]
    # A folder for --out gets both files; the CSV holds the table rows and one Eq. 7 line per n.
    assert rmbcore.cli.main(["select-n", str(tmp_path / "maps"), "--max-n", "3", "--workers", "1",
                             "--out", str(tmp_path / "both")]) == 0
    with open(tmp_path / "both" / "selection.csv", newline="") as handle:
        lines = list(csv.reader(handle))
    assert lines[0][:5] == ["map_type", "n", "queries", "found", "compared"]
    assert [line[1] for line in lines if line[0] == "Eq. 7 score"] == ["1", "2", "3"]
    assert len(lines) == 1 + 2 * 3 + 3
    assert json.loads((tmp_path / "both" / "selection.json").read_text())["n_values"] == [1, 2, 3]


def test_scenarios_are_spread_over_the_buckets():
    rng = np.random.default_rng(0)
    picks = select_n_module.spread_scenarios(100, 10, rng)  # 10 buckets of 10, in bucket order
    assert sorted(p // 10 for p in picks) == list(range(10))
    assert select_n_module.spread_scenarios(7, None, rng) == list(range(7))
    assert select_n_module.spread_scenarios(7, 9, rng) == list(range(7))
    assert select_n_module.spread_scenarios(50, 4, np.random.default_rng(3)) == select_n_module.spread_scenarios(
        50, 4, np.random.default_rng(3))


def test_random_queries_are_reachable_seeded_and_images_of_a_yaml_are_not_maps(tmp_path):
    from scipy import ndimage

    grid = np.zeros((20, 20), bool)
    grid[:, 9] = True  # two rooms, no door
    grid[3:6, 14] = True
    np.save(tmp_path / "rooms.npy", grid)
    rmbcore.maps.example_ros_map(tmp_path, "floor")  # floor.yaml + its image
    got = select_n_module.select_n(tmp_path, max_n=2, queries=6, seed=4, workers=1)
    assert sorted(got.settings["maps"]) == ["floor.yaml", "rooms.npy"]
    labels, _ = ndimage.label(~grid)  # 4-connected: the reachability of no_corner_cut
    runs = [r for r in got.runs if r["map"] == "rooms.npy"]
    assert len(runs) == 6 * 2
    for r in runs:
        start, goal = (r["start_row"], r["start_col"]), (r["goal_row"], r["goal_col"])
        assert start != goal and not grid[start] and not grid[goal]
        assert labels[start] == labels[goal]
        assert r["status"] == "found"
    again = select_n_module.select_n(tmp_path / "rooms.npy", max_n=2, queries=6, seed=4, workers=1)
    other = select_n_module.select_n(tmp_path / "rooms.npy", max_n=2, queries=6, seed=5, workers=1)

    def cells(t):
        return [(r["start_row"], r["start_col"], r["goal_row"], r["goal_col"]) for r in t.runs]

    assert cells(again) == [c for c, r in zip(cells(got), got.runs) if r["map"] == "rooms.npy"]
    assert cells(other) != cells(again)


def test_group_by_folder_makes_each_folder_a_map_type(tmp_path):
    _write_folder(tmp_path, maps=(("x/a.map", (16, 16), 1), ("x/b.map", (16, 16), 2), ("y/c.map", (16, 16), 3)),
                  queries=2)
    got = select_n_module.select_n(tmp_path, max_n=2, scenarios=None, group="folder", parameters=("expanded",),
                             workers=1)
    assert sorted({r["map_type"] for r in got.rows}) == ["x", "y"]
    assert {r["queries"] for r in got.rows if r["map_type"] == "x"} == {4}


# ---------------------------------------------------------------------------------------------
# Bad input: clear errors naming the value
# ---------------------------------------------------------------------------------------------


def test_bad_input_is_a_clear_error(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("not a map")
    with pytest.raises(FileNotFoundError, match=r"no map files in the folder '.*empty'"):
        select_n_module.select_n(empty)
    assert rmbcore.cli.main(["select-n", str(empty)]) == 2
    assert "no map files in the folder" in capsys.readouterr().err

    with pytest.raises(FileNotFoundError, match="does not exist"):
        select_n_module.select_n(tmp_path / "nowhere")

    lone = tmp_path / "lone"
    lone.mkdir()
    write_map(lone / "m.map", np.zeros((5, 5), bool))
    with pytest.raises(FileNotFoundError, match=r"m\.map: no scenario file m\.map\.scen .*--queries K"):
        select_n_module.select_n(lone)
    assert rmbcore.cli.main(["select-n", str(lone)]) == 2
    assert "no scenario file" in capsys.readouterr().err
    assert select_n_module.select_n(lone, queries=2, max_n=2, workers=1).settings["queries"] == 2

    for bad in (0, -1, True, 2.5):
        with pytest.raises(InvalidOptionError, match=r"max_n must be an integer >= 1, got"):
            select_n_module.select_n(lone, max_n=bad, queries=2)
    with pytest.raises(SystemExit) as exit_info:
        rmbcore.cli.main(["select-n", str(lone), "--max-n", "0", "--queries", "2"])
    assert exit_info.value.code == 2
    assert "expected an integer >= 1, got 0" in capsys.readouterr().err

    with pytest.raises(InvalidOptionError, match=r"parameters must be distinct names"):
        select_n_module.select_n(lone, queries=2, parameters=("cells",))
    with pytest.raises(InvalidOptionError, match=r"alpha must be a finite number between 0 and 1e\+06, got -1"):
        select_n_module.select_n(lone, queries=2, alpha=-1.0)
    assert rmbcore.cli.main(["select-n", str(lone), "--queries", "2", "--option", "bogus=1"]) == 2
    assert "bogus" in capsys.readouterr().err

    boxed = tmp_path / "boxed"
    boxed.mkdir()
    np.save(boxed / "one.npy", np.ones((4, 4), bool))
    with pytest.raises(InvalidOptionError, match=r"one\.npy: 0 free cells"):
        select_n_module.select_n(boxed, queries=2)


def test_successors_is_passed_only_when_given(tmp_path, capsys):
    _write_folder(tmp_path / "maps", maps=(("a.map", (16, 16), 1),), queries=2)
    got = select_n_module.select_n(tmp_path / "maps", max_n=2, workers=1)
    assert "successors" not in got.settings["options"]
    assert rmbcore.cli.main(["select-n", str(tmp_path / "maps"), "--max-n", "2", "--workers", "1", "--strict",
                             "--alpha", "0", "--option", "weight=1.5", "--out", str(tmp_path / "strict.json")]) == 0
    options = json.loads((tmp_path / "strict.json").read_text())["settings"]["options"]
    assert (options["complete"], options["alpha"], options["weight"]) == (False, 0.0, 1.5)
    supported = "successors" in inspect.signature(rmbcore.plan).parameters
    code = rmbcore.cli.main(["select-n", str(tmp_path / "maps"), "--max-n", "2", "--workers", "1",
                             "--successors", "paper", "--out", str(tmp_path / "s.json")])
    if supported:
        assert code == 0
        assert json.loads((tmp_path / "s.json").read_text())["settings"]["options"]["successors"] == "paper"
    else:  # before plan() takes the option, a clear error naming it
        assert code == 2
        assert "successors" in capsys.readouterr().err


def test_a_movingai_map_runs(movingai_dir):
    got = select_n_module.select_n(movingai_dir / "arena.map", max_n=3, scenarios=5, workers=1)
    assert got.n in (1, 2, 3) and all(math.isfinite(v) for v in got.scores.values())
    assert {r["queries"] for r in got.rows} == {5}


def test_a_dask_cluster_gives_the_selection_of_the_local_pool(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    _write_folder(tmp_path / "maps")
    options = {"max_n": 3, "scenarios": None, "parameters": ("expanded", "cost")}
    local = select_n_module.select_n(tmp_path / "maps", workers=2, **options)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        remote = select_n_module.select_n(tmp_path / "maps", scheduler=cluster.scheduler_address, **options)
    assert (remote.n, remote.scores) == (local.n, local.scores)
    assert [(r["map"], r["query"], r["n"], r["expanded"]) for r in remote.runs] == [
        (r["map"], r["query"], r["n"], r["expanded"]) for r in local.runs]


def test_on_the_experiment_maps_select_n_measures_what_the_report_tabulates(tmp_path):
    from rmbcore.paper import report, report_tables
    from test_report import build_results_folder

    out = build_results_folder(tmp_path, maps_per_family=1)
    got = select_n_module.select_n(out / "maps", group="folder", scenarios=None, parameters=("expanded", "cost"),
                             workers=1)
    table_ii = {(f"{r[1]}/{r[0]}", r[2]): r for r in report_tables.table_ii(report.load_results(out)).rows}
    assert len(got.rows) == len(table_ii) == 3 * 2 * 6  # sizes x families x n
    for row in got.rows:
        printed = table_ii[(row["map_type"], row["n"])]
        assert (row["expanded"], row["cost"]) == pytest.approx((printed[5], printed[8]))
