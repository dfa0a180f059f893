# rmb_planner in place of nav2's planner_server: the node's parameters, and the
# lifecycle manager that brings it up. Use with
#   rmbcore ros-planner --ros-args -r __node:=planner_server --params-file rmb_planner.yaml
# (or rmb_planner_launch.py beside this file). Every key under planner_server is
# one of the node's parameters (rmbcore.ros.PARAMETERS) or a planner_plugins entry;
# the tests check this file. nav2's own planner_server section (planner_plugins,
# GridBased.*, expected_planner_frequency, costmap_update_timeout) is read as nav2 reads it.
planner_server:
  ros__parameters:
    autostart: false            # the lifecycle manager configures and activates it (the default as planner_server)
    expected_planner_frequency: 20.0
    costmap_update_timeout: 1.0
    planner_plugins: ["GridBased"]
    GridBased:                  # planner_id GridBased (or empty): these, over the parameters below
      plugin: "nav2_navfn_planner::NavfnPlanner"   # read and logged; rmbcore plans
      tolerance: 0.5
      use_astar: false          # true: astar; false: algorithm below
      allow_unknown: true
    algorithm: rmb              # or astar, dijkstra, jps, jps_plus, ...; a goal's planner_id may name one too
    n: 3
    alpha: 0.007
    diagonal: no_corner_cut
    open_list: auto             # astar, dijkstra over the costmap: the fastest exact search (jps_cost or the cost search; bench/results/jps_cost.md)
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
    robot_base_frame: base_link # use_start=false: the start is tf's map <- base_link
    pose_topic: amcl_pose       # ... or, when tf has none, the last pose here (transient local: AMCL's)
    legacy_names: false         # only ~/make_plan (as planner_server, paths still go to plan, as nav2's)
    bond_heartbeat_period: 0.1  # nav2's bond, where the bond package is installed

lifecycle_manager_planner:      # its own manager: nav2's lifecycle_manager_navigation keeps the rest of nav2
  ros__parameters:
    autostart: true
    node_names: ["global_costmap/global_costmap", "planner_server"]
    bond_timeout: 4.0           # nav2's default; 0.0 where the bond package is absent (the ROS 2 wheels)
