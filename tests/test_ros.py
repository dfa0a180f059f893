"""The ROS 2 planner node (rmbcore.ros) on a real ROS 2 graph: maps, make_plan, parameters, lifecycle.

The graph and its helpers are tests/ros_graph.py's. Oracles: MovingAI optimal lengths, brute-force
nearest free cells, and the plain ``rmbcore.plan`` on the same grid.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import rmbcore
from nav2_reference import nav2_costmap_values, nav2_static_layer
from rmbcore import maps
from rmbcore.maps import movingai
from ros_graph import (  # first: skips this module when the ROS 2 wheels are absent
    ROOT,
    TIMEOUT,
    DescribeParameters,
    GetPlan,
    Graph,
    Log,
    OccupancyGrid,
    Parameter,
    ParameterType,
    _change_state,
    _costmap_message,
    _domain,
    _lifecycle_state,
    _pose,
    _xy,
    _yaw,
    check_path,
    deserialize_message,
    hold_plans,
    length_m,
    rclpy,
    ros,
    serialize_message,
)

pytest_plugins = ("ros_graph",)  # its fixtures: graph_factory, action_graph, nav2_actions, floor


def test_example_ros_map_plan_matches_rmbcore_plan(graph_factory, floor) -> None:
    g = graph_factory(robot_radius=0.15)
    g.publish_map(floor)
    start, goal = (-0.6, 2.0), (3.0, 1.0)
    path = g.request(start, goal, goal_yaw=1.0)
    grid = rmbcore.inflate(floor, 0.15)
    cells = check_path(path, floor, grid)
    s, t = rmbcore.world_to_cell(floor, start), rmbcore.world_to_cell(floor, goal)
    assert tuple(cells[0]) == s and tuple(cells[-1]) == t
    expected = rmbcore.plan(floor, s, t, robot_radius=0.15)  # the node's defaults: rmb, n=3
    assert math.isclose(length_m(path) / floor.resolution, expected.cost, rel_tol=1e-9)
    assert math.isclose(_yaw(path.poses[-1].pose.orientation), 1.0, abs_tol=1e-9)  # the goal's heading
    published = g.wait_plan_topic(1)
    np.testing.assert_array_equal(_xy(published), _xy(path))

    # smooth:=true shortcuts the waypoints by line of sight (check_path: still collision-free).
    assert g.set_parameters(smooth=True)[0].successful
    smoothed = g.request(start, goal)
    check_path(smoothed, floor, grid)
    assert length_m(smoothed) <= length_m(path) + 1e-9
    assert math.isclose(length_m(smoothed) / floor.resolution, rmbcore.smooth(expected, grid).cost, rel_tol=1e-9)
    # path_poses:=cells gives every traversed cell: consecutive poses one move apart.
    assert g.set_parameters(path_poses="cells", smooth=False)[0].successful
    dense = g.request(start, goal)
    dense_cells = check_path(dense, floor, grid)
    assert np.abs(np.diff(dense_cells, axis=0)).max() == 1
    np.testing.assert_array_equal(dense_cells, expected.cells())


def _movingai_gridmap(movingai_dir: Path, name: str, resolution: float, origin) -> tuple:
    grid, scenarios = movingai.read_map_and_scen(movingai_dir / name)
    return rmbcore.GridMap(grid, resolution=resolution, origin=origin), scenarios


def test_movingai_map_astar_is_optimal(graph_factory, movingai_dir: Path) -> None:
    # A rotated, offset frame: the conversion has to get every axis right.
    gridmap, scenarios = _movingai_gridmap(movingai_dir, "den312d.map", 0.25, (-3.0, 5.0, 0.4))
    g = graph_factory(algorithm="astar")
    g.publish_map(gridmap, frame_id="world")
    picked = [sc for sc in scenarios if sc.bucket % 5 == 4][::3][:8]
    assert len(picked) >= 4
    for sc in picked:
        start, goal = rmbcore.cell_to_world(gridmap, sc.start), rmbcore.cell_to_world(gridmap, sc.goal)
        path = g.request(start, goal, frame_id="world")
        cells = check_path(path, gridmap, gridmap.occupancy, frame_id="world")
        assert tuple(cells[0]) == sc.start and tuple(cells[-1]) == sc.goal
        got = length_m(path) / gridmap.resolution
        assert abs(got - sc.optimal_length) <= max(1e-3 * sc.optimal_length, 0.006), (sc, got)
        assert math.isclose(got, rmbcore.plan(gridmap, sc.start, sc.goal, algorithm="astar").cost, rel_tol=1e-9)


def test_new_map_replaces_the_old_one(graph_factory) -> None:
    open_map = rmbcore.GridMap(np.zeros((40, 60), bool), resolution=0.1, origin=(0.0, 0.0, 0.0))
    walled = open_map.occupancy.copy()
    walled[5:, 30] = True  # a wall from the bottom up, a gap at the top
    walled[30:35, 50:55] = True  # covers the second goal
    walled_map = rmbcore.GridMap(walled, resolution=0.1)
    start, goal, goal2 = (0.55, 0.55), (5.55, 0.55), (5.25, 0.75)
    g = graph_factory(algorithm="astar")
    g.publish_map(open_map)
    first = g.request(start, goal)
    assert math.isclose(length_m(first) / open_map.resolution, 50.0, rel_tol=1e-9)  # straight along the row
    assert len(g.request(start, goal2).poses) > 0
    g.publish_map(walled_map)
    second = g.request(start, goal)
    check_path(second, walled_map, walled)
    s, t = rmbcore.world_to_cell(walled_map, start), rmbcore.world_to_cell(walled_map, goal)
    expected = rmbcore.plan(walled, s, t, algorithm="astar").cost
    assert math.isclose(length_m(second) / walled_map.resolution, expected, rel_tol=1e-9)
    assert length_m(second) / walled_map.resolution > 50.0 + 10.0
    assert len(g.request(start, goal2).poses) == 0
    g.wait_log(r"goal .* is an obstacle")


def test_a_map_arrives_during_a_plan_which_finishes_on_its_own_map(graph_factory, monkeypatch) -> None:
    """The plan is held inside the search until the test lets it go: no timing is assumed."""
    started, release = hold_plans(monkeypatch)
    open_map = rmbcore.GridMap(np.zeros((20, 40), bool), resolution=0.5)
    walled = np.zeros((20, 40), bool)
    walled[3:, 20] = True
    g = graph_factory(algorithm="astar")
    g.publish_map(open_map)
    start, goal = (0.25, 0.25), (19.75, 0.25)
    req = GetPlan.Request()
    req.start, req.goal = _pose(start), _pose(goal)
    done = threading.Event()
    future = g.client.call_async(req)
    future.add_done_callback(lambda _: done.set())
    assert started.wait(TIMEOUT)
    g.publish_map(rmbcore.GridMap(walled, resolution=0.5))  # taken in while the plan is held
    assert not done.is_set()
    release.set()
    assert done.wait(TIMEOUT)
    held = future.result().plan
    assert math.isclose(length_m(held) / 0.5, 39.0, rel_tol=1e-9)  # straight: the map it started on
    after = g.request(start, goal)
    check_path(after, rmbcore.GridMap(walled, resolution=0.5), walled)
    assert length_m(after) / 0.5 > 39.0 + 10


def test_tolerance_moves_a_blocked_goal_to_the_nearest_free_cell(graph_factory) -> None:
    occ = np.zeros((50, 50), bool)
    occ[20:31, 20:31] = True  # a 11 x 11 block; its centre cell is 5 cells from free space
    gridmap = rmbcore.GridMap(occ, resolution=0.2, origin=(-5.0, -5.0, 0.0))
    g = graph_factory(algorithm="astar")
    g.publish_map(gridmap)
    start = (-4.9, -4.9)
    goal = (0.07, 0.13)  # inside the block, off its centre
    # Brute force over every free cell centre: the one nearest the goal point.
    free = np.argwhere(~occ)
    d = np.hypot(*(rmbcore.cell_to_world(gridmap, free) - goal).T)
    nearest = tuple(free[np.argmin(d)])
    assert len(g.request(start, goal, tolerance=0.0).poses) == 0
    g.wait_log(r"goal .* is an obstacle, and no free cell is within tolerance 0 m")
    assert len(g.request(start, goal, tolerance=d.min() - 0.01).poses) == 0
    g.wait_log(r"no free cell is within tolerance")
    path = g.request(start, goal, tolerance=d.min() + 0.5)
    cells = check_path(path, gridmap, occ)
    assert tuple(cells[-1]) == nearest
    g.wait_log(r"planning to cell")


def test_bad_requests_get_an_empty_path_and_a_reason(graph_factory) -> None:
    occ = np.zeros((30, 30), bool)
    occ[10, 10] = True
    occ[20:25, 20] = occ[20:25, 24] = True
    occ[20, 20:25] = occ[24, 20:25] = True  # a closed box around (21..23, 21..23)
    gridmap = rmbcore.GridMap(occ, resolution=0.5, origin=(0.0, 0.0, 0.0))
    g = graph_factory()
    ok_start, ok_goal = (1.25, 1.25), (13.75, 13.75)
    assert len(g.request(ok_start, ok_goal).poses) == 0
    g.wait_log(r"no map received yet on /map", level=Log.WARN)
    g.publish_map(gridmap)
    box = tuple(rmbcore.cell_to_world(gridmap, (22, 22)))
    wall = tuple(rmbcore.cell_to_world(gridmap, (10, 10)))
    cases = [
        ((ok_start, ok_goal, 0.0, "odom"), r"start is in frame 'odom', the map is in 'map'"),
        (((-0.1, 3.0), ok_goal, 0.0, "map"), r"start: point \(x -0.1, y 3\) m is outside the map"),
        ((ok_start, (3.0, 15.0), 0.0, "map"), r"goal: point \(x 3, y 15\) m is outside the map"),
        ((ok_start, (math.nan, 1.0), 0.0, "map"), r"goal: .*not finite"),
        ((wall, ok_goal, 0.0, "map"), r"start \(x 5.25, y 9.75\) m, cell \(10, 10\), is an obstacle"),
        ((ok_start, box, 0.0, "map"), r"no path from start cell \(27, 2\) to goal cell \(22, 22\) \(no_path\)"),
        ((ok_start, ok_goal, -1.0, "map"), r"tolerance must be a finite number >= 0"),
    ]
    for (start, goal, tolerance, frame), reason in cases:
        path = g.request(start, goal, tolerance=tolerance, frame_id=frame)
        assert len(path.poses) == 0, reason
        g.wait_log(reason, level=Log.WARN)
    # A malformed map is ignored with a warning; the last good one stays.
    broken = ros.occupancy_grid_message(gridmap)
    broken.info.width = 31
    g.map_publisher.publish(broken)
    g.wait_log(r"map ignored, the previous one is kept: occupancy data has 900 values, width x height is 31 x 30",
               level=Log.WARN)
    # Still alive, and still planning.
    check_path(g.request(ok_start, ok_goal), gridmap, occ)


def test_parameters_are_declared_applied_and_checked(graph_factory) -> None:
    occ = np.zeros((30, 60), bool)
    occ[:20, 30] = True
    unknown = np.zeros_like(occ)
    unknown[25:, 50:] = True
    gridmap = rmbcore.GridMap(occ | unknown, resolution=0.1, unknown=unknown)
    g = graph_factory()
    g.publish_map(gridmap)
    start, goal = (0.25, 2.55), (5.55, 2.55)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)

    # Descriptors: ranges and choices are there for tools to read.
    describe = g.client_node.create_client(DescribeParameters, "/rmb_planner/describe_parameters")
    assert describe.wait_for_service(timeout_sec=TIMEOUT)
    req = DescribeParameters.Request(names=["n", "alpha", "robot_radius", "algorithm"])
    n_d, alpha_d, radius_d, algo_d = g.call(describe, req).descriptors
    n_spec = rmbcore.registry.OPTIONS["n"]  # the bounds are the core registry's
    assert (n_d.integer_range[0].from_value, n_d.integer_range[0].to_value) == (n_spec.min, n_spec.max)
    assert alpha_d.floating_point_range[0].from_value == 0.0
    assert radius_d.type == ParameterType.PARAMETER_DOUBLE and "metres" in radius_d.description
    assert "astar" in algo_d.additional_constraints

    rmb_path = g.request(start, goal)
    assert math.isclose(length_m(rmb_path) / gridmap.resolution, rmbcore.plan(gridmap, s, t).cost, rel_tol=1e-9)
    (ok,) = g.set_parameters(algorithm="astar")
    assert ok.successful
    astar = g.request(start, goal)
    optimal = rmbcore.plan(gridmap, s, t, algorithm="dijkstra").cost  # another planner as the oracle
    assert math.isclose(length_m(astar) / gridmap.resolution, optimal, rel_tol=1e-9)

    refused = {
        "algorithm": ("teleport", r"algorithm must be one of: .*astar.*; got 'teleport'"),
        "n": (0, r"n"),
        "alpha": (-0.5, r"alpha"),
        "robot_radius": (-1.0, r"robot_radius"),
        "unknown": ("maybe", r"unknown must be one of: blocked, free; got 'maybe'"),
        "path_poses": ("all", r"path_poses must be one of"),
    }
    for name, (value, reason) in refused.items():
        (result,) = g.set_parameters(**{name: value})
        assert not result.successful and re.search(reason, result.reason), (name, result.reason)
    # An undeclared name is refused naming it.
    (result,) = g.set_parameters(tolerence=0.5)
    assert not result.successful and "tolerence" in result.reason, result.reason
    # A wrong type is refused by rclpy from the descriptor.
    (result,) = g.set_parameters(n="three")
    assert not result.successful
    # A combination the planner cannot run is refused, by the core's own check.
    assert g.set_parameters(diagonal="allow")[0].successful
    (result,) = g.set_parameters(algorithm="jps")
    assert not result.successful and "jps supports diagonal='no_corner_cut' only" in result.reason, result.reason
    assert g.planner.get_parameter("algorithm").value == "astar"
    assert g.set_parameters(diagonal="no_corner_cut")[0].successful

    # robot_radius re-prepares the grid: a start two cells (0.2 m) from the wall is now refused.
    near_wall = (2.85, 2.55)
    assert len(g.request(near_wall, goal).poses) > 0
    assert g.set_parameters(robot_radius=0.3)[0].successful
    assert len(g.request(near_wall, goal).poses) == 0
    g.wait_log(r"start .* is within robot_radius 0.3 m of an obstacle")
    inflated = rmbcore.inflate(gridmap, 0.3)
    check_path(g.request(start, goal), gridmap, inflated)

    # unknown:=free opens the unknown corner.
    in_unknown = (5.55, 0.25)
    assert len(g.request(start, in_unknown).poses) == 0
    g.wait_log(r"is unknown \(unknown:=blocked\)")
    assert g.set_parameters(unknown="free", robot_radius=0.0)[0].successful
    check_path(g.request(start, in_unknown), gridmap, occ)


def test_corridor_parameter_reaches_rmb_and_is_bounded_by_the_registry(graph_factory) -> None:
    occ = np.zeros((30, 60), bool)
    occ[:20, 30] = occ[10:, 15] = occ[8:22, 45] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.1)
    g = graph_factory()
    g.publish_map(gridmap)
    start, goal = (0.25, 2.55), (5.55, 2.55)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)
    spec = rmbcore.registry.OPTIONS["corridor"]
    describe = g.client_node.create_client(DescribeParameters, "/rmb_planner/describe_parameters")
    assert describe.wait_for_service(timeout_sec=TIMEOUT)
    (d,) = g.call(describe, DescribeParameters.Request(names=["corridor"])).descriptors
    assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (spec.min, spec.max)
    assert g.planner.get_parameter("corridor").value == spec.default == 0

    assert g.set_parameters(corridor=3)[0].successful
    path = g.request(start, goal)
    want = rmbcore.plan(gridmap, s, t, corridor=3)
    optimal = rmbcore.plan(gridmap, s, t, algorithm="dijkstra").cost  # another planner as the oracle
    assert math.isclose(length_m(path) / gridmap.resolution, want.cost, rel_tol=1e-9)
    assert optimal - 1e-9 <= want.cost <= rmbcore.plan(gridmap, s, t).cost + 1e-9
    assert ros.search_options(g.planner._config)["corridor"] == 3
    assert "corridor" not in ros.search_options(g.planner._config, "astar")  # RMB's option only

    for value in (-1, spec.max + 1):
        (result,) = g.set_parameters(corridor=value)
        assert not result.successful and "corridor" in result.reason, (value, result.reason)
    assert g.planner.get_parameter("corridor").value == 3  # the old value kept
    config = {p.name: p.default for p in ros.PARAMETERS}
    assert "got -1" in ros.check_config({**config, "corridor": -1})


def test_message_conversion_keeps_the_map(floor) -> None:
    msg = deserialize_message(serialize_message(ros.occupancy_grid_message(floor)), OccupancyGrid)  # the wire
    assert msg.info.resolution != 0.05  # a float32 there
    back = ros.gridmap_from_message(msg)
    assert back.resolution == 0.05 and back.origin == floor.origin
    np.testing.assert_array_equal(back.occupancy, floor.occupancy)
    np.testing.assert_array_equal(back.unknown, floor.unknown)
    # Bottom row first on the wire, as map_server sends it: data[0] is the lower-left cell.
    data = np.frombuffer(msg.data, np.int8).reshape(floor.shape)
    np.testing.assert_array_equal(data[0] == 100, floor.occupancy[-1] & ~floor.unknown[-1])


def test_bad_startup_parameters_are_refused() -> None:
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=_domain())
    try:
        with pytest.raises(ValueError, match="algorithm must be one of: .*got 'teleport'"):
            ros.PlannerNode(context=context, parameter_overrides=[Parameter("algorithm", value="teleport")])
    finally:
        context.try_shutdown()


def _readme_client() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("## On a ROS 2 robot", 1)[1]
    (code,) = re.findall(r"```py\n(.*?)```", section, flags=re.S)[:1]
    return code


def test_ros_planner_command_answers_another_process(floor, tmp_path: Path) -> None:
    """`rmbcore ros-planner --map` as its own process; this test and the README's client call it."""
    domain = _domain()
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "PYTHONUNBUFFERED": "1"}
    yaml_path = maps.example_ros_map(tmp_path / "floor")
    proc = subprocess.Popen(
        [sys.executable, "-m", "rmbcore", "ros-planner", "--map", str(yaml_path),
         "--ros-args", "-p", "robot_radius:=0.15", "-p", "algorithm:=astar", "-p", "exact_goal:=false"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        client = Graph(domain, planner=False)
        try:
            client.wait_log(r"map 90 x 60 cells at 0.05 m in frame 'map'")  # the --map file
            start, goal = (-0.6, 2.0), (3.0, 1.0)
            path = client.request(start, goal)
            grid = rmbcore.inflate(floor, 0.15)
            cells = check_path(path, floor, grid)
            s, t = rmbcore.world_to_cell(floor, start), rmbcore.world_to_cell(floor, goal)
            assert (tuple(cells[0]), tuple(cells[-1])) == (s, t)
            expected = rmbcore.plan(floor, s, t, robot_radius=0.15, algorithm="astar")
            assert math.isclose(length_m(path) / floor.resolution, expected.cost, rel_tol=1e-9)
            # The README's Python client, run as a third process.
            script = tmp_path / "client.py"
            script.write_text(_readme_client())
            run = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                                 timeout=TIMEOUT * 2)
            assert run.returncode == 0, run.stdout + run.stderr
            assert re.search(r"^\d+ poses, \d+\.\d+ m$", run.stdout.strip()), run.stdout
            # A map on the topic replaces the file's: the wall between the rooms closed, no path.
            closed = floor.occupancy.copy()
            closed[:, rmbcore.world_to_cell(floor, (1.25, 1.0))[1]] = True
            client.map_publisher.publish(ros.occupancy_grid_message(
                rmbcore.GridMap(closed, floor.resolution, floor.origin, unknown=floor.unknown)))
            client.wait_log(r"map 90 x 60 cells")
            assert len(client.request(start, goal).poses) == 0
            client.wait_log(r"no path from start cell", level=Log.WARN)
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


def test_costmap_parameters_plan_over_inflation_costs(graph_factory) -> None:
    # A corridor 2 m wide with a wall along its middle third: the occupancy-only
    # path hugs the wall's end, the costmap path keeps away from it.
    occ = np.zeros((40, 80), bool)
    occ[0, :] = occ[-1, :] = True
    occ[:26, 40] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.05)
    g = graph_factory()
    g.publish_map(gridmap)
    start, goal = (0.5, 1.0), (3.5, 1.0)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)
    (ok,) = g.set_parameters(algorithm="astar")
    assert ok.successful
    plain = g.request(start, goal)
    results = g.set_parameters(costmap=True, inflation_radius=0.4, cost_scaling_factor=5.0)
    assert all(r.successful for r in results), [r.reason for r in results]
    weighted = g.request(start, goal)
    # The same plan as rmbcore over the same costmap.
    codes = rmbcore.costmap(gridmap, inflation_radius=0.4, cost_scaling_factor=5.0)
    grid, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=2.0)
    want = rmbcore.plan(grid, s, t, algorithm="astar", costs=costs)
    assert want.found
    cells = check_path(weighted, gridmap, grid)
    assert math.isclose(length_m(weighted) / gridmap.resolution, want.cost, rel_tol=1e-9)
    assert cells[0].tolist() == list(s) and cells[-1].tolist() == list(t)
    # Longer in metres, farther from the wall's end.
    assert length_m(weighted) > length_m(plain)
    wall_end = np.array(rmbcore.cell_to_world(gridmap, (25, 40)))
    clearance = lambda msg: np.hypot(*(_xy(msg) - wall_end).T).min()  # noqa: E731
    assert clearance(weighted) > clearance(plain)
    # jps cannot plan over costs: refused with the reason, the old value kept.
    (refused,) = g.set_parameters(algorithm="jps")
    assert not refused.successful and "uniform costs" in refused.reason


