"""The C++ distance transform, inflation and costmap codes against scipy's exact EDT and rmbcore's numpy code.

scipy.ndimage.distance_transform_edt is the independent oracle of the distances;
the numpy implementations (``squared_distance_strips``, the
row-run inflation and ``strip_codes``, the cost rule on arrays; tests/reference_costmap.py) are the
oracle of the codes, which must stay exactly those, rounding included.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

import rmbcore
from reference_costmap import inflate_by_runs, squared_distance_strips, strip_codes
from rmbcore import GridMap, _core
from rmbcore.costmaps import inflation
from rmbcore.costmaps.inflation import distance_transform, squared_distance_transform
from rmbcore.errors import InvalidOptionError

ndimage = pytest.importorskip("scipy.ndimage")
costmap_module = importlib.import_module("rmbcore.costmaps.model")

SHAPES = [(1, 1), (1, 2), (2, 1), (1, 97), (97, 1), (2, 2), (3, 300), (300, 3), (17, 23), (64, 64), (129, 70),
          (70, 129)]
DENSITIES = [0.0, 0.002, 0.02, 0.2, 0.6, 1.0]


def seeded_grids():
    """Random grids of every shape and density, and a few patterns."""
    for i, shape in enumerate(SHAPES):
        for j, density in enumerate(DENSITIES):
            rng = np.random.default_rng(1000 * i + j)
            yield rng.random(shape) < density
        h, w = shape
        for r, c in ((0, 0), (h - 1, w - 1), (0, w - 1), (h // 2, w // 2)):
            g = np.zeros(shape, bool)
            g[r, c] = True
            yield g
        g = np.zeros(shape, bool)
        g[h // 2] = True
        yield g
        yield (np.indices(shape).sum(axis=0) % 7) == 0


def scipy_squared(blocked: np.ndarray) -> np.ndarray:
    if not blocked.any():
        return np.full(blocked.shape, np.inf)
    return np.rint(ndimage.distance_transform_edt(~blocked) ** 2)


def numpy_squared(blocked: np.ndarray) -> np.ndarray:
    out = np.empty(blocked.shape)
    for index, values in squared_distance_strips(blocked):
        out[index] = values
    return out


def test_squared_distances_equal_scipy_and_the_numpy_transform() -> None:
    for blocked in seeded_grids():
        got = squared_distance_transform(blocked)
        assert got.dtype == np.float64 and got.shape == blocked.shape
        assert np.array_equal(got, scipy_squared(blocked)), blocked.shape
        assert np.array_equal(got, numpy_squared(blocked)), blocked.shape
        assert np.array_equal(distance_transform(blocked), np.sqrt(scipy_squared(blocked)))


def test_any_grid_dtype_and_layout_gives_the_same_distances() -> None:
    rng = np.random.default_rng(3)
    blocked = rng.random((90, 61)) < 0.05
    want = scipy_squared(blocked)
    values = np.where(blocked, rng.integers(-128, 127, blocked.shape), 0)
    values[blocked & (values == 0)] = 7
    for grid in (values.astype(np.int8), values.astype(np.uint8) * 0 + blocked.astype(np.uint8) * 3,
                 values.astype(np.float32), values.astype(np.int64), blocked.tolist()):
        assert np.array_equal(squared_distance_transform(grid), want)
    wide = np.zeros((90, 200), bool)
    wide[:, :61] = blocked
    assert np.array_equal(squared_distance_transform(wide[:, :61]), want)  # a view with a longer row stride
    for view in (blocked[::2], blocked[:, ::3], blocked.T, blocked[::-1]):
        assert np.array_equal(squared_distance_transform(view), scipy_squared(np.ascontiguousarray(view)))


@pytest.mark.parametrize("radius", [0.0, 0.5, 1.0, 1.2, math.sqrt(2), math.sqrt(2) - 1e-12, 2.0, math.sqrt(5), 2.5,
                                    7.0, 13.0, 48.0, 49.0, 60.5])
def test_inflate_equals_scipy_and_the_row_runs(radius: float) -> None:
    for blocked in seeded_grids():
        got = rmbcore.inflate(blocked, radius)
        assert got.dtype == np.bool_
        want = ndimage.distance_transform_edt(~blocked) <= radius + 1e-9 if blocked.any() else blocked
        if radius < 1:
            want = blocked
        assert np.array_equal(got, want), (blocked.shape, radius)
        if radius >= 1:
            assert np.array_equal(got, inflate_by_runs(blocked, radius)), (blocked.shape, radius)


def test_inflate_by_a_radius_wider_than_any_grid() -> None:
    for blocked in seeded_grids():
        for radius in (400.0, 1e6, 1e300):
            assert np.array_equal(rmbcore.inflate(blocked, radius), np.full(blocked.shape, blocked.any()))
    blocked = np.zeros((300, 310), bool)  # a radius beyond one byte of column distance
    blocked[5, 7] = True
    for radius in (254.0, 255.0, 300.0, 420.0):
        want = ndimage.distance_transform_edt(~blocked) <= radius + 1e-9
        assert np.array_equal(rmbcore.inflate(blocked, radius), want), radius


def numpy_costmap(m, inscribed: float, inflation_radius: float, scaling: float, inflate_unknown: bool) -> np.ndarray:
    """rmbcore.costmap's codes by the numpy cost rule, a strip at a time (as rmbcore computed them before)."""
    if isinstance(m, GridMap):
        resolution, blocked, static = m.resolution, m.occupancy, m.occupancy_values
        unknown = m.unknown if m.unknown is not None else np.zeros(m.shape, bool)
    else:
        resolution, blocked, static = 1.0, np.asarray(m) != 0, None
        unknown = np.zeros(blocked.shape, bool)
    lethal = blocked & ~unknown
    codes = np.empty(lethal.shape, np.uint8)
    for index, squared in squared_distance_strips(lethal):
        with np.errstate(invalid="ignore"):  # no obstacle and no decay: 0 * inf, then cut off at the radius
            codes[index] = strip_codes(
                squared, lethal[index], unknown[index], None if static is None else static[index], resolution,
                inscribed, inflation_radius, scaling, inflate_unknown)
    return codes


