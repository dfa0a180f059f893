"""nav2-style costmaps: inflation codes checked cell by cell against hand-computed values,
the static layer, traversal costs, file round trips, the distance transform, robot radii
wider than the grid, and the one-way layering of map preparation below planning."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from oracle import weighted_path_cost
from rmbcore import Costmap, GridMap, costmap, traversal_costs
from rmbcore.cli import main
from rmbcore.costmaps.inflation import InflatedCellError, distance_transform, squared_distance_transform
from rmbcore.errors import BlockedCellError, InvalidOptionError
from rmbcore.maps import from_occupancy_grid, load_map, save_map

# One obstacle at (2, 1) of a 5 x 7 grid; inscribed radius 1, inflation radius 3,
# cost_scaling_factor 1 (all per cell). Code = floor(252 * exp(-(d - 1))) between the radii:
#   d = 1 (inscribed) -> 253;  d = sqrt 2 -> 252 * e^-0.41421 = 166.53 -> 166;
#   d = 2 -> 252 * e^-1 = 92.70 -> 92;  d = sqrt 5 -> 252 * e^-1.23607 = 73.21 -> 73;
#   d = sqrt 8 -> 252 * e^-1.82843 = 40.49 -> 40;  d = 3 -> 252 * e^-2 = 34.10 -> 34;
#   d = sqrt 10, sqrt 13, 4, ... > 3 -> 0.
HAND = np.array(
    [
        [73, 92, 73, 40, 0, 0, 0],
        [166, 253, 166, 73, 0, 0, 0],
        [253, 254, 253, 92, 34, 0, 0],
        [166, 253, 166, 73, 0, 0, 0],
        [73, 92, 73, 40, 0, 0, 0],
    ],
    dtype=np.uint8,
)


def one_obstacle() -> np.ndarray:
    grid = np.zeros((5, 7), bool)
    grid[2, 1] = True
    return grid


def test_inflation_codes_by_hand_on_a_bare_grid() -> None:
    cm = costmap(one_obstacle(), inscribed_radius=1.0, inflation_radius=3.0, cost_scaling_factor=1.0)
    assert isinstance(cm, Costmap) and cm.values.dtype == np.uint8
    assert cm.values.tolist() == HAND.tolist()
    assert cm.parameters == {"inscribed_radius": 1.0, "inflation_radius": 3.0, "cost_scaling_factor": 1.0}
    # A Costmap is a GridMap whose occupancy is inscribed + lethal (+ unknown).
    assert np.array_equal(cm.occupancy, HAND >= 253)


def test_inflation_codes_by_hand_in_metres() -> None:
    # 5 cm cells: the same geometry in metres, the scaling factor per metre (20 / m = 1 / cell).
    m = GridMap(one_obstacle(), resolution=0.05, origin=(1.0, 2.0, 0.0))
    cm = costmap(m, inscribed_radius=0.05, inflation_radius=0.15, cost_scaling_factor=20.0)
    assert cm.values.tolist() == HAND.tolist()
    assert cm.resolution == 0.05 and cm.origin == (1.0, 2.0, 0.0)


def test_no_inscribed_radius_and_no_decay() -> None:
    # inscribed 0: only the obstacle is 254; scaling 0: every cell within the radius is 252.
    cm = costmap(one_obstacle(), inflation_radius=2.0, cost_scaling_factor=0.0)
    expected = np.where(distance_transform(one_obstacle()) <= 2.0, 252, 0)
    expected[2, 1] = 254
    assert cm.values.tolist() == expected.tolist()


def test_unknown_cells_stay_unknown_except_inside_the_inscribed_radius() -> None:
    occupancy = one_obstacle()
    unknown = np.zeros_like(occupancy)
    unknown[2, 2] = True  # d = 1: inscribed, nav2 overwrites unknown with 253
    unknown[0, 2] = True  # d = sqrt 5: code 73, unknown stays 255 unless inflate_unknown
    unknown[4, 6] = True  # far away: 255 either way
    m = GridMap(occupancy | unknown, unknown=unknown)
    params = dict(inscribed_radius=1.0, inflation_radius=3.0, cost_scaling_factor=1.0)
    cm = costmap(m, **params)
    expected = HAND.copy()
    expected[0, 2] = expected[4, 6] = 255
    assert cm.values.tolist() == expected.tolist()
    cm2 = costmap(m, inflate_unknown=True, **params)
    expected[0, 2] = 73
    assert cm2.values.tolist() == expected.tolist()
    # Unknown cells are no obstacles: a map of only unknown cells inflates nothing.
    lone = np.zeros((3, 3), bool)
    lone[1, 1] = True
    assert costmap(GridMap(lone, unknown=lone), inflation_radius=5, cost_scaling_factor=1).values.tolist() == [
        [0, 0, 0], [0, 255, 0], [0, 0, 0]
    ]


def test_static_layer_of_occupancy_values() -> None:
    # OccupancyGrid data, bottom row first; image row r is data row 4 - r.
    values = np.zeros((5, 7), np.int16)
    values[2, 1] = 100  # the obstacle (image row 2 is data row 2)
    values[4 - 4, 5] = 50  # image (4, 5), far from the obstacle: floor(50 * 2.54) = 127
    values[4 - 0, 0] = 30  # image (0, 0), inflation 73, static floor(30 * 2.54) = 76: the larger wins
    values[4 - 1, 4] = 64  # image (1, 4), below the threshold 65: floor(64 * 2.54) = 162, not lethal
    m = from_occupancy_grid(values, width=7, height=5)
    cm = costmap(m, inscribed_radius=1.0, inflation_radius=3.0, cost_scaling_factor=1.0)
    expected = HAND.copy()
    expected[4, 5], expected[0, 0], expected[1, 4] = 127, 76, 162
    assert cm.values.tolist() == expected.tolist()


def test_ros_scale_and_raw_maps_load_as_costs(tmp_path: Path) -> None:
    from PIL import Image

    pixels = np.full((3, 4), 254, np.uint8)
    pixels[0, 0] = 0  # lethal
    pixels[1, 2] = 128  # p = 0.498: scale (0.498 - 0.196) / (0.65 - 0.196) = 0.665 -> 67 -> blocked
    pixels[2, 3] = 200  # p = 0.216: 100 * 0.02 / 0.454 = 4.3 -> 4 -> static floor(4 * 2.54) = 10
    Image.fromarray(pixels, mode="L").save(tmp_path / "s.pgm")
    (tmp_path / "s.yaml").write_text("image: s.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nmode: scale\n")
    m = load_map(tmp_path / "s.yaml")
    assert m.occupancy_values.tolist() == [[100, 0, 0, 0], [0, 0, 67, 0], [0, 0, 0, 4]]
    cm = costmap(m, inflation_radius=0.0, cost_scaling_factor=1.0)
    assert cm.values.tolist() == [[254, 0, 0, 0], [0, 0, 254, 0], [0, 0, 0, 10]]
    raw = np.zeros((2, 3), np.uint8)
    raw[0, 1], raw[1, 2], raw[1, 0] = 40, 100, 250  # 250 is no occupancy value: unknown
    Image.fromarray(raw, mode="L").save(tmp_path / "r.pgm")
    (tmp_path / "r.yaml").write_text("image: r.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nmode: raw\n")
    cm = costmap(load_map(tmp_path / "r.yaml", unknown="free"), inflation_radius=0.0, cost_scaling_factor=1.0)
    assert cm.values.tolist() == [[0, 101, 0], [255, 0, 254]]  # floor(40 * 2.54) = 101


def test_costmap_against_an_independent_distance_transform() -> None:
    ndimage = pytest.importorskip("scipy.ndimage")
    rng = np.random.default_rng(7)
    for trial in range(40):
        shape = tuple(int(v) for v in rng.integers(1, 45, size=2))
        grid = rng.random(shape) < rng.choice([0.005, 0.05, 0.2])
        inscribed, inflation = sorted(rng.uniform(0, 8, size=2))
        k = float(rng.uniform(0, 2))
        cm = costmap(grid, inscribed_radius=inscribed, inflation_radius=inflation, cost_scaling_factor=k)
        if not grid.any():
            assert (cm.values == 0).all()
            continue
        d = ndimage.distance_transform_edt(~grid)
        expected = np.floor(252 * np.exp(-k * (d - inscribed)))
        expected[d <= inscribed + 1e-9] = 253
        expected[d > inflation + 1e-9] = 0
        expected[grid] = 254
        assert np.array_equal(cm.values, expected.astype(np.uint8)), (trial, shape, inscribed, inflation, k)


def test_distance_transform_is_exact() -> None:
    ndimage = pytest.importorskip("scipy.ndimage")
    rng = np.random.default_rng(11)
    for _ in range(200):
        shape = tuple(int(v) for v in rng.integers(1, 50, size=2))
        grid = rng.random(shape) < rng.choice([0.001, 0.02, 0.3, 0.9])
        if not grid.any():
            assert np.isinf(squared_distance_transform(grid)).all()
            continue
        expected = np.rint(ndimage.distance_transform_edt(~grid) ** 2)
        assert np.array_equal(squared_distance_transform(grid), expected), shape


def test_traversal_costs_mapping() -> None:
    codes = np.array([[0, 63, 126, 252], [253, 254, 255, 1]], np.uint8)
    grid, costs = traversal_costs(codes, cost_travel_multiplier=4.0)
    assert grid.tolist() == [[False, False, False, False], [True, True, True, False]]
    assert costs.dtype == np.float32 and costs.flags.c_contiguous
    assert costs[0].tolist() == [1.0, 2.0, 3.0, 5.0]  # 1 + 4 * code / 252
    assert costs[1, 3] == pytest.approx(1 + 4 / 252)
    assert (costs >= 1).all()
    grid, costs = traversal_costs(codes, unknown="free")
    assert not grid[1, 2] and costs[1, 2] == 1.0
    grid, costs = traversal_costs(codes, unknown=126, cost_travel_multiplier=2.0)
    assert not grid[1, 2] and costs[1, 2] == 2.0
    _, costs = traversal_costs(codes, cost_travel_multiplier=0.0)
    assert (costs == 1.0).all()
    for bad, error in (("maybe", InvalidOptionError), (253, InvalidOptionError), (-1, InvalidOptionError),
                       (1.5, TypeError), (True, TypeError)):
        with pytest.raises(error, match=repr(bad) if isinstance(bad, str) else str(bad)):
            traversal_costs(codes, unknown=bad)
    with pytest.raises(InvalidOptionError, match="-2"):
        traversal_costs(codes, cost_travel_multiplier=-2)
    with pytest.raises(InvalidOptionError, match=r"costmap\[0, 1\] is 300"):
        traversal_costs(np.array([[0, 300]]))
    with pytest.raises(TypeError, match="float64"):
        traversal_costs(np.zeros((2, 2)))


def test_bad_costmap_parameters_name_the_value() -> None:
    grid = one_obstacle()
    with pytest.raises(InvalidOptionError, match=r"inflation_radius \(1\) must be >= inscribed_radius \(2\)"):
        costmap(grid, inscribed_radius=2, inflation_radius=1, cost_scaling_factor=1)
    with pytest.raises(InvalidOptionError, match="cost_scaling_factor.*-1"):
        costmap(grid, inflation_radius=1, cost_scaling_factor=-1)
    with pytest.raises(InvalidOptionError, match="nan"):
        costmap(grid, inflation_radius=math.nan, cost_scaling_factor=1)
    with pytest.raises(TypeError, match="'wide'"):
        costmap(grid, inflation_radius="wide", cost_scaling_factor=1)
    with pytest.raises(TypeError):
        costmap(grid, inflation_radius=1)  # the scaling factor has no default: its unit depends on the map
    cm = costmap(grid, inflation_radius=1, cost_scaling_factor=1)
    with pytest.raises(InvalidOptionError, match="already a Costmap"):
        costmap(cm, inflation_radius=1, cost_scaling_factor=1)


def test_costmap_round_trips_through_ros_yaml(tmp_path: Path) -> None:
    occupancy, unknown = rmbcore.maps.example_occupancy()
    m = GridMap(occupancy | unknown, resolution=0.05, origin=(-1.0, -0.5, 0.0), unknown=unknown)
    cm = costmap(m, inscribed_radius=0.1, inflation_radius=0.4, cost_scaling_factor=8.0)
    assert {0, 253, 254, 255} <= set(np.unique(cm.values).tolist())
    save_map(cm, tmp_path / "cm.yaml")
    back = load_map(tmp_path / "cm.yaml")
    assert isinstance(back, Costmap)
    assert np.array_equal(back.values, cm.values)
    assert back.resolution == 0.05 and back.origin == (-1.0, -0.5, 0.0)
    assert back.parameters == cm.parameters
    assert np.array_equal(back.occupancy, cm.occupancy) and np.array_equal(back.unknown, cm.unknown)
    text = (tmp_path / "cm.yaml").read_text()
    assert "mode: raw" in text and "rmbcore_costmap" in text
    with pytest.raises(InvalidOptionError, match="use a .yaml path"):
        save_map(cm, tmp_path / "cm.png")
    # A hand-made Costmap without parameters round-trips too (null in the file).
    plain = Costmap(np.array([[0, 7], [254, 255]], np.uint8))
    save_map(plain, tmp_path / "plain.yaml")
    again = load_map(tmp_path / "plain.yaml")
    assert again.values.tolist() == [[0, 7], [254, 255]] and math.isnan(again.inflation_radius)


def test_bad_costmap_files(tmp_path: Path) -> None:
    from PIL import Image

    Image.fromarray(np.zeros((2, 2), np.uint8), mode="L").save(tmp_path / "c.pgm")
    head = "image: c.pgm\nresolution: 1.0\norigin: [0, 0, 0]\n"
    (tmp_path / "a.yaml").write_text(head + "mode: trinary\nrmbcore_costmap: {inflation_radius: 1}\n")
    with pytest.raises(rmbcore.errors.MapFormatError, match="raw mode"):
        load_map(tmp_path / "a.yaml")
    (tmp_path / "b.yaml").write_text(head + "mode: raw\nrmbcore_costmap: {inflation_radius: wide}\n")
    with pytest.raises(rmbcore.errors.MapFormatError, match="wide"):
        load_map(tmp_path / "b.yaml")
    (tmp_path / "c.yaml").write_text(head + "mode: raw\nrmbcore_costmap: [1, 2]\n")
    with pytest.raises(rmbcore.errors.MapFormatError, match="rmbcore_costmap"):
        load_map(tmp_path / "c.yaml")
    with pytest.raises(InvalidOptionError, match="300"):
        Costmap(np.array([[0, 300]]))


def test_planning_on_a_costmap_as_an_occupancy_map_blocks_inscribed_cells() -> None:
    cm = costmap(one_obstacle(), inscribed_radius=1.0, inflation_radius=3.0, cost_scaling_factor=1.0)
    with pytest.raises(BlockedCellError, match=r"start \(2, 2\)"):
        rmbcore.plan(cm, (2, 2), (0, 6))
    grid, _ = traversal_costs(cm)
    with pytest.raises(BlockedCellError, match=r"goal \(1, 1\) is an obstacle"):
        rmbcore.plan(grid, (0, 6), (1, 1))
    assert rmbcore.plan(cm, (0, 6), (4, 6)).found


# ------------------------------------------------------------------ a robot radius wider than the grid


def test_radius_wider_than_the_grid_is_a_typed_error_and_fast() -> None:
    grid = np.zeros((50, 50), bool)
    grid[20, 30] = True
    with pytest.raises(InflatedCellError, match=r"start \(0, 0\).*robot radius 100 cells"):
        rmbcore.plan(grid, (0, 0), (49, 49), robot_radius=100)
    assert rmbcore.inflate(grid, 100).all()  # every cell is within 100 cells of the obstacle
    # Without obstacles nothing grows, whatever the radius.
    assert rmbcore.plan(np.zeros((50, 50), bool), (0, 0), (49, 49), robot_radius=100).found
    # A million cells and a radius of a million: the distance transform does not loop over the radius.
    big = np.zeros((1000, 1000), bool)
    big[500, 500] = True
    assert rmbcore.inflate(big, 1e6).all()
    assert rmbcore.inflate(big, 2.0).sum() == 13


def test_cli_radius_wider_than_the_grid_exits_2_with_one_line(tmp_path: Path, capsys) -> None:
    grid = np.zeros((50, 50), bool)
    grid[20, 30] = True
    np.save(tmp_path / "g.npy", grid)
    code = main(["plan", str(tmp_path / "g.npy"), "--start", "0,0", "--goal", "49,49", "--robot-radius", "100"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "start (0, 0)" in err and "robot radius 100" in err


# ------------------------------------------------------------------ layering


# ------------------------------------------------------------------ command line and pictures


@pytest.fixture()
def ros_map(tmp_path: Path) -> Path:
    return rmbcore.maps.example_ros_map(tmp_path)


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--inflation-radius", "0.5"], "--inflation-radius: only with --costmap"),
        (["--cost-travel-multiplier", "3"], "--cost-travel-multiplier: only with --costmap"),
        (["--compare-occupancy"], "--compare-occupancy: only with --costmap"),
        (["--costmap", "--smooth"], "not with --costmap"),
        (["--costmap", "--inflation-radius", "0.1", "--robot-radius", "0.2"],
         "inflation_radius (0.1) must be >= inscribed_radius (0.2)"),
        (["--costmap", "--cost-scaling-factor", "-3"], "cost_scaling_factor must be a finite number >= 0, got -3"),
        (["--costmap", "--cost-travel-multiplier", "-1"], "cost_travel_multiplier"),
    ],
)
def test_cli_costmap_bad_options_exit_2(capsys, ros_map: Path, extra: list[str], message: str) -> None:
    code, out, err = _run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "29,80", *extra)
    assert code == 2 and out == ""
    assert message in err and err.count("\n") == 1


def test_cli_start_on_a_costmap_cell_names_its_code(capsys, ros_map: Path) -> None:
    # Row 2 runs along the top wall (rows 0-1): within 0.15 m (3 cells) of it, so inscribed.
    code, _, err = _run(capsys, "plan", ros_map, "--start", "3,8", "--goal", "29,80", "--costmap",
                        "--robot-radius", "0.15")
    assert code == 2 and "start (3, 8) is on an inscribed cell (code 253" in err
    code, _, err = _run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "0,0", "--costmap")
    assert code == 2 and "goal (0, 0) is on a lethal cell (code 254" in err
    code, _, err = _run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "5,80", "--costmap")
    assert code == 2 and "goal (5, 80) is on an unknown cell (code 255" in err


def test_cli_costmap_file_is_planned_over_as_it_is(capsys, ros_map: Path, tmp_path: Path) -> None:
    cm = costmap(load_map(ros_map), inscribed_radius=0.1, inflation_radius=0.5, cost_scaling_factor=5)
    save_map(cm, tmp_path / "cm.yaml")
    code, _, err = _run(capsys, "plan", tmp_path / "cm.yaml", "--start", "9,8", "--goal", "29,80",
                        "--inflation-radius", "0.3")
    assert code == 2 and "is a costmap already" in err


def test_plot_draws_a_costmap_layer_and_a_comparison_path(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rmbcore.plot import plot_result

    m = load_map(rmbcore.maps.example_ros_map(tmp_path))
    cm = costmap(m, inscribed_radius=0.1, inflation_radius=0.5, cost_scaling_factor=5)
    grid, _ = traversal_costs(cm)
    occupancy_only = rmbcore.plan(grid, (9, 8), (29, 80), algorithm="astar")
    ax = plot_result(m, occupancy_only, costs=cm, compare=occupancy_only)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(label.startswith("occupancy only (astar") for label in labels)
    assert "inscribed (253)" in labels
    images = ax.get_images()
    assert len(images) == 2 and images[1].get_array().mask[0, 0]  # free and lethal cells are not on the ramp
    ax.figure.savefig(tmp_path / "c.png")
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="costs has shape"):
        plot_result(m, None, costs=np.zeros((2, 2), np.uint8))


def test_cli_costmap_json_matches_the_library(capsys, ros_map: Path, tmp_path: Path) -> None:
    import json

    code, out, err = _run(capsys, "plan", ros_map, "--start", "9,8", "--goal", "29,80", "--costmap",
                          "--robot-radius", "0.15", "--inflation-radius", "0.6", "--cost-scaling-factor", "6",
                          "--cost-travel-multiplier", "3", "--compare-occupancy", "--algorithm", "astar",
                          "--plot", tmp_path / "p.png", "--json")
    assert code == 0, err
    doc = json.loads(out)
    cm = costmap(load_map(ros_map), inscribed_radius=0.15, inflation_radius=0.6, cost_scaling_factor=6.0)
    grid, costs = traversal_costs(cm, cost_travel_multiplier=3.0)
    expected = rmbcore.plan(grid, (9, 8), (29, 80), algorithm="astar", costs=costs)
    occupancy_only = rmbcore.plan(grid, (9, 8), (29, 80), algorithm="astar")
    assert doc["weighted_cost"] == pytest.approx(expected.weighted_cost)
    assert doc["path"] == expected.path.tolist() and doc["cost"] == pytest.approx(expected.cost)
    assert doc["costmap"] == {"inscribed_radius": 0.15, "inflation_radius": 0.6, "cost_scaling_factor": 6.0}
    assert doc["occupancy_only"]["path"] == occupancy_only.path.tolist()
    assert doc["weighted_cost"] < doc["cost"] * (1 + 3.0)  # costs are at most 1 + multiplier
    assert (tmp_path / "p.png").stat().st_size > 0
    # The occupancy-only path is shorter; over the costs it is dearer.
    assert occupancy_only.cost <= expected.cost
    assert weighted_path_cost(occupancy_only.cells(), costs) >= expected.weighted_cost * (1 - 1e-6)


@pytest.mark.parametrize("radius", [47.5, 48.0, 48.5, 60.0, 150.0])
def test_inflate_on_both_sides_of_the_method_switch_against_scipy(radius: float) -> None:
    ndimage = pytest.importorskip("scipy.ndimage")
    rng = np.random.default_rng(int(radius * 2))
    grid = rng.random((70, 95)) < 0.002
    grid[3, 90] = True
    want = ndimage.distance_transform_edt(~grid) <= radius + 1e-9
    assert np.array_equal(rmbcore.inflate(grid, radius), want)
    assert np.array_equal(rmbcore.inflate(grid.T.copy(), radius), want.T)
