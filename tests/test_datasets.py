"""Map preparation of the paper (docs/design.md §7) on the real motion_planning_datasets images."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

import rmbcore
from rmbcore.errors import InvalidOptionError, MapFormatError
from rmbcore.maps.movingai import read_map_and_scen
from rmbcore.paper.datasets import (
    FAMILIES,
    SIZES,
    export_movingai,
    load_image,
    map_count,
    prepare_map,
    prepared_map,
    prepared_maps,
    queries_for,
)

SHAPES = {"261x261": (261, 261), "462x261": (261, 462), "462x462": (462, 462)}


def _grey(dataset, family, index):
    return np.asarray(Image.open(dataset / family / "train" / f"{index}.png").convert("L"))


def _octile_oracle(grid, start, goal):
    """Shortest 8-connected path length without corner cutting, by scipy's Dijkstra."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    h, w = grid.shape
    free = ~grid
    ids = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc:  # no corner cutting: both orthogonal neighbours free
            a &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
        src = ids[r0:r1, c0:c1][a]
        dst = ids[r0 + dr:r1 + dr, c0 + dc:c1 + dc][a]
        rows += [src, dst]
        cols += [dst, src]
        weights += [np.full(len(src), math.hypot(dr, dc))] * 2
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w,) * 2)
    return float(dijkstra(graph.tocsr(), indices=ids[start], min_only=True)[ids[goal]])


# --------------------------------------------------------------------------- images


def test_load_image_thresholds_at_128(tmp_path):
    values = np.array([[0, 127, 128, 255]], np.uint8)
    Image.fromarray(values).save(tmp_path / "t.png")
    assert load_image(tmp_path / "t.png").tolist() == [[True, True, False, False]]
    assert load_image(tmp_path / "t.png", threshold=1).tolist() == [[True, False, False, False]]
    assert load_image(tmp_path / "t.png", negate=True).tolist() == [[False, False, True, True]]
    Image.fromarray(np.stack([values] * 3, axis=-1)).save(tmp_path / "rgb.png")
    assert load_image(tmp_path / "rgb.png").tolist() == [[True, True, False, False]]


def test_load_image_errors_name_the_file(tmp_path):
    with pytest.raises(MapFormatError, match="missing.png"):
        load_image(tmp_path / "missing.png")
    (tmp_path / "junk.png").write_bytes(b"not a png at all")
    with pytest.raises(MapFormatError, match="junk.png"):
        load_image(tmp_path / "junk.png")
    with pytest.raises(InvalidOptionError, match="threshold"):
        load_image(tmp_path / "junk.png", threshold=-3)


def test_real_images_are_thresholded_dark_as_obstacle(paper_dataset_dir):
    for family in FAMILIES:
        grey = _grey(paper_dataset_dir, family, 5)
        grid = load_image(paper_dataset_dir / family / "train" / "5.png")
        assert grid.shape == (201, 201) and grid.dtype == bool
        assert np.array_equal(grid, grey < 128)
        assert 0 < grid.mean() < 0.5, family  # obstacles are the dark minority


# --------------------------------------------------------------------------- tiling and borders


def test_prepare_map_tiling_order_and_borders():
    tiles = [np.full((4, 5), False) for _ in range(4)]
    for i, t in enumerate(tiles):
        t[0, 0] = True  # a marker in each tile's corner
        t[1, i] = True  # ... and one saying which tile it is
    grid = prepare_map(tiles)
    assert grid.shape == (8 + 60, 10 + 60)
    body = grid[30:-30, 30:-30]
    assert np.array_equal(body[:4, :5], tiles[0]) and np.array_equal(body[:4, 5:], tiles[1])
    assert np.array_equal(body[4:, :5], tiles[2]) and np.array_equal(body[4:, 5:], tiles[3])
    side = prepare_map(tiles[:2])[30:-30, 30:-30]
    assert np.array_equal(side, np.hstack(tiles[:2]))
    with pytest.raises(InvalidOptionError, match="got 3"):
        prepare_map(tiles[:3])
    with pytest.raises(InvalidOptionError, match="tile 1"):
        prepare_map([tiles[0], np.zeros((3, 5))])


@pytest.mark.parametrize("size", SIZES)
def test_real_maps_shape_tiles_and_borders(paper_dataset_dir, size):
    family = "gaps_and_forest"
    index = 3
    m = prepared_map(paper_dataset_dir, family, size, index)
    assert m.grid.shape == SHAPES[size] and m.grid.dtype == bool
    assert m.map_id == f"{size}/{family}/0003"
    g = m.grid
    ring = np.ones(g.shape, bool)
    ring[15:-15, 15:-15] = False
    assert g[ring].all(), "the outer 15 cells are obstacles"
    free = np.zeros(g.shape, bool)
    free[15:-15, 15:-15] = True
    free[30:-30, 30:-30] = False
    assert not g[free].any(), "the next 15 cells are free"
    # Consecutive images form the tile: map 3 is image 3, images 6,7 or images 12..15.
    per = {"261x261": 1, "462x261": 2, "462x462": 4}[size]
    images = [_grey(paper_dataset_dir, family, index * per + j) < 128 for j in range(per)]
    body = g[30:-30, 30:-30]
    if per == 1:
        expected = images[0]
    elif per == 2:
        expected = np.hstack(images)
    else:
        expected = np.vstack([np.hstack(images[:2]), np.hstack(images[2:])])
    assert np.array_equal(body, expected)
    assert m.images[0].endswith(f"{family}/train/{index * per}.png")


