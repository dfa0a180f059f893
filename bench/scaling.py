"""How rmbcore's search scales with the grid, and what plan_many gains from threads.

Part 1 — time, expansions and peak memory versus grid size, 256^2 .. 4096^2,
for astar, jps and rmb n = 3, on generated "forest" maps
(``rmbcore.generate("forest", (N, N), seed)``). Queries cross the map: corner
to corner both ways, west to east and north to south, between the free cells
nearest to points N/20 from the edges. Each (size, planner) runs in a fresh
child process, so its peak memory is its own: the figure is the growth of the
peak resident set (VmHWM) over the process after the grid is built — the
search state (16 bytes per cell), OPEN and the result.

Part 2 — plan_many throughput (queries per second) with 1 and 2 threads on a
1024^2 forest map, the fastest of ``--repeat`` runs.

    python bench/scaling.py                    # both parts, a few minutes
    python bench/scaling.py --sizes 256 512 --no-batch
    python bench/scaling.py --out bench/results/scaling.md
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import rmbcore

PLANNERS = {"astar": {"algorithm": "astar"}, "jps": {"algorithm": "jps"}, "rmb n=3": {"algorithm": "rmb", "n": 3}}


def nearest_free(grid: np.ndarray, cell: tuple[int, int]) -> tuple[int, int]:
    free = np.argwhere(~grid)
    d = np.abs(free - np.asarray(cell)).sum(axis=1)
    r, c = free[int(np.argmin(d))]
    return int(r), int(c)


def crossing_queries(grid: np.ndarray) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    n_rows, n_cols = grid.shape
    m_r, m_c = n_rows // 20, n_cols // 20
    pairs = [((m_r, m_c), (n_rows - 1 - m_r, n_cols - 1 - m_c)),
             ((n_rows - 1 - m_r, m_c), (m_r, n_cols - 1 - m_c)),
             ((n_rows // 2, m_c), (n_rows // 2, n_cols - 1 - m_c)),
             ((m_r, n_cols // 2), (n_rows - 1 - m_r, n_cols // 2))]
    return [(nearest_free(grid, a), nearest_free(grid, b)) for a, b in pairs]


def vm_hwm_bytes() -> int:
    """Peak resident set of this process (Linux /proc; 0 elsewhere)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def reset_peak() -> None:
    """Start the peak over from the current resident set (Linux >= 4.0), so the
    map generator's temporaries do not hide the search's peak."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass


def child(size: int, planner: str, grid_file: str, repeat: int) -> dict:
    grid = np.load(grid_file)  # made by the parent: no generator temporaries here
    queries = crossing_queries(grid)
    reset_peak()
    base = vm_hwm_bytes()
    native = rmbcore.Planner(grid)
    times, expanded, found = [], [], 0
    for s, g in queries:
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            r = native.plan(s, g, **PLANNERS[planner])
            best = min(best, time.perf_counter() - t0)
        times.append(best)
        expanded.append(r.expanded)
        found += r.found
    return {"size": size, "planner": planner, "median_s": statistics.median(times), "max_s": max(times),
            "expanded": statistics.mean(expanded), "found": found, "queries": len(queries),
            "peak_bytes": vm_hwm_bytes() - base,
            "state_bytes_per_cell": native._native.state_bytes_per_cell}


def scaling(sizes: list[int], seed: int, repeat: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            grid_file = os.path.join(tmp, f"forest-{size}.npy")
            np.save(grid_file, rmbcore.generate("forest", (size, size), seed=seed))
            rows += scaling_runs(size, grid_file, repeat)
    return rows


def scaling_runs(size: int, grid_file: str, repeat: int) -> list[dict]:
    rows = []
    for planner in PLANNERS:
        out = subprocess.run([sys.executable, __file__, "--child", str(size), planner, grid_file, str(repeat)],
                             check=True, capture_output=True, text=True)
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
        r = rows[-1]
        print(f"  {size}^2 {planner}: {1e3 * r['median_s']:.2f} ms, peak +{r['peak_bytes'] / 2**20:.1f} MiB",
              file=sys.stderr, flush=True)
    return rows


def batch_throughput(size: int, queries: int, seed: int, repeat: int) -> list[dict]:
    grid = rmbcore.generate("forest", (size, size), seed=seed)
    rng = np.random.default_rng(seed)
    free = np.argwhere(~grid)
    starts = free[rng.integers(0, len(free), queries)]
    goals = free[rng.integers(0, len(free), queries)]
    rows = []
    for algorithm in ("astar", "jps", "rmb"):
        best = {}
        for threads in (1, 2):
            runs = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                rmbcore.plan_many(grid, starts, goals, threads=threads, algorithm=algorithm)
                runs.append(time.perf_counter() - t0)
            best[threads] = min(runs)
        rows.append({"algorithm": algorithm, "queries": queries, "qps1": queries / best[1],
                     "qps2": queries / best[2], "speedup": best[1] / best[2]})
        print(f"  plan_many {algorithm}: x{best[1] / best[2]:.2f}", file=sys.stderr, flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        print(json.dumps(child(int(argv[1]), argv[2], argv[3], int(argv[4]))))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024, 2048, 4096])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--batch-size", type=int, default=1024, help="grid side for the plan_many part")
    parser.add_argument("--batch-queries", type=int, default=400)
    parser.add_argument("--no-batch", action="store_true")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)

    rows = scaling(args.sizes, args.seed, args.repeat)
    lines = [f"### Scaling ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})", "",
             f"`python bench/scaling.py {' '.join(argv)}`".replace(" `", "`")
             + f" — {platform.python_version()}, {os.cpu_count()} cores, rmbcore {rmbcore.__version__}; "
             f"forest maps, seed {args.seed}, 4 crossing queries per size, fastest of {args.repeat} runs.", "",
             "| grid | planner | median ms | max ms | expanded (mean) | found | peak memory growth MiB "
             "| bytes / cell | state bytes / cell |",
             "|---|---|--:|--:|--:|--:|--:|--:|--:|"]
    for r in rows:
        cells = r["size"] ** 2
        lines.append(f"| {r['size']}² | {r['planner']} | {1e3 * r['median_s']:.2f} | {1e3 * r['max_s']:.2f} | "
                     f"{r['expanded']:.0f} | {r['found']}/{r['queries']} | {r['peak_bytes'] / 2**20:.1f} | "
                     f"{r['peak_bytes'] / cells:.1f} | {r['state_bytes_per_cell']} |")
    if not args.no_batch:
        batch = batch_throughput(args.batch_size, args.batch_queries, args.seed, args.repeat)
        lines += ["", f"plan_many on a {args.batch_size}² forest map, {args.batch_queries} random queries, "
                  f"fastest of {args.repeat} runs:", "",
                  "| algorithm | 1 thread q/s | 2 threads q/s | speed-up |", "|---|--:|--:|--:|"]
        lines += [f"| {b['algorithm']} | {b['qps1']:.0f} | {b['qps2']:.0f} | {b['speedup']:.2f} |" for b in batch]
    report = "\n".join(lines)
    print(report)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(report + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
