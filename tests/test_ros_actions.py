"""nav2's planner actions served by the node, on a real ROS 2 graph (tests/ros_graph.py).

nav2_msgs is nav2's own if importable, else generated from tests/ros_interfaces/.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from nav2_reference import nav2_costmap_values
from rmbcore import maps
from ros_graph import (  # first: skips this module when the ROS 2 wheels are absent
    TIMEOUT,
    Graph,
    MultiThreadedExecutor,
    OccupancyGrid,
    PoseWithCovarianceStamped,
    _change_state,
    _costmap_message,
    _domain,
    _pose,
    _send,
    _to_pose_goal,
    _wait,
    _xy,
    _yaw,
    check_path,
    hold_plans,
    rclpy,
    ros,
    wait_for_subscriber,
)

pytest_plugins = ("ros_graph",)  # its fixtures: graph_factory, action_graph, nav2_actions, floor


def test_compute_path_to_pose_with_nav2s_error_codes(action_graph, nav2_actions) -> None:
    from action_msgs.msg import GoalStatus

    to_pose, _, _ = nav2_actions
    R = to_pose.Result
    occ = np.zeros((30, 30), bool)
    occ[10, 10] = True
    occ[20:25, 20] = occ[20:25, 24] = True
    occ[20, 20:25] = occ[24, 20:25] = True  # a closed box around (21..23, 21..23)
    occ[5, 0:25] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.5)
    g = action_graph(algorithm="astar")
    ok_start, ok_goal = (1.3, 1.2), (13.6, 13.7)
    accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, ok_start, ok_goal))
    assert accepted and status == GoalStatus.STATUS_ABORTED
    assert result.error_code == R.UNKNOWN and "no valid map" in result.error_msg
    g.publish_map(gridmap)

    accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, ok_start, ok_goal, yaw=0.7))
    assert status == GoalStatus.STATUS_SUCCEEDED and result.error_code == R.NONE and result.error_msg == ""
    xy = _xy(result.path)
    np.testing.assert_allclose(xy[0], ok_start)  # the exact poses at the ends
    np.testing.assert_allclose(xy[-1], ok_goal)
    assert math.isclose(_yaw(result.path.poses[-1].pose.orientation), 0.7, abs_tol=1e-9)
    s, t = rmbcore.world_to_cell(gridmap, ok_start), rmbcore.world_to_cell(gridmap, ok_goal)
    want = rmbcore.plan(gridmap, s, t, algorithm="astar")
    np.testing.assert_allclose(xy[1:-1], rmbcore.cell_to_world(gridmap, want.path[1:-1]))
    assert result.planning_time.sec > 0 or result.planning_time.nanosec > 0
    assert result.path.header.frame_id == "map"

    # planner_id: an rmbcore algorithm plans with it; anything else is INVALID_PLANNER.
    _, _, rmb = _send(g.to_pose, _to_pose_goal(to_pose, ok_start, ok_goal, planner_id="rmb"))
    assert rmb.error_code == R.NONE
    want_rmb = rmbcore.plan(gridmap, s, t, algorithm="rmb")
    np.testing.assert_allclose(_xy(rmb.path)[1:-1], rmbcore.cell_to_world(gridmap, want_rmb.path[1:-1]))

    box = tuple(rmbcore.cell_to_world(gridmap, (22, 22)))
    wall = tuple(rmbcore.cell_to_world(gridmap, (10, 10)))
    cases = [
        (dict(planner_id="SmacPlanner2D"), R.INVALID_PLANNER, r"planner_id 'SmacPlanner2D'"),
        (dict(frame="odom"), R.TF_ERROR, r"start is in frame 'odom', the map is in 'map', and there is no "
                                         r"transform map <- odom"),
        (dict(start=(-0.1, 3.0)), R.START_OUTSIDE_MAP, r"outside the map"),
        (dict(goal=(3.0, 15.5)), R.GOAL_OUTSIDE_MAP, r"outside the map"),
        (dict(start=wall), R.START_OCCUPIED, r"is an obstacle"),
        (dict(goal=wall), R.GOAL_OCCUPIED, r"is an obstacle"),
        (dict(goal=box), R.NO_VALID_PATH, r"no path from start cell"),
        (dict(use_start=False), R.TF_ERROR, r"the robot's pose is unknown: no transform map <- base_link .*"
                                            r"and no pose on /amcl_pose"),
    ]
    for overrides, code, reason in cases:
        args = dict(start=ok_start, goal=ok_goal, frame="map", planner_id="", use_start=True)
        args.update(overrides)
        accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, **args))
        assert accepted and status == GoalStatus.STATUS_ABORTED, overrides
        assert result.error_code == code and re.search(reason, result.error_msg), (overrides, result)
        assert len(result.path.poses) == 0
    # use_start=false: the robot's pose from amcl_pose (AMCL's QoS: transient local).
    pose_pub = g.client_node.create_publisher(PoseWithCovarianceStamped, "amcl_pose", ros.MAP_QOS)
    robot = PoseWithCovarianceStamped()
    robot.header.frame_id = "map"
    robot.pose.pose.position.x, robot.pose.pose.position.y = ok_start
    while g.planner._robot_pose is None:  # each publish is one more chance to be matched; no sleep
        pose_pub.publish(robot)
        g.planner.wait_for_map(10**9, 0.1)
    _, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.0, 0.0), ok_goal, use_start=False))
    assert result.error_code == R.NONE
    np.testing.assert_allclose(_xy(result.path)[0], ok_start)
    # A bounded search: TIMEOUT.
    assert g.set_parameters(max_iterations=3)[0].successful
    _, status, result = _send(g.to_pose, _to_pose_goal(to_pose, ok_start, ok_goal))
    assert status == GoalStatus.STATUS_ABORTED and result.error_code == R.TIMEOUT
    assert "max_iterations" in result.error_msg
    # Inactive: goals are rejected.
    assert _change_state(g, "deactivate")
    accepted, _, _ = _send(g.to_pose, _to_pose_goal(to_pose, ok_start, ok_goal))
    assert not accepted
    g.wait_log(r"goal rejected: rmb_planner is not active")


def test_compute_path_through_poses(action_graph, nav2_actions) -> None:
    from action_msgs.msg import GoalStatus

    _, through, _ = nav2_actions
    R = through.Result
    occ = np.zeros((40, 40), bool)
    occ[20, :30] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.25)
    g = action_graph(algorithm="astar")
    g.publish_map(gridmap)
    start, via, goal = (0.4, 0.3), (9.6, 3.1), (0.6, 9.7)
    req = through.Goal()
    req.start, req.use_start = _pose(start), True
    req.goals.goals = [_pose(via), _pose(goal, yaw=1.2)]
    _, status, result = _send(g.through, req)
    assert status == GoalStatus.STATUS_SUCCEEDED and result.error_code == R.NONE
    xy = _xy(result.path)
    np.testing.assert_allclose(xy[0], start)
    np.testing.assert_allclose(xy[-1], goal)
    k = int(np.flatnonzero(np.all(np.isclose(xy, via), axis=1))[0])  # through the via point exactly
    cells = [rmbcore.world_to_cell(gridmap, p) for p in (start, via, goal)]
    first = rmbcore.plan(gridmap, cells[0], cells[1], algorithm="astar").path
    second = rmbcore.plan(gridmap, cells[1], cells[2], algorithm="astar").path
    np.testing.assert_allclose(xy[1:k], rmbcore.cell_to_world(gridmap, first[1:-1]))
    np.testing.assert_allclose(xy[k + 1:-1], rmbcore.cell_to_world(gridmap, second[1:-1]))
    assert result.last_reached_index == R.ALL_GOALS
    req.goals.goals = []
    _, status, result = _send(g.through, req)
    assert status == GoalStatus.STATUS_ABORTED and result.error_code == R.NO_VIAPOINTS_GIVEN
    req.goals.goals = [_pose(via), _pose((-5.0, 1.0))]
    _, status, result = _send(g.through, req)
    assert result.error_code == R.GOAL_OUTSIDE_MAP


def test_action_cancelled_while_planning(action_graph, nav2_actions, monkeypatch) -> None:
    from action_msgs.msg import GoalStatus

    to_pose, _, _ = nav2_actions
    started, release = hold_plans(monkeypatch)
    g = action_graph(algorithm="astar")
    g.publish_map(rmbcore.GridMap(np.zeros((20, 20), bool), resolution=0.5))
    cancel = {}

    def cancel_once_planning(handle):
        assert started.wait(TIMEOUT)
        cancel["answer"] = _wait(handle.cancel_goal_async())
        release.set()

    accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.25, 0.25), (9.75, 9.75)),
                                     on_accepted=cancel_once_planning)
    assert accepted and len(cancel["answer"].goals_canceling) == 1
    assert status == GoalStatus.STATUS_CANCELED and result.error_msg == "cancelled"
    assert len(result.path.poses) == 0


def test_a_cancel_reaches_the_search_in_progress(action_graph, nav2_actions, monkeypatch) -> None:
    """The goal's cancel sets the token of its search: the search itself returns cancelled."""
    from action_msgs.msg import GoalStatus

    to_pose, _, _ = nav2_actions
    searches: list = []
    started, release = hold_plans(monkeypatch, searches)
    g = action_graph(algorithm="dijkstra")
    occ = np.zeros((1000, 1000), bool)
    occ[-3, -3:] = occ[-3:, -3] = True  # the goal's corner walled off: a full flood without the cancel
    gridmap = rmbcore.GridMap(occ, resolution=0.05)
    g.publish_map(gridmap)
    goal_xy = tuple(rmbcore.cell_to_world(gridmap, (999, 999)))

    def cancel_once_planning(handle):
        assert started.wait(TIMEOUT)
        assert len(_wait(handle.cancel_goal_async()).goals_canceling) == 1
        release.set()

    accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.025, 49.975), goal_xy),
                                     on_accepted=cancel_once_planning)
    assert accepted and status == GoalStatus.STATUS_CANCELED and result.error_msg == "cancelled"
    assert [r.status for r in searches] == ["cancelled"]
    assert searches[0].expanded < occ.size - 9


