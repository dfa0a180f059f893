"""Ctrl-C during ``plan_many``: KeyboardInterrupt soon, every worker thread joined.

The batch runs in a subprocess (a signal to this process would interrupt
pytest itself) and would take far longer than the test if not interrupted
(tens of minutes). The target is to return within 0.5 s of the signal; the
test does not time it: it checks that the batch was interrupted (not
finished), and waits for the answer at most 120 s, a guard against a hang far
below the batch's length, so an interrupt acted on only at the end of the
batch still fails it. The signal is sent once the batch's worker threads run.
"""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

CHILD = textwrap.dedent("""
    import os, signal, sys, time
    import numpy as np, rmbcore

    # Ctrl-C raises KeyboardInterrupt even when this test runs as a background job of a shell
    # without job control, whose children start with SIGINT ignored (Python then installs no handler).
    signal.signal(signal.SIGINT, signal.default_int_handler)

    def threads():
        # Threads not exiting. pthread_join returns once a thread has let go of its memory, a moment
        # before the kernel takes it off /proc/self/task (longer on a loaded machine); from the start of
        # its exit the kernel marks it PF_EXITING (0x4 in the flags, field 9 of its stat).
        alive = 0
        for tid in os.listdir("/proc/self/task"):
            try:
                with open(f"/proc/self/task/{tid}/stat") as f:
                    flags = int(f.read().rsplit(")", 1)[1].split()[6])
            except (OSError, IndexError, ValueError):
                continue  # gone meanwhile
            alive += not flags & 0x4
        return alive

    grid = np.random.default_rng(1).random((700, 700)) < 0.1
    grid[0, 0] = grid[-1, -1] = False
    k = 40000  # dijkstra corner to corner: tens of milliseconds each, tens of minutes in all
    starts, goals = [(0, 0)] * k, [(699, 699)] * k
    before = threads()
    try:
        print("started", before, flush=True)
        rmbcore.plan_many(grid, starts, goals, algorithm="dijkstra", threads=2)
    except KeyboardInterrupt:
        print("interrupted", threads() - before, flush=True)
        sys.exit(0)
    print("finished", flush=True)
""")


def _live_threads(pid: int) -> int:
    """Threads of process ``pid`` not exiting (as the child's ``threads()``)."""
    alive = 0
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/stat") as f:
                alive += not int(f.read().rsplit(")", 1)[1].split()[6]) & 0x4
        except (OSError, IndexError, ValueError):
            continue
    return alive


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="counts threads through /proc (Linux)")
def test_sigint_during_plan_many_raises_keyboard_interrupt_and_joins_the_threads():
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in child.stdout], daemon=True).start()
    try:
        started = lines.get(timeout=120).split()
        assert started[:1] == ["started"], started
        # Into the batch: its worker threads are running.
        while _live_threads(child.pid) <= int(started[1]):
            assert child.poll() is None, child.stderr.read()
            time.sleep(0.01)
        child.send_signal(signal.SIGINT)
        try:
            line = lines.get(timeout=120).split()
        except queue.Empty:
            line = ["(no answer 120 s after SIGINT)"]
        child.wait(timeout=120)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert line[:1] == ["interrupted"], f"{line}: {child.stderr.read()[-2000:] if child.stderr else ''}"
    assert int(line[1]) == 0, "worker threads still alive after KeyboardInterrupt"
    assert child.returncode == 0
