"""The cost search and costmap Planners against independent checks, on random maps.

Three parts, each printing its counts (bench/results/reliability.md records a run):

* **Oracle.** astar (Euclidean and octile heuristics) and dijkstra with ``open_list="radix"``
  over float costs (a ``Planner``) and, for costmap codes, over the codes (``Planner.from_costmap``),
  under the three diagonal rules, against ``scipy.sparse.csgraph.dijkstra`` on the weighted move
  graph this script builds itself (a move costs its length, 1 or sqrt 2, times the cost of the cell
  it enters, in float64). Cost families: ``ulp`` (float32 costs 0-3 ulps apart, around 1 and around
  1000), ``integers``, ``large`` (log-uniform up to 1e6), ``buckets`` (largest cost around 2,895,
  where the cost search's keys stop fitting its 65,536 buckets and the radix heap plans), ``codes``
  (nav2 codes, multipliers 0 to 1e4, the three unknown policies, costs computed here from nav2's
  rule; each codes plan must also equal the plan over its float costs exactly: path, counters and
  weighted_cost) and ``big`` (maps above 2^22 cells, beyond the cost search's flat state). A plan is a
  mismatch when its status disagrees with the oracle (found iff reachable), its path is not a chain
  of legal moves from start to goal, its ``weighted_cost`` differs from that path's cost summed here
  (relative 1e-12), or from the oracle's optimum by more than 1e-9 relative; the largest relative
  difference from the optimum is reported.
* **Updates.** A ``from_costmap`` Planner takes whole-map and window updates (``update_costmap``);
  after each, its codes and its plans (astar and dijkstra, radix and indexed, rmb, rmb with a
  corridor) must equal those of a fresh Planner over the updated codes: path, status, counters and
  weighted_cost.
* **Threads.** Three threads plan on one costmap Planner while the main thread applies updates that
  cycle through a few costmap versions; every result must equal the result of one version's fresh
  Planner for that query.

Usage::

    python bench/oracle_sweep.py --maps 3000 --big 3 --update-maps 120 --thread-seconds 60 --seed 1
"""

from __future__ import annotations

import argparse
import math
import os
import random
import sys
import threading
import time

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import rmbcore

SQRT2 = math.sqrt(2.0)
DIAGONALS = ("no_corner_cut", "allow", "never")
SEARCHES = (("astar", "euclidean"), ("astar", "octile"), ("dijkstra", "euclidean"))
CARDINAL = [(1, 0), (0, 1), (-1, 0), (0, -1)]
DIAGONAL = [(-1, -1), (-1, 1), (1, -1), (1, 1)]
TOLERANCE = 1e-9  # relative, from the optimum: the searches rank diagonal moves by float32 sqrt 2


# ---------------------------------------------------------------------------------------------
# The oracle: the move graph and its shortest paths, built here from the rule (README, Conventions).
# ---------------------------------------------------------------------------------------------

def move_graph(blocked: np.ndarray, costs: np.ndarray, diagonal: str) -> csr_matrix:
    h, w = blocked.shape
    free = ~blocked
    index = np.arange(h * w, dtype=np.int64).reshape(h, w)
    cost64 = costs.astype(np.float64)
    rows, cols, weights = [], [], []
    for dr, dc in CARDINAL + ([] if diagonal == "never" else DIAGONAL):
        r0, r1, c0, c1 = max(0, -dr), h - max(0, dr), max(0, -dc), w - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc and diagonal == "no_corner_cut":
            ok &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
        rows.append(index[r0:r1, c0:c1][ok])
        cols.append(index[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok])
        weights.append((SQRT2 if dr and dc else 1.0) * cost64[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok])
    return csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w))


def optimum(blocked: np.ndarray, costs: np.ndarray, diagonal: str, start) -> np.ndarray:
    dist = dijkstra(move_graph(blocked, costs, diagonal), indices=start[0] * blocked.shape[1] + start[1])
    return dist.reshape(blocked.shape)