class _GoalHandle:
    """A goal handle as rclpy's execute callback gets it, its cancel not yet recorded on it."""

    def __init__(self, request, uuid: int) -> None:
        from unique_identifier_msgs.msg import UUID

        self.request = request
        self.goal_id = UUID(uuid=[uuid] * 16)
        self.is_cancel_requested = False
        self.ended = None

    def succeed(self):
        self.ended = "succeeded"

    def abort(self):
        self.ended = "aborted"

    def canceled(self):
        self.ended = "canceled"


def test_a_cancel_before_the_goal_runs_still_cancels_its_search(action_graph, nav2_actions, monkeypatch) -> None:
    """The race: the cancel is answered before the goal's execution registered its token, and the
    handle does not say so yet when the execution reads it. The search still ends cancelled."""
    to_pose, _, _ = nav2_actions
    searches: list = []
    _, release = hold_plans(monkeypatch, searches)
    release.set()
    g = action_graph(algorithm="astar")
    g.publish_map(rmbcore.GridMap(np.zeros((40, 40), bool), resolution=0.5))
    node = g.planner
    request = _to_pose_goal(to_pose, (0.25, 0.25), (19.75, 19.75))
    plain = _GoalHandle(request, 1)  # no cancel: the same goal plans to its end
    result = node._run_goal(plain, to_pose, [request.goal], through=False)
    assert plain.ended == "succeeded" and result.error_code == to_pose.Result.NONE and len(result.path.poses) > 1
    early = _GoalHandle(request, 2)
    node._on_cancel(early)
    result = node._run_goal(early, to_pose, [request.goal], through=False)
    assert [r.status for r in searches] == ["found", "cancelled"]
    assert early.ended == "aborted" and result.error_msg == ros.CANCELLED and len(result.path.poses) == 0
    assert not node._cancelled_early and not node._searches  # nothing kept once the goal has ended
    result = node._run_goal(_GoalHandle(request, 3), to_pose, [request.goal], through=False)
    assert [r.status for r in searches][-1] == "found"  # the early cancel was that goal's only


