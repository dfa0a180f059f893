"""Map formats: every reader against hand-computed expectations, every writer round-tripped, every bad input typed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import rmbcore
from rmbcore import maps
from rmbcore.errors import InvalidOptionError, MapFormatError
from rmbcore.maps import GridMap, from_occupancy_grid, load_map, movingai, save_map, to_occupancy_grid


def random_map(seed: int, shape=(23, 31), with_unknown=True) -> GridMap:
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < 0.3
    unknown = (rng.random(shape) < 0.1) if with_unknown else None
    if unknown is not None:
        occ = occ | unknown
    return GridMap(occ, resolution=0.05 * (1 + seed % 3), origin=(-1.25 * seed, 3.5, 0.0), unknown=unknown)


def write_yaml(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def grey_pgm(path: Path, pixels) -> Path:
    Image.fromarray(np.asarray(pixels, dtype=np.uint8), mode="L").save(path)
    return path


# ------------------------------------------------------------------ round trips, one test per format


@pytest.mark.parametrize("seed", range(4))
def test_ros_yaml_round_trip(tmp_path: Path, seed: int) -> None:
    m = random_map(seed)
    save_map(m, tmp_path / "m.yaml")
    assert (tmp_path / "m.pgm").is_file()
    back = load_map(tmp_path / "m.yaml")
    assert back.shape == m.shape
    assert np.array_equal(back.occupancy, m.occupancy)
    assert np.array_equal(back.unknown, m.unknown)
    assert back.resolution == m.resolution and back.origin == m.origin
    free = load_map(tmp_path / "m.yaml", unknown="free")
    assert np.array_equal(free.occupancy, m.occupancy & ~m.unknown)


@pytest.mark.parametrize("with_unknown", [True, False])
def test_png_round_trip_keeps_resolution_origin_and_unknown(tmp_path: Path, with_unknown: bool) -> None:
    m = random_map(5, with_unknown=with_unknown)
    save_map(m, tmp_path / "m.png")
    back = load_map(tmp_path / "m.png")
    assert np.array_equal(back.occupancy, m.occupancy)
    assert back.resolution == m.resolution and back.origin == m.origin
    if with_unknown:
        assert np.array_equal(back.unknown, m.unknown)
    else:
        assert back.unknown is None


@pytest.mark.parametrize("suffix", [".pgm", ".bmp"])
def test_plain_image_round_trip(tmp_path: Path, suffix: str) -> None:
    m = random_map(6, with_unknown=False)
    save_map(m, tmp_path / f"m{suffix}")
    back = load_map(tmp_path / f"m{suffix}")
    assert np.array_equal(back.occupancy, m.occupancy)


def test_movingai_map_and_scen_round_trip(tmp_path: Path) -> None:
    m = random_map(7, with_unknown=False)
    free = np.argwhere(~m.occupancy)
    queries = [(0, tuple(free[0]), tuple(free[-1]), 12.5), (3, tuple(free[5]), tuple(free[9]), 0.0)]
    save_map(m, tmp_path / "m.map", scenarios=queries)
    back = load_map(tmp_path / "m.map")
    assert np.array_equal(back.occupancy, m.occupancy)
    grid, scen = movingai.read_map_and_scen(tmp_path / "m.map")
    assert [(s.bucket, s.start, s.goal, s.optimal_length) for s in scen] == [
        (b, tuple(map(int, s)), tuple(map(int, g)), length) for b, s, g, length in queries
    ]


def test_npy_round_trip(tmp_path: Path) -> None:
    m = random_map(8, with_unknown=False)
    save_map(m, tmp_path / "m.npy")
    assert np.array_equal(load_map(tmp_path / "m.npy").occupancy, m.occupancy)
    np.save(tmp_path / "ints.npy", np.where(m.occupancy, 7, 0).astype(np.int32))
    assert np.array_equal(load_map(tmp_path / "ints.npy").occupancy, m.occupancy)


@pytest.mark.parametrize("seed", range(3))
def test_occupancy_grid_round_trip(seed: int) -> None:
    m = random_map(seed)
    data = to_occupancy_grid(m)
    h, w = m.shape
    for d in (data, data.ravel(), data.ravel().tolist()):
        back = from_occupancy_grid(d, w, h, resolution=m.resolution, origin=m.origin)
        assert np.array_equal(back.occupancy, m.occupancy) and np.array_equal(back.unknown, m.unknown)


def test_array_saved_as_gridmap(tmp_path: Path) -> None:
    grid = np.eye(4, dtype=np.uint8)
    save_map(grid, tmp_path / "eye.map")
    assert np.array_equal(load_map(tmp_path / "eye.map").occupancy, grid != 0)


# ------------------------------------------------------------------ reader semantics


def _ros_value(v: float, alpha: float, mode: str, negate: bool, occ_t: float, free_t: float) -> int:
    """map_server's per-pixel rule written out once more, one pixel at a time."""
    if mode == "raw":
        return int(round(v)) if 0 <= round(v) <= 100 else -1
    p = v / 255.0 if negate else (255.0 - v) / 255.0
    if p > occ_t:
        return 100
    if p < free_t:
        return 0
    if mode == "trinary" or alpha < 255:
        return -1
    return int(round(100 * (p - free_t) / (occ_t - free_t)))


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("negate", [0, 1])
def test_ros_pixel_rule_and_vertical_flip(tmp_path: Path, mode: str, negate: int) -> None:
    rng = np.random.default_rng(11)
    pixels = rng.integers(0, 256, size=(9, 13)).astype(np.uint8)
    pixels[0, :] = 0  # the top image row is black: blocked unless negated
    grey_pgm(tmp_path / "img.pgm", pixels)
    write_yaml(
        tmp_path / "m.yaml",
        f"image: img.pgm\nresolution: 0.1\norigin: [2.0, -1.0, 0.0]\nnegate: {negate}\n"
        f"occupied_thresh: 0.6\nfree_thresh: 0.3\nmode: {mode}\n",
    )
    m = load_map(tmp_path / "m.yaml", unknown="free")
    expected = np.array(
        [[_ros_value(float(v), 255, mode, bool(negate), 0.6, 0.3) for v in row] for row in pixels]
    )
    assert np.array_equal(m.unknown, expected == -1)
    assert np.array_equal(m.occupancy, expected >= 65)
    # OccupancyGrid data is bottom row first: the image's last row is data row 0.
    bottom = expected[-1]
    assert np.array_equal(to_occupancy_grid(m)[0], np.where(bottom == -1, -1, np.where(bottom >= 65, 100, 0)))
    # A point near the top edge of the map (largest y) is in image row 0.
    top_y = -1.0 + 9 * 0.1 - 0.01
    assert rmbcore.world_to_cell(m, (2.05, top_y)) == (0, 0)
    if mode != "raw" and not negate:
        assert m.occupancy[0].all()