def path_cost(cells: np.ndarray, blocked: np.ndarray, costs: np.ndarray, diagonal: str, start, goal) -> float | None:
    """The cost of a chain of single moves, or None when it is not a legal path from start to goal."""
    if len(cells) == 0 or tuple(cells[0]) != tuple(start) or tuple(cells[-1]) != tuple(goal):
        return None
    if blocked[cells[:, 0], cells[:, 1]].any():
        return None
    steps = np.diff(cells, axis=0)
    if len(steps) and (np.abs(steps).max() > 1 or (np.abs(steps).sum(axis=1) == 0).any()):
        return None
    diagonal_steps = (steps[:, 0] != 0) & (steps[:, 1] != 0)
    if diagonal == "never" and diagonal_steps.any():
        return None
    if diagonal == "no_corner_cut" and diagonal_steps.any():
        at, step = cells[:-1][diagonal_steps], steps[diagonal_steps]
        if blocked[at[:, 0] + step[:, 0], at[:, 1]].any() or blocked[at[:, 0], at[:, 1] + step[:, 1]].any():
            return None
    lengths = np.where(diagonal_steps, SQRT2, 1.0)
    return float((lengths * costs[cells[1:, 0], cells[1:, 1]].astype(np.float64)).sum())


# ---------------------------------------------------------------------------------------------
# Random maps of each cost family
# ---------------------------------------------------------------------------------------------

def obstacles(rng: np.random.Generator, shape) -> np.ndarray:
    blocked = rng.random(shape) < rng.uniform(0.0, 0.35)
    for _ in range(int(rng.integers(0, 4))):  # a few walls with a gap
        if rng.random() < 0.5:
            r = int(rng.integers(0, shape[0]))
            blocked[r, :] = True
            blocked[r, int(rng.integers(0, shape[1]))] = False
        else:
            c = int(rng.integers(0, shape[1]))
            blocked[:, c] = True
            blocked[int(rng.integers(0, shape[0])), c] = False
    return blocked


def ulp_costs(rng, shape):
    base = np.float32(rng.choice([1.0, 1.0, 1000.0]))
    bits = np.full(shape, base, np.float32).view(np.int32) + rng.integers(0, 4, size=shape).astype(np.int32)
    return bits.view(np.float32)


def integer_costs(rng, shape):
    return rng.integers(1, int(rng.choice([2, 3, 10, 255, 1000])) + 1, size=shape).astype(np.float32)


def large_costs(rng, shape):
    return np.exp(rng.uniform(0.0, math.log(1e6), size=shape)).astype(np.float32).clip(1.0, 1e6)


def bucket_costs(rng, shape):
    # The cost search's keys fit its buckets while (sqrt 2 * largest + 1.5) * 16 + 2 <= 65,536: largest <= 2,895.3.
    top = float(rng.choice([2894.0, 2895.0, 2895.25, 2895.3, 2895.35, 2896.0, 3000.0]))
    costs = rng.uniform(1.0, top, size=shape).astype(np.float32)
    costs.flat[int(rng.integers(0, costs.size))] = np.float32(top)
    return costs


def random_codes(rng, shape) -> np.ndarray:
    """nav2-like codes: lethal obstacles, inscribed and decaying inflated codes around them, noise, unknown."""
    blocked = obstacles(rng, shape)
    codes = np.zeros(shape, np.uint8)
    if blocked.any():
        distance = np.sqrt(rmbcore._core.squared_distance_transform(blocked))
        inflated = 252.0 * np.exp(-float(rng.uniform(0.2, 1.5)) * (distance - 1.0))
        codes = np.where(distance <= 1.0, 253, np.clip(inflated, 0, 252)).astype(np.uint8)
        codes[blocked] = 254
    noise = rng.random(shape) < 0.1
    codes[noise & (codes < 253)] = rng.integers(0, 253, size=int((noise & (codes < 253)).sum()))
    codes[rng.random(shape) < 0.03] = 255
    return codes


def costs_of_codes(codes: np.ndarray, multiplier: float, unknown) -> tuple[np.ndarray, np.ndarray]:
    """nav2's rule, computed here: code c <= 252 costs float32(1 + m c / 252); 253, 254 blocked; 255 by policy."""
    effective = codes.astype(np.int64)
    if unknown == "free":
        effective = np.where(codes == 255, 0, effective)
    elif unknown != "blocked":
        effective = np.where(codes == 255, int(unknown), effective)
    blocked = (effective >= 253)
    costs = (1.0 + (multiplier / 252.0) * np.minimum(effective, 252).astype(np.float64)).astype(np.float32)
    return blocked, costs


