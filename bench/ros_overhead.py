"""What the ROS 2 node adds to a plan: service round trip against rmbcore.plan, and map ingestion.

A ``rmbcore ros-planner`` process (its own ROS_DOMAIN_ID, localhost only)
gets each map on ``map``; this process calls ``make_plan`` on it and, in the
same run, times ``rmbcore.plan`` / ``Planner.plan`` on the same grid and query
(the baselines). Maps: a seeded random grid (5 % obstacles, a free border)
of each size, one corner-to-corner query. The node's own log line gives the
time it took to take a map in (np.frombuffer + from_occupancy_grid); the time
from publishing a map to the first plan on it (transfer, ingestion, the
search buffers made on the first plan) is measured with a short query outside
the previous, smaller map, asked until it is answered. "Overhead" is the round
trip less Planner.plan (what the node calls); part of it is this Python
client turning the answer into Python objects, shown on its own (a C++ client
such as a nav2 behaviour tree does not pay it); the 2-pose query (goal next to
the start) gives the fixed cost of a call. Medians, and the difference of
the best times (the machine's load only adds time).

    python bench/ros_overhead.py                  # 512 and 4000, 30 round trips each
    python bench/ros_overhead.py --sizes 512 --calls 100
    python bench/ros_overhead.py --actions --sizes 512 2000 4000   # nav2's costmap and action

``--actions`` measures instead nav2's way in: a node with
``costmap_topic:=global_costmap/costmap`` gets each map as the costmap
nav2 publishes (``rmbcore.costmap`` codes translated to nav2's 0..100 values,
inscribed radius 0.1 m, inflation 0.5 m, scaling 3 per metre), and this process sends
``compute_path_to_pose`` goals (nav2_msgs from nav2 if importable, else built
by ``tests/ros_interfaces/build.py`` into ``build/nav2_msgs``); the baseline is
``Planner.plan`` over the same costs read back. "costmap taken in" is the
node's log line (value table, flip, ``traversal_costs``, the swap).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import threading
import time

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 70))

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from nav_msgs.msg import Path as PathMsg  # noqa: E402
from nav_msgs.srv import GetPlan  # noqa: E402
from rcl_interfaces.msg import Log  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

import rmbcore  # noqa: E402
from rmbcore import ros  # noqa: E402


def random_map(size: int, seed: int = 7) -> rmbcore.GridMap:
    occ = np.random.default_rng(seed).random((size, size)) < 0.05
    occ[:2], occ[-2:], occ[:, :2], occ[:, -2:] = False, False, False, False
    return rmbcore.GridMap(occ, resolution=0.125, origin=(0.0, 0.0, 0.0))


class Client:
    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node("ros_overhead_bench")
        self.pub = self.node.create_publisher(OccupancyGrid, "map", ros.MAP_QOS)
        self.client = self.node.create_client(GetPlan, "make_plan")
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.logs: list[str] = []
        self.cv = threading.Condition()
        self.node.create_subscription(Log, "/rosout", self._on_log, qos)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=30)
        self.thread.join(30)
        self.node.destroy_node()
        rclpy.try_shutdown()

    def _on_log(self, msg: Log) -> None:
        with self.cv:
            self.logs.append(msg.msg)
            self.cv.notify_all()

    def wait_log(self, pattern: str, timeout: float = 120.0) -> re.Match:
        rx = re.compile(pattern)
        with self.cv:
            def find():
                return next((m for m in map(rx.search, self.logs) if m), None)
            if not self.cv.wait_for(find, timeout):
                raise RuntimeError(f"the node never logged {pattern!r}")
            match = find()
            self.logs.clear()
            return match

    def call(self, gridmap: rmbcore.GridMap, start, goal, want_message: bool = False):
        req = GetPlan.Request()
        for pose, cell in ((req.start, start), (req.goal, goal)):
            pose.header.frame_id = "map"
            pose.pose.position.x, pose.pose.position.y = rmbcore.cell_to_world(gridmap, cell).tolist()
        done = threading.Event()
        t0 = time.perf_counter()
        future = self.client.call_async(req)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(120):
            raise RuntimeError("make_plan did not answer")
        elapsed = time.perf_counter() - t0
        plan = future.result().plan
        return (elapsed, plan) if want_message else (elapsed, len(plan.poses))


def _nav2_values(codes: np.ndarray) -> np.ndarray:
    table = np.zeros(256, np.int16)
    table[1:253] = 1 + (97 * (np.arange(1, 253) - 1)) // 251
    table[253], table[254], table[255] = 99, 100, -1
    return table[codes].astype(np.int8)


def _actions(args, client: Client) -> None:
    """Costmap ingestion and the compute_path_to_pose round trip against Planner.plan."""
    import array
    import pathlib

    try:
        from nav2_msgs.action import ComputePathToPose
        env = dict(os.environ)
    except ImportError:
        import importlib.util

        root = pathlib.Path(__file__).resolve().parent.parent
        spec = importlib.util.spec_from_file_location("nav2_build", root / "tests" / "ros_interfaces" / "build.py")
        builder = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(builder)
        out = builder.build(root / "build" / "nav2_msgs")
        builder.preload(out)
        sys.path.insert(0, str(out / "python"))
        from nav2_msgs.action import ComputePathToPose
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(out / "python"),
                                                                        os.environ.get("PYTHONPATH")])),
               "LD_LIBRARY_PATH": os.pathsep.join(filter(None, [str(out / "lib"),
                                                                os.environ.get("LD_LIBRARY_PATH")]))}
    from rclpy.action import ActionClient

    topic = "global_costmap/costmap"
    node = subprocess.Popen([sys.executable, "-m", "rmbcore", "ros-planner", "--ros-args", "-p",
                             f"algorithm:={args.algorithm}", "-p", f"costmap_topic:={topic}"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        action = ActionClient(client.node, ComputePathToPose, "compute_path_to_pose")
        if not action.wait_for_server(timeout_sec=60):
            raise RuntimeError("compute_path_to_pose did not come up")
        pub = client.node.create_publisher(OccupancyGrid, topic, ros.MAP_QOS)

        def send(gridmap, start, goal):
            g = ComputePathToPose.Goal()
            g.use_start = True
            for pose, cell in ((g.start, start), (g.goal, goal)):
                pose.header.frame_id = "map"
                pose.pose.position.x, pose.pose.position.y = rmbcore.cell_to_world(gridmap, cell).tolist()
            done = threading.Event()
            t0 = time.perf_counter()
            fut = action.send_goal_async(g)
            box = {}

            def accepted(f):
                box["res"] = f.result().get_result_async()
                box["res"].add_done_callback(lambda _: done.set())

            fut.add_done_callback(accepted)
            if not done.wait(600):
                raise RuntimeError("no result")
            return time.perf_counter() - t0, box["res"].result().result

        print(f"compute_path_to_pose on nav2's costmap, algorithm {args.algorithm}, median of {args.calls} calls "
              f"up to 1024², {args.calls_large} above")
        print("| map | poses | Planner.plan ms | action round trip ms | overhead ms | overhead, best ms "
              "| node's planning_time ms | 2-pose overhead ms | costmap taken in (node) ms |")
        print("|---|--:|--:|--:|--:|--:|--:|--:|--:|")
        for size in sorted(args.sizes):
            gridmap = random_map(size)
            codes = np.asarray(rmbcore.costmap(gridmap, inscribed_radius=0.1, inflation_radius=0.5,
                                               cost_scaling_factor=3.0).values)
            values = _nav2_values(codes)
            msg = ros.occupancy_grid_message(gridmap)
            data = array.array("b")
            data.frombytes(np.ascontiguousarray(values[::-1]).tobytes())
            msg.data = data
            pub.publish(msg)
            ingest = float(client.wait_log(rf"costmap {size} x {size} cells.*taken in in ([\d.]+) ms").group(1))
            grid, costs = rmbcore.traversal_costs(ros.costs_from_costmap_values(values), unknown=252)
            planner = rmbcore.Planner(grid, costs)
            start, goal = (2, 2), (size - 3, size - 3)
            want = planner.plan(start, goal, algorithm=args.algorithm)
            assert want.found
            calls = args.calls if size <= 1024 else args.calls_large
            base, trip, node_t, short = [], [], [], []
            for _ in range(calls):
                t = time.perf_counter()
                planner.plan(start, goal, algorithm=args.algorithm)
                base.append(time.perf_counter() - t)
                dt, result = send(gridmap, start, goal)
                if result.error_code:
                    raise RuntimeError(f"error {result.error_code}: {result.error_msg}")
                assert len(result.path.poses) == len(want.path)
                trip.append(dt)
                node_t.append(result.planning_time.sec + result.planning_time.nanosec * 1e-9)
                t = time.perf_counter()
                planner.plan(start, (3, 3), algorithm=args.algorithm)
                s_plan = time.perf_counter() - t
                short.append(send(gridmap, start, (3, 3))[0] - s_plan)
            b, r, n, sh = (statistics.median(v) * 1e3 for v in (base, trip, node_t, short))
            print(f"| {size}² | {len(want.path)} | {b:.2f} | {r:.2f} | {r - b:.2f} "
                  f"| {(min(trip) - min(base)) * 1e3:.2f} | {n:.2f} | {sh:.2f} | {ingest:.1f} |", flush=True)
            del planner, grid, costs
    finally:
        node.terminate()
        node.wait(60)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 4000])
    parser.add_argument("--calls", type=int, default=30, help="round trips per map up to 1024²")
    parser.add_argument("--calls-large", type=int, default=5, help="round trips per larger map")
    parser.add_argument("--algorithm", default="rmb")
    parser.add_argument("--actions", action="store_true", help="nav2's costmap topic and compute_path_to_pose")
    args = parser.parse_args()
    if args.actions:
        client = Client()
        try:
            _actions(args, client)
        finally:
            client.close()
        return
    node = subprocess.Popen([sys.executable, "-m", "rmbcore", "ros-planner", "--ros-args",
                             "-p", f"algorithm:={args.algorithm}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    client = Client()
    try:
        if not client.client.wait_for_service(timeout_sec=60):
            raise RuntimeError("rmbcore ros-planner did not come up")
        print(f"ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}, algorithm {args.algorithm}, "
              f"median of {args.calls} calls per map up to 1024², {args.calls_large} above")
        print("| map | poses | rmbcore.plan ms | Planner.plan ms | make_plan round trip ms | overhead ms "
              "| overhead, best ms | client reads the Path ms | best overhead less that ms "
              "| overhead, 2-pose query ms | the same, best ms | map taken in (node) ms "
              "| map publish -> first plan ms |")
        print("|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
        conversions = []
        for size in sorted(args.sizes):
            gridmap = random_map(size)
            occ = gridmap.occupancy
            start, goal = (2, 2), (size - 3, size - 3)
            # A short query outside the previous (smaller) map: answered only once this map is in.
            probe_start, probe_goal = (size - 3, size - 3), (size - 3, size - 6)
            occ[size - 3, size - 6 : size - 2] = False
            msg = ros.occupancy_grid_message(gridmap)
            t0 = time.perf_counter()
            client.pub.publish(msg)
            first = None
            while first is None:  # asks until the node plans on the new map (no sleep: each call is a round trip)
                _, poses = client.call(gridmap, probe_start, probe_goal)
                if poses:
                    first = time.perf_counter() - t0
                if time.perf_counter() - t0 > 120:
                    raise RuntimeError("the map never arrived")
            ingest = float(client.wait_log(rf"map {size} x {size} cells.*taken in in ([\d.]+) ms").group(1))
            convert = []
            for _ in range(5):  # the same conversion in this process, best of 5: less exposed to the machine's load
                t = time.perf_counter()
                ros.gridmap_from_message(msg)
                convert.append(time.perf_counter() - t)
            conversions.append(f"{size}²: {min(convert) * 1e3:.1f} ms")
            base = [rmbcore.plan(occ, start, goal, algorithm=args.algorithm) for _ in range(3)]
            assert base[0].found
            planner = rmbcore.Planner(occ)
            plan_t, planner_t, trip, parse, short_trip, short_plan = [], [], [], [], [], []
            calls = args.calls if size <= 1024 else args.calls_large
            for _ in range(calls):
                t = time.perf_counter()
                r = rmbcore.plan(occ, start, goal, algorithm=args.algorithm)
                plan_t.append(time.perf_counter() - t)
                t = time.perf_counter()
                planner.plan(start, goal, algorithm=args.algorithm)
                planner_t.append(time.perf_counter() - t)
                dt, path = client.call(gridmap, start, goal, want_message=True)
                assert len(path.poses) == len(r.path)
                trip.append(dt)
                wire = serialize_message(path)
                t = time.perf_counter()
                deserialize_message(wire, PathMsg)  # what this Python client spends reading the answer
                parse.append(time.perf_counter() - t)
                t = time.perf_counter()
                rmbcore.plan(occ, start, (3, 3), algorithm=args.algorithm)
                short_plan.append(time.perf_counter() - t)
                short_trip.append(client.call(gridmap, start, (3, 3))[0])
            p, q, s, d, st, sp = (statistics.median(v) * 1e3 for v in
                                  (plan_t, planner_t, trip, parse, short_trip, short_plan))
            # Best-of differences too: the machine's load only ever adds time.
            best = (min(trip) - min(planner_t)) * 1e3
            best_short = (min(short_trip) - min(short_plan)) * 1e3
            print(f"| {size}² | {len(r.path)} | {p:.2f} | {q:.2f} | {s:.2f} | {s - q:.2f} | {best:.2f} | {d:.2f} "
                  f"| {best - d:.2f} | {st - sp:.2f} | {best_short:.2f} | {ingest:.1f} | {first * 1e3:.0f} |",
                  flush=True)
            del planner
        print("gridmap_from_message in this process, best of 5: " + ", ".join(conversions))
    finally:
        node.terminate()
        node.wait(60)
        client.close()


if __name__ == "__main__":
    main()
