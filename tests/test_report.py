"""Tests of rmbcore.paper.report: Eqs. 5-9 on the paper's own numbers, and the report end to end.

The selection functions (Eqs. 5-7) are fed the paper's Table II means and must
give its Table III rows to the paper's rounding, except where the paper's table
disagrees with itself; those rows are named below as explicit xfail / skip
parameters. The impact (Eq. 8) and performance (Eq. 9) functions are checked
against the paper's headline reductions and Fig. 14. The end-to-end test builds
a small results folder from real ``rmbcore.plan`` runs on generated maps and
recomputes the report's numbers from the database with plain Python.
"""

from __future__ import annotations

import csv
import math
import sqlite3
from pathlib import Path

import numpy as np
import pytest

import rmbcore
import rmbcore.cli
from rmbcore.maps.movingai import write_map, write_scen
from rmbcore.paper import datasets, report, report_data, report_tables
from rmbcore.paper import selection as equations

PAPER = report.paper_values()
N = equations.N_VALUES
TABLE_III_ROWS = ("expanded", "cost", "time_s")


def _half_unit(decimals: int) -> float:
    return 0.5 * 10.0 ** (-decimals)


def _ranged_error_bound(values: list[float], decimals: int) -> np.ndarray:
    """How far Eq. 5 on values rounded to ``decimals`` can be from Eq. 5 on the exact means.

    With every input off by at most u = half a unit of the last printed digit,
    the numerator and the denominator are each off by at most 2u, so
    ``|dRa_j| <= 2u (R + Ra_j) / (max - min)`` to first order; 1 % more covers
    the second-order term.
    """
    u = _half_unit(decimals)
    spread = max(values) - min(values)
    return 1.01 * 2 * u * (equations.R_RANGE + equations.ranged(values)) / spread


def _table_ii(family: str, size: str) -> dict | None:
    for block in PAPER["table_II"]["blocks"]:
        if (block["family"], block["size"]) == (family, size):
            return block
    return None


def _table_iii_params():
    """One parameter per printed Table III row, marked where the paper is inconsistent."""
    for block in PAPER["table_III"]["blocks"]:
        family, size = block["family"], block["size"]
        for row in (*TABLE_III_ROWS, "average"):
            marks = []
            if _table_ii(family, size) is None:
                marks.append(pytest.mark.skip(reason=f"the paper's Table II has no {family} {size} block"))
            elif row in block.get("inconsistent", ()):
                marks.append(pytest.mark.xfail(strict=True, reason=f"the paper's Table III {family} {size} "
                                               f"'{row}' row repeats forest's 261 X 261 averages"))
            yield pytest.param(family, size, row, marks=marks, id=f"{family}-{size}-{row}")


@pytest.mark.parametrize(("family", "size", "row"), list(_table_iii_params()))
def test_eq5_eq6_on_table_ii_reproduce_table_iii(family, size, row):
    means = _table_ii(family, size)
    printed = next(b for b in PAPER["table_III"]["blocks"] if (b["family"], b["size"]) == (family, size))
    decimals = PAPER["conventions"]["printed_decimals"]["table_II"]
    table_iii_half_unit = _half_unit(PAPER["conventions"]["printed_decimals"]["table_III"]["average"])
    ranged = {p: equations.ranged(means[p]) for p in TABLE_III_ROWS}
    bounds = {p: _ranged_error_bound(means[p], decimals[p]) for p in TABLE_III_ROWS}
    if row == "average":
        ours = equations.ranged_average([ranged[p] for p in TABLE_III_ROWS])
        bound = np.mean([bounds[p] for p in TABLE_III_ROWS], axis=0)
    else:
        ours, bound = ranged[row], bounds[row]
    np.testing.assert_array_less(np.abs(ours - np.asarray(printed[row])), bound + table_iii_half_unit)


def _table_iii_average_params():
    for block in PAPER["table_III"]["blocks"]:
        marks = []
        if block.get("inconsistent"):
            marks.append(pytest.mark.xfail(strict=True, reason="the printed parameter rows do not average to the "
                                           "printed Average row"))
        yield pytest.param(block, marks=marks, id=f"{block['family']}-{block['size']}")