_BURST_CLIENTS = r'''
import os, sys, threading
import rclpy
from nav_msgs.srv import GetPlan
from rclpy.executors import MultiThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

clients_n, per_client, deadline = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
goals = [tuple(map(float, g.split(","))) for g in sys.argv[4:]]
rclpy.init()
nodes = [rclpy.create_node(f"burst_client_{i}") for i in range(clients_n)]
# Each client holds every reply it waits for (keep-all): what is measured is the node's side.
qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
clients = [n.create_client(GetPlan, "make_plan", qos_profile=qos) for n in nodes]
executor = MultiThreadedExecutor(num_threads=4)
for n in nodes:
    executor.add_node(n)
threading.Thread(target=executor.spin, daemon=True).start()
assert all(c.wait_for_service(timeout_sec=deadline) for c in clients)
lock, done, answers = threading.Lock(), threading.Event(), []
total = clients_n * per_client

def on_answer(future, i, k):
    with lock:
        answers.append((i, k, len(future.result().plan.poses)))
        if len(answers) == total:
            done.set()

futures = []
for k in range(per_client):  # all sent before any answer is read
    for i, client in enumerate(clients):
        req = GetPlan.Request()
        goal = goals[(i + k) % len(goals)]
        for pose, (x, y) in ((req.start, (0.25, 0.25)), (req.goal, goal)):
            pose.header.frame_id, pose.pose.position.x, pose.pose.position.y = "map", x, y
        future = client.call_async(req)
        future.add_done_callback(lambda f, i=i, k=k: on_answer(f, i, k))
        futures.append(future)
done.wait(deadline)
with lock:
    for i, k, poses in sorted(answers):
        print(i, k, poses, flush=True)
os._exit(0)
'''