# (inscribed, inflation, cost_scaling_factor): in cells, or metres for the maps of resolution 0.05.
PARAMETERS = [(0.0, 0.0, 0.0), (0.0, 6.0, 0.7), (0.5, 6.0, 0.7), (2.0, 2.0, 5.0), (1.0, 10.0, 0.0),
              (0.0, 1e9, 1e-9), (3.0, 1e6, 1e9), (0.0, 40.0, 0.05), (math.sqrt(2), math.sqrt(8), 1.0),
              (0.1, 0.45, 10.0), (0.1, 0.55, 3.0)]


def seeded_maps():
    for i, shape in enumerate([(1, 1), (1, 60), (60, 1), (23, 31), (80, 65)]):
        rng = np.random.default_rng(50 + i)
        for density in (0.0, 0.02, 0.3, 1.0):
            grid = rng.random(shape) < density
            yield grid
            values = np.where(grid, 100, rng.integers(0, 90, shape)).astype(np.int8)
            values[rng.random(shape) < 0.1] = -1
            yield rmbcore.from_occupancy_grid(values[::-1], shape[1], shape[0], resolution=0.05, unknown="blocked")
            yield GridMap(grid, resolution=0.05, unknown=rng.random(shape) < 0.1)


@pytest.mark.parametrize("table_size", [None, 7])
def test_costmap_codes_are_the_numpy_rules(monkeypatch, table_size) -> None:
    if table_size is not None:  # the C++ core evaluates the rule itself beyond its table
        monkeypatch.setattr(costmap_module, "_TABLE_SIZE", table_size)
    for m in seeded_maps():
        for inscribed, inflation_radius, scaling in PARAMETERS:
            for inflate_unknown in (False, True):
                got = rmbcore.costmap(m, inscribed_radius=inscribed, inflation_radius=inflation_radius,
                                      cost_scaling_factor=scaling, inflate_unknown=inflate_unknown).values
                want = numpy_costmap(m, inscribed, inflation_radius, scaling, inflate_unknown)
                assert np.array_equal(got, want), (type(m).__name__, got.shape, inscribed, inflation_radius, scaling)


