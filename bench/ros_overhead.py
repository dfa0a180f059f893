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
by ``tests/ros_interfaces/build.py`` into ``build/nav2_msgs``); the baselines
are ``Planner.plan`` over the same costs read back, as float costs and as
``Planner.from_costmap`` (what the node plans with). "costmap taken in" is the
node's log line (value table, flip, blocked cells, the Planner made or
updated, the swap): first a costmap of a new shape (a new Planner), then the
same shape again (``update_costmap``), idle and while ``--pollers`` client
processes ask ``make_plan`` for a short plan as fast as they are answered.

``--sigint`` measures Ctrl-C during ingestion: a node is sent SIGINT at
increasing delays after a costmap (or, with ``--sigint-map``, a map it
inflates itself, ``costmap:=true``) is published, and the time from the
signal to the process's exit is reported, with whether ingestion had
finished by then (the node's log line).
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


POLLER = """
import os, sys, threading, time
import rclpy
from nav_msgs.srv import GetPlan
rclpy.init()
node = rclpy.create_node("ros_overhead_poller")
client = node.create_client(GetPlan, "make_plan")
client.wait_for_service(timeout_sec=60)
req = GetPlan.Request()
for pose, xy in ((req.start, (0.31, 0.31)), (req.goal, (0.44, 0.31))):
    pose.header.frame_id = "map"
    pose.pose.position.x, pose.pose.position.y = xy
stop = threading.Event()
threading.Thread(target=lambda: (sys.stdin.read(), stop.set()), daemon=True).start()
answered = 0
print("polling", flush=True)
while not stop.is_set():
    future = client.call_async(req)
    rclpy.spin_until_future_complete(node, future, timeout_sec=30)
    answered += future.done()
print(answered, flush=True)
node.destroy_node()
rclpy.try_shutdown()
"""


def _costmap_message(gridmap: rmbcore.GridMap, values: np.ndarray) -> OccupancyGrid:
    import array

    msg = ros.occupancy_grid_message(gridmap)
    data = array.array("b")
    data.frombytes(np.ascontiguousarray(values[::-1]).tobytes())
    msg.data = data
    return msg


def _pollers(count: int, env: dict) -> list:
    procs = [subprocess.Popen([sys.executable, "-c", POLLER], env=env, stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True) for _ in range(count)]
    for proc in procs:
        if proc.stdout.readline().strip() != "polling":
            raise RuntimeError("a poller did not start")
    return procs


def _stop_pollers(procs: list) -> int:
    answered = 0
    for proc in procs:
        out, _ = proc.communicate("", timeout=120)
        answered += int(out.split()[-1])
    return answered


def _actions(args, client: Client) -> None:
    """Costmap ingestion and the compute_path_to_pose round trip against Planner.plan."""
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
                             f"algorithm:={args.algorithm}", "-p", f"open_list:={args.open_list}",
                             "-p", f"costmap_topic:={topic}"],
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

        options = {"algorithm": args.algorithm}
        if args.algorithm in ("astar", "dijkstra"):
            options["open_list"] = args.open_list
        print(f"compute_path_to_pose on nav2's costmap, {options}, median of {args.calls} calls "
              f"up to 1024², {args.calls_large} above; {args.pollers} pollers")
        print("| map | poses | Planner.plan (float costs) ms | Planner.from_costmap plan ms | action round trip ms "
              "| overhead ms | overhead, best ms | node's planning_time ms | 2-pose overhead ms "
              "| costmap taken in: new ms | same shape ms | same shape, polled ms | polls answered meanwhile |")
        print("|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
        taken_in = r"costmap {size} x {size} cells.*taken in in ([\d.]+) ms"
        for size in sorted(args.sizes):
            gridmap = random_map(size)
            codes = np.asarray(rmbcore.costmap(gridmap, inscribed_radius=0.1, inflation_radius=0.5,
                                               cost_scaling_factor=3.0).values)
            values = _nav2_values(codes)
            msg = _costmap_message(gridmap, values)
            pub.publish(msg)
            ingest = float(client.wait_log(taken_in.format(size=size)).group(1))
            pub.publish(msg)  # the same shape again: the node's Planner takes the codes in place
            again = float(client.wait_log(taken_in.format(size=size)).group(1))
            pollers = _pollers(args.pollers, env)
            try:
                pub.publish(_costmap_message(gridmap, values))
                polled = float(client.wait_log(taken_in.format(size=size)).group(1))
            finally:
                answered = _stop_pollers(pollers)
            read_back = ros.costs_from_costmap_values(values)
            grid, costs = rmbcore.traversal_costs(read_back, unknown=252)
            planner = rmbcore.Planner(grid, costs)
            coded = rmbcore.Planner.from_costmap(read_back, unknown=252)
            start, goal = (2, 2), (size - 3, size - 3)
            want = coded.plan(start, goal, **options)
            assert want.found
            calls = args.calls if size <= 1024 else args.calls_large
            base, float_t, trip, node_t, short = [], [], [], [], []
            for _ in range(calls):
                t = time.perf_counter()
                planner.plan(start, goal, **options)
                float_t.append(time.perf_counter() - t)
                t = time.perf_counter()
                coded.plan(start, goal, **options)
                base.append(time.perf_counter() - t)
                dt, result = send(gridmap, start, goal)
                if result.error_code:
                    raise RuntimeError(f"error {result.error_code}: {result.error_msg}")
                assert len(result.path.poses) == len(want.path)
                trip.append(dt)
                node_t.append(result.planning_time.sec + result.planning_time.nanosec * 1e-9)
                t = time.perf_counter()
                coded.plan(start, (3, 3), **options)
                s_plan = time.perf_counter() - t
                short.append(send(gridmap, start, (3, 3))[0] - s_plan)
            f, b, r, n, sh = (statistics.median(v) * 1e3 for v in (float_t, base, trip, node_t, short))
            print(f"| {size}² | {len(want.path)} | {f:.2f} | {b:.2f} | {r:.2f} | {r - b:.2f} "
                  f"| {(min(trip) - min(base)) * 1e3:.2f} | {n:.2f} | {sh:.2f} | {ingest:.1f} | {again:.1f} "
                  f"| {polled:.1f} | {answered} |", flush=True)
            del planner, coded, grid, costs
    finally:
        node.terminate()
        node.wait(60)


def _sigint(args, client: Client) -> None:
    """Time from SIGINT to exit while a large costmap (or map) is taken in."""
    size = max(args.sizes)
    gridmap = random_map(size)
    if args.sigint_map:
        params, topic = ["-p", "costmap:=true", "-p", "robot_radius:=0.1", "-p", "inflation_radius:=0.5"], "map"
        msg = ros.occupancy_grid_message(gridmap)
    else:
        params, topic = ["-p", "costmap_topic:=global_costmap/costmap"], "global_costmap/costmap"
        codes = np.asarray(rmbcore.costmap(gridmap, inscribed_radius=0.1, inflation_radius=0.5,
                                           cost_scaling_factor=3.0).values)
        msg = _costmap_message(gridmap, _nav2_values(codes))
    pub = client.node.create_publisher(OccupancyGrid, topic, ros.MAP_QOS)
    print(f"SIGINT during ingestion of a {size}² {'map (costmap:=true)' if args.sigint_map else 'costmap'}")
    print("| SIGINT after publish ms | exit after SIGINT ms | taken in before exit |")
    print("|--:|--:|---|")
    for delay in args.sigint_delays:
        node = subprocess.Popen([sys.executable, "-m", "rmbcore", "ros-planner", "--ros-args", *params],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            client.wait_log(r"active: serving")
            while pub.get_subscription_count() < 1:
                time.sleep(0.01)
            pub.publish(msg)
            time.sleep(delay / 1e3)
            t0 = time.perf_counter()
            node.send_signal(2)
            out, _ = node.communicate(timeout=120)
            exit_ms = (time.perf_counter() - t0) * 1e3
        finally:
            if node.poll() is None:
                node.kill()
        print(f"| {delay:.0f} | {exit_ms:.0f} | {'yes' if 'taken in in' in out else 'no'} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 4000])
    parser.add_argument("--calls", type=int, default=30, help="round trips per map up to 1024²")
    parser.add_argument("--calls-large", type=int, default=5, help="round trips per larger map")
    parser.add_argument("--algorithm", default="rmb")
    parser.add_argument("--open-list", default="radix", help="astar/dijkstra's OPEN list (--actions)")
    parser.add_argument("--actions", action="store_true", help="nav2's costmap topic and compute_path_to_pose")
    parser.add_argument("--pollers", type=int, default=2, help="--actions: client processes polling make_plan")
    parser.add_argument("--sigint", action="store_true", help="SIGINT during a costmap's ingestion")
    parser.add_argument("--sigint-map", action="store_true", help="--sigint: a map inflated by the node instead")
    parser.add_argument("--sigint-delays", type=float, nargs="+", default=[100, 200, 300, 500, 800],
                        help="--sigint: ms from publishing to the signal")
    args = parser.parse_args()
    if args.sigint:
        client = Client()
        try:
            _sigint(args, client)
        finally:
            client.close()
        return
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
