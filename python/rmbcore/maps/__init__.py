"""Maps a robot actually has: images, ROS map_server YAML, OccupancyGrid data, MovingAI, numpy.

:func:`load_map` reads any of them into a :class:`GridMap`; :func:`save_map`
writes a :class:`GridMap` back, so every format round-trips. One module per
concern:

* :mod:`rmbcore.maps.model` — :class:`GridMap` (conventions: docs/design.md
  §2) and ``nav_msgs/OccupancyGrid`` data (:func:`from_occupancy_grid`,
  :func:`to_occupancy_grid`);
* :mod:`rmbcore.maps.images` — PNG, PGM, BMP, ... (the paper's "pixel < 128
  is an obstacle" rule);
* :mod:`rmbcore.maps.ros_yaml` — ROS map_server YAML + image, and its
  metadata reader :func:`read_ros_metadata`;
* :mod:`rmbcore.maps.movingai` — MovingAI ``.map`` and ``.scen``;
* :mod:`rmbcore.maps.npy` — numpy ``.npy``;
* :mod:`rmbcore.maps.dispatch` — :func:`load_map`, :func:`map_format`, :func:`save_map`;
* :mod:`rmbcore.maps.examples` — the example floor plan.

Costmaps (:class:`~rmbcore.costmaps.Costmap` and nav2's codes) live in
:mod:`rmbcore.costmaps`, which builds on this package (never the other way round). Every file is saved
atomically; malformed input raises :class:`~rmbcore.errors.MapFormatError`
naming the file, the key or line, and the value.

>>> import numpy as np
>>> m = from_occupancy_grid([0, 100, -1, 0, 0, 0], width=3, height=2, resolution=0.5)
>>> m.occupancy.astype(int).tolist()       # data row 0 (y = 0) is the bottom row
[[0, 0, 0], [0, 1, 1]]
"""

from __future__ import annotations

from . import movingai
from .dispatch import load_map, map_format, save_map
from .examples import example_occupancy, example_ros_map
from .images import IMAGE_EXTENSIONS, image_occupancy, read_image, write_image
from .model import UNKNOWN_POLICIES, GridMap, from_occupancy_grid, to_occupancy_grid
from .npy import read_npy, write_npy
from .ros_yaml import ROS_MODES, RosMapMetadata, read_ros_metadata, read_ros_yaml, write_ros_yaml

__all__ = [
    "IMAGE_EXTENSIONS",
    "ROS_MODES",
    "UNKNOWN_POLICIES",
    "GridMap",
    "RosMapMetadata",
    "example_occupancy",
    "example_ros_map",
    "from_occupancy_grid",
    "image_occupancy",
    "load_map",
    "map_format",
    "movingai",
    "read_image",
    "read_npy",
    "read_ros_metadata",
    "read_ros_yaml",
    "save_map",
    "to_occupancy_grid",
    "write_image",
    "write_npy",
    "write_ros_yaml",
]