# ---------------------------------------------------------------------------------------------
# Part 1: radix plans against the oracle
# ---------------------------------------------------------------------------------------------

class Tally:
    def __init__(self) -> None:
        self.maps = self.plans = self.mismatches = 0
        self.compared = self.unequal = 0  # codes against their float costs
        self.max_relative = 0.0
        self.examples: list[str] = []

    def check(self, result, blocked, costs, diagonal, start, goal, best: float, where: str) -> None:
        self.plans += 1
        problem = None
        if math.isinf(best):
            if result.status != "no_path":
                problem = f"status {result.status}, the oracle: unreachable"
        elif not result.found:
            problem = f"status {result.status}, the oracle: {best!r}"
        else:
            cost = path_cost(result.cells(), blocked, costs, diagonal, start, goal)
            if cost is None:
                problem = "not a legal path"
            elif abs(cost - result.weighted_cost) > 1e-12 * max(1.0, cost):
                problem = f"weighted_cost {result.weighted_cost!r}, its path sums to {cost!r}"
            else:
                relative = abs(result.weighted_cost - best) / best if best > 0 else abs(result.weighted_cost)
                self.max_relative = max(self.max_relative, relative)
                if relative > TOLERANCE:
                    problem = f"weighted_cost {result.weighted_cost!r}, the optimum {best!r}"
        if problem:
            self.mismatches += 1
            if len(self.examples) < 10:
                self.examples.append(f"{where}: {problem}")


def free_cell(rng, blocked):
    free = np.flatnonzero(~blocked.ravel())
    i = int(free[int(rng.integers(0, free.size))])
    return divmod(i, blocked.shape[1])


def sweep_family(family: str, rng, tally: Tally, shape, goals: int, diagonals=DIAGONALS) -> None:
    codes = multiplier = unknown = None
    if family == "codes":
        codes = random_codes(rng, shape)
        multiplier = float(rng.choice([0.0, 1.0, 2.0, 4.032, 50.0, 2894.0, 2895.0, 3000.0, 1e4]))
        unknown = ["blocked", "free", int(rng.integers(0, 253))][int(rng.integers(0, 3))]
        blocked, costs = costs_of_codes(codes, multiplier, unknown)
    else:
        blocked = obstacles(rng, shape)
        make = {"ulp": ulp_costs, "integers": integer_costs, "large": large_costs, "buckets": bucket_costs,
                "big": integer_costs}[family]
        costs = make(rng, shape)
    if blocked.all():
        return
    tally.maps += 1
    planners = {"floats": rmbcore.Planner(blocked, costs)}
    if codes is not None:
        planners["codes"] = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier, unknown=unknown)
    start = free_cell(rng, blocked)
    targets = [free_cell(rng, blocked) for _ in range(goals)]
    for diagonal in diagonals:
        best = optimum(blocked, costs, diagonal, start)
        for goal in targets:
            for algorithm, heuristic in SEARCHES:
                results = {}
                for name, planner in planners.items():
                    r = results[name] = planner.plan(start, goal, algorithm=algorithm, heuristic=heuristic,
                                                     diagonal=diagonal, open_list="radix")
                    where = f"{family} {shape} {name} {algorithm}/{heuristic} {diagonal} {start}->{goal}"
                    tally.check(r, blocked, costs, diagonal, start, goal, float(best[goal]), where)
                if "codes" in results:  # the codes plan exactly as their float costs (path, counters, cost)
                    tally.compared += 1
                    a, b = results["codes"], results["floats"]
                    if not (same(a, b) and a.checked == b.checked):
                        tally.unequal += 1
                        if len(tally.examples) < 10:
                            tally.examples.append(f"{where}: codes and floats differ (multiplier {multiplier})")


# ---------------------------------------------------------------------------------------------
# Part 2: updated costmap Planners against fresh ones
# ---------------------------------------------------------------------------------------------

UPDATE_OPTIONS = ({"algorithm": "astar", "open_list": "radix"}, {"algorithm": "dijkstra", "open_list": "radix"},
                  {"algorithm": "astar"}, {"algorithm": "rmb", "n": 3}, {"algorithm": "rmb", "n": 3, "corridor": 2})


def same(a, b) -> bool:
    return (a.status == b.status and np.array_equal(a.path, b.path) and a.expanded == b.expanded
            and a.generated == b.generated and (a.weighted_cost == b.weighted_cost or not a.found))


