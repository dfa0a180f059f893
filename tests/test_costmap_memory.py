"""rmbcore.costmap a strip at a time: the same codes as the whole-map computation, a few bytes a cell of memory."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import rmbcore
from rmbcore.costmaps import LETHAL_OBSTACLE, MAX_NON_OBSTACLE, NO_INFORMATION, inflation_cost
from rmbcore.costmaps.inflation import distance_transform
from rmbcore.maps import GridMap


def _whole_map_codes(m: GridMap, inscribed: float, inflation_radius: float, scaling: float) -> np.ndarray:
    """The cost rule on whole arrays, written out (docs/design.md §6), as an oracle for the strips."""
    unknown = m.unknown if m.unknown is not None else np.zeros(m.shape, bool)
    lethal = m.occupancy & ~unknown
    d = distance_transform(lethal) * m.resolution
    codes = inflation_cost(d, inscribed, scaling)
    codes[d > inflation_radius + 1e-9] = 0
    if m.occupancy_values is not None:
        scaled = np.floor(np.clip(m.occupancy_values, 0, 100).astype(np.float64) * LETHAL_OBSTACLE / 100)
        scaled = np.minimum(scaled.astype(np.uint8), MAX_NON_OBSTACLE)
        codes = np.maximum(codes, np.where(lethal | unknown, 0, scaled).astype(np.uint8))
    codes[unknown & (codes < 253)] = NO_INFORMATION
    codes[lethal] = LETHAL_OBSTACLE
    return codes


@pytest.mark.parametrize("shape", [(37, 53), (53, 37), (120, 41), (1, 90), (90, 1), (64, 64)])
def test_strips_give_the_whole_maps_codes(shape):
    rng = np.random.default_rng(sum(shape))
    for trial in range(4):
        values = np.where(rng.random(shape) < 0.05, 100, rng.integers(0, 60, shape)).astype(np.int8)
        values[rng.random(shape) < 0.05] = -1
        if trial == 3:
            values[:] = 0  # no obstacle at all
        m = rmbcore.from_occupancy_grid(values[::-1], shape[1], shape[0], resolution=0.05, unknown="blocked")
        got = rmbcore.costmap(m, inscribed_radius=0.1, inflation_radius=0.4, cost_scaling_factor=5.0).values
        assert (got == _whole_map_codes(m, 0.1, 0.4, 5.0)).all(), (shape, trial)


def test_costmap_peak_is_a_few_bytes_a_cell_beyond_input_and_output():
    side = 1200  # 1.44 M cells: done in strips
    grid = np.random.default_rng(1).random((side, side)) < 0.02
    rmbcore.costmap(grid[:50, :50], inscribed_radius=2.0, inflation_radius=8.0, cost_scaling_factor=0.5)  # warm up
    tracemalloc.start()
    try:
        cm = rmbcore.costmap(grid, inscribed_radius=2.0, inflation_radius=8.0, cost_scaling_factor=0.5)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    output = cm.values.nbytes + cm.occupancy.nbytes + cm.unknown.nbytes
    beyond = (peak - output) / grid.size
    assert beyond <= 16.0, f"{beyond:.1f} bytes a cell beyond input and output"