def test_ros_scale_mode_transparent_pixels_are_unknown(tmp_path: Path) -> None:
    rgba = np.zeros((2, 2, 4), np.uint8)
    rgba[..., :3] = 128
    rgba[..., 3] = [[255, 0], [255, 254]]
    Image.fromarray(rgba, mode="RGBA").save(tmp_path / "a.png")
    write_yaml(tmp_path / "m.yaml", "image: a.png\nresolution: 1\norigin: [0, 0, 0]\nmode: scale\n")
    m = load_map(tmp_path / "m.yaml", unknown="free")
    assert m.unknown.tolist() == [[False, True], [False, True]]


def test_ros_threshold_option_applies_to_scale_values(tmp_path: Path) -> None:
    grey_pgm(tmp_path / "g.pgm", [[0, 100, 150, 254]])  # p = 1.0, 0.61, 0.41, 0.004
    write_yaml(tmp_path / "m.yaml", "image: g.pgm\nresolution: 1\norigin: [0, 0, 0]\nmode: scale\n")
    lenient = load_map(tmp_path / "m.yaml").occupancy[0].tolist()
    strict = load_map(tmp_path / "m.yaml", threshold=30).occupancy[0].tolist()
    assert lenient == [True, True, False, False]
    assert strict == [True, True, True, False]


