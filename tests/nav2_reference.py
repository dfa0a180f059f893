"""nav2's own conversions, written out independently from nav2's source, as oracles for the node's tests.

``nav2_costmap_values`` is ``Costmap2DPublisher``'s code -> OccupancyGrid value
translation; ``nav2_static_layer`` is ``StaticLayer::interpretValue`` (trinary_costmap false).
"""

from __future__ import annotations

import numpy as np


def nav2_costmap_values(codes: np.ndarray) -> np.ndarray:
    """nav2's Costmap2DPublisher translation, written out independently: code -> OccupancyGrid value."""
    table = np.zeros(256, np.int16)
    for c in range(1, 253):
        table[c] = 1 + (97 * (c - 1)) // 251
    table[253], table[254], table[255] = 99, 100, -1
    return table[codes].astype(np.int8)


def nav2_static_layer(value: int, lethal: int = 100, track_unknown: bool = True) -> int:
    """nav2's StaticLayer::interpretValue (trinary_costmap false), one unsigned byte, written out independently."""
    if value == 255:
        return 255 if track_unknown else 0
    if value == 99:
        return 253
    if value >= lethal:
        return 254
    return int(value / lethal * 254)  # a double converted to unsigned char: truncated