def test_a_burst_of_100_requests_from_10_clients_is_answered_in_full(graph_factory, tmp_path: Path) -> None:
    """Every request of a burst is answered (the service's queue keeps them all, not the last 10)."""
    occ = np.zeros((40, 80), bool)
    occ[5:, 40] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.25)
    g = graph_factory(algorithm="astar")
    g.publish_map(gridmap)
    goals = [(19.75, 0.25), (19.75, 9.75), (10.25, 0.25), (5.0, 5.0)]
    want = [len(rmbcore.plan(occ, rmbcore.world_to_cell(gridmap, (0.25, 0.25)), rmbcore.world_to_cell(gridmap, goal),
                             algorithm="astar").path) for goal in goals]
    script = tmp_path / "burst.py"
    script.write_text(_BURST_CLIENTS)
    env = {**os.environ, "ROS_DOMAIN_ID": str(g.domain_id)}
    run = subprocess.run([sys.executable, str(script), "10", "10", str(TIMEOUT), *(f"{x},{y}" for x, y in goals)],
                         env=env, capture_output=True, text=True, timeout=TIMEOUT * 3)
    assert run.returncode == 0, run.stdout + run.stderr
    answers = [tuple(map(int, line.split())) for line in run.stdout.split("\n") if line.strip()]
    assert len(answers) == 100, f"{len(answers)} of 100 answered:\n{run.stderr[-2000:]}"
    assert {(i, k) for i, k, _ in answers} == {(i, k) for i in range(10) for k in range(10)}
    for i, k, poses in answers:  # each the answer to its own request
        assert poses == want[(i + k) % len(goals)], (i, k, poses)


