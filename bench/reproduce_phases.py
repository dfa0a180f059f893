"""Where the time of ``rmbcore reproduce`` goes: wall and CPU seconds, and a per-phase split.

Runs ``rmbcore reproduce`` in this process (the CLI's own entry point, with
the arguments given after ``--``), and reports:

* wall seconds of the whole command, and CPU seconds of this process plus its
  worker processes (``resource.getrusage`` RUSAGE_SELF + RUSAGE_CHILDREN; the
  workers are reaped at the end of the run, so their time is counted);
* the parent's time per phase, by wrapping the runner's functions: saving
  each case (``.map`` export when it happens, the sqlite rows), waiting for
  workers, the report (tables + figures);
* with ``--worker-split K``: the first K cases of the run again, serially in
  this process, split into map preparation (image decoding, tiling), the
  searches, and packing the result for the parent.

Usage::

    python bench/reproduce_phases.py [--worker-split K] -- reproduce --dataset DIR --full --workers 2 --out OUT

The output folder should be fresh (a resumed run skips finished maps).
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from collections import defaultdict


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _wrap(module: object, name: str, totals: dict[str, float], cpu: dict[str, float], label: str) -> None:
    original = getattr(module, name)

    def timed(*args: object, **kwargs: object) -> object:
        began, began_cpu = time.perf_counter(), time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            totals[label] += time.perf_counter() - began
            cpu[label] += time.process_time() - began_cpu

    setattr(module, name, timed)


def worker_split(cli_args: list[str], count: int) -> dict[str, float]:
    """Time the worker's steps on the first ``count`` cases of the run, serially."""
    import numpy as np

    from rmbcore.cli import build_parser
    from rmbcore.paper import experiment
    from rmbcore.paper.datasets import prepared_map
    from rmbcore.planning.api import Planner

    args = build_parser().parse_args(cli_args)
    source = None if args.dataset is None else str(__import__("pathlib").Path(args.dataset).resolve())
    configs = experiment.configs_named(args.configs) if args.configs else experiment.CONFIGS
    cases = experiment.plan_cases(source, args.families, args.sizes, None if args.full else args.maps_per_family,
                                  configs, args.diagonal, args.split, args.seed)
    # Spread the sample over the sizes and families, as the run is.
    step = max(1, len(cases) // count)
    sample = cases[::step][:count]
    split: dict[str, float] = defaultdict(float)
    for case in sample:
        t0 = time.perf_counter()
        prepared = prepared_map(case.source, case.family, case.size, case.index, split=case.split, seed=case.seed)
        t1 = time.perf_counter()
        planner = Planner(prepared.grid)
        for c in case.configs:
            planner.plan(prepared.start, prepared.goal, **c.options(case.diagonal))
        t2 = time.perf_counter()
        result = experiment.run_case(case)
        t3 = time.perf_counter()
        blob = __import__("pickle").dumps(result)
        __import__("pickle").loads(blob)
        t4 = time.perf_counter()
        split["prepare_map_s"] += t1 - t0
        split["searches_s"] += t2 - t1
        split["run_case_s"] += t3 - t2
        split["pickle_roundtrip_s"] += t4 - t3
        split["pickle_bytes"] += len(blob)
    split["cases"] = len(sample)
    split["total_cases"] = len(cases)
    del np
    return dict(split)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker-split", type=int, default=0, metavar="K",
                        help="also time the worker's steps on K cases of the run, serially (default: 0 = no)")
    parser.add_argument("cli", nargs=argparse.REMAINDER, help="-- then the rmbcore arguments")
    options = parser.parse_args()
    cli_args = options.cli[1:] if options.cli[:1] == ["--"] else options.cli

    from rmbcore import cli
    from rmbcore.cli import experiment as cli_experiment
    from rmbcore.paper import datasets, experiment, report, runner

    phases: dict[str, float] = defaultdict(float)
    phases_cpu: dict[str, float] = defaultdict(float)
    _wrap(experiment, "write_prepared_map", phases, phases_cpu, "parent: .map export")
    _wrap(experiment, "store_case", phases, phases_cpu, "parent: sqlite rows")
    _wrap(runner, "run_cases", phases, phases_cpu, "parent: run (workers + saving)")
    _wrap(report, "write_report", phases, phases_cpu, "parent: report")
    _wrap(cli_experiment, "run_experiment", phases, phases_cpu, "parent: experiment")
    del datasets

    wall0, cpu0, own0 = time.perf_counter(), _cpu(), time.process_time()
    code = cli.main(cli_args)
    wall, cpu = time.perf_counter() - wall0, _cpu() - cpu0
    out = {"command": "rmbcore " + " ".join(cli_args), "exit": code, "wall_s": round(wall, 2),
           "cpu_s_parent_plus_workers": round(cpu, 2),
           "cpu_s_parent": round(time.process_time() - own0, 2),
           "phases_wall_s": {k: round(v, 2) for k, v in phases.items()},
           "phases_parent_cpu_s": {k: round(v, 2) for k, v in phases_cpu.items()}}
    if options.worker_split:
        out["worker_split"] = {k: round(v, 3) for k, v in worker_split(cli_args, options.worker_split).items()}
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