def sweep_updates(rng, maps: int, updates: int, queries: int) -> dict:
    out = {"maps": 0, "whole": 0, "windows": 0, "plans": 0, "mismatches": 0, "examples": []}
    for trial in range(maps):
        shape = tuple(int(v) for v in rng.integers(10, 160, size=2))
        codes = random_codes(rng, shape)
        multiplier = float(rng.choice([0.0, 2.0, 4.032, 50.0, 2895.0, 1e4]))
        unknown = ["blocked", "free", 100][trial % 3]
        planner = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier, unknown=unknown)
        out["maps"] += 1
        for step in range(updates):
            if rng.random() < 0.3:
                codes = random_codes(rng, shape)
                planner.update_costmap(codes)
                out["whole"] += 1
            else:
                r0, c0 = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
                h, w = int(rng.integers(1, shape[0] - r0 + 1)), int(rng.integers(1, shape[1] - c0 + 1))
                window = random_codes(rng, (h, w))
                codes = codes.copy()
                codes[r0:r0 + h, c0:c0 + w] = window
                planner.update_costmap(window, origin=(r0, c0))
                out["windows"] += 1
            fresh = rmbcore.Planner.from_costmap(codes, cost_travel_multiplier=multiplier, unknown=unknown)
            blocked = costs_of_codes(codes, multiplier, unknown)[0]
            if not np.array_equal(planner.costmap_codes(), fresh.costmap_codes()):
                out["mismatches"] += 1
                out["examples"].append(f"map {trial} step {step}: codes differ")
            if blocked.all():
                continue
            for _ in range(queries):
                start, goal = free_cell(rng, blocked), free_cell(rng, blocked)
                for options in UPDATE_OPTIONS:
                    out["plans"] += 1
                    if not same(planner.plan(start, goal, **options), fresh.plan(start, goal, **options)):
                        out["mismatches"] += 1
                        if len(out["examples"]) < 10:
                            out["examples"].append(f"map {trial} step {step} {options} {start}->{goal}")
    return out


# ---------------------------------------------------------------------------------------------
# Part 3: plans in threads while updates go in
# ---------------------------------------------------------------------------------------------

def _plan_until(k: int, stop: threading.Event, shared, pairs, options, expected, counts: list[int]) -> None:
    """Random queries on the shared Planner until `stop`: counts[0] plans, counts[1] matching no version."""
    local = random.Random(k)
    while not stop.is_set():
        q, o = local.randrange(len(pairs)), local.randrange(len(options))
        r = shared.plan(*pairs[q], **options[o])
        counts[0] += 1
        counts[1] += (r.status, r.path.tobytes(), r.weighted_cost) not in expected[q][o]


