"""Costmap ingestion: a map message made into the grid, cost codes and Planner the node plans on.

No ROS import: a message is read by its fields (:mod:`.messages`).
"""

from __future__ import annotations

import copy
import math
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..costmaps import static_layer_codes
from ..costmaps.codes import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, MAX_NON_OBSTACLE, NO_INFORMATION
from ..costmaps.inflation import inflate
from ..costmaps.model import costmap
from ..maps import GridMap
from ..planning.api import Planner
from .messages import costs_from_costmap_values, frame_of, gridmap_from_message


class PreparedMap:
    """One map as the node plans on it; replaced whole when a map arrives.

    ``gridmap`` is the map as received (``unknown`` policy applied; its
    ``occupancy`` the obstacles), ``grid`` the bool grid searched (``gridmap``
    grown by ``robot_radius``, or the costmap's blocked cells: inscribed,
    lethal, and unknown unless passable), ``codes`` the nav2 cost codes planned
    over (None for plain occupancy), ``weighted`` whether they are. A map
    with codes is planned by a :meth:`rmbcore.Planner.from_costmap` Planner,
    made at once; over ``costmap_topic`` a costmap of the previous one's
    shape, frame and cost model goes into the previous Planner with
    :meth:`~rmbcore.Planner.update_costmap` (no Planner rebuilt) when no
    search is running on it; while one runs, the costmap gets a new Planner,
    so taking it in never waits for a search. An
    occupancy map's Planner (its search buffers, 16 bytes per cell) is made
    on the first plan, by the planning callback group alone. ``is_costmap``
    says the message was nav2's costmap (``costmap_topic``).
    """

    def __init__(self, message: Any, config: dict[str, Any], is_costmap: bool = False,
                 previous: PreparedMap | None = None, attach: bool = True) -> None:
        self._attach = attach
        self.message = message
        self.frame_id = message.header.frame_id
        self.is_costmap = is_costmap
        radius = config["robot_radius"]
        self.robot_radius = radius
        self.codes: np.ndarray | None = None
        self._planner: Planner | None = None
        self._model: tuple[Any, ...] | None = None
        if is_costmap:
            info = message.info
            w, h = int(info.width), int(info.height)
            data = np.frombuffer(message.data, dtype=np.int8)
            if w < 1 or h < 1 or data.size != w * h:
                raise ValueError(f"costmap data has {data.size} values, width x height is {w} x {h}")
            codes = costs_from_costmap_values(data.reshape(h, w)[::-1])  # row 0 at the top, C-contiguous
            unknown = codes == NO_INFORMATION
            resolution, origin = frame_of(message)
            obstacles = codes == LETHAL_OBSTACLE
            if not config["allow_unknown"]:
                obstacles |= unknown
            self.gridmap = GridMap(obstacles, resolution=resolution, origin=origin, unknown=unknown)
            self._over_codes(codes, config, MAX_NON_OBSTACLE if config["allow_unknown"] else "blocked", previous)
            return
        trinary = config["trinary_costmap"]
        threshold = (int(math.ceil(100 * config["occupied_thresh"] - 1e-9)) if trinary
                     else int(config["lethal_cost_threshold"]))
        self.gridmap = gridmap_from_message(message, unknown=config["unknown"], threshold=threshold)
        static = None if trinary else static_layer_codes(  # nav2's StaticLayer::interpretValue, the one rule
            np.frombuffer(message.data, dtype=np.int8).reshape(self.gridmap.shape[0], -1)[::-1], trinary=False,
            lethal_threshold=threshold, track_unknown=config["unknown"] == "blocked")
        if config["costmap"]:
            # The robot's radius is the costmap's inscribed radius (253, blocked), as in nav2.
            codes = np.asarray(costmap(self.gridmap, inscribed_radius=radius,
                                       inflation_radius=max(config["inflation_radius"], radius),
                                       cost_scaling_factor=config["cost_scaling_factor"]).values)
            if static is not None:  # nav2's layers combine by the maximum (unknown stays unknown)
                codes = np.where(static == NO_INFORMATION, NO_INFORMATION, np.maximum(codes, static)).astype(np.uint8)
            self._over_codes(codes, config, config["unknown"], None)
        elif static is not None:
            if radius > 0:  # within the robot's radius of an obstacle: inscribed
                static = np.where(inflate(self.gridmap, radius) & (static < INSCRIBED_INFLATED_OBSTACLE),
                                  np.uint8(INSCRIBED_INFLATED_OBSTACLE), static)
            self._over_codes(np.ascontiguousarray(static), config, config["unknown"], None)
        else:
            self.grid = inflate(self.gridmap, radius) if radius > 0 else self.gridmap.occupancy

    def _over_codes(self, codes: np.ndarray, config: dict[str, Any], unknown: Any,
                    previous: PreparedMap | None) -> None:
        """Plan over nav2 cost codes: the blocked grid as traversal_costs makes it, a from_costmap Planner."""
        self.codes = codes
        blocked = codes >= INSCRIBED_INFLATED_OBSTACLE  # inscribed, lethal, unknown
        if unknown != "blocked":
            blocked &= codes != NO_INFORMATION
        self.grid = blocked
        multiplier = config["cost_travel_multiplier"]
        self._model = (codes.shape, self.frame_id, self.gridmap.resolution, self.gridmap.origin, multiplier, unknown)
        if self._attach:
            self.attach_planner(previous)

    def attach_planner(self, previous: PreparedMap | None = None) -> None:
        """Give a map with codes its Planner: ``previous``'s, updated in place, if it fits, else a new one.

        Updating waits for the searches running on that Planner; the node
        passes ``previous`` only when none runs (see ``PlannerNode._install``).
        """
        if previous is not None and previous._model == self._model and previous._planner is not None:
            self._planner = previous._planner
            self._planner.update_costmap(self.codes)  # the same Planner, the new codes
        else:
            multiplier, unknown = self._model[4], self._model[5]
            self._planner = Planner.from_costmap(self.codes, cost_travel_multiplier=multiplier, unknown=unknown)

    def with_window(self, update: Any, config: dict[str, Any], in_place: bool) -> PreparedMap:
        """This costmap with an ``OccupancyGridUpdate``'s window applied (``ValueError`` if it does not fit).

        The window's values are read as the full costmap's are. ``in_place``:
        this map's Planner takes the window (:meth:`~rmbcore.Planner.update_costmap`,
        nothing rebuilt), else the copy gets a new Planner (a search runs on
        this one). This map is left as it was, for a plan already running.
        """
        if not self.is_costmap:
            raise ValueError("a costmap update needs a costmap from costmap_topic, the map is from map")
        h, w = self.codes.shape
        x, y, uw, uh = int(update.x), int(update.y), int(update.width), int(update.height)
        data = np.frombuffer(update.data, dtype=np.int8)
        if update.header.frame_id and update.header.frame_id != self.frame_id:
            raise ValueError(f"the update is in frame {update.header.frame_id!r}, the costmap in {self.frame_id!r}")
        if uw < 1 or uh < 1 or data.size != uw * uh:
            raise ValueError(f"the update has {data.size} values for a window of {uw} x {uh} cells")
        if x < 0 or y < 0 or x + uw > w or y + uh > h:
            raise ValueError(f"the window x {x}..{x + uw - 1}, y {y}..{y + uh - 1} does not fit the costmap of "
                             f"{w} x {h} cells")
        window = costs_from_costmap_values(data.reshape(uh, uw)[::-1])
        row = h - (y + uh)  # row 0 at the top
        new = copy.copy(self)
        new.codes = self.codes.copy()
        new.codes[row:row + uh, x:x + uw] = window
        values = np.frombuffer(self.message.data, dtype=np.int8).reshape(h, w).copy()
        values[y:y + uh, x:x + uw] = data.reshape(uh, uw)
        new.message = SimpleNamespace(header=self.message.header, info=self.message.info, data=values.tobytes())
        unknown = new.codes == NO_INFORMATION
        obstacles = new.codes == LETHAL_OBSTACLE
        if not config["allow_unknown"]:
            obstacles |= unknown
        new.gridmap = GridMap(obstacles, resolution=self.gridmap.resolution, origin=self.gridmap.origin,
                              unknown=unknown)
        new.grid = new.codes >= INSCRIBED_INFLATED_OBSTACLE
        if self._model[5] != "blocked":
            new.grid &= ~unknown
        if in_place and self._planner is not None:
            self._planner.update_costmap(window, origin=(row, x))
        else:
            new._planner = None
            new.attach_planner(None)
        return new

    @property
    def weighted(self) -> bool:
        return self.codes is not None

    def planner(self) -> Planner:
        if self._planner is None:
            self._planner = Planner(self.grid)
        return self._planner


def prepare_grid(message: Any, config: dict[str, Any], is_costmap: bool = False,
                 previous: PreparedMap | None = None) -> PreparedMap:
    """Read a map message with the ``stage="map"`` parameters of ``config``.

    ``previous``, the map planned on until now, lends its costmap Planner to
    a costmap of the same shape, frame and cost model (see :class:`PreparedMap`).
    """
    return PreparedMap(message, config, is_costmap, previous)