def test_real_map_counts(paper_dataset_dir):
    for family in FAMILIES:
        assert [map_count(paper_dataset_dir, family, s) for s in SIZES] == [800, 400, 200]
    assert map_count(paper_dataset_dir, "forest", "462x462", split="test") == 25
    first_test = prepared_map(paper_dataset_dir, "forest", "261x261", 0, split="test")
    assert first_test.images[0].endswith("forest/test/900.png")  # splits are numbered on: 800.., 900..
    last = next(prepared_maps(paper_dataset_dir, "mazes", "462x462", indices=[199]))
    assert last.index == 199
    with pytest.raises(IndexError, match="map index 200"):
        next(prepared_maps(paper_dataset_dir, "mazes", "462x462", indices=[200]))
    with pytest.raises(FileNotFoundError, match="nothing.*no such dataset folder"):
        map_count(paper_dataset_dir / "nothing", "forest", "261x261")


# --------------------------------------------------------------------------- queries


def test_queries_follow_spec_section_6():
    # Square maps: H//2 = 130 (231), m = 22, W-1-m = 238 (439).
    assert queries_for((261, 261), 0) == ((130, 22), (130, 238), "W->E")
    assert queries_for((261, 261), 1) == ((130, 238), (130, 22), "E->W")
    assert queries_for((261, 261), 2) == ((22, 130), (238, 130), "N->S")
    assert queries_for((261, 261), 3) == ((238, 130), (22, 130), "S->N")
    assert queries_for((462, 462), 6) == ((22, 231), (439, 231), "N->S")
    # 261 rows x 462 columns: rows m, H-1-m, H//2, H//2.
    assert queries_for((261, 462), 0) == ((22, 22), (22, 439), "W->E")
    assert queries_for((261, 462), 1) == ((238, 439), (238, 22), "E->W")
    assert queries_for((261, 462), 2) == ((130, 22), (130, 439), "W->E")
    assert queries_for((261, 462), 7) == ((130, 439), (130, 22), "E->W")
    with pytest.raises(InvalidOptionError, match="too small"):
        queries_for((40, 40), 0)


def test_each_direction_gets_a_quarter_of_the_maps():
    for k in range(8):
        assert queries_for((261, 261), k)[2] == ("W->E", "E->W", "N->S", "S->N")[k % 4]


def test_real_queries_are_free_and_reachable(paper_dataset_dir):
    for size in SIZES:
        for family in FAMILIES:
            for m in prepared_maps(paper_dataset_dir, family, size, indices=range(4)):
                assert not m.grid[m.start] and not m.grid[m.goal]
                assert (m.start, m.goal, m.direction) == queries_for(m.grid.shape, m.index)
                assert rmbcore.plan(m.grid, m.start, m.goal, algorithm="astar").found, m.map_id


@pytest.mark.slow
def test_every_real_query_is_reachable(paper_dataset_dir):
    for size in SIZES:
        for family in FAMILIES:
            for m in prepared_maps(paper_dataset_dir, family, size):
                assert rmbcore.plan(m.grid, m.start, m.goal, algorithm="astar").found, m.map_id


# --------------------------------------------------------------------------- MovingAI export


def test_export_movingai_round_trip_with_oracle_lengths(paper_dataset_dir, tmp_path):
    maps = [prepared_map(paper_dataset_dir, "mazes", "261x261", 2),
            prepared_map(paper_dataset_dir, "bugtrap_forest", "462x261", 1)]
    paths = export_movingai(maps, tmp_path)
    assert [p.relative_to(tmp_path).as_posix() for p in paths] == [
        "maps/261x261/mazes/0002.map", "maps/462x261/bugtrap_forest/0001.map"]
    for m, path in zip(maps, paths):
        grid, [scen] = read_map_and_scen(path)
        assert np.array_equal(grid, m.grid)
        assert (scen.start, scen.goal, scen.bucket) == (m.start, m.goal, 0)
        assert scen.optimal_length == pytest.approx(_octile_oracle(m.grid, m.start, m.goal), abs=1e-6)
    assert not list(tmp_path.rglob("*.tmp")), "no temporary files are left behind"


def test_procedural_source_tiles_like_the_dataset():
    from rmbcore.paper.datasets import procedural_image_seed
    from rmbcore.paper.generators import generate

    m = prepared_map(None, "forest", "462x261", 5)
    images = [generate("forest", (201, 201), seed=procedural_image_seed(0, "forest", i)) for i in (10, 11)]
    assert np.array_equal(m.grid[30:-30, 30:-30], np.hstack(images))
    assert m.images == ("procedural:0/forest/10", "procedural:0/forest/11")
    assert not np.array_equal(prepared_map(None, "forest", "462x261", 5, seed=1).grid, m.grid)