# --------------------------------------------------------------------------------------------
# Lifecycle, nav2's costmap, NavFn's semantics, bounds, QoS, parameter batches
# --------------------------------------------------------------------------------------------


def test_lifecycle_serves_only_while_active(graph_factory) -> None:
    occ = np.zeros((20, 40), bool)
    gridmap = rmbcore.GridMap(occ, resolution=0.25)
    start, goal = (0.125, 0.125), (9.875, 0.125)
    g = graph_factory(wait=False, autostart=False, algorithm="astar")
    assert _lifecycle_state(g) == "unconfigured"
    assert not g.client.service_is_ready()  # no make_plan before configure
    assert _change_state(g, "configure")
    assert _lifecycle_state(g) == "inactive"
    assert g.client.wait_for_service(timeout_sec=TIMEOUT)
    g.publish_map(gridmap)  # subscribed on configure
    assert len(g.request(start, goal).poses) == 0
    g.wait_log(r"rmb_planner is not active \(lifecycle state inactive\): request refused", level=Log.WARN)
    assert _change_state(g, "activate")
    assert _lifecycle_state(g) == "active"
    path = g.request(start, goal)
    assert math.isclose(length_m(path) / 0.25, 39.0, rel_tol=1e-9)
    assert g.wait_plan_topic(1).poses  # the lifecycle publisher publishes while active
    assert _change_state(g, "deactivate")
    assert len(g.request(start, goal).poses) == 0
    g.wait_log(r"not active \(lifecycle state inactive\)")
    assert _change_state(g, "cleanup")
    assert _lifecycle_state(g) == "unconfigured"
    assert g.planner._state is None  # the map is freed
    count = g.planner.maps_received
    assert _change_state(g, "configure") and _change_state(g, "activate")
    assert g.planner.wait_for_map(count + 1, TIMEOUT)  # subscribed again: the transient-local map comes back
    assert len(g.request(start, goal).poses) == 40


def test_private_names_and_legacy_names_off(graph_factory) -> None:
    gridmap = rmbcore.GridMap(np.zeros((10, 10), bool), resolution=1.0)
    g = graph_factory(wait=False, legacy_names=False)
    private = g.client_node.create_client(GetPlan, "/rmb_planner/make_plan")
    assert private.wait_for_service(timeout_sec=TIMEOUT)
    g.publish_map(gridmap)
    req = GetPlan.Request()
    req.start, req.goal = _pose((0.5, 0.5)), _pose((9.5, 0.5))
    assert len(g.call(private, req).plan.poses) > 0
    names = dict(g.client_node.get_service_names_and_types_by_node("rmb_planner", "/"))
    assert "/rmb_planner/make_plan" in names and "/make_plan" not in names


def test_costmap_topic_plans_on_nav2s_costmap_as_rmbcore_plan(graph_factory) -> None:
    occ = np.zeros((40, 80), bool)
    occ[0, :] = occ[-1, :] = True
    occ[:26, 40] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.05, origin=(-1.0, 2.0, 0.0))
    codes = np.array(rmbcore.costmap(gridmap, inscribed_radius=0.1, inflation_radius=0.5,
                                     cost_scaling_factor=5.0).values)
    codes[30:33, 10:13] = 255  # an unknown patch
    values = nav2_costmap_values(codes)
    msg = ros.occupancy_grid_message(gridmap)
    import array as _array

    data = _array.array("b")
    data.frombytes(np.ascontiguousarray(values[::-1]).tobytes())  # bottom row first, as on the wire
    msg.data = data
    g = graph_factory(costmap_topic="global_costmap/costmap", algorithm="astar", cost_travel_multiplier=3.0)
    pub = g.client_node.create_publisher(OccupancyGrid, "global_costmap/costmap", ros.MAP_QOS)
    count = g.planner.maps_received
    pub.publish(msg)
    assert g.planner.wait_for_map(count + 1, TIMEOUT)
    g.wait_log(r"costmap 80 x 40 cells")
    start, goal = (-0.5, 3.0), (2.5, 3.0)
    path = g.request(start, goal)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)
    read_back = np.array([[0]], np.uint8)
    read_back = ros.costs_from_costmap_values(values)
    grid, costs = rmbcore.traversal_costs(read_back, cost_travel_multiplier=3.0, unknown=252)  # allow_unknown
    want = rmbcore.plan(grid, s, t, algorithm="astar", costs=costs)
    assert want.found
    cells = check_path(path, gridmap, grid)
    np.testing.assert_array_equal(cells, want.path)
    # The same plan as over the original codes wherever they publish as their own value.
    assert (np.abs(read_back.astype(int) - codes.astype(int)) <= 3).all()
    # allow_unknown:=false blocks the unknown patch: a goal there is refused.
    assert g.set_parameters(allow_unknown=False)[0].successful
    assert len(g.request(start, tuple(rmbcore.cell_to_world(gridmap, (31, 11)))).poses) == 0
    g.wait_log(r"goal .* is unknown")


