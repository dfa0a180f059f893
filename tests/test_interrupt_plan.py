"""Ctrl-C during one long ``rmbcore.plan`` or ``Planner.plan``: KeyboardInterrupt at the next checkpoint.

As tests/test_interrupt.py does for ``plan_many``, the search runs in a subprocess (a signal to this
process would interrupt pytest itself). The search — RMB with n = 800 on an empty 800 x 800 grid
whose goal is walled off, so the complete fallback sweeps 8 x 800 cells from each of 640,000 cells —
takes minutes uninterrupted (the 600 x 600 one took 52 s with a load of 6 on 2 cores). The signal is
sent once the child has spent 0.5 s of CPU time in the search; the test then waits at most 60 s for
the answer and asserts it came within 20 s, far below the search's length, so an interrupt acted on
only when the search ends fails it (the target, about 100 ms, is not timed here). The child then
plans again: a Ctrl-C leaves no flag set behind it, nor the CancelToken it was given cancelled.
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
    import signal, sys, time
    import numpy as np, rmbcore

    # Ctrl-C raises KeyboardInterrupt even when this test runs as a background job (SIGINT ignored).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    how = sys.argv[1]
    N = 800
    grid = np.zeros((N, N), bool)
    grid[N - 3, N - 3:] = grid[N - 3:, N - 3] = True  # the goal (N - 1, N - 1) walled off
    planner = rmbcore.Planner(grid)
    token = rmbcore.CancelToken() if how == "token" else None
    query = dict(algorithm="rmb", n=N)
    try:
        print("started", flush=True)
        if how == "plan":
            rmbcore.plan(grid, (0, 0), (N - 1, N - 1), **query)
        else:
            planner.plan((0, 0), (N - 1, N - 1), cancel=token, **query)
    except KeyboardInterrupt:
        ended = time.monotonic()
        again = (rmbcore.plan(grid, (0, 0), (5, 5), algorithm="astar") if how == "plan" else
                 planner.plan((0, 0), (5, 5), algorithm="astar", cancel=token))
        print("interrupted", ended, again.status, token is not None and token.cancelled, flush=True)
        sys.exit(0)
    print("finished", flush=True)
""")


def _cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads the child's CPU time from /proc (Linux)")
@pytest.mark.parametrize("how", ["plan", "Planner.plan", "token"])
def test_sigint_during_one_long_plan_raises_keyboard_interrupt_soon(how: str) -> None:
    child = subprocess.Popen([sys.executable, "-c", CHILD, how], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in child.stdout], daemon=True).start()
    try:
        assert lines.get(timeout=120).split() == ["started"]
        begun = _cpu_seconds(child.pid)
        while _cpu_seconds(child.pid) < begun + 0.5:  # into the search
            assert child.poll() is None, child.stderr.read()
            time.sleep(0.01)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        try:
            line = lines.get(timeout=60).split()
            child.wait(timeout=60)
        except queue.Empty:
            line = ["(no answer 60 s after SIGINT)"]
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert line[:1] == ["interrupted"], f"{line}: {child.stderr.read()[-2000:] if child.stderr else ''}"
    assert float(line[1]) - sent < 20.0, f"KeyboardInterrupt {float(line[1]) - sent:.1f} s after SIGINT"
    assert line[2:] == ["found", "False"], line  # the next plan runs; the token is not left cancelled
    assert child.returncode == 0
