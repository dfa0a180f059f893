# rmb_planner in place of nav2's planner_server: the node's parameters, and the
# lifecycle manager that brings it up. Use with
#   rmbcore ros-planner --ros-args -r __node:=planner_server --params-file rmb_planner.yaml
# (or rmb_planner_launch.py beside this file). Every key under planner_server is
# one of the node's parameters (rmbcore.ros.PARAMETERS; the tests check this file).
planner_server:
  ros__parameters:
    autostart: false            # the lifecycle manager configures and activates it
    algorithm: rmb              # or astar, dijkstra, jps, jps_plus, ...; a goal's planner_id may name one too
    n: 3
    alpha: 0.007
    diagonal: no_corner_cut
    open_list: radix            # astar, dijkstra over the costmap: the cost search (timed: bench/results/navfn.md)
    corridor: 0                 # rmb: 2 follows RMB with an optimal search within 2 cells of its path
    # nav2's costmap, published by a costmap node (see rmb_planner_launch.py):
    # 0 free, 1-98 inflated, 99 inscribed, 100 lethal, -1 unknown.
    costmap_topic: global_costmap/costmap
    map_qos: transient_local    # nav2's costmap publisher and map_server: transient local
    allow_unknown: true         # nav2's default: unknown cells passable at the highest inflated cost
    cost_travel_multiplier: 2.0
    # NavFn's habits
    tolerance: 0.5              # a blocked or unreachable goal moves to the nearest reachable cell within 0.5 m
    clear_start: true           # a start in the inflated zone leaves it
    # Smac's bounds (0: no bound); a search stopped by either is the action's TIMEOUT
    max_iterations: 1000000
    max_planning_time: 5.0
    pose_topic: amcl_pose       # use_start=false takes the robot's pose from here (no tf2)
    legacy_names: false         # only ~/make_plan and ~/plan: no clash with other planners' plan topic

lifecycle_manager_navigation:
  ros__parameters:
    autostart: true
    node_names: ["map_server", "amcl", "global_costmap/global_costmap", "planner_server", "controller_server",
                 "behavior_server", "bt_navigator"]
    bond_timeout: 0.0           # rmb_planner has no bond (no bond wheel exists): nav2 then skips the bond