def test_image_threshold_negate_and_colour(tmp_path: Path) -> None:
    grey_pgm(tmp_path / "g.png", [[0, 127, 128, 255]])
    assert load_map(tmp_path / "g.png").occupancy[0].tolist() == [True, True, False, False]
    assert load_map(tmp_path / "g.png", negate=True).occupancy[0].tolist() == [False, False, True, True]
    assert load_map(tmp_path / "g.png", threshold=200).occupancy[0].tolist() == [True, True, True, False]
    rgb = np.array([[[255, 0, 0], [255, 255, 0], [10, 10, 10]]], np.uint8)  # means 85, 170, 10
    Image.fromarray(rgb, mode="RGB").save(tmp_path / "c.bmp")
    assert load_map(tmp_path / "c.bmp").occupancy[0].tolist() == [True, False, True]


def test_image_alpha_is_unknown(tmp_path: Path) -> None:
    la = np.array([[[255, 255], [255, 0], [0, 255], [0, 10]]], np.uint8)
    Image.fromarray(la, mode="LA").save(tmp_path / "a.png")
    blocked = load_map(tmp_path / "a.png")
    assert blocked.unknown[0].tolist() == [False, True, False, True]
    assert blocked.occupancy[0].tolist() == [False, True, True, True]
    assert load_map(tmp_path / "a.png", unknown="free").occupancy[0].tolist() == [False, False, True, False]


def test_sixteen_bit_png(tmp_path: Path) -> None:
    values = np.array([[0, 30000, 40000, 65535]], np.uint16)
    Image.fromarray(values).save(tmp_path / "w.png")
    assert load_map(tmp_path / "w.png").occupancy[0].tolist() == [True, True, False, False]


def test_format_sniffed_without_extension(tmp_path: Path) -> None:
    m = random_map(9, with_unknown=False)
    for suffix in (".png", ".map", ".npy"):
        save_map(m, tmp_path / f"m{suffix}")
        (tmp_path / f"m{suffix}").rename(tmp_path / f"plain{suffix[1:]}")
        assert np.array_equal(load_map(tmp_path / f"plain{suffix[1:]}").occupancy, m.occupancy)
    save_map(m, tmp_path / "r.yaml")
    (tmp_path / "r.yaml").rename(tmp_path / "r.cfg")
    assert np.array_equal(load_map(tmp_path / "r.cfg").occupancy, m.occupancy)


def test_gridmap_plans_directly_and_validates() -> None:
    m = GridMap(np.zeros((5, 5)), resolution=0.2)
    assert rmbcore.plan(m, (0, 0), (4, 4), algorithm="astar").found
    with pytest.raises(InvalidOptionError, match="resolution"):
        GridMap(np.zeros((2, 2)), resolution=0)
    with pytest.raises(InvalidOptionError, match="origin"):
        GridMap(np.zeros((2, 2)), origin=(1, 2))
    with pytest.raises(InvalidOptionError, match="shape"):
        GridMap(np.zeros((2, 2)), unknown=np.zeros((3, 2)))


def test_example_ros_map_is_deterministic(tmp_path: Path) -> None:
    a = load_map(maps.example_ros_map(tmp_path / "a"))
    b = load_map(maps.example_ros_map(tmp_path / "b"))
    assert np.array_equal(a.occupancy, b.occupancy) and np.array_equal(a.unknown, b.unknown)
    occ, unknown = maps.example_occupancy()
    assert np.array_equal(a.occupancy, occ | unknown) and np.array_equal(a.unknown, unknown)
    assert (tmp_path / "a" / "floor.pgm").read_bytes() == (tmp_path / "b" / "floor.pgm").read_bytes()


# ------------------------------------------------------------------ real data


