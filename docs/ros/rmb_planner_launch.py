"""Launch rmb_planner in place of nav2's planner_server (a sketch for a machine with ROS 2 and nav2).

    ros2 launch rmb_planner_launch.py params_file:=rmb_planner.yaml

rmb_planner comes from the rmbcore wheel, not a ROS package, so it runs as a
process (``rmbcore ros-planner``) under the name ``planner_server``; nav2's
behaviour tree then finds ``compute_path_to_pose`` and
``compute_path_through_poses`` where it expects them. The global costmap that
planner_server would hold runs as nav2's standalone costmap node
``global_costmap/global_costmap`` and publishes ``global_costmap/costmap``
(and its ``_updates``), which the planner reads (``costmap_topic``); its
clear services are remapped to the names the default behaviour tree calls
(``global_costmap/clear_entirely_global_costmap``, ...). Its own lifecycle
manager, ``lifecycle_manager_planner``, brings up these two; the rest of nav2
(map_server, amcl, controller_server, bt_navigator, ...) is launched as
usual with ``planner_server`` left out of nav2's own navigation manager.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    params = LaunchConfiguration("params_file")
    default_params = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rmb_planner.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=default_params),
        ExecuteProcess(
            cmd=["rmbcore", "ros-planner", "--ros-args", "-r", "__node:=planner_server", "--params-file", params],
            output="screen",
        ),
        # nav2's global costmap on its own (nav2_costmap_2d's standalone node), publishing
        # global_costmap/costmap; its parameters go under global_costmap in the params file.
        # Its clear services are named after its costmap ("costmap"): the BT asks for global_costmap's.
        Node(package="nav2_costmap_2d", executable="nav2_costmap_2d", name="global_costmap",
             namespace="global_costmap", parameters=[params], output="screen",
             remappings=[(f"clear_{what}_costmap", f"clear_{what}_global_costmap")
                         for what in ("entirely", "around", "except")]),
        Node(package="nav2_lifecycle_manager", executable="lifecycle_manager", name="lifecycle_manager_planner",
             parameters=[params], output="screen"),
    ])