def test_costmap_with_an_inflation_beyond_one_byte_of_column_distance() -> None:
    rng = np.random.default_rng(9)
    grid = rng.random((300, 280)) < 0.0005
    for inscribed, inflation_radius, scaling in ((0.0, 400.0, 0.01), (10.0, 260.0, 0.0), (0.0, 1e9, 1e-6)):
        got = rmbcore.costmap(grid, inscribed_radius=inscribed, inflation_radius=inflation_radius,
                              cost_scaling_factor=scaling).values
        assert np.array_equal(got, numpy_costmap(grid, inscribed, inflation_radius, scaling, False))
        d = ndimage.distance_transform_edt(~grid)  # and the rule on scipy's distances, written out
        want = np.floor(252 * np.exp(-scaling * np.maximum(d - inscribed, 0)))
        want[d <= inscribed + 1e-9] = 253
        want[d > inflation_radius + 1e-9] = 0
        want[grid] = 254
        assert np.array_equal(got, want.astype(np.uint8))


def test_the_native_functions_refuse_bad_arrays_with_typed_errors() -> None:
    grid = np.zeros((4, 5), bool)
    with pytest.raises(InvalidOptionError, match="2-D, got 3"):
        _core.squared_distance_transform(np.zeros((2, 2, 2), bool))
    with pytest.raises(InvalidOptionError, match="float64"):
        _core.squared_distance_transform(np.zeros((2, 2)))
    with pytest.raises(InvalidOptionError, match="unit column stride"):
        _core.within_squared_distance(grid[:, ::2], 1)
    with pytest.raises(InvalidOptionError, match="max_squared must be >= 0, got -1"):
        _core.within_squared_distance(grid, -1)
    # The largest bounds return (every cell within reach), not overflow the integer square root.
    for bound in (2**62, 2**63 - 1):
        assert _core.within_squared_distance(np.eye(5, dtype=np.uint8), bound).all()
    table = np.array([254, 253], np.uint8)
    with pytest.raises(InvalidOptionError, match=r"unknown mask has shape \(4, 4\)"):
        _core.inflation_codes(grid, np.zeros((4, 4), bool), None, None, table, 1, 1.0, 1.0, 1.0, 1.0, 1e-9, False)
    with pytest.raises(InvalidOptionError, match="256 values, got 3"):
        _core.inflation_codes(grid, None, np.zeros((4, 5), np.int8), np.zeros(3, np.uint8), table, 1, 1.0, 1.0,
                              1.0, 1.0, 1e-9, False)
    with pytest.raises(InvalidOptionError, match="reach must be >= 0"):
        _core.inflation_codes(grid, None, None, None, table, -4, 1.0, 1.0, 1.0, 1.0, 1e-9, False)
    with pytest.raises(TypeError, match="masked array"):
        squared_distance_transform(np.ma.masked_array(grid))
    with pytest.raises(InvalidOptionError, match="empty"):
        distance_transform(np.zeros((0, 3)))


def test_the_largest_squared_distance_within_a_radius() -> None:
    for limit in (0.0, 0.5, 1.0, 1.0 + 1e-9, math.sqrt(2), 5.0, 1e3 + 0.5, 1e6):
        s = inflation._max_squared(limit, (10**7, 10**7))
        assert math.sqrt(s) <= limit < math.sqrt(s + 1)
    assert inflation._max_squared(1e300, (3, 4)) == 2**2 + 3**2


def whole_array_traversal_costs(codes: np.ndarray, multiplier: float, unknown) -> tuple[np.ndarray, np.ndarray]:
    """traversal_costs' rule on whole arrays, written out (docs/design.md §6)."""
    is_unknown = codes == 255
    grid = (codes == 253) | (codes == 254)
    effective = np.minimum(codes, 252).astype(np.float32)
    if unknown == "blocked":
        grid |= is_unknown
    else:
        effective[is_unknown] = 0 if unknown == "free" else unknown
    return grid, (1.0 + (multiplier / 252) * effective.astype(np.float64)).astype(np.float32)


def test_traversal_costs_are_the_rule_on_whole_arrays() -> None:
    rng = np.random.default_rng(21)
    for shape in [(1, 1), (1, 300), (300, 1), (37, 53), (256, 256)]:
        codes = rng.integers(0, 256, shape).astype(np.uint8)
        for multiplier in (0.0, 2.0, 4.032, 1e30):
            for unknown in ("blocked", "free", 0, 126, 252):
                got = rmbcore.traversal_costs(codes, cost_travel_multiplier=multiplier, unknown=unknown)
                grid, costs = whole_array_traversal_costs(codes, multiplier, unknown)
                assert got.grid.dtype == np.bool_ and got.costs.dtype == np.float32
                assert got.grid.flags.c_contiguous and got.costs.flags.c_contiguous
                assert np.array_equal(got.grid, grid) and np.array_equal(got.costs, costs), (shape, multiplier)