def test_tolerance_reaches_the_nearest_reachable_cell(graph_factory) -> None:
    from scipy import ndimage

    occ = np.zeros((40, 40), bool)
    occ[10, 10:21] = occ[20, 10:21] = True
    occ[10:21, 10] = occ[10:21, 20] = True  # a closed box; (15, 15) is free inside it
    gridmap = rmbcore.GridMap(occ, resolution=0.1)
    g = graph_factory(algorithm="astar")
    g.publish_map(gridmap)
    start = (0.25, 0.25)
    goal = tuple(rmbcore.cell_to_world(gridmap, (15, 15)) + (0.02, -0.01))
    assert len(g.request(start, goal).poses) == 0  # no tolerance: no path
    g.wait_log(r"no path from start cell")
    # Oracle: the free cells connected to the start (scipy's labelling), nearest to the goal point.
    labels, _ = ndimage.label(~occ)
    s = rmbcore.world_to_cell(gridmap, start)
    reachable = np.argwhere(labels == labels[s])
    d = np.hypot(*(rmbcore.cell_to_world(gridmap, reachable) - goal).T)
    nearest = tuple(reachable[np.argmin(d)])
    assert len(g.request(start, goal, tolerance=d.min() - 0.02).poses) == 0
    g.wait_log(r"no free cell is within tolerance .* that is reachable")
    path = g.request(start, goal, tolerance=d.min() + 0.02)
    cells = check_path(path, gridmap, occ)
    assert tuple(cells[-1]) == nearest
    g.wait_log(r"not reachable: planning to cell")
    # The tolerance parameter applies when the request gives none.
    assert g.set_parameters(tolerance=float(d.min() + 0.02))[0].successful
    assert tuple(check_path(g.request(start, goal), gridmap, occ)[-1]) == nearest


def test_start_in_the_inflated_zone_leaves_it_with_clear_start(graph_factory) -> None:
    occ = np.zeros((30, 60), bool)
    occ[:, 30] = True
    occ[6:24, 30] = False  # a door, open for the robot too
    gridmap = rmbcore.GridMap(occ, resolution=0.1)
    g = graph_factory(algorithm="astar", robot_radius=0.3)
    g.publish_map(gridmap)
    start, goal = (2.85, 0.45), (5.5, 1.5)  # 0.2 m left of the wall: inflated, not an obstacle
    assert len(g.request(start, goal).poses) == 0
    g.wait_log(r"start .* is within robot_radius 0.3 m of an obstacle \[START_OCCUPIED\]")
    assert g.set_parameters(clear_start=True, path_poses="cells")[0].successful
    path = g.request(start, goal)
    cells = rmbcore.world_to_cell(gridmap, _xy(path))
    inflated = rmbcore.inflate(gridmap, 0.3)
    s = rmbcore.world_to_cell(gridmap, start)
    assert tuple(cells[0]) == s and tuple(cells[-1]) == rmbcore.world_to_cell(gridmap, goal)
    assert not occ[cells[:, 0], cells[:, 1]].any()  # never on an obstacle
    free_from = int(np.argmax(~inflated[cells[:, 0], cells[:, 1]]))
    assert free_from > 0 and not inflated[cells[free_from:, 0], cells[free_from:, 1]].any()  # out, then free
    assert np.abs(np.diff(cells, axis=0)).max() == 1  # one move at a time
    # The way out is a shortest one: as many moves as the nearest free cell is away (Chebyshev, 8-connected).
    free = np.argwhere(~inflated)
    assert free_from == np.abs(free - s).max(axis=1).min()
    g.wait_log(r"leaving it through")
    # On an obstacle there is no way out.
    assert len(g.request((3.05, 2.5), goal).poses) == 0
    g.wait_log(r"start .* is an obstacle")


def test_search_bounds_give_timeout(graph_factory) -> None:
    gridmap = rmbcore.GridMap(np.zeros((200, 200), bool), resolution=0.1)
    g = graph_factory(algorithm="astar", max_iterations=50)
    g.publish_map(gridmap)
    start, goal = (0.05, 0.05), (19.95, 19.95)
    assert len(g.request(start, goal).poses) == 0
    g.wait_log(r"within max_iterations \(expansion_limit\) \[TIMEOUT\]")
    assert g.set_parameters(max_iterations=0, max_planning_time=1e-9)[0].successful
    assert len(g.request(start, goal).poses) == 0
    g.wait_log(r"within max_planning_time \(time_limit\) \[TIMEOUT\]")
    assert g.set_parameters(max_planning_time=0.0)[0].successful
    want = rmbcore.plan(gridmap, rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal),
                        algorithm="astar")
    assert len(g.request(start, goal).poses) == len(want.path)  # unbounded again
    (bad,) = g.set_parameters(max_iterations=-1)
    assert not bad.successful


def test_exact_ends(graph_factory) -> None:
    gridmap = rmbcore.GridMap(np.zeros((20, 20), bool), resolution=0.1)
    g = graph_factory(algorithm="astar", exact_ends=True)
    g.publish_map(gridmap)
    start, goal = (0.03, 0.07), (1.51, 1.02)
    xy = _xy(g.request(start, goal, goal_yaw=0.5))
    np.testing.assert_allclose(xy[0], start)
    np.testing.assert_allclose(xy[-1], goal)
    # Between the ends, the cells' centres of the plan.
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)
    want = rmbcore.plan(gridmap, s, t, algorithm="astar").path
    np.testing.assert_allclose(xy[1:-1], rmbcore.cell_to_world(gridmap, want[1:-1]))


def test_volatile_map_publisher(graph_factory) -> None:
    from rclpy.qos import DurabilityPolicy as D
    from rclpy.qos import HistoryPolicy, QoSProfile

    gridmap = rmbcore.GridMap(np.zeros((10, 10), bool), resolution=1.0)
    g = graph_factory(map_qos="volatile")
    volatile = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, durability=D.VOLATILE)
    pub = g.client_node.create_publisher(OccupancyGrid, "map", volatile)
    msg = ros.occupancy_grid_message(gridmap)
    deadline = TIMEOUT
    # A volatile sample reaches only subscribers already matched: publish until one is taken in.
    import time as _time

    t0 = _time.monotonic()
    while g.planner.maps_received == 0 and _time.monotonic() - t0 < deadline:
        pub.publish(msg)
        g.planner.wait_for_map(1, 0.2)
    assert g.planner.maps_received >= 1
    assert len(g.request((0.5, 0.5), (9.5, 9.5)).poses) > 0