def sweep_threads(rng, seconds: float, threads: int = 3, versions: int = 4, queries: int = 40) -> dict:
    out = {"rounds": 0, "plans": 0, "updates": 0, "unmatched": 0}
    deadline = time.monotonic() + seconds
    options = ({"algorithm": "astar", "open_list": "radix"}, {"algorithm": "rmb", "n": 3})
    while time.monotonic() < deadline:
        shape = tuple(int(v) for v in rng.integers(40, 120, size=2))
        states = [random_codes(rng, shape) for _ in range(versions)]
        free = ~np.logical_or.reduce([s >= 253 for s in states])  # free in every version
        if free.sum() < 2:
            continue
        cells = np.argwhere(free)
        pairs = [(tuple(map(int, cells[i])), tuple(map(int, cells[j])))
                 for i, j in rng.integers(0, len(cells), size=(queries, 2))]
        expected = [[{} for _ in options] for _ in pairs]
        for state in states:
            fresh = rmbcore.Planner.from_costmap(state)
            for q, (s, g) in enumerate(pairs):
                for o, opts in enumerate(options):
                    r = fresh.plan(s, g, **opts)
                    expected[q][o][(r.status, r.path.tobytes(), r.weighted_cost)] = True
        shared = rmbcore.Planner.from_costmap(states[0])
        stop = threading.Event()
        counts = [[0, 0] for _ in range(threads)]
        workers = [threading.Thread(target=_plan_until, args=(k, stop, shared, pairs, options, expected, counts[k]))
                   for k in range(threads)]
        for t in workers:
            t.start()
        round_end = min(deadline, time.monotonic() + 5.0)
        v = 0
        while time.monotonic() < round_end:
            v = (v + 1) % versions
            if rng.random() < 0.5:
                shared.update_costmap(states[v])
            else:  # the changed rows of the next version as a window
                changed = np.flatnonzero((states[v] != shared.costmap_codes()).any(axis=1))
                if changed.size:
                    r0, r1 = int(changed[0]), int(changed[-1]) + 1
                    shared.update_costmap(np.ascontiguousarray(states[v][r0:r1]), origin=(r0, 0))
                else:
                    shared.update_costmap(states[v])
            out["updates"] += 1
            time.sleep(0.001)
        stop.set()
        for t in workers:
            t.join()
        out["rounds"] += 1
        out["plans"] += sum(c[0] for c in counts)
        out["unmatched"] += sum(c[1] for c in counts)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", type=int, default=600, help="maps of the oracle part, over the families")
    parser.add_argument("--goals", type=int, default=2, help="goals per map (each planned 3 x 3 ways per planner)")
    parser.add_argument("--big", type=int, default=1, help="maps above 2^22 cells")
    parser.add_argument("--update-maps", type=int, default=30)
    parser.add_argument("--updates", type=int, default=10, help="updates per map")
    parser.add_argument("--update-queries", type=int, default=3, help="queries after each update")
    parser.add_argument("--thread-seconds", type=float, default=15.0)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    started = time.monotonic()
    print(f"load average {os.getloadavg()[0]:.2f}; rmbcore {rmbcore.__file__}")

    families = ("ulp", "integers", "large", "buckets", "codes")
    tallies = {family: Tally() for family in families + ("big",)}
    for k in range(args.maps):
        family = families[k % len(families)]
        shape = tuple(int(v) for v in rng.integers(8, 140, size=2))
        sweep_family(family, rng, tallies[family], shape, args.goals)
    for k in range(args.big):  # above 2^22 cells: one diagonal rule each, the graph is large
        shape = (2049 + k, 2050)
        sweep_family("big", rng, tallies["big"], shape, args.goals, diagonals=(DIAGONALS[k % 3],))
    oracle_time = time.monotonic() - started

    print("\n| family | maps | plans | mismatches | largest relative error |\n|---|--:|--:|--:|--:|")
    total = Tally()
    for family, t in tallies.items():
        print(f"| {family} | {t.maps} | {t.plans} | {t.mismatches} | {t.max_relative:.2g} |")
        total.maps += t.maps
        total.plans += t.plans
        total.mismatches += t.mismatches
        total.max_relative = max(total.max_relative, t.max_relative)
        total.examples += t.examples
        total.compared += t.compared
        total.unequal += t.unequal
    print(f"| all | {total.maps} | {total.plans} | {total.mismatches} | {total.max_relative:.2g} |")
    print(f"\ncodes against their float costs: {total.compared} pairs of plans, {total.unequal} not equal "
          "(path, expanded, generated, checked, weighted_cost)")
    for line in total.examples[:10]:
        print("  mismatch:", line)
    print(f"({oracle_time:.0f} s)")

    t0 = time.monotonic()
    updates = sweep_updates(rng, args.update_maps, args.updates, args.update_queries)
    print(f"\nupdates: {updates['maps']} maps, {updates['whole']} whole-map and {updates['windows']} window updates, "
          f"{updates['plans']} plans against fresh Planners, {updates['mismatches']} mismatches "
          f"({time.monotonic() - t0:.0f} s)")
    for line in updates["examples"]:
        print("  mismatch:", line)

    t0 = time.monotonic()
    threaded = sweep_threads(rng, args.thread_seconds)
    print(f"threads: {threaded['plans']} plans in 3 threads while {threaded['updates']} updates went in "
          f"({threaded['rounds']} maps), {threaded['unmatched']} results matching no costmap version "
          f"({time.monotonic() - t0:.0f} s)")
    print(f"\ntotal {time.monotonic() - started:.0f} s; load average {os.getloadavg()[0]:.2f}")
    return 1 if total.mismatches or total.unequal or updates["mismatches"] or threaded["unmatched"] else 0


if __name__ == "__main__":
    sys.exit(main())