@pytest.mark.parametrize(("algorithm", "open_list"), [("astar", "radix"), ("dijkstra", "heap")])
def test_costmap_updates_keep_the_planner_and_plan_as_rmbcore_plan(action_graph, nav2_actions, algorithm,
                                                                   open_list) -> None:
    """A costmap of an unchanged shape goes into the same Planner; GetPlan and the action plan as rmbcore.plan."""
    from action_msgs.msg import GoalStatus

    to_pose, _, _ = nav2_actions
    occ = np.zeros((60, 90), bool)
    occ[0, :] = occ[-1, :] = True
    occ[:40, 45] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.05, origin=(-1.0, 2.0, 0.0))
    codes = np.array(rmbcore.costmap(gridmap, inscribed_radius=0.1, inflation_radius=0.5,
                                     cost_scaling_factor=5.0).values)
    g = action_graph(costmap_topic="global_costmap/costmap", algorithm=algorithm, open_list=open_list,
                     cost_travel_multiplier=3.0)
    pub = g.client_node.create_publisher(OccupancyGrid, "global_costmap/costmap", ros.MAP_QOS)
    start, goal = (-0.5, 2.5), (2.8, 2.5)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)

    def publish(values_of):
        count = g.planner.maps_received
        wait_for_subscriber(pub)
        pub.publish(_costmap_message(gridmap, values_of))
        assert g.planner.wait_for_map(count + 1, TIMEOUT)

    def expected(codes_sent):
        read_back = ros.costs_from_costmap_values(nav2_costmap_values(codes_sent))
        grid, costs = rmbcore.traversal_costs(read_back, cost_travel_multiplier=3.0, unknown=252)
        want = rmbcore.plan(grid, s, t, algorithm=algorithm, costs=costs, open_list=open_list)
        assert want.found
        return grid, want

    def check_both(codes_sent):
        grid, want = expected(codes_sent)
        np.testing.assert_array_equal(check_path(g.request(start, goal), gridmap, grid), want.path)
        accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, start, goal))
        assert accepted and status == GoalStatus.STATUS_SUCCEEDED, result.error_msg
        xy = _xy(result.path)
        np.testing.assert_allclose(xy[[0, -1]], [start, goal])  # the exact poses at the ends
        np.testing.assert_allclose(xy[1:-1], rmbcore.cell_to_world(gridmap, want.path[1:-1]))
        return want

    publish(codes)
    first = check_both(codes)
    builds = g.planner.planner_builds
    assert builds == 1
    # The wall's gap closes below and opens above: the same shape, so the same Planner takes it.
    occ2 = occ.copy()
    occ2[:40, 45] = False
    occ2[20:, 45] = True
    changed = np.array(rmbcore.costmap(rmbcore.GridMap(occ2, resolution=0.05), inscribed_radius=0.1,
                                       inflation_radius=0.5, cost_scaling_factor=5.0).values)
    publish(changed)
    second = check_both(changed)
    assert second.path.tolist() != first.path.tolist()  # the new codes were planned on
    assert g.planner.planner_builds == builds
    # A costmap of another shape gets a Planner of its own.
    bigger = rmbcore.GridMap(np.zeros((70, 90), bool), resolution=0.05, origin=(-1.0, 2.0, 0.0))
    count = g.planner.maps_received
    pub.publish(_costmap_message(bigger, np.zeros((70, 90), np.uint8)))
    assert g.planner.wait_for_map(count + 1, TIMEOUT)
    assert g.planner.planner_builds == builds + 1


