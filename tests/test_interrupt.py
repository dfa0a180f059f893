"""Ctrl-C during ``plan_many``: KeyboardInterrupt soon, every worker thread joined.

The batch runs in a subprocess (a signal to this process would interrupt
pytest itself) and would take far longer than the test if not interrupted.
The target is to return within 0.5 s of the signal; the test asserts only a
bound many times that (10 s), generous enough for a loaded machine: it checks
for a hang (the batch finishing first, or an interrupt acted on only at the
end of the batch), not for speed.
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
    import os, sys, time
    import numpy as np, rmbcore

    def threads():
        return len(os.listdir("/proc/self/task"))

    grid = np.random.default_rng(1).random((700, 700)) < 0.1
    grid[0, 0] = grid[-1, -1] = False
    k = 4000  # dijkstra corner to corner: tens of milliseconds each, minutes in all
    starts, goals = [(0, 0)] * k, [(699, 699)] * k
    before = threads()
    print("started", flush=True)
    try:
        rmbcore.plan_many(grid, starts, goals, algorithm="dijkstra", threads=2)
    except KeyboardInterrupt:
        print("interrupted", threads() - before, flush=True)
        sys.exit(0)
    print("finished", flush=True)
""")


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="counts threads through /proc (Linux)")
def test_sigint_during_plan_many_raises_keyboard_interrupt_and_joins_the_threads():
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in child.stdout], daemon=True).start()
    try:
        assert lines.get(timeout=120).strip() == "started"
        time.sleep(1.0)  # into the batch
        assert child.poll() is None, child.stderr.read()
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        try:
            line = lines.get(timeout=30).split()
        except queue.Empty:
            line = ["(no answer 30 s after SIGINT)"]
        waited = time.monotonic() - sent
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert line[:1] == ["interrupted"], f"{line}: {child.stderr.read()[-2000:] if child.stderr else ''}"
    assert int(line[1]) == 0, "worker threads still alive after KeyboardInterrupt"
    assert child.returncode == 0
    assert waited < 10.0, f"KeyboardInterrupt {waited:.1f} s after SIGINT"
