"""The paper's maps: image loading, tiling, borders, queries, MovingAI export.

Implements the map preparation of Section IV-A of Kabir et al. ("Enhanced Robot
Motion Block of A-star Algorithm for Robotic Path Planning") as docs/design.md §7
reads it:

* Images of the ``motion_planning_datasets`` (201 x 201 PNG, 0 = obstacle,
  255 = free) are thresholded: a pixel ``< 128`` is an obstacle.
* 1, 2 (side by side) or 2 x 2 images of one family form a tile; consecutive
  image indices form a tile (images 0, 1 / 2, 3 ...; 0..3 / 4..7 ...).
* The tile gets a 15-cell free border and, outside it, a 15-cell obstacle
  border: 261 x 261, 261 rows x 462 columns (the paper's "462 x 261") and
  462 x 462 maps; 800 / 400 / 200 maps per family from the 800 train images.
* Each map has one query along the free border's centre line (``m = 22``
  cells from the edges); map ``k`` uses direction ``k mod 4``
  (:func:`queries_for`).

Cells are ``(row, col)``; a grid is a bool array with ``True`` = obstacle.
Without a dataset (``source=None``) the tiles come from the procedural
generators of :mod:`rmbcore.paper.generators`, image ``i`` of a family being a fixed
function of ``(seed, family, i)``.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import _checks
from ..errors import InvalidOptionError, MapFormatError

#: The five dataset families the paper uses, in its order.
FAMILIES: tuple[str, ...] = ("alternating_gaps", "forest", "bugtrap_forest", "gaps_and_forest", "mazes")

#: The paper's map-size labels; ``"462x261"`` is 261 rows x 462 columns.
SIZES: tuple[str, ...] = ("261x261", "462x261", "462x462")

#: Image tiles per map of each size, as ``(tile rows, tile columns)``.
TILE_LAYOUT: dict[str, tuple[int, int]] = {"261x261": (1, 1), "462x261": (1, 2), "462x462": (2, 2)}

#: Side of one dataset image, in cells.
IMAGE_SIDE = 201
#: Width of the free border around the tile, and of the obstacle border around that.
FREE_BORDER = 15
OBSTACLE_BORDER = 15
#: Distance of the query line (the free border's centre line) from the map's edges.
QUERY_MARGIN = OBSTACLE_BORDER + FREE_BORDER // 2  # 22

#: Dataset splits as they are named on disk.
SPLITS: tuple[str, ...] = ("train", "validation", "test")

_DIRECTIONS_SQUARE = ("W->E", "E->W", "N->S", "S->N")
_DIRECTIONS_WIDE = ("W->E", "E->W", "W->E", "E->W")
_DIRECTIONS_TALL = ("N->S", "S->N", "N->S", "S->N")


def load_image(path: str | os.PathLike[str], threshold: int = 128, negate: bool = False) -> np.ndarray:
    """Read an image (PNG, PGM, BMP, ...) as an occupancy grid, ``True`` = obstacle.

    The rule is the one of :func:`rmbcore.load_map` (:func:`rmbcore.maps.image_occupancy`):
    a pixel's grey level is the mean of its colour channels, and a pixel whose
    grey level is ``< threshold`` is an obstacle (dark = occupied, the
    dataset's convention); transparent pixels (alpha < 128) are obstacles too.
    ``negate=True`` swaps this: bright pixels are obstacles. The dataset's
    images are grey, where the rule is the paper's "pixel < 128".

    Raises
    ------
    MapFormatError
        The file is missing, is not an image Pillow can read, or is a PNG
        whose data ends before its last row; the message starts with the path.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from PIL import Image
    >>> path = tempfile.mkdtemp() + "/tiny.png"
    >>> Image.fromarray(np.array([[0, 255], [127, 128]], np.uint8)).save(path)
    >>> load_image(path).tolist()
    [[True, False], [True, False]]
    """
    from ..maps import image_occupancy

    _checks.integer(threshold, "threshold", minimum=0, maximum=256)
    if not Path(path).is_file():
        raise MapFormatError(f"{path}: no such image file")
    occupancy, _, _ = image_occupancy(path, threshold=int(threshold), negate=bool(negate))
    return np.ascontiguousarray(occupancy)


def prepare_map(tiles: Sequence[np.ndarray]) -> np.ndarray:
    """Tile 1, 2 or 4 images and add the free and obstacle borders (docs/design.md §7).

    Two tiles are placed side by side (``[t0 t1]``); four form a 2 x 2 block in
    row-major order (``[[t0 t1], [t2 t3]]``). Around the result go a
    ``FREE_BORDER``-cell free border and an ``OBSTACLE_BORDER``-cell obstacle
    border, so 201 x 201 images give 261 x 261, 261 x 462 and 462 x 462 maps.

    Parameters
    ----------
    tiles : sequence of 2-D arrays of one shape
        Occupancy images, non-zero = obstacle.

    Returns
    -------
    numpy.ndarray
        A C-contiguous bool grid, ``True`` = obstacle.

    Examples
    --------
    >>> import numpy as np
    >>> grid = prepare_map([np.zeros((201, 201), bool)] * 2)
    >>> grid.shape, bool(grid[0, 0]), bool(grid[15, 15]), bool(grid[22, 22])
    ((261, 462), True, False, False)
    """
    tiles = [np.asarray(t) != 0 for t in tiles]
    if len(tiles) not in (1, 2, 4):
        raise InvalidOptionError(f"a map is made of 1, 2 or 4 tiles, got {len(tiles)}")
    for i, tile in enumerate(tiles):
        if tile.ndim != 2 or tile.size == 0:
            raise InvalidOptionError(f"tile {i} must be a non-empty 2-D array, got shape {tile.shape}")
        if tile.shape != tiles[0].shape:
            raise InvalidOptionError(f"tile {i} has shape {tile.shape}, tile 0 has {tiles[0].shape}")
    if len(tiles) == 1:
        body = tiles[0]
    elif len(tiles) == 2:
        body = np.hstack(tiles)
    else:
        body = np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])
    free = np.pad(body, FREE_BORDER, constant_values=False)
    return np.ascontiguousarray(np.pad(free, OBSTACLE_BORDER, constant_values=True))


def queries_for(shape: Sequence[int], k: int) -> tuple[tuple[int, int], tuple[int, int], str]:
    """The start, goal and direction label of map ``k`` (docs/design.md §7).

    With ``m = QUERY_MARGIN`` (22) and an ``H x W`` map, map ``k`` uses direction
    ``k mod 4``:

    * square maps: W->E ``(H//2, m) -> (H//2, W-1-m)``, E->W (reversed),
      N->S ``(m, W//2) -> (H-1-m, W//2)``, S->N (reversed);
    * wide maps (W > H): W->E along row ``m``, E->W along row ``H-1-m``,
      W->E along row ``H//2``, E->W along row ``H//2``;
    * tall maps (H > W, not in the paper): the same with rows and columns swapped.

    The cells lie on the free border's centre line, so they are free and
    mutually reachable on every prepared map.

    Examples
    --------
    >>> queries_for((261, 261), 0)
    ((130, 22), (130, 238), 'W->E')
    >>> queries_for((261, 462), 1)
    ((238, 439), (238, 22), 'E->W')
    """
    height, width = int(shape[0]), int(shape[1])
    m = QUERY_MARGIN
    if height <= 2 * m or width <= 2 * m:
        raise InvalidOptionError(
            f"a map of shape {(height, width)} is too small for queries {m} cells from its edges"
        )
    d = int(k) % 4
    if height == width:
        direction = _DIRECTIONS_SQUARE[d]
        west, east = (height // 2, m), (height // 2, width - 1 - m)
        north, south = (m, width // 2), (height - 1 - m, width // 2)
        pairs = [(west, east), (east, west), (north, south), (south, north)]
    elif width > height:
        direction = _DIRECTIONS_WIDE[d]
        pairs = [
            ((m, m), (m, width - 1 - m)),
            ((height - 1 - m, width - 1 - m), (height - 1 - m, m)),
            ((height // 2, m), (height // 2, width - 1 - m)),
            ((height // 2, width - 1 - m), (height // 2, m)),
        ]
    else:
        direction = _DIRECTIONS_TALL[d]
        pairs = [
            ((m, m), (height - 1 - m, m)),
            ((height - 1 - m, width - 1 - m), (m, width - 1 - m)),
            ((m, width // 2), (height - 1 - m, width // 2)),
            ((height - 1 - m, width // 2), (m, width // 2)),
        ]
    start, goal = pairs[d]
    return start, goal, direction


@dataclass(frozen=True)
class PreparedMap:
    """One prepared map of the experiment and its query.

    ``map_id`` is ``"<size>/<family>/<index:04d>"``; ``grid`` is a bool array
    (``True`` = obstacle); ``start`` and ``goal`` are ``(row, col)`` cells;
    ``direction`` is ``"W->E"``, ``"E->W"``, ``"N->S"`` or ``"S->N"``;
    ``images`` names the source images (paths, or ``procedural:...``).
    """

    map_id: str
    family: str
    size: str
    index: int
    grid: np.ndarray = field(repr=False, compare=False)
    start: tuple[int, int]
    goal: tuple[int, int]
    direction: str
    images: tuple[str, ...] = field(default=(), compare=False)


def map_id_for(size: str, family: str, index: int) -> str:
    """``"<size>/<family>/<index:04d>"``, the key of a map in files and results.

    >>> map_id_for("462x261", "forest", 7)
    '462x261/forest/0007'
    """
    return f"{size}/{family}/{int(index):04d}"


def check_family(family: str) -> str:
    if family not in FAMILIES:
        raise InvalidOptionError(f"unknown family {family!r}; expected one of: {', '.join(FAMILIES)}")
    return family


def check_size(size: str) -> str:
    if size not in SIZES:
        raise InvalidOptionError(f"unknown size {size!r}; expected one of: {', '.join(SIZES)}")
    return size


def tiles_per_map(size: str) -> int:
    rows, cols = TILE_LAYOUT[check_size(size)]
    return rows * cols


@functools.lru_cache(maxsize=64)
def _image_files(folder: str) -> tuple[str, ...]:
    path = Path(folder)
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: no such dataset folder (expected DATASET/<family>/<split>/<number>.png)")
    numbered = [(int(p.stem), p.name) for p in path.glob("*.png") if p.stem.isdigit()]
    return tuple(name for _, name in sorted(numbered))


def image_files(source: str | os.PathLike[str], family: str, split: str = "train") -> list[Path]:
    """The images of ``source/family/split``, in the order of their numbers.

    The dataset numbers its images across splits (train 0..799, validation
    800..899, test 900..999); image ``i`` of a split is the ``i``-th of them.
    """
    check_family(family)
    if split not in SPLITS:
        raise InvalidOptionError(f"unknown split {split!r}; expected one of: {', '.join(SPLITS)}")
    folder = Path(source) / family / split
    return [folder / name for name in _image_files(str(folder))]


def image_count(source: str | os.PathLike[str] | None, family: str, split: str = "train") -> int:
    """How many images ``source/family/split`` holds; 800 for the procedural source (``None``)."""
    if source is None:
        check_family(family)
        return 800
    return len(image_files(source, family, split))


def map_count(source: str | os.PathLike[str] | None, family: str, size: str, split: str = "train") -> int:
    """How many maps of ``size`` the family's images make (800 / 400 / 200 for the train split)."""
    return image_count(source, family, split) // tiles_per_map(size)


def procedural_image_seed(seed: int, family: str, image_index: int) -> int:
    """The generator seed of procedural image ``image_index`` of ``family``.

    Independent of the map size, so the procedural maps tile like the dataset's.
    """
    state = np.random.SeedSequence([int(seed), FAMILIES.index(check_family(family)), int(image_index)])
    return int(state.generate_state(1, dtype=np.uint32)[0])


def _tile_images(
    source: str | os.PathLike[str] | None, family: str, image_indices: Iterable[int], split: str, seed: int
) -> tuple[list[np.ndarray], tuple[str, ...]]:
    if source is None:
        from .generators import generate

        tiles, names = [], []
        for i in image_indices:
            image_seed = procedural_image_seed(seed, family, i)
            tiles.append(generate(family, (IMAGE_SIDE, IMAGE_SIDE), seed=image_seed))
            names.append(f"procedural:{seed}/{family}/{i}")
        return tiles, tuple(names)
    check_family(family)
    if split not in SPLITS:
        raise InvalidOptionError(f"unknown split {split!r}; expected one of: {', '.join(SPLITS)}")
    folder = Path(source) / family / split
    names = _image_files(str(folder))  # cached: this map's 1-4 paths, not the split's 800 per map
    paths = [folder / names[i] for i in image_indices]
    tiles = []
    for p in paths:
        tile = load_image(p)
        if tile.shape != (IMAGE_SIDE, IMAGE_SIDE):
            # Tiled and bordered, it would make a map of another size filed under this one's label.
            raise MapFormatError(
                f"{p}: the image is {tile.shape[1]} x {tile.shape[0]} pixels; the dataset's images are "
                f"{IMAGE_SIDE} x {IMAGE_SIDE}"
            )
        tiles.append(tile)
    return tiles, tuple(str(p) for p in paths)


def prepared_map(
    source: str | os.PathLike[str] | None,
    family: str,
    size: str,
    index: int,
    split: str = "train",
    seed: int = 0,
) -> PreparedMap:
    """Map ``index`` of ``family`` at ``size``; see :func:`prepared_maps`."""
    per_map = tiles_per_map(size)
    check_family(family)
    _checks.integer(index, "map index", minimum=0)
    first = int(index) * per_map
    tiles, names = _tile_images(source, family, range(first, first + per_map), split, seed)
    grid = prepare_map(tiles)
    start, goal, direction = queries_for(grid.shape, int(index))
    map_id = map_id_for(size, family, index)
    return PreparedMap(map_id, family, size, int(index), grid, start, goal, direction, names)


def prepared_maps(
    source: str | os.PathLike[str] | None,
    family: str,
    size: str,
    indices: Iterable[int] | None = None,
    split: str = "train",
    seed: int = 0,
) -> Iterator[PreparedMap]:
    """Yield the prepared maps of one family and size, with their queries.

    Parameters
    ----------
    source : path or None
        The ``motion_planning_datasets`` folder (``source/<family>/<split>/<i>.png``),
        or ``None`` for the procedural generators.
    family : str
        One of :data:`FAMILIES`.
    size : str
        One of :data:`SIZES`.
    indices : iterable of int, optional
        Map indices (default: all, ``0 .. map_count - 1``; 800 / 400 / 200 for
        the train split). Map ``k`` is made of images
        ``k * t .. k * t + t - 1`` with ``t`` = 1, 2, 4 tiles.
    split : {"train", "validation", "test"}
        Dataset split (the procedural source has one set of 800 images).
    seed : int
        Seed of the procedural images (ignored for a dataset).

    Raises
    ------
    IndexError
        An index beyond the maps the images make; the message names it.

    Examples
    --------
    >>> m = next(prepared_maps(None, "forest", "462x261", indices=[2]))
    >>> m.map_id, m.grid.shape, m.start, m.goal, m.direction
    ('462x261/forest/0002', (261, 462), (130, 22), (130, 439), 'W->E')
    """
    count = map_count(source, family, size, split)
    wanted = range(count) if indices is None else [int(i) for i in indices]
    for index in wanted:
        if not 0 <= index < count:
            where = "procedural source" if source is None else f"{Path(source) / family / split}"
            raise IndexError(
                f"map index {index} is out of range: {where} makes {count} {size} maps of {family}"
            )
        yield prepared_map(source, family, size, index, split=split, seed=seed)


def _atomic_write(path: Path, writer: Callable[..., None], *args: object) -> None:
    # Write beside the target then rename, so an interrupted export never leaves half a file.
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        writer(tmp, *args)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def map_path_for(out_dir: str | os.PathLike[str], map_id: str) -> Path:
    """``OUT/maps/<size>/<family>/<index:04d>.map`` (its query file adds ``.scen``)."""
    return Path(out_dir) / "maps" / f"{map_id}.map"


def write_prepared_map(
    prepared: PreparedMap, out_dir: str | os.PathLike[str], optimal_length: float | None
) -> Path:
    """Write one prepared map and its query as MovingAI ``.map`` + ``.map.scen``.

    MovingAI scenario files have no notation for an unreachable query, so when
    ``optimal_length`` is ``None`` (no path) the ``.scen`` holds no query line.
    """
    from ..maps.movingai import write_map, write_scen

    path = map_path_for(out_dir, prepared.map_id)
    path.parent.mkdir(parents=True, exist_ok=True)
    _atomic_write(path, write_map, prepared.grid)
    query = [] if optimal_length is None else [(0, prepared.start, prepared.goal, float(optimal_length))]
    _atomic_write(Path(str(path) + ".scen"), write_scen, path.name, prepared.grid.shape, query)
    return path


def optimal_length(prepared: PreparedMap, diagonal: str = "no_corner_cut") -> float | None:
    """Length of the optimal path of the map's query (A*), ``None`` when there is none."""
    from ..planning.api import plan

    result = plan(prepared.grid, prepared.start, prepared.goal, algorithm="astar", diagonal=diagonal)
    return float(result.cost) if result.found else None


def export_movingai(
    maps: Iterable[PreparedMap], out_dir: str | os.PathLike[str], diagonal: str = "no_corner_cut"
) -> list[Path]:
    """Write prepared maps as ``OUT/maps/<size>/<family>/<index:04d>.map`` + ``.map.scen``.

    The scenario's optimal-length column comes from A* (optimal) under the
    ``diagonal`` rule; one query (bucket 0) per map (none when it has no path). ``bench_rmb --maps
    OUT/maps/<size>/<family>`` then runs the same queries natively.

    Returns
    -------
    list of pathlib.Path
        The ``.map`` files written.

    Examples
    --------
    >>> import tempfile
    >>> from rmbcore.maps.movingai import read_map_and_scen
    >>> out = tempfile.mkdtemp()
    >>> [path] = export_movingai(prepared_maps(None, "mazes", "261x261", indices=[0]), out)
    >>> path.relative_to(out).as_posix()
    'maps/261x261/mazes/0000.map'
    >>> grid, [scen] = read_map_and_scen(path)
    >>> grid.shape, scen.start, scen.goal, scen.optimal_length >= 216
    ((261, 261), (130, 22), (130, 238), True)
    """
    return [write_prepared_map(m, out_dir, optimal_length(m, diagonal)) for m in maps]


__all__ = [
    "FAMILIES",
    "SIZES",
    "PreparedMap",
    "export_movingai",
    "image_count",
    "image_files",
    "load_image",
    "map_count",
    "map_id_for",
    "map_path_for",
    "prepare_map",
    "prepared_map",
    "prepared_maps",
    "queries_for",
]