def test_ros_planner_command_serves_the_action_to_another_process(floor, nav2_actions, tmp_path: Path) -> None:
    """`rmbcore ros-planner --map` as its own process, asked by compute_path_to_pose from this one."""
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient

    to_pose, _, child_env = nav2_actions
    domain = _domain()
    env = {**os.environ, **child_env, "ROS_DOMAIN_ID": str(domain), "PYTHONUNBUFFERED": "1"}
    yaml_path = maps.example_ros_map(tmp_path / "floor")
    proc = subprocess.Popen(
        [sys.executable, "-m", "rmbcore", "ros-planner", "--map", str(yaml_path),
         "--ros-args", "-p", "robot_radius:=0.15", "-p", "algorithm:=astar", "-p", "clear_start:=true"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        client = Graph(domain, planner=False)
        try:
            client.wait_log(r"map 90 x 60 cells")
            action = ActionClient(client.client_node, to_pose, "compute_path_to_pose")
            assert action.wait_for_server(timeout_sec=TIMEOUT)
            start, goal = (-0.6, 2.0), (3.0, 1.0)
            accepted, status, result = _send(action, _to_pose_goal(to_pose, start, goal))
            assert accepted and status == GoalStatus.STATUS_SUCCEEDED, result
            xy = _xy(result.path)
            np.testing.assert_allclose(xy[[0, -1]], [start, goal])
            s, t = rmbcore.world_to_cell(floor, start), rmbcore.world_to_cell(floor, goal)
            want = rmbcore.plan(floor, s, t, robot_radius=0.15, algorithm="astar")
            np.testing.assert_allclose(xy[1:-1], rmbcore.cell_to_world(floor, want.path[1:-1]))
            action.destroy()
        finally:
            client.close()
    finally:
        proc.terminate()
        try:
            out, _ = proc.communicate(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
            pytest.fail(f"rmbcore ros-planner did not stop on SIGTERM within {TIMEOUT} s:\n{out}")
    assert proc.returncode == 0, out


def test_the_start_comes_from_tf_and_goals_in_other_frames_are_transformed(tf_graph, nav2_actions) -> None:
    """map <- odom on /tf_static, odom <- base_link on /tf: use_start false starts at base_link's pose in map
    (composed by hand below), and a goal in odom is planned to in map."""
    from action_msgs.msg import GoalStatus

    to_pose, _, _ = nav2_actions
    g = tf_graph(algorithm="astar", pose_topic="")
    gridmap = rmbcore.GridMap(np.zeros((60, 80), bool), resolution=0.1)  # 8 x 6 m
    g.publish_map(gridmap)
    accepted, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.0, 0.0), (7.0, 5.0), use_start=False))
    assert status == GoalStatus.STATUS_ABORTED and result.error_code == to_pose.Result.TF_ERROR
    assert re.search(r"no transform map <- base_link \(/tf and /tf_static, composed in 2-D: no transform has been "
                     r"received\), and no pose_topic", result.error_msg), result.error_msg
    g.send_tf("map", "odom", 2.0, 1.0, math.pi / 2, static=True)
    g.send_tf("odom", "base_link", 1.0, 0.5, 0.0)
    # base_link in map: (2, 1) + R(90 deg) (1, 0.5) = (2 - 0.5, 1 + 1) = (1.5, 2.0)
    _, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.0, 0.0), (7.0, 5.0), use_start=False))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_msg
    np.testing.assert_allclose(_xy(result.path)[[0, -1]], [(1.5, 2.0), (7.0, 5.0)], atol=1e-9)
    # A goal in odom: (1, -3) in odom is (2 + 3, 1 + 1) = (5, 2) in map; the path's frame is the map's.
    _, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.0, 0.0), (1.0, -3.0), frame="odom",
                                                       use_start=False))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_msg
    assert result.path.header.frame_id == "map"
    np.testing.assert_allclose(_xy(result.path)[[0, -1]], [(1.5, 2.0), (5.0, 2.0)], atol=1e-9)
    # The robot moves (odom <- base_link changes): the next start follows.
    g.send_tf("odom", "base_link", 2.0, 0.5, 0.0)
    _, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.0, 0.0), (7.0, 5.0), use_start=False))
    np.testing.assert_allclose(_xy(result.path)[0], (1.5, 3.0), atol=1e-9)
    # A frame tf never heard of: TF_ERROR naming it.
    _, status, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.0, 0.0), (1.0, 1.0), frame="utm"))
    assert result.error_code == to_pose.Result.TF_ERROR and "frame 'utm' is in no transform received" in \
        result.error_msg, result.error_msg


