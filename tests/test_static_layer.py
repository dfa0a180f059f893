"""rmbcore.costmaps.static_layer_codes against nav2's StaticLayer::interpretValue, written out here.

The oracle follows nav2_costmap_2d/plugins/static_layer.cpp line by line on one
unsigned char at a time (lethal_threshold_ clamped to 0..100, unknown_cost_value_
an unsigned char, the scaled value truncated to unsigned char), for every byte
0..255, both trinary modes and both unknown-tracking modes.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import rmbcore
from rmbcore.costmaps import static_layer_codes, static_layer_table
from rmbcore.errors import InvalidOptionError


def interpret_value(value: int, *, trinary: bool, lethal_threshold: int, unknown_cost_value: int,
                    track_unknown: bool, inscribed_obstacle_cost_value: int = 99) -> int:
    threshold = max(min(lethal_threshold, 100), 0)  # getParameters: std::max(std::min(t, 100), 0)
    unknown = unknown_cost_value % 256  # unsigned char unknown_cost_value_
    if track_unknown and value == unknown:
        return 255  # NO_INFORMATION
    if not track_unknown and value == unknown:
        return 0  # FREE_SPACE
    if value == inscribed_obstacle_cost_value:
        return 253  # INSCRIBED_INFLATED_OBSTACLE
    if value >= threshold:
        return 254  # LETHAL_OBSTACLE
    if trinary:
        return 0
    scale = float(value) / threshold
    return int(scale * 254)  # double -> unsigned char: truncation


CASES = list(itertools.product((True, False), (True, False), (100, 65, 1, 0, 150, -3), (-1, 255, 0, 99, 100)))


@pytest.mark.parametrize("trinary,track_unknown,lethal_threshold,unknown_cost_value", CASES)
def test_every_byte_as_nav2(trinary, track_unknown, lethal_threshold, unknown_cost_value) -> None:
    options = dict(trinary=trinary, lethal_threshold=lethal_threshold, unknown_cost_value=unknown_cost_value,
                   track_unknown=track_unknown)
    want = [interpret_value(v, **options) for v in range(256)]
    assert static_layer_codes(np.arange(256, dtype=np.uint8), **options).tolist() == want
    # OccupancyGrid data is int8: -1 is the byte 255
    assert static_layer_codes(np.arange(256, dtype=np.uint8).view(np.int8), **options).tolist() == want
    assert static_layer_table(**options).tolist() == want


def test_the_values_of_the_defaults() -> None:
    got = static_layer_codes(np.array([0, 1, 50, 98, 99, 100, -1], np.int8), trinary=False)
    assert got.tolist() == [0, 2, 127, 248, 253, 254, 255]  # 99 is inscribed, also untrinary
    assert static_layer_codes([0, 64, 99, 100, -1]).tolist() == [0, 0, 253, 254, 255]
    assert static_layer_codes([-1], track_unknown=False).tolist() == [0]
    assert static_layer_codes(np.zeros((2, 3), np.int8)).shape == (2, 3)


@pytest.mark.parametrize("bad", [[1.5], [256], [-129], ["a"], [True]])
def test_values_that_are_no_bytes_are_refused(bad) -> None:
    with pytest.raises((InvalidOptionError, TypeError)):
        static_layer_codes(np.array(bad))


@pytest.mark.parametrize("option,value", [("trinary", 1), ("track_unknown", "yes"), ("lethal_threshold", 1.5),
                                          ("lethal_threshold", True), ("unknown_cost_value", 300)])
def test_options_of_the_wrong_kind_are_refused(option, value) -> None:
    with pytest.raises((InvalidOptionError, TypeError), match=option):
        static_layer_codes([0], **{option: value})


def test_costmap_reads_occupancy_values_with_the_static_layer() -> None:
    """Free cells far from obstacles get nav2's untrinary code of their value (99 inscribed)."""
    values = np.repeat(np.arange(101, dtype=np.int8)[None], 2, axis=0)
    m = rmbcore.from_occupancy_grid(values, width=101, height=2, threshold=101)  # nothing blocked
    cm = rmbcore.costmap(m, inscribed_radius=0.0, inflation_radius=0.0, cost_scaling_factor=1.0)
    want = [interpret_value(v, trinary=False, lethal_threshold=100, unknown_cost_value=-1, track_unknown=False)
            for v in range(101)]
    assert cm.values[0].tolist() == want
    assert cm.values[0, 99] == rmbcore.costmaps.INSCRIBED_INFLATED_OBSTACLE
