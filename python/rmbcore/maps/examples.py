"""The example floor plan the README and the tests plan on."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .model import GridMap
from .ros_yaml import write_ros_yaml

__all__ = ["example_occupancy", "example_ros_map"]


def example_occupancy() -> tuple[np.ndarray, np.ndarray]:
    """A 60 x 90 two-room floor plan with a doorway, a table and an unmapped corner.

    Returns ``(occupancy, unknown)`` in image order. Deterministic.
    """
    h, w = 60, 90
    occ = np.zeros((h, w), bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True  # outer walls
    occ[:, 44:46] = True  # the wall between the rooms ...
    occ[24:34, 44:46] = False  # ... with a doorway
    occ[10:22, 15:30] = True  # a table
    occ[38:41, 55:80] = True  # a shelf
    for r, c in ((45, 20), (48, 30), (15, 65), (50, 12)):  # chair legs and a bin
        occ[r : r + 3, c : c + 3] = True
    unknown = np.zeros((h, w), bool)
    unknown[2:14, 70:88] = True  # a corner the robot has not mapped
    return occ, unknown


def example_ros_map(directory: str | os.PathLike[str], name: str = "floor") -> Path:
    """Write the example floor plan as ROS map_server ``name.yaml`` + ``name.pgm``; return the YAML path.

    5 cm cells, origin ``(-1.0, -0.5, 0)``, so the map spans x in [-1.0, 3.5] m
    and y in [-0.5, 2.5] m.

    >>> import tempfile
    >>> from rmbcore import load_map
    >>> m = load_map(example_ros_map(tempfile.mkdtemp()))
    >>> m.shape, m.resolution, m.origin
    ((60, 90), 0.05, (-1.0, -0.5, 0.0))
    """
    occ, unknown = example_occupancy()
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"{name}.yaml"
    write_ros_yaml(GridMap(occ | unknown, 0.05, (-1.0, -0.5, 0.0), unknown=unknown), path)
    return path

