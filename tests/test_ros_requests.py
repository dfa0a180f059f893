"""The node's ROS-free parts, without ROS: parameter checks on plain values, map ingestion, the request logic.

rmbcore.ros.parameters, .messages (reading), .ingest and .requests import no
rclpy; these tests run where the ROS 2 wheels are absent. A message is a plain
object with an OccupancyGrid's fields. Oracles: nav2's conversions written out
from its source (tests/nav2_reference.py), brute-force nearest cells, scipy's
connected components, and the plain ``rmbcore.plan`` on the same grid.
"""

from __future__ import annotations

import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

import rmbcore
from nav2_reference import nav2_costmap_values, nav2_static_layer
from rmbcore.maps import to_occupancy_grid
from rmbcore.ros import ingest, messages, parameters, requests
from rmbcore.ros.requests import PlanRefused

DEFAULTS = {p.name: p.default for p in parameters.PARAMETERS}


def plain_message(gridmap: rmbcore.GridMap, frame_id: str = "map") -> SimpleNamespace:
    """An object with the fields of the OccupancyGrid of ``gridmap`` (what the node reads of a message)."""
    ox, oy, yaw = gridmap.origin
    h, w = gridmap.shape
    pose = SimpleNamespace(position=SimpleNamespace(x=ox, y=oy, z=0.0),
                           orientation=SimpleNamespace(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)))
    info = SimpleNamespace(width=w, height=h, resolution=float(np.float32(gridmap.resolution)), origin=pose)
    return SimpleNamespace(header=SimpleNamespace(frame_id=frame_id), info=info,
                           data=to_occupancy_grid(gridmap).tobytes())


def prepared(occupancy: np.ndarray, resolution: float = 0.5, **config) -> ingest.PreparedMap:
    gridmap = rmbcore.GridMap(np.asarray(occupancy, bool), resolution=resolution)
    return ingest.PreparedMap(plain_message(gridmap), {**DEFAULTS, **config})