def test_one_rebuild_per_parameter_batch(graph_factory) -> None:
    occ = np.zeros((60, 60), bool)
    occ[30, :50] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.05)
    g = graph_factory(algorithm="astar")
    g.publish_map(gridmap)
    builds = g.planner.map_builds
    results = g.set_parameters(costmap=True, robot_radius=0.1, inflation_radius=0.3)
    assert all(r.successful for r in results)
    start, goal = (0.3, 0.3), (0.3, 2.7)
    path = g.request(start, goal)  # waits for the rebuild
    assert g.planner.map_builds == builds + 1
    codes = rmbcore.costmap(gridmap, inscribed_radius=0.1, inflation_radius=0.3, cost_scaling_factor=10.0)
    grid, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=2.0)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)
    np.testing.assert_array_equal(check_path(path, gridmap, grid), rmbcore.plan(grid, s, t, algorithm="astar",
                                                                                 costs=costs).path)
    # Search-only parameters rebuild nothing.
    assert g.set_parameters(heuristic="octile", n=5)[0].successful
    g.request(start, goal)
    assert g.planner.map_builds == builds + 1


def test_deactivate_cancels_the_make_plan_in_progress(graph_factory, monkeypatch) -> None:
    """Deactivating ends the search in progress cancelled; activated again, the node plans."""
    searches: list = []
    started, release = hold_plans(monkeypatch, searches)
    g = graph_factory(algorithm="astar")
    g.publish_map(rmbcore.GridMap(np.zeros((400, 400), bool), resolution=0.05))
    req = GetPlan.Request()
    req.start, req.goal = _pose((0.025, 0.025)), _pose((19.975, 19.975))
    done = threading.Event()
    future = g.client.call_async(req)
    future.add_done_callback(lambda _: done.set())
    assert started.wait(TIMEOUT)
    assert _change_state(g, "deactivate")
    release.set()
    assert done.wait(TIMEOUT)
    assert len(future.result().plan.poses) == 0
    g.wait_log(r"make_plan: search cancelled \[UNKNOWN\]")
    assert [r.status for r in searches] == ["cancelled"]
    assert _change_state(g, "activate")
    assert len(g.request((0.025, 0.025), (19.975, 19.975)).poses) > 1
    assert [r.status for r in searches] == ["cancelled", "found"]


def test_cancel_searches_stops_a_make_plan_in_progress(graph_factory, monkeypatch) -> None:
    """What a signal does to the node (main() calls cancel_searches): the plan in progress is cancelled."""
    searches: list = []
    started, release = hold_plans(monkeypatch, searches)
    g = graph_factory(algorithm="astar")
    g.publish_map(rmbcore.GridMap(np.zeros((400, 400), bool), resolution=0.05))
    req = GetPlan.Request()
    req.start, req.goal = _pose((0.025, 0.025)), _pose((19.975, 19.975))
    done = threading.Event()
    future = g.client.call_async(req)
    future.add_done_callback(lambda _: done.set())
    assert started.wait(TIMEOUT)
    assert g.planner.cancel_searches() == 1
    release.set()
    assert done.wait(TIMEOUT)
    assert len(future.result().plan.poses) == 0
    g.wait_log(r"make_plan: search cancelled \[UNKNOWN\]")
    assert [r.status for r in searches] == ["cancelled"]


def test_a_costmap_arriving_during_a_plan_gets_a_new_planner_instead_of_waiting(graph_factory, monkeypatch) -> None:
    searches: list = []
    started, release = hold_plans(monkeypatch, searches)
    g = graph_factory(costmap_topic="global_costmap/costmap", algorithm="astar")
    pub = g.client_node.create_publisher(OccupancyGrid, "global_costmap/costmap", ros.MAP_QOS)
    gridmap = rmbcore.GridMap(np.zeros((40, 40), bool), resolution=0.05)
    codes = np.zeros((40, 40), np.uint8)

    def publish():
        count = g.planner.maps_received
        pub.publish(_costmap_message(gridmap, codes))
        assert g.planner.wait_for_map(count + 1, TIMEOUT)

    publish()
    assert g.planner.planner_builds == 1
    req = GetPlan.Request()
    req.start, req.goal = _pose((0.025, 0.025)), _pose((1.975, 1.975))
    done = threading.Event()
    future = g.client.call_async(req)
    future.add_done_callback(lambda _: done.set())
    assert started.wait(TIMEOUT)
    publish()  # taken in while the plan is held: the Planner in use is left alone
    assert g.planner.planner_builds == 2
    release.set()
    assert done.wait(TIMEOUT) and len(future.result().plan.poses) > 0
    publish()  # nothing running now: the same shape goes into the Planner in place
    assert g.planner.planner_builds == 2


def test_the_params_file_example_starts_the_node_as_planner_server() -> None:
    import yaml

    path = ROOT / "docs" / "ros" / "rmb_planner.yaml"
    params = yaml.safe_load(path.read_text())["planner_server"]["ros__parameters"]
    names = {p.name for p in ros.PARAMETERS} | set(params.get("planner_plugins", []))
    assert set(params) <= names, set(params) - names
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=_domain(),
               args=["rmbcore", "--ros-args", "-r", "__node:=planner_server", "--params-file", str(path)])
    try:
        node = ros.PlannerNode(context=context)
        try:
            assert node.get_name() == "planner_server"
            for name, value in params.items():
                if isinstance(value, dict):  # a planner_plugins entry: NAME.field
                    for field, v in value.items():
                        assert node.get_parameter(f"{name}.{field}").value == v, (name, field)
                else:
                    assert node.get_parameter(name).value == value, name
            assert not node.active  # autostart: false, waiting for the lifecycle manager
            node.trigger_configure()
            node.trigger_activate()
            assert node.active
            assert node.resolve_topic_name("~/plan") == "/planner_server/plan"
        finally:
            node.destroy_node()
    finally:
        context.try_shutdown()


def test_occupied_thresh_reads_the_map_as_nav2s_static_layer(graph_factory) -> None:
    import array as _array

    gridmap = rmbcore.GridMap(np.zeros((10, 30), bool), resolution=0.5)
    msg = ros.occupancy_grid_message(gridmap)
    values = np.zeros((10, 30), np.int8)
    values[:, 15] = 70  # a wall of 70s: blocked at map_server's 0.65, free where only 100 is lethal
    data = _array.array("b")
    data.frombytes(values.tobytes())
    msg.data = data
    g = graph_factory(algorithm="astar")
    count = g.planner.maps_received
    g.map_publisher.publish(msg)
    assert g.planner.wait_for_map(count + 1, TIMEOUT)
    start, goal = (0.25, 2.25), (14.75, 2.25)
    assert len(g.request(start, goal).poses) == 0
    g.wait_log(r"no path from start cell")
    assert g.set_parameters(occupied_thresh=1.0)[0].successful
    path = g.request(start, goal)
    assert math.isclose(length_m(path) / 0.5, 29.0, rel_tol=1e-9)  # straight through