@pytest.mark.parametrize("block", list(_table_iii_average_params()))
def test_eq6_on_printed_table_iii_rows_gives_its_average_row(block):
    ours = equations.ranged_average([block[p] for p in TABLE_III_ROWS])
    # Inputs rounded to 0.01 (mean error <= 0.005) and the average printed to 0.01.
    np.testing.assert_allclose(ours, block["average"], atol=0.0101)


def test_eq7_on_the_papers_table_iii_selects_n3_for_every_size():
    blocks = PAPER["table_III"]["blocks"]
    for size in datasets.SIZES:
        selection = equations.optimal_rmb({b["family"]: b["average"] for b in blocks if b["size"] == size})
        assert selection.n == PAPER["table_III"]["selected_n"] == 3, (size, selection)
    assert report_tables.paper_selections()["overall"].n == 3


def test_eq7_on_table_iii_per_family_matches_the_text_for_gaps_and_forest():
    # The text: "for the map type gaps_and_forest n = 2 is optimal ... for 462 x 462 the values are 94.02 and 105.11".
    block = next(b for b in PAPER["table_III"]["blocks"] if (b["family"], b["size"]) == ("gaps_and_forest", "462x462"))
    selection = equations.optimal_rmb([block["average"]])
    assert selection.n == 2
    assert (selection.scores[2], selection.scores[3]) == (94.02, 105.11)


def test_ranged_edge_cases():
    assert equations.ranged([3.0, 3.0, 3.0]).tolist() == [0.0, 0.0, 0.0]
    assert equations.ranged([1.0, 2.0], R=10).tolist() == [0.0, 10.0]
    partial = equations.ranged([1.0, math.nan, 3.0])
    assert partial[0] == 0.0 and math.isnan(partial[1]) and partial[2] == 1000.0
    with pytest.raises(ValueError, match="1-D"):
        equations.ranged([[1.0, 2.0]])


def test_optimal_rmb_skips_n_without_a_score_and_names_bad_shapes():
    selection = equations.optimal_rmb([[5.0, math.nan, 1.0], [5.0, 0.0, 1.0]], n_values=(1, 2, 3))
    assert selection.n == 3 and math.isnan(selection.scores[2])
    with pytest.raises(ValueError, match=r"one per n in \(1, 2\)"):
        equations.optimal_rmb([[1.0, 2.0, 3.0]], n_values=(1, 2))


def test_eq8_on_table_iv_gives_the_headline_reductions():
    rows = PAPER["table_IV"]["rows"]
    for parameter, key in (("expanded", "expanded_reduction_percent"), ("time_s", "time_s_reduction_percent")):
        per_size = [[rows[a][s][parameter] for s in datasets.SIZES] for a in ("astar", "proposed")]
        assert round(equations.impact(*per_size), 2) == PAPER["headline"][key]
        averages = [rows[a]["average"][parameter] for a in ("astar", "proposed")]
        assert round(equations.impact(*averages), 2) == PAPER["headline"][key]
    # The paper states no path-cost impact for n = 3; its Table IV gives a 0.83 % longer path.
    assert round(equations.impact(rows["astar"]["average"]["cost"], rows["proposed"]["average"]["cost"]), 2) == -0.83


def test_eq8_on_table_i_gives_its_reductions():
    rows, printed = PAPER["table_I"]["rows"], PAPER["table_I"]["reductions_percent"]
    for parameter in ("expanded", "cost", "time_s"):
        assert round(equations.impact(rows["astar"][parameter], rows["rmb_n1"][parameter]), 2) == printed[parameter]


def test_table_iv_average_rows_are_the_means_of_their_sizes():
    for algorithm, row in PAPER["table_IV"]["rows"].items():
        for parameter in ("expanded", "cost", "time_s"):
            mean = np.mean([row[s][parameter] for s in datasets.SIZES])
            assert abs(mean - row["average"][parameter]) <= 0.0051, (algorithm, parameter)


def _fig14_params():
    inconsistent = {(i["algorithm"], i["parameter"]): i["note"] for i in PAPER["fig_14"]["inconsistent"]}
    for algorithm in PAPER["fig_14"]["percent"]:
        for parameter in ("expanded", "cost", "time_s"):
            marks = []
            if (algorithm, parameter) in inconsistent:
                marks.append(pytest.mark.xfail(strict=True, reason=inconsistent[(algorithm, parameter)]))
            yield pytest.param(algorithm, parameter, marks=marks, id=f"{algorithm}-{parameter}")