def test_a_latched_amcl_pose_published_before_configure_is_the_start(action_graph, graph_factory,
                                                                     nav2_actions) -> None:
    """AMCL publishes amcl_pose transient local, once, before the planner is configured: it is still the start."""
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient

    to_pose, _, _ = nav2_actions
    g = graph_factory(autostart=False, wait=False, algorithm="astar")
    pose_pub = g.client_node.create_publisher(PoseWithCovarianceStamped, "amcl_pose", ros.MAP_QOS)
    robot = PoseWithCovarianceStamped()
    robot.header.frame_id = "map"
    robot.pose.pose.position.x, robot.pose.pose.position.y = 1.05, 2.05
    pose_pub.publish(robot)  # once, before the planner subscribes
    assert _change_state(g, "configure") and _change_state(g, "activate")
    g.publish_map(rmbcore.GridMap(np.zeros((60, 80), bool), resolution=0.1))
    client = ActionClient(g.client_node, to_pose, "compute_path_to_pose")
    assert client.wait_for_server(timeout_sec=TIMEOUT)
    waited = 0.0
    while g.planner._robot_pose is None:  # delivered on matching, without another publish
        assert waited < TIMEOUT, "the latched amcl_pose never arrived"
        g.planner.wait_for_map(10**9, 0.05)
        waited += 0.05
    _, status, result = _send(client, _to_pose_goal(to_pose, (0.0, 0.0), (7.0, 5.0), use_start=False))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_msg
    np.testing.assert_allclose(_xy(result.path)[0], (1.05, 2.05), atol=1e-9)


