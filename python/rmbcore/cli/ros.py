"""``rmbcore ros-planner``: the ROS 2 planner node (:mod:`rmbcore.ros`).

    rmbcore ros-planner [--map FILE] [--threads K] [--ros-args -p algorithm:=astar -r map:=/slam/map ...]

Everything after ``--ros-args`` goes to ROS (parameters, remapping, node name,
log level). This module imports neither ROS nor :mod:`rmbcore.ros` until the
command runs, so the rest of the command line works without the ROS extra.
"""

from __future__ import annotations

import argparse
import sys

_MISSING = "rmbcore ros-planner needs the ROS 2 wheels: pip install 'rmbcore[ros]' (Python 3.10 or newer)"


def _ros_planner(args: argparse.Namespace) -> int:
    if args.threads < 2:
        raise ValueError(f"--threads must be >= 2 (maps and plans run side by side), got {args.threads}")
    try:
        from ..ros.main import main
    except ImportError as exc:
        print(f"rmbcore: error: {_MISSING} ({exc})", file=sys.stderr)
        return 2
    return main(args.ros_args, threads=args.threads, map_file=args.map, frame_id=args.frame_id)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ros-planner",
        help="run the ROS 2 global planner node rmb_planner (map in, make_plan service and nav2's actions, plan out)",
        description="Run the ROS 2 lifecycle node rmb_planner (configured and activated at start unless "
        "-p autostart:=false): subscribes to map (nav_msgs/OccupancyGrid) or nav2's costmap (costmap_topic), "
        "serves make_plan and ~/make_plan (nav_msgs/srv/GetPlan), nav2's compute_path_to_pose and "
        "compute_path_through_poses when nav2_msgs is importable, and publishes plan and ~/plan (nav_msgs/Path). "
        "Parameters: algorithm, n, alpha, diagonal, heuristic, max_iterations, max_planning_time, robot_radius (m), "
        "unknown (blocked/free), occupied_thresh, smooth, path_poses, exact_goal, exact_ends, tolerance (m), "
        "clear_start, "
        "costmap, inflation_radius, cost_scaling_factor, cost_travel_multiplier, costmap_topic, allow_unknown, "
        "map_qos, pose_topic, pose_qos, robot_base_frame, legacy_names, autostart, and nav2's planner_server "
        "parameters (see the README's ROS section).",
    )
    p.add_argument("--map", metavar="FILE", help="plan on this map file (ROS YAML, image, MovingAI, .npy) until "
                   "one arrives on the map topic: for machines without a map_server")
    p.add_argument("--frame-id", default="map", help="the frame of --map (default map)")
    p.add_argument("--threads", type=int, default=3, help="executor threads (default 3)")
    p.add_argument(
        "--ros-args", nargs=argparse.REMAINDER, dest="ros_args", default=[],
        help="ROS arguments, e.g. --ros-args -p algorithm:=astar -r __ns:=/robot1 (must come last)",
    )
    p.set_defaults(func=_ros_planner)
