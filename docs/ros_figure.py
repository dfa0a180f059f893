"""Draw docs/ros_plan.png: a real rmb_planner node's answer to make_plan on the example map.

The node and a client run in this process on a private ROS_DOMAIN_ID
(localhost only); the map goes out on ``map`` as map_server sends it, and the
picture shows the ``nav_msgs/Path`` that comes back: each pose's position and
heading, in metres in the map frame.

    python docs/ros_figure.py [--out docs/ros_plan.png]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import threading

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from nav_msgs.srv import GetPlan  # noqa: E402
from rclpy.executors import MultiThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

import rmbcore  # noqa: E402
from rmbcore import maps, ros  # noqa: E402

START, GOAL, RADIUS = (-0.6, 2.0), (3.0, 1.0), 0.15


def node_answer(gridmap: rmbcore.GridMap):
    rclpy.init()
    node = ros.PlannerNode(parameter_overrides=[Parameter("robot_radius", value=RADIUS),
                                                Parameter("smooth", value=False),
                                                Parameter("exact_goal", value=False)])  # every pose a cell centre
    client_node = rclpy.create_node("figure_client")
    executor = MultiThreadedExecutor(num_threads=3)
    for n in (node, client_node):
        executor.add_node(n)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        client_node.create_publisher(OccupancyGrid, "map", ros.MAP_QOS).publish(ros.occupancy_grid_message(gridmap))
        if not node.wait_for_map(1, 60):
            raise RuntimeError("the node did not take the map in")
        client = client_node.create_client(GetPlan, "make_plan")
        if not client.wait_for_service(timeout_sec=60):
            raise RuntimeError("make_plan did not come up")
        req = GetPlan.Request()
        for pose, (x, y) in ((req.start, START), (req.goal, GOAL)):
            pose.header.frame_id, pose.pose.position.x, pose.pose.position.y = "map", x, y
        done = threading.Event()
        future = client.call_async(req)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(60):
            raise RuntimeError("no answer from make_plan")
        return future.result().plan
    finally:
        executor.shutdown(timeout_sec=30)
        thread.join(30)
        node.destroy_node()
        client_node.destroy_node()
        rclpy.try_shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "ros_plan.png"))
    args = parser.parse_args()
    gridmap = rmbcore.load_map(maps.example_ros_map(tempfile.mkdtemp()))
    path = node_answer(gridmap)
    if not path.poses:
        raise RuntimeError("the node answered an empty path")
    xy = np.array([(p.pose.position.x, p.pose.position.y) for p in path.poses])
    q = [p.pose.orientation for p in path.poses]
    yaw = np.array([math.atan2(2 * (o.w * o.z + o.x * o.y), 1 - 2 * (o.y * o.y + o.z * o.z)) for o in q])
    length = float(np.hypot(*np.diff(xy, axis=0).T).sum())

    fig, ax = plt.subplots(figsize=(8, 5.6), dpi=110)
    rmbcore.plot_result(gridmap, None, ax, inflated=rmbcore.inflate(gridmap, RADIUS), legend=False,
                        title=f"rmb_planner: make_plan answer in frame '{path.header.frame_id}'")
    ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:red", lw=2.2, label=f"nav_msgs/Path: {len(xy)} poses, {length:.2f} m")
    ax.quiver(xy[:, 0], xy[:, 1], np.cos(yaw), np.sin(yaw), color="tab:red", angles="xy", scale_units="xy",
              scale=14.0, width=0.004, zorder=4, label="pose headings")
    ax.plot(*START, "o", color="tab:green", ms=9, label=f"start ({START[0]}, {START[1]}) m")
    ax.plot(*GOAL, "*", color="tab:blue", ms=14, label=f"goal ({GOAL[0]}, {GOAL[1]}) m")
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    ax.text(0.0, -0.16, f"rmb (n=3), robot_radius {RADIUS} m (tinted: inflation), a pose per waypoint; "
            "rmbcore ros-planner on the example map", transform=ax.transAxes, fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"{args.out}: {len(xy)} poses, {length:.3f} m")


if __name__ == "__main__":
    main()