def test_is_path_valid_as_planner_server(action_graph, nav2_actions) -> None:
    """nav2_msgs/srv/IsPathValid on is_path_valid: a planned path is valid until an obstacle lands on it."""
    from nav2_msgs.srv import IsPathValid

    to_pose, _, _ = nav2_actions
    g = action_graph(algorithm="astar", robot_radius=0.1)
    gridmap = rmbcore.GridMap(np.zeros((40, 60), bool), resolution=0.1)
    g.publish_map(gridmap)
    client = g.client_node.create_client(IsPathValid, "is_path_valid")
    assert client.wait_for_service(timeout_sec=TIMEOUT)
    _, _, result = _send(g.to_pose, _to_pose_goal(to_pose, (0.55, 2.05), (5.55, 2.05)))
    req = IsPathValid.Request(path=result.path)
    answer = g.call(client, req)
    assert answer.is_valid and list(answer.invalid_pose_indices) == []
    blocked = gridmap.occupancy.copy()
    blocked[19:22, 30] = True  # a wall across the path's middle
    g.publish_map(rmbcore.GridMap(blocked, resolution=0.1))
    answer = g.call(client, req)
    cells = rmbcore.world_to_cell(gridmap, _xy(result.path))
    inflated = rmbcore.inflate(rmbcore.GridMap(blocked, resolution=0.1), 0.1)
    want = int(np.flatnonzero(inflated[cells[:, 0], cells[:, 1]])[0])  # the first pose within the radius
    assert not answer.is_valid and list(answer.invalid_pose_indices) == [want]
    assert not g.call(client, IsPathValid.Request()).is_valid  # an empty path: invalid, as nav2
    if hasattr(req, "max_cost"):  # Kilted's fields: a cost bound below the inflation's
        g.publish_map(gridmap)
        assert g.call(client, req).is_valid


NAV2_PLANNER_SERVER = """
planner_server:
  ros__parameters:
    expected_planner_frequency: 1000000.0
    planner_plugins: ["GridBased"]
    costmap_update_timeout: 1.0
    service_introspection_mode: "disabled"
    GridBased:
      plugin: "nav2_navfn_planner::NavfnPlanner"
      tolerance: 0.5
      use_astar: true
      allow_unknown: true
      bogus_field: 1
    bogus_parameter: 3
"""


