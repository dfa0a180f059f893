"""plot_result: what is drawn where, under the Agg backend."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402

import rmbcore  # noqa: E402
from rmbcore.maps import GridMap  # noqa: E402
from rmbcore.plot import plot_result  # noqa: E402


@pytest.fixture()
def wall_plan():
    grid = np.zeros((30, 40), bool)
    grid[5:25, 20] = True
    result = rmbcore.plan(grid, (15, 5), (15, 35), record_expanded=True)
    yield grid, result
    plt.close("all")


def lines_by_label(ax) -> dict:
    return {line.get_label(): line for line in ax.get_lines()}


def test_cells_drawn_as_x_col_y_row(wall_plan) -> None:
    grid, result = wall_plan
    ax = plot_result(grid, result)
    lines = lines_by_label(ax)
    path = lines["path"]
    assert np.array_equal(path.get_xdata(), result.path[:, 1]) and np.array_equal(path.get_ydata(), result.path[:, 0])
    assert to_rgba(path.get_color()) == to_rgba("red")
    assert to_rgba(lines["start"].get_color()) == to_rgba("green")
    assert to_rgba(lines["goal"].get_color()) == to_rgba("blue")
    searched = next(v for k, v in lines.items() if k.startswith("searched"))
    assert searched.get_marker() == "x" and to_rgba(searched.get_color()) == to_rgba("cyan")
    assert len(searched.get_xdata()) == result.expanded
    # Image orientation: row 0 at the top, so the y axis is inverted.
    bottom, top = ax.get_ylim()
    assert bottom > top
    image = ax.get_images()[0]
    shade = image.get_array()
    assert np.array_equal(np.asarray(shade) == 2, grid)  # blocked cells are the darkest shade
    assert ax.get_legend() is not None and ax.get_title().startswith("rmb (n=3): found")


def test_show_searched_false_and_map_alone(wall_plan) -> None:
    grid, result = wall_plan
    ax = plot_result(grid, result, show_searched=False, legend=False, title="t", caption="c")
    assert not any(k.startswith("searched") for k in lines_by_label(ax))
    assert ax.get_legend() is None and ax.get_title() == "t"
    assert any(t.get_text() == "c" for t in ax.texts)
    bare = plot_result(grid)
    assert bare.get_lines() == [] and len(bare.get_images()) == 1


def test_metric_extent_for_gridmaps(wall_plan) -> None:
    grid, result = wall_plan
    m = GridMap(grid, resolution=0.05, origin=(-1.0, 2.0, 0.0))
    ax = plot_result(m, result)
    left, right, bottom, top = ax.get_images()[0].get_extent()
    assert (left, right, bottom, top) == pytest.approx((-1.0, -1.0 + 40 * 0.05, 2.0, 2.0 + 30 * 0.05))
    path = lines_by_label(ax)["path"]
    xy = rmbcore.cell_to_world(m, result.path)
    assert np.allclose(path.get_xdata(), xy[:, 0]) and np.allclose(path.get_ydata(), xy[:, 1])
    assert ax.get_xlabel() == "x [m]"


def test_unknown_cells_are_grey_and_plan_into_given_axes(tmp_path: Path, wall_plan) -> None:
    grid, result = wall_plan
    unknown = np.zeros_like(grid)
    unknown[:3, :3] = True
    fig, ax = plt.subplots()
    out = plot_result(GridMap(grid | unknown, unknown=unknown), result, ax=ax)
    assert out is ax
    shade = np.asarray(ax.get_images()[0].get_array())
    assert (shade[:3, :3] == 1).all()
    fig.savefig(tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000


def test_world_plan_and_bad_result(wall_plan) -> None:
    grid, _ = wall_plan
    m = GridMap(grid, resolution=0.1)
    wp = rmbcore.plan_world(m, (0.55, 1.45), (3.55, 1.45))
    assert lines_by_label(plot_result(m, wp))["path"] is not None
    with pytest.raises(TypeError, match="PlanResult"):
        plot_result(grid, "a path")


def test_saved_picture_has_the_colours(tmp_path: Path, wall_plan) -> None:
    grid, result = wall_plan
    ax = plot_result(grid, result, legend=False)
    ax.figure.savefig(tmp_path / "p.png", dpi=80)
    from PIL import Image

    rgb = np.asarray(Image.open(tmp_path / "p.png").convert("RGB")).astype(int)

    def count(colour) -> int:
        return int((np.abs(rgb - np.array(colour)).sum(axis=2) < 60).sum())

    assert count((255, 0, 0)) > 50  # path
    assert count((0, 255, 255)) > 20  # searched cells
    assert count((0, 0, 0)) > 200  # obstacles


def test_import_rmbcore_does_not_import_matplotlib() -> None:
    code = "import sys, rmbcore; assert 'matplotlib' not in sys.modules; rmbcore.plot_result; print('ok')"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"


def test_robot_radius_zone_is_tinted(wall_plan) -> None:
    grid, result = wall_plan
    inflated = rmbcore.inflate(grid, 2)
    ax = plot_result(grid, result, inflated=inflated)
    shade = np.asarray(ax.get_images()[0].get_array())
    assert np.array_equal(shade == 3, inflated & ~grid) and np.array_equal(shade == 2, grid)
    assert "robot radius" in [t.get_text() for t in ax.get_legend().get_texts()]
    with pytest.raises(ValueError, match="shape"):
        plot_result(grid, result, inflated=inflated[:-1])
