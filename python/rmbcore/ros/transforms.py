"""A 2-D transform tree: what the node composes from ``/tf`` and ``/tf_static`` where ``tf2_ros`` is absent.

A planner on a map needs each frame's position and heading in the plane: a
transform here is ``(x, y, yaw)``, the yaw taken from the quaternion about z
(roll, pitch and height are dropped), and the latest transform of each frame
is used whatever its stamp (no interpolation in time, no
``transform_tolerance``). Where ``tf2_ros`` is importable (every ROS 2
install) the node uses its Buffer instead. No ROS import here.
"""

from __future__ import annotations

import math
import threading
from typing import NamedTuple


class Transform2D(NamedTuple):
    """A frame's pose in its parent: position (m) and heading (radians)."""

    x: float
    y: float
    yaw: float

    def then(self, other: Transform2D) -> Transform2D:
        """``self * other``: ``other`` (a pose in this transform's child frame) in its parent frame.

        >>> [round(v, 9) for v in Transform2D(1.0, 0.0, math.pi / 2).then(Transform2D(1.0, 0.0, 0.0))]
        [1.0, 1.0, 1.570796327]
        """
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Transform2D(self.x + c * other.x - s * other.y, self.y + s * other.x + c * other.y,
                           math.atan2(math.sin(self.yaw + other.yaw), math.cos(self.yaw + other.yaw)))

    def inverse(self) -> Transform2D:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Transform2D(-c * self.x - s * self.y, s * self.x - c * self.y, -self.yaw)


IDENTITY = Transform2D(0.0, 0.0, 0.0)


def _frame(name: str) -> str:
    return name.lstrip("/")  # tf2 ignores a leading slash


class TransformTree:
    """The latest transform of each child frame to its parent, as ``/tf`` and ``/tf_static`` deliver them."""

    def __init__(self) -> None:
        self._parent: dict[str, tuple[str, Transform2D]] = {}
        self._lock = threading.Lock()
        self.received = 0

    def set(self, parent: str, child: str, transform: Transform2D) -> None:
        with self._lock:
            self._parent[_frame(child)] = (_frame(parent), transform)
            self.received += 1

    def _to_root(self, frame: str) -> tuple[str, Transform2D]:
        """(root frame, the frame's pose in the root)."""
        pose, seen = IDENTITY, {frame}
        while frame in self._parent:
            frame, step = self._parent[frame]
            if frame in seen:
                break  # a loop in what was published: stop at it
            seen.add(frame)
            pose = step.then(pose)
        return frame, pose

    def lookup(self, target: str, source: str) -> Transform2D:
        """The pose of frame ``source`` in frame ``target``; ``LookupError`` says why there is none.

        >>> tree = TransformTree()
        >>> tree.set("map", "odom", Transform2D(1.0, 2.0, 0.0)); tree.set("odom", "base_link", Transform2D(0.5, 0, 0))
        >>> tree.lookup("map", "base_link")
        Transform2D(x=1.5, y=2.0, yaw=0.0)
        """
        target, source = _frame(target), _frame(source)
        with self._lock:
            if target == source:
                return IDENTITY
            if not self._parent:
                raise LookupError("no transform has been received")
            known = set(self._parent) | {p for p, _ in self._parent.values()}
            for f in (target, source):
                if f not in known:
                    raise LookupError(f"frame {f!r} is in no transform received (frames: {', '.join(sorted(known))})")
            root_t, in_root_t = self._to_root(target)
            root_s, in_root_s = self._to_root(source)
        if root_t != root_s:
            raise LookupError(f"frames {target!r} and {source!r} are not connected (their roots: {root_t!r}, "
                              f"{root_s!r})")
        return in_root_t.inverse().then(in_root_s)
