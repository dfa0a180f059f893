"""nav2's static layer: the cost code of each map value (``StaticLayer::interpretValue``).

The one rule rmbcore has for it: :func:`rmbcore.costmap` takes its table for a
map's ``occupancy_values``, and a node fed ``nav_msgs/OccupancyGrid`` messages
calls it on their data.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _checks
from ..errors import InvalidOptionError
from .codes import (
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    INSCRIBED_OBSTACLE_COST_VALUE,
    LETHAL_COST_THRESHOLD,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    UNKNOWN_COST_VALUE,
)

__all__ = ["static_layer_codes", "static_layer_table"]


def static_layer_table(
    *, trinary: bool = True, lethal_threshold: int = LETHAL_COST_THRESHOLD,
    unknown_cost_value: int = UNKNOWN_COST_VALUE, track_unknown: bool = True,
) -> np.ndarray:
    """The static layer's code of every map byte 0..255 (a uint8 array of 256, indexed by the byte).

    nav2_costmap_2d ``StaticLayer::interpretValue``, in its order: the byte of
    ``unknown_cost_value`` is 255 (unknown) with ``track_unknown``, else 0;
    99 (``inscribed_obstacle_cost_value``) is 253; a byte ``>= lethal_threshold``
    (clamped to 0..100, as nav2 does) is 254; any other is 0 when ``trinary``,
    else ``byte / lethal_threshold * 254`` truncated. ``unknown_cost_value`` is
    an int8 (-1) or a byte (255) value; both name the byte 255.
    """
    for name, flag in (("trinary", trinary), ("track_unknown", track_unknown)):
        _checks.flag(flag, name)
    _checks.integer(lethal_threshold, "lethal_threshold")
    _checks.integer(unknown_cost_value, "unknown_cost_value")
    if not -128 <= unknown_cost_value <= 255:
        raise InvalidOptionError(f"unknown_cost_value must be a byte (-128..255), got {unknown_cost_value}")
    threshold = max(min(int(lethal_threshold), 100), 0)  # nav2: std::max(std::min(t, 100), 0)
    unknown = int(unknown_cost_value) & 0xFF
    byte = np.arange(256)
    if trinary:
        table = np.full(256, FREE_SPACE, np.uint8)
    else:  # threshold 0 makes every byte lethal below, so the division is never by 0
        table = (byte.astype(np.float64) / max(threshold, 1) * LETHAL_OBSTACLE).astype(np.uint8)
    table[byte >= threshold] = LETHAL_OBSTACLE
    table[INSCRIBED_OBSTACLE_COST_VALUE] = INSCRIBED_INFLATED_OBSTACLE
    table[unknown] = NO_INFORMATION if track_unknown else FREE_SPACE
    return table


def static_layer_codes(
    values: Any, *, trinary: bool = True, lethal_threshold: int = LETHAL_COST_THRESHOLD,
    unknown_cost_value: int = UNKNOWN_COST_VALUE, track_unknown: bool = True,
) -> np.ndarray:
    """The cost codes nav2's static layer makes of map values (``OccupancyGrid`` data).

    ``values``: integers, int8 (-1 unknown, 0..100) or their bytes (0..255); the
    result is uint8 of the same shape (see :func:`static_layer_table` for the rule).

    >>> static_layer_codes([0, 1, 50, 98, 99, 100, -1], trinary=False).tolist()
    [0, 2, 127, 248, 253, 254, 255]
    >>> static_layer_codes([0, 50, 99, 100, -1]).tolist()
    [0, 0, 253, 254, 255]
    >>> static_layer_codes([-1, 99], track_unknown=False, lethal_threshold=65).tolist()
    [0, 253]
    """
    v = np.asarray(values)
    if v.dtype == object or v.dtype == np.bool_ or not np.issubdtype(v.dtype, np.integer):
        raise InvalidOptionError(f"static layer values must be integers (int8 or uint8), got dtype {v.dtype}")
    if v.size and (v.min() < -128 or v.max() > 255):
        bad = v[(v < -128) | (v > 255)].flat[0]
        raise InvalidOptionError(f"static layer value {int(bad)} is not a byte (-128..255)")
    table = static_layer_table(trinary=trinary, lethal_threshold=lethal_threshold,
                               unknown_cost_value=unknown_cost_value, track_unknown=track_unknown)
    return table[v.astype(np.int64) & 0xFF]