def test_the_ros_free_modules_import_without_rclpy() -> None:
    code = ("import sys; sys.modules['rclpy'] = None; sys.modules['rcl_interfaces'] = None\n"
            "import rmbcore.ros.parameters, rmbcore.ros.messages, rmbcore.ros.ingest, rmbcore.ros.requests\n"
            "print(sorted(m for m, mod in sys.modules.items() if mod is not None\n"
            "            and m.split('.')[0] in ('rclpy', 'rcl_interfaces', 'nav_msgs', 'geometry_msgs')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_import_rmbcore_does_not_import_ros() -> None:
    code = "import sys, rmbcore, rmbcore.cli; rmbcore.cli.build_parser(); print('rclpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_check_config_on_plain_values() -> None:
    assert parameters.check_config(DEFAULTS) is None
    assert parameters.check_config({**DEFAULTS, "unknown": "maybe"}) == (
        "unknown must be one of: blocked, free; got 'maybe'")
    assert "jps supports diagonal='no_corner_cut' only" in parameters.check_config(
        {**DEFAULTS, "algorithm": "jps", "diagonal": "allow"})
    assert "got -1" in parameters.check_config({**DEFAULTS, "corridor": -1})
    # jps over costs (costmap): the registry refuses it
    assert parameters.check_config({**DEFAULTS, "algorithm": "jps", "costmap": True}) is not None
    # a topic name: the rule given (the node gives ROS's), else white space refused
    assert "costmap_topic must be a topic name ROS accepts, got 'a b'" in parameters.check_config(
        {**DEFAULTS, "costmap_topic": "a b"})
    why = parameters.check_config({**DEFAULTS, "pose_topic": "1bad"}, topic_error=lambda t: "starts with a digit")
    assert why == "pose_topic must be a topic name ROS accepts, got '1bad': starts with a digit"


def test_search_options_map_nav2s_bounds_onto_the_core() -> None:
    opts = parameters.search_options({**DEFAULTS, "algorithm": "astar", "max_iterations": 7, "max_planning_time": 0.5})
    assert opts["max_expansions"] == 7 and opts["time_limit"] == 0.5 and "corridor" not in opts
    opts = parameters.search_options(DEFAULTS, "rmb")
    assert "open_list" not in opts and "max_expansions" not in opts and "time_limit" not in opts


def test_costmap_value_translation_round_trips() -> None:
    values = np.arange(-1, 101).astype(np.int8)
    codes = messages.costs_from_costmap_values(values)
    np.testing.assert_array_equal(nav2_costmap_values(codes), values)  # publishing them back gives the same
    # each value reads back as the lowest code nav2 publishes as that value
    forward = nav2_costmap_values(np.arange(256, dtype=np.uint8))
    for v in range(1, 99):
        assert codes[v + 1] == np.flatnonzero(forward == v).min()


@pytest.mark.parametrize("lethal", [100, 65, 1])
def test_the_node_reads_a_map_with_the_one_static_layer_rule(lethal) -> None:
    """trinary_costmap false: the codes planned over are nav2's interpretValue of every map value (the
    oracle written out from nav2's source), through rmbcore.costmaps' static layer."""
    values = np.arange(-1, 101).astype(np.int8).reshape(6, 17)  # every value a map message may hold
    for track in (True, False):
        msg = SimpleNamespace(header=SimpleNamespace(frame_id="map"), data=np.ascontiguousarray(values).tobytes(),
                              info=SimpleNamespace(width=17, height=6, resolution=0.5, origin=SimpleNamespace(
                                  position=SimpleNamespace(x=0.0, y=0.0),
                                  orientation=SimpleNamespace(x=0.0, y=0.0, z=0.0, w=1.0))))
        config = {**DEFAULTS, "trinary_costmap": False, "lethal_cost_threshold": lethal,
                  "unknown": "blocked" if track else "free"}
        state = ingest.PreparedMap(msg, config)
        want = np.array([[nav2_static_layer(int(v), lethal, track) for v in row] for row in values.view(np.uint8)],
                        np.uint8)[::-1]  # row 0 at the top
        np.testing.assert_array_equal(state.codes, want)


def test_a_plain_message_reads_as_the_map() -> None:
    rng = np.random.default_rng(3)
    occ = rng.random((7, 11)) < 0.3
    unknown = rng.random((7, 11)) < 0.1
    gridmap = rmbcore.GridMap(occ | unknown, resolution=0.05, origin=(1.0, -2.0, 0.3), unknown=unknown)
    back = messages.gridmap_from_message(plain_message(gridmap))
    assert back.resolution == 0.05 and np.allclose(back.origin, gridmap.origin)
    np.testing.assert_array_equal(back.occupancy, gridmap.occupancy)
    np.testing.assert_array_equal(back.unknown, gridmap.unknown)


def _plan(state, start_xy, goal_xy, tolerance=0.0, **config):
    return requests.plan_between(state, {**DEFAULTS, **config}, (start_xy, "map"), (goal_xy, "map"), tolerance)


def test_plan_between_gives_the_plain_plan_and_nav2s_error_codes() -> None:
    occ = np.zeros((10, 20), bool)
    occ[:8, 10] = True  # a wall, open at the bottom
    state = prepared(occ)
    start, goal = (1.25, 2.75), (8.25, 2.75)  # cells (4, 2) and (4, 16)
    planned = _plan(state, start, goal, algorithm="astar")
    want = rmbcore.plan(occ, (4, 2), (4, 16), algorithm="astar")
    np.testing.assert_array_equal(planned.cells, want.path)
    codes = {}
    for name, args in {
        "START_OUTSIDE_MAP": ((-1.0, 1.0), goal), "GOAL_OUTSIDE_MAP": (start, (99.0, 1.0)),
        "START_OCCUPIED": ((5.25, 2.75), goal), "GOAL_OCCUPIED": (start, (5.25, 2.75)),
    }.items():
        with pytest.raises(PlanRefused) as info:
            _plan(state, *args)
        codes[name] = info.value.code
    assert codes == {k: k for k in codes}
    with pytest.raises(PlanRefused, match="frame 'odom', the map is in 'map'") as info:
        requests.plan_between(state, DEFAULTS, (start, "odom"), (goal, "map"), 0.0)
    assert info.value.code == "TF_ERROR"
    with pytest.raises(PlanRefused, match="tolerance must be a finite number"):
        _plan(state, start, goal, tolerance=math.nan)
    assert requests.planner_of("GridBased") is None and requests.planner_of("astar") == "astar"
    with pytest.raises(PlanRefused) as info:
        requests.planner_of("NavFn")
    assert info.value.code == "INVALID_PLANNER"


def _brute_nearest(state, xy, tolerance, allowed=None):
    """Every free cell's distance, the nearest within tolerance (ties: row-major): the oracle."""
    ok = ~state.grid if allowed is None else ~state.grid & allowed
    cells = np.argwhere(ok)
    if len(cells) == 0:
        return None
    d = np.hypot(*(rmbcore.cell_to_world(state.gridmap, cells) - np.asarray(xy)).T)
    order = np.lexsort((cells[:, 0] * state.grid.shape[1] + cells[:, 1], d))
    i = order[0]
    return tuple(int(v) for v in cells[i]) if d[i] <= tolerance + 1e-9 else None


def test_nearest_free_cell_is_the_brute_force_nearest() -> None:
    rng = np.random.default_rng(11)
    for trial in range(300):
        h, w = rng.integers(1, 25, size=2)
        occ = rng.random((h, w)) < rng.choice([0.2, 0.6, 0.95, 1.0])
        state = prepared(occ, resolution=float(rng.choice([0.05, 0.5, 1.0])))
        res = state.gridmap.resolution
        xy = (rng.uniform(0, w * res), rng.uniform(0, h * res))
        cell = rmbcore.world_to_cell(state.gridmap, xy)
        tolerance = float(rng.choice([0.0, res * rng.uniform(0, 6), 1e6]))
        allowed = rng.random((h, w)) < 0.5 if trial % 3 == 0 else None
        assert requests.nearest_free_cell(state, xy, cell, tolerance, allowed) == \
            _brute_nearest(state, xy, tolerance, allowed), (trial, xy, tolerance)


def test_a_large_tolerance_costs_the_distance_to_the_cell_found_not_the_tolerance() -> None:
    """A goal on an obstacle beside free cells, tolerance 1e6 m, on 2000 x 2000 cells: memory of a few rings
    (listing and sorting the window's free cells, as before, traced 320 MB)."""
    import tracemalloc

    occ = np.zeros((2000, 2000), bool)
    occ[1000:1004, 1000:1004] = True
    state = prepared(occ, resolution=0.05)
    state.planner()  # made before measuring (its buffers are the core's, not Python's)
    goal = (1001.5 * 0.05, (2000 - 1001.5) * 0.05)  # the middle of the block: cell (1001, 1001)
    goal_cell = rmbcore.world_to_cell(state.gridmap, goal)
    assert occ[goal_cell]
    tracemalloc.start()
    try:
        planned = _plan(state, (0.025, 0.025), goal, tolerance=1e6, algorithm="astar")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert tuple(planned.cells[-1]) == _brute_nearest(state, goal, 1e6) and planned.goal_moved
    assert peak < 8e6, f"{peak / 1e6:.1f} MB traced"


def test_tolerance_reaches_the_nearest_cell_of_the_start_s_component() -> None:
    from scipy import ndimage

    occ = np.zeros((30, 40), bool)
    occ[5:20, 20] = occ[5:20, 32] = occ[5, 20:33] = occ[19, 20:33] = True  # a closed room
    state = prepared(occ, resolution=0.5)
    goal = ((26 + 0.5) * 0.5, (30 - 12 - 0.5) * 0.5)  # cell (12, 26), inside the room
    labels, _ = ndimage.label(~occ, structure=np.ones((3, 3)))
    reachable = labels == labels[0, 0]
    planned = _plan(state, (0.25, 14.75), goal, tolerance=5.0, algorithm="astar")
    assert tuple(planned.cells[-1]) == _brute_nearest(state, goal, 5.0, reachable)
    with pytest.raises(PlanRefused, match="no free cell is within tolerance 2 m that is reachable") as info:
        _plan(state, (0.25, 14.75), goal, tolerance=2.0)
    assert info.value.code == "NO_VALID_PATH"


def test_tolerance_is_bounded_on_its_own_not_by_max_iterations() -> None:
    """A goal on a wall far from the start, max_iterations enough for the search but not for a flood of the
    area: the plan reaches the nearest free cell (a flood first ended in TIMEOUT)."""
    occ = np.zeros((400, 400), bool)
    occ[:, 300] = True
    occ[0, 300] = False
    state = prepared(occ, resolution=0.05)
    goal = (300.5 * 0.05, (400 - 200.5) * 0.05)  # cell (200, 300), on the wall
    planned = _plan(state, (10.5 * 0.05, (400 - 200.5) * 0.05), goal, tolerance=1.0, algorithm="astar",
                    max_iterations=5000)
    assert tuple(planned.cells[-1]) == _brute_nearest(state, goal, 1.0)
    with pytest.raises(PlanRefused) as info:  # the request's own search still has its bound
        _plan(state, (10.5 * 0.05, (400 - 200.5) * 0.05), goal, tolerance=1.0, algorithm="dijkstra",
              max_iterations=5000)
    assert info.value.code == "TIMEOUT"


def test_first_invalid_pose_is_planner_servers_rule() -> None:
    occ = np.zeros((10, 10), bool)
    occ[5, 5] = True
    unknown = np.zeros((10, 10), bool)
    unknown[1, 1] = True
    gridmap = rmbcore.GridMap(occ | unknown, resolution=1.0, unknown=unknown)
    codes = np.asarray(rmbcore.costmap(gridmap, inscribed_radius=1.0, inflation_radius=3.0,
                                       cost_scaling_factor=1.0).values)
    state = ingest.PreparedMap(plain_message(gridmap), {**DEFAULTS, "costmap": True, "robot_radius": 1.0,
                                                        "inflation_radius": 3.0, "cost_scaling_factor": 1.0,
                                                        "unknown": "free"})
    np.testing.assert_array_equal(state.codes, codes)
    centre = lambda r, c: rmbcore.cell_to_world(gridmap, (r, c))  # noqa: E731
    free, near, inscribed, lethal, unk = centre(9, 0), centre(5, 7), centre(5, 6), centre(5, 5), centre(1, 1)
    assert 0 < codes[5, 7] < 253 and codes[5, 6] == 253 and codes[5, 5] == 254
    f = requests.first_invalid_pose
    assert f(state, [free, free]) is None
    assert f(state, [free, inscribed, free]) == 1 and f(state, [free, lethal]) == 1
    assert f(state, [free, near]) is None and f(state, [free, near], max_cost=int(codes[5, 7])) == 1
    assert f(state, [free, unk]) is None and f(state, [free, unk], unknown_is_obstacle=True) == 1
    assert f(state, [free, (-5.0, 1.0)]) == 1  # outside the map: lethal
    assert f(state, [lethal, free], first=1) is None  # poses before the robot's are not checked
    # A map without codes: 254 on obstacles, 253 within robot_radius, as nav2's costmap would have them.
    plain = prepared(occ, resolution=1.0, robot_radius=1.0)
    assert f(plain, [free, near]) is None and f(plain, [free, inscribed]) == 1 and f(plain, [lethal]) == 0


def test_the_2d_transform_tree_composes_chains_and_says_why_not() -> None:
    from rmbcore.ros.transforms import Transform2D, TransformTree

    tree = TransformTree()
    with pytest.raises(LookupError, match="no transform has been received"):
        tree.lookup("map", "base_link")
    tree.set("map", "odom", Transform2D(2.0, 1.0, math.pi / 2))
    tree.set("/odom", "base_link", Transform2D(1.0, 0.5, 0.25))
    tree.set("base_link", "laser", Transform2D(0.2, 0.0, math.pi))
    t = tree.lookup("map", "base_link")  # by hand: (2, 1) + R(90) (1, 0.5) = (1.5, 2), heading 90 + 0.25
    assert t.x == pytest.approx(1.5) and t.y == pytest.approx(2.0) and t.yaw == pytest.approx(math.pi / 2 + 0.25)
    back = tree.lookup("base_link", "map")  # the inverse: composing both gives the identity
    both = t.then(back)
    assert both.x == pytest.approx(0.0, abs=1e-12) and both.y == pytest.approx(0.0, abs=1e-12)
    laser_in_odom = tree.lookup("odom", "laser")  # across a branch: odom -> base_link -> laser
    want = Transform2D(1.0, 0.5, 0.25).then(Transform2D(0.2, 0.0, math.pi))
    assert laser_in_odom == pytest.approx(want)
    tree.set("world", "utm", Transform2D(0.0, 0.0, 0.0))
    with pytest.raises(LookupError, match="'map' and 'utm' are not connected"):
        tree.lookup("map", "utm")
    with pytest.raises(LookupError, match="frame 'nowhere' is in no transform received"):
        tree.lookup("map", "nowhere")
    tree.set("odom", "map", Transform2D(0.0, 0.0, 0.0))  # a loop in what was published: refused, no hang
    with pytest.raises(LookupError, match="not connected"):
        tree.lookup("map", "base_link")