def test_movingai_files_read_the_same_way(movingai_dir: Path) -> None:
    path = movingai_dir / "arena.map"
    assert np.array_equal(load_map(path).occupancy, movingai.read_map(path))


def test_paper_png_is_pixel_below_128(paper_dataset_dir: Path) -> None:
    path = paper_dataset_dir / "forest" / "train" / "0.png"
    raw = np.asarray(Image.open(path).convert("L"))
    m = load_map(path)
    assert m.shape == raw.shape and np.array_equal(m.occupancy, raw < 128)


# ------------------------------------------------------------------ bad input


def _ros_dir(tmp_path: Path) -> Path:
    grey_pgm(tmp_path / "ok.pgm", [[0, 254], [254, 254]])
    return tmp_path


@pytest.mark.parametrize(
    ("text", "key", "value"),
    [
        ("resolution: 0.1\norigin: [0, 0, 0]\n", "image", "missing"),
        ("image: ok.pgm\norigin: [0, 0, 0]\n", "resolution", "missing"),
        ("image: ok.pgm\nresolution: 0.1\n", "origin", "missing"),
        ("image: ok.pgm\nresolution: fast\norigin: [0, 0, 0]\n", "resolution", "'fast'"),
        ("image: ok.pgm\nresolution: -0.1\norigin: [0, 0, 0]\n", "resolution", "-0.1"),
        ("image: ok.pgm\nresolution: .nan\norigin: [0, 0, 0]\n", "resolution", "nan"),
        ("image: ok.pgm\nresolution: 0.1\norigin: [0, 0]\n", "origin", "[0, 0]"),
        ("image: ok.pgm\nresolution: 0.1\norigin: [0, a, 0]\n", "origin", "'a'"),
        ("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "negate", "2"),
        ("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n", "mode", "'fancy'"),
        ("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 1.5\n", "free_thresh", "1.5"),
        ("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: [1]\n", "free_thresh", "[1]"),
        ("image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "image", "'missing.pgm'"),
        ("image: 42\nresolution: 0.1\norigin: [0, 0, 0]\n", "image", "42"),
    ],
)
def test_ros_yaml_errors_name_file_key_and_value(tmp_path: Path, text: str, key: str, value: str) -> None:
    path = write_yaml(_ros_dir(tmp_path) / "bad.yaml", text)
    with pytest.raises(MapFormatError) as info:
        load_map(path)
    message = str(info.value)
    assert message.startswith(f"{path}: key {key!r}:"), message
    assert value in message, message


@pytest.mark.parametrize(
    "text",
    [
        "image: [unclosed\n", "- just\n- a list\n", "", "image: a\n  bad: indent\n",
        # PyYAML's own constructors fail on these with IndexError / KeyError / AttributeError / ValueError.
        "resolution: !!float\n", "negate: !!bool\n", "origin: !!timestamp x\n", "image: !!int 0x\n",
    ],
)
def test_ros_yaml_that_is_not_a_mapping(tmp_path: Path, text: str) -> None:
    path = write_yaml(tmp_path / "bad.yaml", text)
    with pytest.raises(MapFormatError, match=str(path)):
        load_map(path)


def test_unreadable_image_and_missing_files(tmp_path: Path) -> None:
    (tmp_path / "junk.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    with pytest.raises(MapFormatError, match=r"junk\.png"):
        load_map(tmp_path / "junk.png")
    (tmp_path / "img.pgm").write_bytes(b"not an image")
    write_yaml(tmp_path / "m.yaml", "image: img.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFormatError, match=r"m\.yaml: key 'image': 'img\.pgm': not an image"):
        load_map(tmp_path / "m.yaml")
    for name in ("none.yaml", "none.png", "none.map", "none.npy", "none"):
        with pytest.raises(MapFormatError, match=r"none"):
            load_map(tmp_path / name)


def test_movingai_errors_name_line_and_value(tmp_path: Path) -> None:
    (tmp_path / "short.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n...\n....\n")
    with pytest.raises(MapFormatError, match=r"short\.map:6: row 1 has 3 characters"):
        load_map(tmp_path / "short.map")
    (tmp_path / "nan.map").write_text("type octile\nheight x\nwidth 4\nmap\n....\n")
    with pytest.raises(MapFormatError, match=r"nan\.map:2: height is not an integer: 'x'"):
        load_map(tmp_path / "nan.map")
    save_map(np.zeros((3, 4)), tmp_path / "a.map")
    (tmp_path / "a.map.scen").write_text("version 1\n0\tother.map\t4\t3\t0\t0\t1\t1\t1.4\n")
    with pytest.raises(MapFormatError, match=r"a\.map\.scen:2: names map 'other\.map'"):
        movingai.read_map_and_scen(tmp_path / "a.map")
    (tmp_path / "a.map.scen").write_text("version 1\n0\ta.map\t4\t3\t0\t0\t4\t1\t1.4\n")
    with pytest.raises(MapFormatError, match=r"a\.map\.scen:2: goal \(x 4, y 1\) is outside the map"):
        movingai.read_map_and_scen(tmp_path / "a.map")
    (tmp_path / "a.map.scen").write_text("version 1\n0\ta.map\t4\t3\t0\t0\t1\t1\tlong\n")
    with pytest.raises(MapFormatError, match=r"a\.map\.scen:2: optimal length .*'long'"):
        movingai.read_map_and_scen(tmp_path / "a.map")


def test_npy_errors(tmp_path: Path) -> None:
    np.save(tmp_path / "3d.npy", np.zeros((2, 2, 2)))
    with pytest.raises(MapFormatError, match=r"3d\.npy: expected a non-empty 2-D array, got shape \(2, 2, 2\)"):
        load_map(tmp_path / "3d.npy")
    np.save(tmp_path / "s.npy", np.array([["a", "b"]]))
    with pytest.raises(MapFormatError, match="dtype"):
        load_map(tmp_path / "s.npy")
    np.save(tmp_path / "nan.npy", np.array([[0.0, math.nan]]))
    with pytest.raises(MapFormatError, match=r"cell \(0, 1\)"):
        load_map(tmp_path / "nan.npy")
    (tmp_path / "cut.npy").write_bytes(b"\x93NUMPY\x01\x00garbage")
    with pytest.raises(MapFormatError, match=r"cut\.npy"):
        load_map(tmp_path / "cut.npy")


def test_options_and_writers_reject_what_does_not_apply(tmp_path: Path) -> None:
    save_map(np.zeros((2, 2)), tmp_path / "a.map")
    with pytest.raises(InvalidOptionError, match="'negate' does not apply to movingai maps"):
        load_map(tmp_path / "a.map", negate=True)
    with pytest.raises(InvalidOptionError, match="unknown="):
        load_map(maps.example_ros_map(tmp_path), unknown="maybe")
    with pytest.raises(InvalidOptionError, match=r"\.txt"):
        save_map(np.zeros((2, 2)), tmp_path / "a.txt")
    with pytest.raises(InvalidOptionError, match="alpha"):
        save_map(random_map(1), tmp_path / "u.pgm")
    with pytest.raises(MapFormatError, match="cannot tell the map format"):
        (tmp_path / "mystery.dat").write_bytes(b"hello")
        load_map(tmp_path / "mystery.dat")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"data": [0, 1, 2], "width": 2, "height": 2}, "3 values"),
        ({"data": [0, 101, 0, 0], "width": 2, "height": 2}, r"101 at data index 1 \(x 1, y 0\)"),
        ({"data": [0.5, 0, 0, 0], "width": 2, "height": 2}, "integers"),
        ({"data": [0, 0, 0, 0], "width": 0, "height": 4}, "positive"),
        ({"data": np.zeros((4, 1), int), "width": 2, "height": 2}, r"shape \(4, 1\)"),
    ],
)
def test_occupancy_grid_errors(kwargs, match: str) -> None:
    with pytest.raises(InvalidOptionError, match=match):
        from_occupancy_grid(**kwargs)