def test_trinary_costmap_false_plans_over_the_map_values_as_costs(graph_factory) -> None:
    import array as _array

    values = np.zeros((30, 60), np.int8)
    values[3:27, 25:35] = 60  # a costly band: free in trinary mode (below 65), cost 1 + m * 152 / 252 otherwise
    values[3:27, 24] = 99     # inscribed in nav2's reading: blocked when not trinary
    values[10, 40] = -1
    gridmap = rmbcore.GridMap(np.zeros((30, 60), bool), resolution=0.5)
    msg = ros.occupancy_grid_message(gridmap)
    data = _array.array("b")
    data.frombytes(np.ascontiguousarray(values[::-1]).tobytes())  # bottom row first
    msg.data = data
    g = graph_factory(algorithm="astar", occupied_thresh=1.0, cost_travel_multiplier=10.0)
    count = g.planner.maps_received
    g.map_publisher.publish(msg)
    assert g.planner.wait_for_map(count + 1, TIMEOUT)
    start, goal = (0.25, 7.25), (29.75, 7.25)
    s, t = rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal)
    straight = g.request(start, goal)  # trinary: 60 and 99 are free (below 100), the straight row
    assert math.isclose(length_m(straight) / 0.5, 59.0, rel_tol=1e-9)
    assert g.set_parameters(trinary_costmap=False)[0].successful
    path = g.request(start, goal)
    codes = np.array([[nav2_static_layer(int(v)) for v in row] for row in values.view(np.uint8)], np.uint8)
    grid, costs = rmbcore.traversal_costs(codes, cost_travel_multiplier=10.0)  # unknown:=blocked
    want = rmbcore.plan(grid, s, t, algorithm="astar", costs=costs)
    assert want.found
    np.testing.assert_array_equal(check_path(path, gridmap, grid), want.path)
    assert length_m(path) > length_m(straight)  # round the band, not through it
    # A goal on the unknown cell is blocked (unknown:=blocked, nav2's track_unknown_space).
    assert len(g.request(start, tuple(rmbcore.cell_to_world(gridmap, (10, 40)))).poses) == 0
    g.wait_log(r"goal .* is unknown")


def test_smoothing_over_costs_keeps_the_planned_clearance(graph_factory) -> None:
    from scipy import ndimage

    # The corridor of the costmap test: the costmap path keeps off the wall's end; a plain
    # line-of-sight shortcut would cut the corner back towards it.
    occ = np.zeros((40, 80), bool)
    occ[0, :] = occ[-1, :] = True
    occ[:26, 40] = True
    gridmap = rmbcore.GridMap(occ, resolution=0.05)
    g = graph_factory(algorithm="astar", costmap=True, inflation_radius=0.6, cost_scaling_factor=3.0)
    g.publish_map(gridmap)
    start, goal = (0.5, 1.0), (3.5, 1.0)
    planned = g.request(start, goal)
    assert g.set_parameters(smooth=True)[0].successful
    smoothed = g.request(start, goal)
    codes = rmbcore.costmap(gridmap, inflation_radius=0.6, cost_scaling_factor=3.0)
    grid, _ = rmbcore.traversal_costs(codes)
    distance = ndimage.distance_transform_edt(~occ)  # the oracle: scipy's exact distance to the obstacles

    def clearance(msg) -> float:
        xy = _xy(msg)
        dense = np.concatenate([np.linspace(a, b, 50) for a, b in zip(xy[:-1], xy[1:])])  # along each segment
        cells = rmbcore.world_to_cell(gridmap, dense)
        return float(distance[cells[:, 0], cells[:, 1]].min())

    check_path(smoothed, gridmap, grid)
    assert len(smoothed.poses) < len(planned.poses)
    assert length_m(smoothed) <= length_m(planned) + 1e-9
    assert clearance(smoothed) >= clearance(planned) - 1e-9
    # rmbcore.smooth alone on the same path comes nearer the wall: what the node avoids.
    cells = rmbcore.world_to_cell(gridmap, _xy(planned))
    plain = rmbcore.smooth(cells, grid)
    plain_xy = rmbcore.cell_to_world(gridmap, plain)
    dense = np.concatenate([np.linspace(a, b, 50) for a, b in zip(plain_xy[:-1], plain_xy[1:])])
    near = rmbcore.world_to_cell(gridmap, dense)
    assert distance[near[:, 0], near[:, 1]].min() < clearance(planned)


def test_topic_parameters_are_checked_with_ros_name_rules_at_runtime(graph_factory) -> None:
    """A topic name ROS refuses is refused when set, naming the parameter and ROS's reason; the node stays up."""
    g = graph_factory()
    floor_map = rmbcore.GridMap(np.zeros((20, 20), bool), resolution=0.1)
    g.publish_map(floor_map)
    for name in ("costmap_topic", "pose_topic"):
        for bad in ("1bad", "a b", "x//y"):
            (result,) = g.set_parameters(**{name: bad})
            assert not result.successful, (name, bad)
            assert result.reason.startswith(f"{name} must be a topic name ROS accepts, got {bad!r}: "), result.reason
    (result,) = g.set_parameters(costmap_topic="1bad")
    assert "must not start with a number" in result.reason
    assert g.planner.get_parameter("costmap_topic").value == ""  # the old value kept
    assert len(g.request((0.05, 0.05), (1.95, 1.95)).poses) > 1  # still answering, on the same map
    (result,) = g.set_parameters(pose_topic="~/robot_pose")  # a name ROS accepts is taken
    assert result.successful and g.planner.get_parameter("pose_topic").value == "~/robot_pose"
    assert len(g.request((0.05, 0.05), (1.95, 1.95)).poses) > 1


