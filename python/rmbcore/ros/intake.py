"""Maps in: the node's ``map`` or ``costmap_topic`` subscription and nav2's ``<costmap>_updates`` windows.

A mixin of :class:`~.node.PlannerNode`; what a message becomes is :mod:`.ingest`'s.
"""

from __future__ import annotations

import time
from typing import Any

from nav_msgs.msg import OccupancyGrid
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .ingest import PreparedMap

try:  # on a robot with ROS 2 installed; the tests generate it from its .msg file
    from map_msgs.msg import OccupancyGridUpdate
except ImportError:
    OccupancyGridUpdate = None


class MapIntake:
    """The map subscriptions and what they take in (one at a time, under ``_prepare_lock``)."""

    def _subscribe(self, config: dict[str, Any]) -> None:
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if config["map_qos"] == "transient_local"
                         else DurabilityPolicy.VOLATILE)
        if config["costmap_topic"]:
            self._map_subscription = self.create_subscription(
                OccupancyGrid, config["costmap_topic"], self._on_costmap, qos, callback_group=self._map_group)
            if OccupancyGridUpdate is not None:  # nav2's costmap publisher: one full costmap, then windows
                updates = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=qos.reliability,
                                     durability=qos.durability)
                self._update_subscription = self.create_subscription(
                    OccupancyGridUpdate, config["costmap_topic"] + "_updates", self._on_costmap_update, updates,
                    callback_group=self._map_group)
        else:
            self._map_subscription = self.create_subscription(
                OccupancyGrid, "map", self._on_map, qos, callback_group=self._map_group)
        self._subscribe_poses(config)

    def _unsubscribe(self) -> None:
        for sub in (self._map_subscription, self._update_subscription):
            if sub is not None:
                self.destroy_subscription(sub)
        self._map_subscription = self._update_subscription = None
        self._unsubscribe_poses()

    def _on_map(self, msg: OccupancyGrid) -> None:
        self._take_in(msg, is_costmap=False)

    def _on_costmap(self, msg: OccupancyGrid) -> None:
        self._take_in(msg, is_costmap=True)

    def _on_costmap_update(self, msg: Any) -> None:
        """A window of the costmap (nav2's ``<costmap>_updates``), applied to the costmap's Planner in place."""
        topic = self.resolve_topic_name(self._config["costmap_topic"])
        with self._prepare_lock:
            state = self._state
            if self._awaiting_full or state is None or not state.is_costmap:
                self.updates_refused += 1
                self.get_logger().warning(f"costmap update refused: awaiting the next full costmap on {topic}")
                return
            try:
                with self._searches_lock:  # in place unless a search runs on the Planner: never waiting for it
                    new = state.with_window(msg, self._config, in_place=not self._searches)
            except (ValueError, TypeError) as exc:
                self._awaiting_full = True
                self.updates_refused += 1
                self.get_logger().warning(f"costmap update refused ({exc}); updates are refused until the next full "
                                          f"costmap on {topic}")
                return
            self._state = new
        with self._maps:
            self.updates_applied += 1
            if new._planner is not state._planner:
                self.planner_builds += 1
            self._maps.notify_all()

    def wait_for(self, predicate: Any, timeout: float = 30.0) -> bool:
        """Wait until ``predicate()`` holds after a map, costmap or update was taken in (False after ``timeout``)."""
        with self._maps:
            return self._maps.wait_for(predicate, timeout)

    def set_initial_map(self, msg: OccupancyGrid) -> None:
        """Plan on ``msg`` until a map arrives (taken in by the executor once configured)."""
        self._initial_map = msg
        if self._configured:
            self._initial_guard.trigger()

    def _take_initial(self) -> None:
        if self._initial_map is not None and self._state is None and self._configured:
            self._on_map(self._initial_map)

    @property
    def busy(self) -> bool:
        """Is a map being taken in (or the grid rebuilt) now?"""
        return self._prepare_lock.locked()

    def _take_in(self, msg: OccupancyGrid, is_costmap: bool) -> None:
        t0 = time.perf_counter()
        try:
            with self._prepare_lock:
                self._install(msg, self._config, is_costmap)
        except (ValueError, TypeError) as exc:
            self.get_logger().warning(f"{'costmap' if is_costmap else 'map'} ignored, the previous one is kept: {exc}")
            return
        info = msg.info
        self.get_logger().info(
            f"{'costmap' if is_costmap else 'map'} {info.width} x {info.height} cells at {info.resolution:g} m in "
            f"frame {msg.header.frame_id!r} (taken in in {(time.perf_counter() - t0) * 1e3:.1f} ms)"
        )

    def _install(self, msg: OccupancyGrid, config: dict[str, Any], is_costmap: bool = False) -> None:
        state = PreparedMap(msg, config, is_costmap, attach=False)
        previous = self._state if is_costmap else None  # its costmap Planner takes a costmap of its shape ...
        if state.weighted:
            with self._searches_lock:  # ... unless a search runs on it: a new one then, never waiting for it
                state.attach_planner(previous if not self._searches else None)
        self._state = state  # one reference swap: a plan already running keeps the map it read
        self._awaiting_full = False
        with self._maps:
            self.maps_received += 1
            self.map_builds += 1
            if state.weighted and (previous is None or state._planner is not previous._planner):
                self.planner_builds += 1
            self._maps.notify_all()

    def wait_for_map(self, count: int = 1, timeout: float = 30.0) -> bool:
        """True once ``count`` maps have been taken in; False after ``timeout`` seconds."""
        with self._maps:
            return self._maps.wait_for(lambda: self.maps_received >= count, timeout)
