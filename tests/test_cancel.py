"""Cancelling searches from another thread: ``rmbcore.CancelToken``.

A token handed to ``plan``, ``Planner.plan`` or ``plan_many`` stops the
searches given it at their next checkpoint (every 1024 expansions) with
status ``"cancelled"`` and no path. The long searches here would run for
seconds (one 4000 x 4000 flood) to hours (a batch) if the token were not
read inside the search; the tests assert the status and counters, never a
time (the joins have a generous deadline only to catch a hang).
"""

from __future__ import annotations

import threading

import numpy as np
import pytest

import rmbcore

DEADLINE = 120.0  # seconds: a hang detector for a loaded machine, not a speed bound


def _walled_off(size: int) -> np.ndarray:
    """A free square whose far corner is walled off: a search for it floods every other cell."""
    grid = np.zeros((size, size), bool)
    grid[size - 3, size - 3 :] = True
    grid[size - 3 :, size - 3] = True
    return grid


def _in_thread(call):
    """Run ``call`` in a thread; returns (started event, thread, result box)."""
    started, box = threading.Event(), {}

    def run():
        started.set()
        box["result"] = call()

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return started, thread, box


def test_a_4000_square_search_cancelled_from_another_thread_returns_cancelled():
    grid = _walled_off(4000)
    planner = rmbcore.Planner(grid)
    token = rmbcore.CancelToken()
    started, thread, box = _in_thread(
        lambda: planner.plan((0, 0), (3999, 3999), algorithm="dijkstra", cancel=token))
    assert started.wait(DEADLINE)
    token.cancel()
    thread.join(DEADLINE)
    assert not thread.is_alive(), "the search did not stop when its token was cancelled"
    r = box["result"]
    assert r.status == "cancelled" and not r.found
    assert r.path.shape == (0, 2) and r.cost == float("inf")
    # Stopped inside the search: a full flood expands every reachable cell.
    reachable = grid.size - 9
    assert r.expanded < reachable
    assert token.cancelled
    # Reset, the same token lets the next search run to its end (a small query).
    token.reset()
    assert not token.cancelled
    assert planner.plan((0, 0), (50, 50), algorithm="dijkstra", cancel=token).found


@pytest.mark.parametrize("algorithm", list(rmbcore.ALGORITHMS))
def test_a_cancelled_token_stops_every_planner_at_its_first_checkpoint(algorithm):
    grid = np.zeros((300, 300), bool)
    token = rmbcore.CancelToken()
    token.cancel()
    r = rmbcore.plan(grid, (0, 0), (299, 299), algorithm=algorithm, cancel=token)
    assert r.status == "cancelled" and r.expanded == 0 and r.path.shape == (0, 2)
    r = rmbcore.Planner(grid).plan((0, 0), (299, 299), algorithm=algorithm, cancel=token)
    assert r.status == "cancelled" and r.expanded == 0
    # Without the token the same query is found: the status above is the token's doing.
    assert rmbcore.plan(grid, (0, 0), (299, 299), algorithm=algorithm).found


def test_a_costmap_planner_honours_the_token():
    codes = np.zeros((300, 300), np.uint8)
    codes[100:200, 150] = 254
    planner = rmbcore.Planner.from_costmap(codes)
    token = rmbcore.CancelToken()
    token.cancel()
    for algorithm in ("astar", "dijkstra", "rmb"):
        assert planner.plan((0, 0), (299, 299), algorithm=algorithm, cancel=token).status == "cancelled"
    token.reset()
    assert planner.plan((0, 0), (299, 299), algorithm="astar", cancel=token).found


def test_plan_many_cancelled_from_another_thread_returns_every_result():
    grid = _walled_off(700)
    k = 4000  # a flood of 490,000 cells each: minutes in all unless cancelled
    token = rmbcore.CancelToken()
    started, thread, box = _in_thread(
        lambda: rmbcore.plan_many(grid, [(0, 0)] * k, [(699, 699)] * k, algorithm="dijkstra", threads=2,
                                  cancel=token))
    assert started.wait(DEADLINE)
    token.cancel()
    thread.join(DEADLINE)
    assert not thread.is_alive(), "the batch did not stop when its token was cancelled"
    results = box["result"]
    assert len(results) == k
    statuses = {r.status for r in results}
    assert statuses <= {"no_path", "cancelled"}, statuses
    assert results[-1].status == "cancelled"  # the batch stopped before its last query
    assert all(r.path.shape == (0, 2) for r in results)


@pytest.mark.parametrize("bad", [True, 1, "cancel", object(), threading.Event()])
def test_a_bad_cancel_argument_is_a_type_error_naming_it(bad):
    grid = np.zeros((5, 5), bool)
    for call in (lambda: rmbcore.plan(grid, (0, 0), (4, 4), cancel=bad),
                 lambda: rmbcore.Planner(grid).plan((0, 0), (4, 4), cancel=bad),
                 lambda: rmbcore.plan_many(grid, [(0, 0)], [(4, 4)], cancel=bad)):
        message = r"cancel must be a rmbcore\.CancelToken or None, got " + type(bad).__name__
        with pytest.raises(TypeError, match=message):
            call()
