"""``rmbcore ros-planner``: the node on a multi-threaded executor until a signal."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Sequence

import rclpy
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import MultiThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from ..maps import load_map
from .messages import occupancy_grid_message
from .node import PlannerNode


def main(ros_args: Sequence[str] = (), threads: int = 3, map_file: str | None = None, frame_id: str = "map") -> int:
    """Run the node until Ctrl-C or SIGTERM; ``ros_args`` are what follows ``--ros-args``.

    ``map_file`` (anything :func:`rmbcore.load_map` reads) is planned on until
    a map arrives on ``map``, for machines without a map_server. A signal
    stops the node within half a second, even during a map's ingestion (the
    process then exits without waiting for it).
    """
    initial = None
    if map_file is not None:
        initial = occupancy_grid_message(load_map(map_file), frame_id)  # unknown cells stay -1
    argv = ["rmbcore", "--ros-args", *ros_args] if ros_args else ["rmbcore"]
    # Our own SIGINT/SIGTERM handling: the executor spins in a thread and the main thread waits
    # for a signal, so a signal always stops the node (rclpy's handlers could leave the
    # main thread asleep in the middleware's wait now and then).
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        try:
            node = PlannerNode()
        except (ValueError, TypeError, ParameterException, NameValidationException) as exc:
            print(f"rmbcore ros-planner: error: {exc}", file=sys.stderr)
            return 2
        if initial is not None:
            initial.header.stamp = node.get_clock().now().to_msg()
            node.set_initial_map(initial)
        executor = MultiThreadedExecutor(num_threads=threads)
        executor.add_node(node)
        spinner = threading.Thread(target=executor.spin, name="rmb_planner executor", daemon=True)
        spinner.start()
        while spinner.is_alive() and not stop.wait(0.1):
            pass
        node.cancel_searches()  # a plan in progress returns within 1024 expansions
        executor.shutdown(timeout_sec=0.3, wait_for_threads=False)
        deadline = time.monotonic() + 0.3
        while node.busy and time.monotonic() < deadline:
            time.sleep(0.01)
        if node.busy:
            # A map is still being taken in (seconds on a large map): leave without waiting for it.
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(0)
        spinner.join(1)
        node.destroy_node()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        rclpy.try_shutdown()
    return 0