@pytest.mark.parametrize(("algorithm", "parameter"), list(_fig14_params()))
def test_eq9_on_table_iv_gives_fig14(algorithm, parameter):
    row = PAPER["table_IV"]["rows"][algorithm]
    maximum = PAPER["fig_14"]["maxima_used"][parameter]
    ours = equations.performance([row[s][parameter] for s in datasets.SIZES], maximum)
    assert abs(ours - PAPER["fig_14"]["percent"][algorithm][parameter]) <= 0.0051


def test_fig14_path_costs_fit_the_printed_maximum_not_the_texts():
    row = PAPER["table_IV"]["rows"]["dfs"]["average"]
    assert round(equations.performance(row["cost"], PAPER["fig_14"]["maxima_printed"]["cost"]), 2) == 82.34
    assert round(equations.performance(row["cost"], PAPER["fig_14"]["maxima_text"]["cost"]), 2) != 82.34


def test_paper_values_ship_as_package_data():
    from importlib import resources

    assert resources.files("rmbcore").joinpath("data", "paper_values.json").is_file()
    assert {"table_I", "table_II", "table_III", "table_IV", "fig_7", "fig_13", "fig_14", "headline"} <= set(PAPER)


# ---------------------------------------------------------------------------------------------
# End to end: a small results folder written in the on-disk contract, then write_report.
# ---------------------------------------------------------------------------------------------

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
  config TEXT NOT NULL, algorithm TEXT NOT NULL, n INTEGER NOT NULL, alpha REAL NOT NULL, diagonal TEXT NOT NULL,
  family TEXT NOT NULL, size TEXT NOT NULL, map_id TEXT NOT NULL, query INTEGER NOT NULL, direction TEXT NOT NULL,
  start_row INTEGER, start_col INTEGER, goal_row INTEGER, goal_col INTEGER,
  status TEXT NOT NULL, cost REAL, expanded INTEGER, generated INTEGER, checked INTEGER, time_s REAL,
  optimal_cost REAL, PRIMARY KEY (config, map_id, query));
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
"""
#: Tiny stand-ins for the paper's sizes (the report goes by the size labels).
TINY_SHAPES = {"261x261": (22, 22), "462x261": (22, 34), "462x462": (34, 34)}
TINY_FAMILIES = ("forest", "mazes")


def _config_options(config: str) -> dict:
    if config.startswith("rmb_n"):
        n = int(config[5])
        return {"algorithm": "rmb", "n": n, "alpha": 0.0 if config.endswith("_a0") else 0.007}
    return {"algorithm": config, "n": 1, "alpha": 0.0}


def _tiny_map(shape, seed):
    rng = np.random.default_rng(seed)
    grid = rng.random(shape) < 0.22
    grid[:, :2] = grid[:, -2:] = False
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
    return grid


def build_results_folder(out: Path, configs=report_data.EXPECTED_CONFIGS, maps_per_family=2) -> Path:
    connection = sqlite3.connect(out / "results.sqlite")
    connection.executescript(SCHEMA)
    connection.executemany("INSERT INTO meta VALUES (?, ?)", [
        ("protocol", '{"diagonal": "no_corner_cut", "maps_per_family": 2}'), ("dataset", "procedural:0"),
        ("machine", "test"), ("versions", '{"rmbcore": "test"}')])
    seed = 0
    for size, shape in TINY_SHAPES.items():
        for family in TINY_FAMILIES:
            for index in range(maps_per_family):
                start, goal = (shape[0] // 2, 1), (shape[0] // 2, shape[1] - 2)
                while True:
                    seed += 1
                    grid = _tiny_map(shape, seed)
                    optimal = rmbcore.plan(grid, start, goal, algorithm="astar")
                    if optimal.found:
                        break
                map_id = f"{size}/{family}/{index:04d}"
                path = out / "maps" / f"{map_id}.map"
                path.parent.mkdir(parents=True, exist_ok=True)
                write_map(path, grid)
                write_scen(str(path) + ".scen", path.name, shape, [(0, start, goal, optimal.cost)])
                for config in configs:
                    options = _config_options(config)
                    r = rmbcore.plan(grid, start, goal, **options)
                    connection.execute(
                        "INSERT INTO runs VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                        (config, options["algorithm"], options["n"], options["alpha"], "no_corner_cut", family,
                         size, map_id, 0, "W->E", *start, *goal, r.status, r.cost if r.found else None,
                         r.expanded, r.generated, r.checked, r.time_s, optimal.cost))
    connection.commit()
    connection.close()
    return out


@pytest.fixture(scope="module")
def full_report(tmp_path_factory):
    out = build_results_folder(tmp_path_factory.mktemp("report_full"))
    return out, report.write_report(out)


def _csv(out: Path, name: str) -> list[dict]:
    with open(out / "tables" / f"{name}.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def _db_mean(out: Path, column: str, where: str, args: tuple) -> float:
    connection = sqlite3.connect(out / "results.sqlite")
    values = [row[0] for row in connection.execute(f"SELECT {column} FROM runs WHERE {where}", args)]
    connection.close()
    return sum(values) / len(values)


def test_report_writes_every_table_and_figure(full_report):
    out, path = full_report
    assert path == out / "report.md"
    text = path.read_text()
    for name in ("table_1", "table_2", "table_3", "table_optimal_rmb", "table_4", "table_impact",
                 "table_performance", "table_alpha"):
        assert (out / "tables" / f"{name}.md").stat().st_size > 0
        assert (out / "tables" / f"{name}.csv").stat().st_size > 0
        assert f"tables/{name}.csv" in text
    for name in ("fig08_rmb_sizes", "fig09_261x261", "fig10_462x261", "fig11_462x462", "fig12_ranged_averages",
                 "fig13_algorithms", "fig14_performance"):
        png = out / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figures/{name}.png" in text
    assert "## Where we differ from the paper, and why" in text
    assert "Re-planning for a figure disagreed" not in text  # the figures re-plan exactly what the DB holds


def test_table_ii_holds_the_database_means(full_report):
    out, _ = full_report
    rows = _csv(out, "table_2")
    assert len(rows) == len(TINY_SHAPES) * len(TINY_FAMILIES) * len(N)
    for row in rows:
        key = (f"rmb_n{row['n']}", row["family"], row["size"])
        where = "config = ? AND family = ? AND size = ?"
        assert float(row["search cells (ours)"]) == pytest.approx(_db_mean(out, "expanded", where, key))
        assert float(row["time (s) (ours)"]) == pytest.approx(_db_mean(out, "time_s", where, key))
        assert float(row["path cost (ours)"]) == pytest.approx(
            _db_mean(out, "cost", where + " AND status = 'found'", key))
        printed = _table_ii(row["family"], row["size"])
        assert float(row["search cells (paper)"]) == printed["expanded"][int(row["n"]) - 1]
        assert float(row["search cells Δ"]) == pytest.approx(
            float(row["search cells (ours)"]) - printed["expanded"][int(row["n"]) - 1])


def _size_means(out: Path, config: str, column: str) -> list[float]:
    per_size = []
    for size in TINY_SHAPES:
        per_family = [_db_mean(out, column, "config = ? AND family = ? AND size = ?", (config, f, size))
                      for f in TINY_FAMILIES]
        per_size.append(sum(per_family) / len(per_family))
    return per_size


def test_table_iv_and_eq8_hold_the_database_means(full_report):
    out, _ = full_report
    rows = {(r["algorithm"], r["size"]): r for r in _csv(out, "table_4")}
    astar = _size_means(out, "astar", "expanded")
    assert float(rows[("A*", "average")]["search cells (ours)"]) == pytest.approx(sum(astar) / 3)
    assert float(rows[("A*", "average")]["search cells (paper)"]) == 46878.88
    for size, value in zip(TINY_SHAPES, astar):
        assert float(rows[("A*", size)]["search cells (ours)"]) == pytest.approx(value)
    rmb3 = _size_means(out, "rmb_n3", "expanded")
    impact = {r["configuration"]: r for r in _csv(out, "table_impact")}
    expected = (sum(astar) - sum(rmb3)) / sum(astar) * 100
    assert float(impact["rmb_n3"]["search cells (ours)"]) == pytest.approx(expected)
    assert float(impact["rmb_n3"]["search cells (paper)"]) == 93.98
    # The report's headline sentence states the same Eq. 8 numbers, each under its own name.
    sentence = next(line for line in (out / "report.md").read_text().splitlines() if "**Headline" in line)
    for label, column in (("search cells", "search cells (ours)"), ("time", "time (s) (ours)"),
                          ("path cost", "path cost (ours)")):
        assert f"{label} {report._reduction(float(impact['rmb_n3'][column]))}" in sentence


def test_table_iii_and_the_selection_follow_from_table_ii(full_report):
    out, _ = full_report
    table_ii = _csv(out, "table_2")
    table_iii = _csv(out, "table_3")
    averages: dict[str, list[list[float]]] = {}
    for family in TINY_FAMILIES:
        for size in TINY_SHAPES:
            cells = [float(r["search cells (ours)"]) for r in table_ii if (r["family"], r["size"]) == (family, size)]
            low, high = min(cells), max(cells)
            ranged = [0.0 if high == low else 1000 * (c - low) / (high - low) for c in cells]
            got = [float(r["Ra cells (ours)"]) for r in table_iii if (r["family"], r["size"]) == (family, size)]
            assert got == pytest.approx(ranged)
            averages.setdefault(size, []).append(
                [float(r["Ra' average (ours)"]) for r in table_iii if (r["family"], r["size"]) == (family, size)])
    scores = [sum(np.mean(averages[s], axis=0)[j] for s in TINY_SHAPES) / 3 for j in range(len(N))]
    selected = [r for r in _csv(out, "table_optimal_rmb") if (r["scope"], r["source"]) == ("overall", "ours")][0]
    assert int(selected["selected n"]) == N[int(np.argmin(scores))]
    assert [float(selected[f"n = {n}"]) for n in N] == pytest.approx(scores)


def test_report_on_a_partial_run_says_what_is_missing(tmp_path):
    configs = [c for c in report_data.EXPECTED_CONFIGS if c not in ("dfs", "rmb_n5", "rmb_n6_a0")]
    out = build_results_folder(tmp_path, configs=configs, maps_per_family=1)
    connection = sqlite3.connect(out / "results.sqlite")
    connection.execute("DELETE FROM runs WHERE size = '462x462'")
    connection.execute("DELETE FROM runs WHERE map_id = '261x261/forest/0000' AND config = 'bfs'")  # interrupted
    connection.commit()
    connection.close()
    text = report.write_report(out).read_text()
    assert "Configurations not in the results: dfs, rmb_n5, rmb_n6_a0" in text
    assert "Sizes not in the results: 462x462" in text
    assert "1 of 4 queries were not run by every configuration" in text
    assert (out / "figures" / "fig08_rmb_sizes.png").is_file()
    assert not (out / "figures" / "fig11_462x462.png").exists()
    rows = _csv(out, "table_2")
    assert {r["size"] for r in rows} == {"261x261", "462x261"}
    assert "5" not in {r["n"] for r in rows}
    assert {r["family"] for r in rows if r["size"] == "261x261"} == {"mazes"}


def test_absent_or_foreign_database_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"no results database at .*results\.sqlite"):
        report.write_report(tmp_path)
    connection = sqlite3.connect(tmp_path / "results.sqlite")
    connection.execute("CREATE TABLE other (x)")
    connection.commit()
    connection.close()
    with pytest.raises(ValueError, match=r"results\.sqlite: not a results database \(no 'runs' table"):
        report.write_report(tmp_path)
    connection = sqlite3.connect(tmp_path / "results.sqlite")
    connection.executescript(SCHEMA)
    connection.close()
    with pytest.raises(ValueError, match="holds no rows"):
        report.write_report(tmp_path)


@pytest.mark.parametrize("configs", [("astar",), ("dijkstra", "bfs"), ("rmb_n3",), ("rmb_n1_a0",), ("dfs",)])
def test_report_on_a_few_configurations_names_what_is_missing(tmp_path, configs):
    # Issue 8 item 15: 'rmbcore report' after 'reproduce --configs astar' died in matplotlib
    # ("number sections must be larger than 0."); now the figures that need RMB runs are skipped, saying why.
    out = build_results_folder(tmp_path, configs=configs, maps_per_family=1)
    assert rmbcore.cli.main(["report", str(out)]) == 0
    text = (out / "report.md").read_text()
    absent = [c for c in report_data.EXPECTED_CONFIGS if c not in configs]
    assert f"Configurations not in the results: {', '.join(absent)}." in text
    has_rmb = any(c.startswith("rmb_n") and not c.endswith("_a0") for c in configs)
    for number, size in zip((9, 10, 11), datasets.SIZES):
        if has_rmb:
            assert (out / "figures" / f"fig{number:02d}_{size}.png").is_file()
        else:
            assert f"Fig. {number} ({size}) needs RMB runs (rmb_n1, " in text
            assert not (out / "figures" / f"fig{number:02d}_{size}.png").exists()
    if not has_rmb:
        assert "Fig. 12 needs RMB runs" in text
        assert "No rows: this table needs rmb_n1, rmb_n2, rmb_n3, rmb_n4, rmb_n5, rmb_n6" in text


def test_search_cells_against_table_iv_per_size(full_report):
    out, _ = full_report
    rows = {(r["algorithm"], r["size"]): r for r in _csv(out, "table_cells_vs_paper")}
    table_iv = PAPER["table_IV"]["rows"]
    for config, key, label in (("dijkstra", "dijkstra", "Dijkstra"), ("bfs", "bfs", "BFS"), ("astar", "astar", "A*"),
                               ("rmb_n3", "proposed", "RMB n = 3")):
        for size, ours in zip(TINY_SHAPES, _size_means(out, config, "expanded")):
            row = rows[(label, size)]
            paper = table_iv[key][size]["expanded"]
            assert float(row["search cells (ours)"]) == pytest.approx(ours)
            assert float(row["search cells (paper)"]) == paper
            assert float(row["ours / paper"]) == pytest.approx(ours / paper)
            off = abs(ours - paper) / paper
            assert row["reproduced"] == ("within 1 %" if off <= 0.01 else "within 10 %" if off <= 0.1
                                         else "not reproduced")
    text = (out / "report.md").read_text()
    sentence = next(line for line in text.splitlines() if "**Where the paper's gap comes from.**" in line)
    assert "This run uses the procedural maps" in sentence  # the tiny maps are not the paper's


def _gap_line(out: Path) -> str:
    text = report.write_report(out).read_text()
    return next(line for line in text.splitlines() if "**Where the paper's gap comes from.**" in line)


def test_the_gap_sentence_says_what_agreement_of_dijkstra_and_bfs_means(tmp_path):
    out = build_results_folder(tmp_path, configs=("dijkstra", "bfs", "astar"), maps_per_family=1)
    table_iv = PAPER["table_IV"]["rows"]
    connection = sqlite3.connect(out / "results.sqlite")
    connection.execute("UPDATE meta SET value = '/data/motion_planning_datasets' WHERE key = 'dataset'")
    for config in ("dijkstra", "bfs"):  # every map of a size at the paper's mean, +0.5 %: within 1 %
        for size in TINY_SHAPES:
            connection.execute("UPDATE runs SET expanded = ? WHERE config = ? AND size = ?",
                               (round(table_iv[config][size]["expanded"] * 1.005), config, size))
    connection.commit()
    line = _gap_line(out)
    assert "Reproduced within 10 % on every size: Dijkstra, BFS." in line
    assert "261x261 43657 vs 43440 (+0.5 %, within 1 %)" in line  # 43440.25 * 1.005 = 43657.45
    assert "the maps and queries match the paper's" in line
    assert "Not reproduced: A* (ours / paper" in line
    # Dijkstra 30 % above the paper at 462x261 while BFS agrees there: the gap is Dijkstra's own.
    connection.execute("UPDATE runs SET expanded = ? WHERE config = 'dijkstra' AND size = '462x261'",
                       (round(table_iv["dijkstra"]["462x261"]["expanded"] * 1.3),))
    connection.commit()
    line = _gap_line(out)
    assert "462x261 95545 vs 73497 (ours is 1.30 times the paper's)" in line  # 73496.51 * 1.3 = 95545.46
    assert "Not reproduced: Dijkstra on 462x261 (ours / paper 1.30)" in line
    assert ("Dijkstra on 462x261 is +30.0 % from the paper's while BFS on the same maps is +0.5 %: that gap is "
            "Dijkstra's own, not the data's.") in line
    # Both off at 462x261, where the run has 1 of the paper's 400 maps per map type: a sample.
    connection.execute("UPDATE runs SET expanded = ? WHERE config = 'bfs' AND size = '462x261'",
                       (round(table_iv["bfs"]["462x261"]["expanded"] * 0.8),))
    connection.commit()
    connection.close()
    line = _gap_line(out)
    assert ("Dijkstra and BFS differ from the paper by more than 10 % on 462x261, where this run has fewer maps "
            "per map type than the paper (462x261: 1 of the paper's 400)") in line
