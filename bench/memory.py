"""Peak memory and time of queries on large maps, each in a fresh process.

Every measurement runs in a subprocess of its own (``python bench/memory.py
--case ...``), so its peak RSS (``VmHWM`` of ``/proc/self/status``) is that
measurement's alone. Each grid is all free: a sparse file of zeros (a hole,
no disk blocks) memory-mapped read-only with ``np.memmap``, so only the pages
the search reads become resident, and they sit in a mapping of their own. The
grid's resident share is measured (the ``Rss`` of that mapping in
``/proc/self/smaps`` after the query) and reported apart, so the search
state's share is visible: ``search = peak - RSS before the query - grid
resident`` (the interpreter, numpy and rmbcore are in the baseline).
(``np.zeros`` would do as well for the total, but its anonymous mapping can
merge with the planner's allocations, so its share could not be told apart.)

Cases (``S`` = 4096, 16384, 20000):

* ``short``: rmb (the default planner) from the centre to a goal (30, 40)
  cells away, through ``rmbcore.plan`` and through ``rmbcore.Planner``
  (constructor and first query timed apart).
* ``long``: Dijkstra from the centre to a goal ``r`` cells along the row, ``r``
  chosen so the cells with g < r (an octagon of 2.83 r^2 cells) are 1 % of
  the map; the expanded count is printed.
* ``threads``: 8 Python threads, each planning 20 short queries with
  ``rmbcore.plan`` on its own 4096^2 grid, all alive at once (a barrier) when
  the peak is read.
* ``repeat``: the per-call time of repeated short ``plan()`` calls (median of
  10 to 300 calls, 3 s at most, after a first call) at 4096^2 and 4097^2, just
  below and above 2^24 cells.
* ``limit``: the error a grid of 2^31 cells (65536 x 32768) gives.

* ``costmap`` (``--costmap SIDE ...``): the peak of ``rmbcore.costmap`` on a
  SIDE^2 bool map with 2 % obstacles, beyond its input and its output, in
  bytes per cell; ``--baseline DIR`` runs another rmbcore package (a folder
  put first on ``PYTHONPATH``) alternating with this one and prints the
  ratios and whether the codes are the same.

Run the same script with the build before the change and the build after it,
then compare::

    /work/venvs/old/bin/python bench/memory.py --out before.json
    /work/venvs/membench/bin/python bench/memory.py --out after.json
    python bench/memory.py --compare before.json after.json

Each case runs ``--repeats`` times (3), each time in a fresh process; the
row keeps the fastest run's times and the largest peak. Cases on maps above 2^28
cells (20000^2) run once: the old build needs over 6 GB and seconds
for each. ``--compare`` takes comma-separated files per side, a later file's
rows replacing an earlier's (e.g. ``before.json,before_small.json``).

Cases run one at a time; a case is skipped (and says so) when the machine has
less memory available than 1.3 x 16 bytes per cell + 1 GiB (what the old
build allocates up front) before it starts.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

SIZES = (4096, 16384, 20000)
SHORT_OFFSET = (30, 40)


def status_kib(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"no {field} in /proc/self/status")


def resident_kib(address: int, nbytes: int) -> int:
    """Resident KiB of the mappings overlapping [address, address + nbytes)."""
    total, overlap = 0, False
    with open("/proc/self/smaps") as f:
        for line in f:
            head = line.split()[0]
            if "-" in head and not head.endswith(":"):
                lo, hi = (int(x, 16) for x in head.split("-"))
                overlap = lo < address + nbytes and address < hi
            elif overlap and head == "Rss:":
                total += int(line.split()[1])
    return total


def available_gb() -> float:
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) / 2**20
    return math.nan


def long_radius(side: int) -> int:
    return round(math.sqrt(0.01 * side * side / (2 * math.sqrt(2))))


def free_grid(side: int, directory: str):
    """An all-free side x side bool grid: a sparse file mapped read-only."""
    import numpy as np

    fd, path = tempfile.mkstemp(suffix=".grid", dir=directory)
    try:
        os.ftruncate(fd, side * side)
        return np.memmap(path, dtype=np.bool_, mode="r", shape=(side, side))
    finally:
        os.close(fd)
        os.unlink(path)  # the mapping keeps the file until the process ends


def run_case(kind: str, side: int, via: str, directory: str) -> dict:
    """Runs one measurement in this process; returns what it saw."""
    import numpy as np

    import rmbcore

    out: dict = {"case": kind, "side": side, "via": via}
    if kind == "costmap":
        return costmap_case(side, out)
    base_kib = status_kib("VmRSS")
    if kind == "limit":
        grid = np.zeros((2**16, 2**15), bool)
        try:
            (rmbcore.plan if via == "plan" else lambda g, *_: rmbcore.Planner(g))(grid, (0, 0), (1, 1))
            out["error"] = None
        except Exception as e:  # what it raises is the measurement
            out["error"] = f"{type(e).__name__}: {e}"
        return out
    if kind == "threads":
        n_threads, barrier = 8, threading.Barrier(9)
        grids = [free_grid(side, directory) for _ in range(n_threads)]
        out["rss_before_kib"] = status_kib("VmRSS")
        c = side // 2
        errors: list = []

        def work(k: int) -> None:
            try:
                for i in range(20):
                    r = rmbcore.plan(grids[k], (c + i, c), (c + i + SHORT_OFFSET[0], c + SHORT_OFFSET[1]))
                    assert r.found
            except Exception as e:  # reported, not hidden
                errors.append(repr(e))
            barrier.wait()  # every thread (and its buffers) alive at once
            barrier.wait()

        ts = [threading.Thread(target=work, args=(k,)) for k in range(n_threads)]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        barrier.wait()
        out["time_s"] = time.perf_counter() - t0
        out["peak_kib"] = status_kib("VmHWM")
        out["rss_alive_kib"] = status_kib("VmRSS")
        out["grid_kib"] = sum(resident_kib(g.ctypes.data, g.nbytes) for g in grids)
        barrier.wait()
        for t in ts:
            t.join()
        out["errors"] = errors
        out["search_kib"] = out["peak_kib"] - out["rss_before_kib"] - out["grid_kib"]
        out["base_kib"] = base_kib
        return out

    grid = free_grid(side, directory)
    c = side // 2
    start = (c, c)
    if kind == "long":
        goal, options = (c, c + long_radius(side)), {"algorithm": "dijkstra"}
    else:
        goal, options = (c + SHORT_OFFSET[0], c + SHORT_OFFSET[1]), {}
    out["rss_before_kib"] = status_kib("VmRSS")
    if kind == "repeat":
        rmbcore.plan(grid, start, goal)
        times: list = []
        while len(times) < 10 or (len(times) < 300 and sum(times) < 3.0):
            t0 = time.perf_counter()
            rmbcore.plan(grid, start, goal)
            times.append(time.perf_counter() - t0)
        out["calls"] = len(times)
        out["per_call_s"] = statistics.median(times)
        result = None
    elif via == "plan":
        t0 = time.perf_counter()
        result = rmbcore.plan(grid, start, goal, **options)
        out["time_s"] = time.perf_counter() - t0
    else:
        t0 = time.perf_counter()
        planner = rmbcore.Planner(grid)
        out["construct_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        result = planner.plan(start, goal, **options)
        out["query_s"] = time.perf_counter() - t0
        if hasattr(planner._native, "state_allocated_bytes"):  # the tiled state says what it holds
            out["state_allocated_kib"] = planner._native.state_allocated_bytes / 1024
        out["time_s"] = out["construct_s"] + out["query_s"]
    out["peak_kib"] = status_kib("VmHWM")
    out["grid_kib"] = resident_kib(grid.ctypes.data, grid.nbytes)
    out["search_kib"] = out["peak_kib"] - out["rss_before_kib"] - out["grid_kib"]
    out["base_kib"] = base_kib
    if result is not None:
        out.update(found=result.found, expanded=result.expanded, generated=result.generated, search_s=result.time_s,
                   cost=result.cost, touched_fraction=result.generated / (side * side))
    return out


def costmap_case(side: int, out: dict) -> dict:
    """Peak memory of ``rmbcore.costmap`` on a side x side bool map, beyond its input and its output.

    The input (a bool grid, 2 % obstacles in seeded random blocks) is built a
    row block at a time, so building it leaves no peak behind; the peak RSS is
    then reset (``/proc/self/clear_refs``) and read after the call. The output
    is the Costmap's arrays (codes, occupancy, unknown: 3 bytes a cell).
    """
    import numpy as np

    import rmbcore

    grid = np.zeros((side, side), bool)
    rng = np.random.default_rng(0)
    for r in range(0, side, 256):
        block = grid[r:r + 256]
        block[rng.random(block.shape, dtype=np.float32) < 0.02] = True
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # reset VmHWM to the current RSS
    before = status_kib("VmHWM")
    t0 = time.perf_counter()
    cm = rmbcore.costmap(grid, inscribed_radius=3.0, inflation_radius=12.0, cost_scaling_factor=0.5)
    out["time_s"] = time.perf_counter() - t0
    peak = status_kib("VmHWM")
    output = cm.values.nbytes + cm.occupancy.nbytes + cm.unknown.nbytes
    cells = side * side
    out.update(peak_kib=peak - before, output_bytes_per_cell=output / cells,
               beyond_bytes_per_cell=((peak - before) * 1024 - output) / cells,
               checksum=int(cm.values.astype(np.int64).sum()))
    return out


def costmap_compare(sides, baseline: str | None, repeats: int, tmpdir: str) -> None:
    """``rmbcore.costmap``'s peak beyond input and output, this build against ``baseline``, runs alternating."""
    builds = [("this build", None)] + ([("baseline", baseline)] if baseline else [])
    for side in sides:
        rows = {}
        for _ in range(repeats):
            for name, path in builds:
                env = dict(os.environ)
                if path:
                    env["PYTHONPATH"] = path + os.pathsep + env.get("PYTHONPATH", "")
                proc = subprocess.run([sys.executable, __file__, "--case", "costmap", str(side), "codes",
                                       "--tmpdir", tmpdir], capture_output=True, text=True, env=env)
                if proc.returncode != 0:
                    raise SystemExit(f"{name}, {side}^2: {proc.stderr[-2000:]}")
                run = json.loads(proc.stdout.strip().splitlines()[-1])
                best = rows.get(name)
                if best is None or run["time_s"] < best["time_s"]:
                    peak = max(run["beyond_bytes_per_cell"], best["beyond_bytes_per_cell"]) if best else None
                    rows[name] = run | ({"beyond_bytes_per_cell": peak} if peak is not None else {})
                else:
                    best["beyond_bytes_per_cell"] = max(best["beyond_bytes_per_cell"], run["beyond_bytes_per_cell"])
        for name, row in rows.items():
            print(f"costmap {side}^2, {name}: {row['beyond_bytes_per_cell']:.1f} bytes/cell beyond input and "
                  f"output ({row['output_bytes_per_cell']:.0f} B/cell output), {row['time_s']:.2f} s, "
                  f"checksum {row['checksum']}", flush=True)
        if len(rows) == 2:
            a, b = rows["this build"], rows["baseline"]
            same = "same codes" if a["checksum"] == b["checksum"] else "DIFFERENT codes"
            print(f"costmap {side}^2: memory {a['beyond_bytes_per_cell'] / b['beyond_bytes_per_cell']:.2f} x, "
                  f"time {a['time_s'] / b['time_s']:.2f} x the baseline; {same}; "
                  f"load average {os.getloadavg()[0]:.1f}", flush=True)


