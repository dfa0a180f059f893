"""The node with each nav2 release's nav2_msgs: Humble, Jazzy and Kilted, generated from navigation2's own files.

The ``.action`` and ``.srv`` files are read from a git mirror of navigation2
(``RMBCORE_NAV2_GIT``, default the machine's mirror; the test skips, naming
it, when absent), one branch per release, and built with
tests/ros_interfaces/build.py. Each release runs in its own process (every
release is a package named nav2_msgs): the node serves compute_path_to_pose,
compute_path_through_poses and is_path_valid with whatever fields that
release has (Humble: no error_code nor error_msg; Humble and Jazzy:
``goals`` is ``PoseStamped[]``; Kilted: ``nav_msgs/Goals``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ros_graph import ROOT, TIMEOUT, _domain

NAV2_GIT = Path(os.environ.get("RMBCORE_NAV2_GIT", "/work/.mirror/ros-navigation+navigation2/repo"))
FILES = ("action/ComputePathToPose.action", "action/ComputePathThroughPoses.action", "srv/IsPathValid.srv")

CLIENT = r'''
import json, math, threading
import numpy as np
import rclpy
from rclpy.action import ActionClient
from rclpy.executors import MultiThreadedExecutor
from geometry_msgs.msg import PoseStamped
from nav2_msgs.action import ComputePathThroughPoses, ComputePathToPose
from nav2_msgs.srv import IsPathValid
import rmbcore
from rmbcore.ros.messages import occupancy_grid_message
from rmbcore.ros.node import PlannerNode

rclpy.init()
node = PlannerNode(parameter_overrides=[rclpy.parameter.Parameter("algorithm", value="astar")])
client = rclpy.create_node("release_client")
executor = MultiThreadedExecutor(num_threads=4)
executor.add_node(node)
executor.add_node(client)
threading.Thread(target=executor.spin, daemon=True).start()
node.set_initial_map(occupancy_grid_message(rmbcore.GridMap(np.zeros((20, 30), bool), resolution=0.1)))
assert node.wait_for_map(1, 60)

def pose(x, y):
    p = PoseStamped()
    p.header.frame_id = "map"
    p.pose.position.x, p.pose.position.y, p.pose.orientation.w = x, y, 1.0
    return p

def wait(future):
    done = threading.Event()
    future.add_done_callback(lambda _: done.set())
    assert done.wait(60)
    return future.result()

def send(action, goal):
    handle = wait(action.send_goal_async(goal))
    answer = wait(handle.get_result_async())
    r = answer.result
    return {"status": answer.status, "end": [r.path.poses[-1].pose.position.x, r.path.poses[-1].pose.position.y]
            if r.path.poses else None, "error_code": getattr(r, "error_code", None),
            "error_msg": getattr(r, "error_msg", None)}, r

out = {}
to_pose = ActionClient(client, ComputePathToPose, "compute_path_to_pose")
through = ActionClient(client, ComputePathThroughPoses, "compute_path_through_poses")
assert to_pose.wait_for_server(timeout_sec=60) and through.wait_for_server(timeout_sec=60)
out["to_pose"], r = send(to_pose, ComputePathToPose.Goal(start=pose(0.15, 0.15), goal=pose(2.55, 1.55), use_start=True))
path = r.path
out["outside"], _ = send(to_pose, ComputePathToPose.Goal(start=pose(0.15, 0.15), goal=pose(9.0, 1.0), use_start=True))
goal = ComputePathThroughPoses.Goal(start=pose(0.15, 0.15), use_start=True)
vias = [pose(1.05, 1.55), pose(2.55, 0.15)]
if hasattr(goal.goals, "goals"):
    goal.goals.goals = vias
else:
    goal.goals = vias
out["through"], _ = send(through, goal)
valid = client.create_client(IsPathValid, "is_path_valid")
assert valid.wait_for_service(timeout_sec=60)
out["is_path_valid"] = wait(valid.call_async(IsPathValid.Request(path=path))).is_valid
out["codes"] = {"GOAL_OUTSIDE_MAP": getattr(ComputePathToPose.Result, "GOAL_OUTSIDE_MAP", None)}
print(json.dumps(out), flush=True)
import os
os._exit(0)  # what is checked is above; the process ends without tearing the graph down
'''


@pytest.fixture(scope="module")
def builder():
    import importlib.util

    spec = importlib.util.spec_from_file_location("ros_interface_build", ROOT / "tests" / "ros_interfaces" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("release", ["humble", "jazzy", "kilted"])
def test_the_node_serves_each_nav2_release(release, builder, tmp_path_factory) -> None:
    if not (NAV2_GIT / "HEAD").exists():
        pytest.skip(f"no navigation2 git mirror at {NAV2_GIT} (set RMBCORE_NAV2_GIT)")
    source = tmp_path_factory.mktemp(f"nav2_msgs_{release}_src")
    for name in FILES:
        text = subprocess.run(["git", "-C", str(NAV2_GIT), "show", f"{release}:nav2_msgs/{name}"],
                              capture_output=True, text=True, check=True).stdout
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        (source / name).write_text(text)
    try:
        out = builder.build(tmp_path_factory.mktemp(f"nav2_msgs_{release}"), "nav2_msgs", source)
    except builder.BuildUnavailable as exc:
        pytest.skip(f"nav2_msgs ({release}) cannot be built here: {exc}")
    # rmbcore as the test process imports it (installed, or the PYTHONPATH given); the generated messages first
    env = {**os.environ, "ROS_DOMAIN_ID": str(_domain()),
           "PYTHONPATH": os.pathsep.join([str(out / "python"), os.environ.get("PYTHONPATH", "")]),
           "LD_LIBRARY_PATH": os.pathsep.join([str(out / "lib"), os.environ.get("LD_LIBRARY_PATH", "")])}
    run = subprocess.run([sys.executable, "-c", CLIENT], env=env, capture_output=True, text=True,
                         timeout=TIMEOUT * 3)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-4000:]
    got = json.loads(run.stdout.strip().splitlines()[-1])
    succeeded, aborted = 4, 6  # action_msgs/GoalStatus
    assert got["to_pose"]["status"] == succeeded and got["to_pose"]["end"] == pytest.approx([2.55, 1.55])
    assert got["through"]["status"] == succeeded and got["through"]["end"] == pytest.approx([2.55, 0.15])
    assert got["outside"]["status"] == aborted and got["outside"]["end"] is None
    assert got["is_path_valid"] is True
    if release == "humble":  # no error fields at all
        assert got["to_pose"]["error_code"] is None and got["outside"]["error_msg"] is None
    else:
        assert got["to_pose"]["error_code"] == 0
        assert got["outside"]["error_code"] == got["codes"]["GOAL_OUTSIDE_MAP"] == 204
        assert "outside the map" in got["outside"]["error_msg"]