def test_a_bad_topic_at_start_up_names_the_parameter_and_the_reason() -> None:
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=_domain())
    try:
        with pytest.raises(ValueError, match=r"bad parameters: costmap_topic must be a topic name ROS accepts, "
                                             r"got '1bad': .*must not start with a number"):
            ros.PlannerNode(context=context, parameter_overrides=[Parameter("costmap_topic", value="1bad")])
    finally:
        context.try_shutdown()
    # The command exits 2 with the parameter and the reason (it stayed up, unconfigured, printing neither).
    env = {**os.environ, "ROS_DOMAIN_ID": str(_domain())}
    run = subprocess.run([sys.executable, "-m", "rmbcore", "ros-planner", "--ros-args", "-p", "costmap_topic:=1bad"],
                         env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert run.returncode == 2, run.stdout + run.stderr
    assert "costmap_topic must be a topic name ROS accepts, got '1bad'" in run.stderr, run.stderr


def test_shutdown_answers_the_request_in_flight_before_its_service_goes(graph_factory, monkeypatch) -> None:
    """A lifecycle shutdown while make_plan plans: the client gets its (cancelled) answer, the executor spins on."""
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState

    searches: list = []
    started, release = hold_plans(monkeypatch, searches)
    g = graph_factory(algorithm="astar")
    g.publish_map(rmbcore.GridMap(np.zeros((400, 400), bool), resolution=0.05))
    req = GetPlan.Request()
    req.start, req.goal = _pose((0.025, 0.025)), _pose((19.975, 19.975))
    answered = threading.Event()
    future = g.client.call_async(req)
    future.add_done_callback(lambda _: answered.set())
    assert started.wait(TIMEOUT)
    lifecycle = g.client_node.create_client(ChangeState, "/rmb_planner/change_state")
    assert lifecycle.wait_for_service(timeout_sec=TIMEOUT)
    change = ChangeState.Request()
    change.transition.id = Transition.TRANSITION_ACTIVE_SHUTDOWN
    shut = threading.Event()
    shutdown = lifecycle.call_async(change)
    shutdown.add_done_callback(lambda _: shut.set())
    deadline = time.monotonic() + TIMEOUT
    while not g.planner._stopping and time.monotonic() < deadline:  # the shutdown has cancelled the search
        time.sleep(0.005)
    release.set()
    assert answered.wait(TIMEOUT), "the request in flight got no answer"
    assert len(future.result().plan.poses) == 0
    g.wait_log(r"make_plan: search cancelled \[UNKNOWN\]")
    assert shut.wait(TIMEOUT) and shutdown.result().success
    assert [r.status for r in searches] == ["cancelled"]
    assert _lifecycle_state(g) == "finalized"  # the executor still spins and answers
    assert g._thread.is_alive()
    assert not g.client.service_is_ready() or not g.client.wait_for_service(timeout_sec=0.5)


def test_costmap_updates_windows_go_into_the_planner_and_a_misfit_waits_for_the_next_full_costmap(
        graph_factory, grid_updates, monkeypatch) -> None:
    """nav2's costmap publisher: one full costmap, then OccupancyGridUpdate windows on <topic>_updates. A window
    closing a door changes the next plans (as rmbcore.plan over the updated codes), with no new Planner; a
    window that does not fit is refused with a warning, and so are the next ones until a full costmap."""
    from rmbcore.ros import intake as ros_intake

    monkeypatch.setattr(ros_intake, "OccupancyGridUpdate", grid_updates)
    occ = np.zeros((40, 60), bool)
    occ[:, 30] = True
    occ[18:22, 30] = False  # a door in the wall
    gridmap = rmbcore.GridMap(occ, resolution=0.1)
    codes = np.where(occ, 254, 0).astype(np.uint8)
    g = graph_factory(costmap_topic="costmap", algorithm="astar", cost_travel_multiplier=3.0)
    pub = g.client_node.create_publisher(OccupancyGrid, "costmap", ros.MAP_QOS)
    updates = g.client_node.create_publisher(grid_updates, "costmap_updates", ros.MAP_QOS)

    def publish_full(c):
        count = g.planner.maps_received
        pub.publish(_costmap_message(gridmap, c))
        assert g.planner.wait_for_map(count + 1, TIMEOUT)

    def send(x, y, window_codes):
        msg = grid_updates()
        msg.header.frame_id = "map"
        msg.x, msg.y = x, y
        msg.height, msg.width = window_codes.shape
        msg.data = np.ascontiguousarray(nav2_costmap_values(window_codes)[::-1]).tobytes()
        done = g.planner.updates_applied + g.planner.updates_refused
        waited = 0.0
        while g.planner.updates_applied + g.planner.updates_refused == done:  # once matched, it arrives
            assert waited < TIMEOUT, "the update was not taken in"
            updates.publish(msg)
            g.planner.wait_for(lambda: g.planner.updates_applied + g.planner.updates_refused > done, 0.2)
            waited += 0.2

    def planned(c, start, goal):
        grid, costs = rmbcore.traversal_costs(c, cost_travel_multiplier=3.0, unknown=252)
        want = rmbcore.plan(grid, rmbcore.world_to_cell(gridmap, start), rmbcore.world_to_cell(gridmap, goal),
                            algorithm="astar", costs=costs)
        path = g.request(start, goal)
        if not want.found:
            return len(path.poses) == 0
        return np.array_equal(check_path(path, gridmap, grid), want.path)

    start, goal = (1.05, 2.05), (5.05, 2.05)
    publish_full(codes)
    builds = g.planner.planner_builds
    assert planned(codes, start, goal) and len(g.request(start, goal).poses) > 1
    # Close the door: a window of rows 18..21 (map y 18..21 counted from the bottom), columns 29..31.
    closed = codes.copy()
    closed[18:22, 29:32] = 254
    send(29, 40 - 22, closed[18:22, 29:32])
    assert g.planner.updates_applied == 1
    assert planned(closed, start, goal) and len(g.request(start, goal).poses) == 0  # no way through now
    assert g.planner.planner_builds == builds  # the window went into the same Planner
    # A window beyond the costmap: refused, named; the next good one is refused too, until a full costmap.
    send(55, 0, np.zeros((3, 10), np.uint8))
    g.wait_log(r"costmap update refused \(the window x 55..64, y 0..2 does not fit the costmap of 60 x 40 cells\)")
    opened = codes.copy()
    send(29, 40 - 22, opened[18:22, 29:32])
    g.wait_log(r"costmap update refused: awaiting the next full costmap on /costmap")
    assert len(g.request(start, goal).poses) == 0  # still closed
    publish_full(codes)
    send(29, 40 - 22, closed[18:22, 29:32])
    assert g.planner.updates_applied == 2 and len(g.request(start, goal).poses) == 0
    send(29, 40 - 22, opened[18:22, 29:32])
    assert g.planner.updates_applied == 3 and planned(opened, start, goal)


def test_the_bond_heartbeats_while_active_as_nav2s_lifecycle_nodes(graph_factory, bond_status, monkeypatch) -> None:
    """bond/msg/Status on bond with the node's name as id, every bond_heartbeat_period while active; a last
    status with active false on deactivate, then silence; none with bond_heartbeat_period 0."""
    from rmbcore.ros import bond

    monkeypatch.setattr(bond, "Status", bond_status)
    g = graph_factory(autostart=False, wait=False, bond_heartbeat_period=0.05)
    heard: list = []
    cv = threading.Condition()

    def on_status(msg):
        with cv:
            heard.append(msg)
            cv.notify_all()

    g.client_node.create_subscription(bond_status, "bond", on_status, 10)
    assert _change_state(g, "configure")
    assert not heard  # configured, not active: no bond yet
    assert _change_state(g, "activate")
    with cv:
        assert cv.wait_for(lambda: sum(m.active for m in heard) >= 5, TIMEOUT), "no heartbeats"
    first = heard[0]
    assert first.id == "rmb_planner" and first.active and first.heartbeat_timeout == 4.0
    assert math.isclose(first.heartbeat_period, 0.05, rel_tol=1e-6)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in heard]
    assert stamps == sorted(stamps) and len({m.instance_id for m in heard}) == 1
    assert _change_state(g, "deactivate")
    with cv:
        assert cv.wait_for(lambda: any(not m.active for m in heard), TIMEOUT), "no closing status"
        n = len(heard)
    assert not heard[-1].active
    # After it, silence: a heartbeat would come within 0.05 s; the planner's own map wait is the clock here.
    g.planner.wait_for_map(10**9, 0.5)
    assert len(heard) == n


def test_make_plan_ends_on_the_exact_goal_pose_by_default(graph_factory) -> None:
    """As ROS's navfn make_plan: the last pose is the goal as requested (the others on cell centres)."""
    g = graph_factory(exact_goal=True, algorithm="astar")
    gridmap = rmbcore.GridMap(np.zeros((20, 30), bool), resolution=0.1)
    g.publish_map(gridmap)
    start, goal = (0.12, 0.13), (2.71, 1.38)
    path = g.request(start, goal, goal_yaw=0.5)
    xy = _xy(path)
    np.testing.assert_allclose(xy[-1], goal)
    np.testing.assert_allclose(xy[0], rmbcore.cell_to_world(gridmap, rmbcore.world_to_cell(gridmap, start)))
    cells = rmbcore.world_to_cell(gridmap, xy[:-1])
    np.testing.assert_allclose(rmbcore.cell_to_world(gridmap, cells), xy[:-1], atol=1e-9)
    assert math.isclose(_yaw(path.poses[-1].pose.orientation), 0.5, abs_tol=1e-9)
    context = {p.name: p.default for p in ros.PARAMETERS}
    assert context["exact_goal"] is True  # the node's default