def cases(sizes) -> list[tuple[str, int, str]]:
    todo = []
    for side in sizes:
        for kind in ("short", "long"):
            for via in ("plan", "Planner"):
                todo.append((kind, side, via))
    todo.append(("threads", 4096, "plan"))
    todo += [("repeat", 4096, "plan"), ("repeat", 4097, "plan")]
    todo += [("limit", 0, "plan"), ("limit", 0, "Planner")]
    return todo


def summarise(runs: list) -> dict:
    """One row from repeated runs of a case: the fastest run's times, the largest peak."""
    if any("failed" in r for r in runs):
        return next(r for r in runs if "failed" in r)
    timed = [r for r in runs if "time_s" in r or "per_call_s" in r]
    row = dict(min(timed, key=lambda r: r.get("time_s", r.get("per_call_s"))) if timed else runs[0])
    for key in ("peak_kib", "search_kib", "grid_kib"):
        if key in row:
            row[key] = max(r[key] for r in runs)
    row["runs"] = len(runs)
    return row


def run_all(args) -> None:
    results = []
    for kind, side, via in cases(args.sizes):
        # the old build needs 16 bytes per cell up front: leave room
        need = 1.0 + 1.3 * 16 * max(side, 4096) ** 2 / 2**30 * (16 if kind == "threads" else 1)
        if available_gb() < need:
            print(f"skip {kind} {side} {via}: {available_gb():.1f} GB available, want {need:.1f}", flush=True)
            results.append({"case": kind, "side": side, "via": via, "skipped": True})
            continue
        runs = []
        # a map of more than 2^28 cells costs the old build > 4 GiB and seconds a run: once only
        for _ in range(1 if side * side > 2**28 or kind == "limit" else args.repeats):
            proc = subprocess.run([sys.executable, __file__, "--case", kind, str(side), via, "--tmpdir", args.tmpdir],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                runs.append({"case": kind, "side": side, "via": via, "failed": proc.returncode,
                             "stderr": proc.stderr[-2000:]})
                break
            runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
        row = summarise(runs)
        row["load_1min"] = os.getloadavg()[0]  # the machine is shared: how busy it was
        print(json.dumps(row), flush=True)
        results.append(row)
    import rmbcore

    doc = {"python": sys.executable, "rmbcore": os.path.dirname(rmbcore.__file__), "results": results,
           "utc": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=1)


def mib(kib) -> str:
    return "-" if kib is None else f"{kib / 1024:,.0f}"


def ratio(a, b) -> str:
    if a is None or b is None or not a:
        return "-"
    r = b / a
    return f"{r:.1e}" if r < 0.001 else f"{r:.3f}" if r < 0.1 else f"{r:.2f}"


def secs(s) -> str:
    if s is None:
        return "-"
    if s < 1e-3:
        return f"{s * 1e6:.1f} µs"
    return f"{s * 1e3:.2f} ms" if s < 1 else f"{s:.2f} s"


def load_rows(paths: str) -> dict:
    """Rows by case from comma-separated JSON files, a later file's rows replacing an earlier's."""
    rows: dict = {}
    for path in paths.split(","):
        with open(path) as f:
            rows.update({(r["case"], r["side"], r["via"]): r for r in json.load(f)["results"] if "skipped" not in r})
    return rows


def compare(before_path: str, after_path: str) -> None:
    before, after = load_rows(before_path), load_rows(after_path)
    print("| case | grid | via | peak RSS before MiB | after MiB | after/before | search share before MiB"
          " | after MiB | after/before | grid resident before/after MiB | time before | after | after/before |"
          " after: search alone | cells touched (after) |")
    print("|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    for key, b in before.items():
        a = after.get(key, {})
        kind, side, via = key
        if kind in ("repeat", "limit"):
            continue
        label = {"short": "short", "long": "long (1 %)", "threads": "8 threads, short"}[kind]
        via_text = "plan" if kind == "threads" else via
        if via == "Planner":
            t_b = f"{secs(b.get('construct_s'))} + {secs(b.get('query_s'))}"
            t_a = f"{secs(a.get('construct_s'))} + {secs(a.get('query_s'))}"
        else:
            t_b, t_a = secs(b.get("time_s")), secs(a.get("time_s"))
        touched = f"{a['generated']:,} ({100 * a['touched_fraction']:.2f} %)" if "generated" in a else "-"
        print(f"| {label} | {side}² | {via_text} | {mib(b.get('peak_kib'))} | {mib(a.get('peak_kib'))} | "
              f"{ratio(b.get('peak_kib'), a.get('peak_kib'))} | {mib(b.get('search_kib'))} | "
              f"{mib(a.get('search_kib'))} | {ratio(b.get('search_kib'), a.get('search_kib'))} | "
              f"{mib(b.get('grid_kib'))} / {mib(a.get('grid_kib'))} | {t_b} | {t_a} | "
              f"{ratio(b.get('time_s'), a.get('time_s'))} | {secs(a.get('search_s'))} | {touched} |")
    print()
    print("| Planner query (after) | state allocated MiB | cells touched | state bytes per touched cell |")
    print("|---|--:|--:|--:|")
    for (kind, side, _via), a in after.items():
        if "state_allocated_kib" in a:
            print(f"| {kind} {side}² | {a['state_allocated_kib'] / 1024:,.1f} | {a['generated']:,} | "
                  f"{1024 * a['state_allocated_kib'] / a['generated']:,.1f} |")
    print()
    print("| repeated short plan() | per call before | after | after/before |")
    print("|---|--:|--:|--:|")
    for side in (4096, 4097):
        b, a = before.get(("repeat", side, "plan"), {}), after.get(("repeat", side, "plan"), {})
        print(f"| {side}² ({side * side:,} cells) | {secs(b.get('per_call_s'))} | {secs(a.get('per_call_s'))} | "
              f"{ratio(b.get('per_call_s'), a.get('per_call_s'))} |")
    print()
    for via in ("plan", "Planner"):
        for name, doc in (("before", before), ("after", after)):
            print(f"2^31 cells, {via}, {name}: {doc.get(('limit', 0, via), {}).get('error')}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="memory.json", help="where to write this build's results (JSON)")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--repeats", type=int, default=3,
                        help="fresh runs of each case (maps above 2^28 cells: one); fastest time, largest peak")
    parser.add_argument("--tmpdir", default=tempfile.gettempdir(), help="where the sparse grid files go")
    parser.add_argument("--case", nargs=3, metavar=("KIND", "SIDE", "VIA"), help=argparse.SUPPRESS)
    parser.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    parser.add_argument("--costmap", type=int, nargs="+", metavar="SIDE",
                        help="only rmbcore.costmap's peak beyond input and output on SIDE^2 maps")
    parser.add_argument("--baseline", metavar="DIR",
                        help="with --costmap: a folder holding another rmbcore package to compare with (PYTHONPATH)")
    args = parser.parse_args()
    if args.costmap:
        costmap_compare(args.costmap, args.baseline, args.repeats, args.tmpdir)
    elif args.case:
        kind, side, via = args.case
        print(json.dumps(run_case(kind, int(side), via, args.tmpdir)))
    elif args.compare:
        compare(*args.compare)
    else:
        run_all(args)


if __name__ == "__main__":
    main()