def test_nav2s_planner_server_section_is_read_as_nav2_reads_it(graph_factory, action_graph, nav2_actions,
                                                               tmp_path) -> None:
    """The planner_server section of a robot's nav2_params.yaml (nav2 Kilted's, plus two unknown names): the
    node named planner_server waits for its lifecycle manager, GridBased's tolerance and use_astar apply to
    goals naming it (or none), unknown names are warned by name, paths go to /plan, and a goal slower than
    expected_planner_frequency is warned about as planner_server does."""
    from action_msgs.msg import GoalStatus
    from nav_msgs.msg import Path as PathMsg
    from rclpy.action import ActionClient

    to_pose, _, _ = nav2_actions
    params = tmp_path / "nav2_params.yaml"
    params.write_text(NAV2_PLANNER_SERVER)
    g = graph_factory(planner=False, wait=False)  # a graph whose planner is started as nav2 starts it
    context_args = ["rmbcore", "--ros-args", "-r", "__node:=planner_server", "--params-file", str(params)]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=g.domain_id, args=context_args)
    try:
        node = ros.PlannerNode(context=ctx)
        try:
            assert node.get_name() == "planner_server" and not node.active  # autostart false as planner_server
            assert node.get_parameter("GridBased.tolerance").value == 0.5
            assert node.request_overrides("GridBased") == {"tolerance": 0.5, "algorithm": "astar"}
            assert node.request_overrides("") == {"tolerance": 0.5, "algorithm": "astar"}
            assert node.request_overrides("dijkstra") == {"algorithm": "dijkstra"}
            assert node.get_parameter("tolerance").value == 0.0  # the node's own, for make_plan
        finally:
            node.destroy_node()
    finally:
        ctx.try_shutdown()
    # The same over a graph: the warnings, /plan, and a goal on an obstacle planned to within 0.5 m.
    g2 = graph_factory(planner=False, wait=False)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=g2.domain_id, args=context_args)
    node = ros.PlannerNode(context=ctx)
    executor = MultiThreadedExecutor(num_threads=3, context=ctx)
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    try:
        g2.wait_log(r"parameter 'GridBased.bogus_field' is not one of this node's: ignored", node="planner_server")
        g2.wait_log(r"parameter 'bogus_parameter' is not one of this node's: ignored", node="planner_server")
        plans: list = []
        g2.client_node.create_subscription(PathMsg, "/plan", plans.append, 10)
        assert _change_state(g2, "configure", node="planner_server")
        assert _change_state(g2, "activate", node="planner_server")
        occ = np.zeros((40, 60), bool)
        occ[15:25, 40:45] = True
        gridmap = rmbcore.GridMap(occ, resolution=0.1)
        pub = g2.client_node.create_publisher(OccupancyGrid, "map", ros.MAP_QOS)
        pub.publish(ros.occupancy_grid_message(gridmap))
        assert node.wait_for_map(1, TIMEOUT)
        client = ActionClient(g2.client_node, to_pose, "compute_path_to_pose")
        assert client.wait_for_server(timeout_sec=TIMEOUT)
        goal = tuple(rmbcore.cell_to_world(gridmap, (20, 42)))  # inside the block, 0.25 m from its edge
        _, status, result = _send(client, _to_pose_goal(to_pose, (0.55, 2.05), goal, planner_id="GridBased"))
        assert status == GoalStatus.STATUS_SUCCEEDED, result.error_msg
        end = rmbcore.world_to_cell(gridmap, _xy(result.path)[-1])
        assert not occ[end] and math.dist(_xy(result.path)[-1], goal) <= 0.5 + 1e-9
        s = rmbcore.world_to_cell(gridmap, (0.55, 2.05))
        want = rmbcore.plan(occ, s, end, algorithm="astar")  # use_astar: true
        np.testing.assert_array_equal(rmbcore.world_to_cell(gridmap, _xy(result.path)[1:-1]), want.path[1:-1])
        g2.wait_log(r"Planner loop missed its desired rate of 1000000.0000 Hz", node="planner_server")
        waited = 0.0
        while not plans:  # /plan, as planner_server publishes it
            assert waited < TIMEOUT, "nothing on /plan"
            node.wait_for_map(10**9, 0.05)
            waited += 0.05
        assert len(plans[0].poses) == len(result.path.poses)
        client.destroy()
    finally:
        executor.shutdown(timeout_sec=TIMEOUT)
        spin.join(TIMEOUT)
        node.destroy_node()
        ctx.try_shutdown()


def test_a_newer_goal_preempts_the_waiting_one_as_nav2(action_graph, nav2_actions, monkeypatch) -> None:
    """While goal 1 plans, goal 2 waits; goal 3 replaces goal 2, which ends aborted (as nav2's
    SimpleActionServer terminates it); then goal 3 is planned. One search at a time on the action."""
    from action_msgs.msg import GoalStatus

    to_pose, _, _ = nav2_actions
    searches: list = []
    started, release = hold_plans(monkeypatch, searches)
    g = action_graph(algorithm="astar")
    g.publish_map(rmbcore.GridMap(np.zeros((20, 20), bool), resolution=0.5))
    goals = [_to_pose_goal(to_pose, (0.25, 0.25), (9.75, y)) for y in (9.75, 5.25, 1.25)]
    handles = [_wait(g.to_pose.send_goal_async(goals[0]))]
    assert handles[0].accepted and started.wait(TIMEOUT)
    results = [handles[0].get_result_async()]
    for goal in goals[1:]:
        handles.append(_wait(g.to_pose.send_goal_async(goal)))
        assert handles[-1].accepted
        results.append(handles[-1].get_result_async())
    second = _wait(results[1])  # replaced by the third while the first still plans
    assert second.status == GoalStatus.STATUS_ABORTED and second.result.error_msg == "preempted by a newer goal"
    assert len(searches) == 0 and g.planner.goals_preempted == 1
    release.set()
    first, third = _wait(results[0]), _wait(results[2])
    assert first.status == third.status == GoalStatus.STATUS_SUCCEEDED
    np.testing.assert_allclose(_xy(first.result.path)[-1], (9.75, 9.75))
    np.testing.assert_allclose(_xy(third.result.path)[-1], (9.75, 1.25))
    assert len(searches) == 2  # goals 1 and 3, one after the other
