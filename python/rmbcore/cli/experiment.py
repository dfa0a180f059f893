"""The experiment's subcommands: ``prepare``, ``reproduce``, ``results export``, ``report``.

``rmbcore reproduce`` regenerates the evaluation of Kabir et al. (Section IV):
it runs :func:`rmbcore.paper.experiment.run_experiment` into an output folder and then
writes the report with :func:`rmbcore.paper.report.write_report`. The dataset comes
from ``--dataset DIR`` or the ``RMBCORE_DATASET`` environment variable; without
either, the procedural maps of :mod:`rmbcore.paper.generators` are used, and the
command says so.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

from .. import DIAGONAL_RULES
from ..paper.datasets import FAMILIES, SIZES
from ..paper.experiment import (
    CONFIGS,
    CONFIGS_BY_NAME,
    DB_NAME,
    DEFAULT_MAPS_PER_FAMILY,
    configs_named,
    export_csv,
    prepare_maps,
    run_experiment,
)

DEFAULT_OUT = "rmb_results"
DATASET_ENV = "RMBCORE_DATASET"


def name_list(allowed: tuple[str, ...], what: str) -> Callable[[str], list[str]]:
    def parse(text: str) -> list[str]:
        names = [t for t in text.replace(",", " ").split() if t]
        for name in names:
            if name not in allowed:
                raise argparse.ArgumentTypeError(f"unknown {what} {name!r}; expected some of: {', '.join(allowed)}")
        if not names:
            raise argparse.ArgumentTypeError(f"no {what} given")
        return names

    return parse


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


_names, _positive = name_list, positive_int  # their names before select-n shared them


def _dataset(args: argparse.Namespace) -> str | None:
    """The dataset folder of a command, announcing the procedural maps when there is none."""
    dataset = args.dataset or os.environ.get(DATASET_ENV) or None
    if dataset is None:
        print(f"No dataset given (--dataset DIR or {DATASET_ENV}): using the procedural maps of the five "
              f"families, seed {args.seed}.")
    elif not Path(dataset).is_dir():
        raise FileNotFoundError(f"dataset folder {dataset!r} does not exist")
    else:
        print(f"Dataset: {dataset}")
    return dataset


def _add_selection(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--dataset", metavar="DIR",
                        help=f"motion_planning_datasets folder (default: ${DATASET_ENV}, else procedural maps)")
    parser.add_argument("--families", type=name_list(FAMILIES, "family"), default=list(FAMILIES),
                        metavar="LIST", help=f"comma-separated subset of: {', '.join(FAMILIES)}")
    parser.add_argument("--sizes", type=name_list(SIZES, "size"), default=list(SIZES), metavar="LIST",
                        help=f"comma-separated subset of: {', '.join(SIZES)} (462x261 = 261 rows x 462 columns)")
    parser.add_argument("--split", choices=("train", "validation", "test"), default="train",
                        help="dataset split to read (default: train, as the paper)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the procedural maps (default: 0)")
    parser.add_argument("--diagonal", choices=DIAGONAL_RULES, default="no_corner_cut",
                        help="diagonal rule of every planner (default: no_corner_cut)")
    parser.add_argument("--workers", type=positive_int, metavar="N", help="local worker processes (default: CPU count)")


def _prepare(args: argparse.Namespace) -> int:
    dataset = _dataset(args)
    began = time.perf_counter()
    count = prepare_maps(
        args.out, dataset=dataset, families=args.families, sizes=args.sizes,
        maps_per_family=args.maps_per_family, diagonal=args.diagonal, split=args.split, seed=args.seed,
        workers=args.workers,
    )
    print(f"Wrote {count} maps with their queries to {Path(args.out) / 'maps'} "
          f"in {time.perf_counter() - began:.1f} s (bench_rmb --maps {Path(args.out) / 'maps'}/<size>/<family>)")
    return 0


def _write_report(out: Path) -> int:
    try:
        from ..paper.report import write_report
    except ImportError as exc:  # the report module (or one of its dependencies) is not installed
        print(f"Report skipped: rmbcore.paper.report cannot be imported ({exc}).")
        return 0
    written = write_report(out)
    print(f"Report: {written if written else out / 'report.md'}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    dataset = _dataset(args)
    maps_per_family = None if args.full else (args.maps_per_family or DEFAULT_MAPS_PER_FAMILY)
    configs = configs_named(args.configs) if args.configs else CONFIGS
    extent = "all maps" if maps_per_family is None else f"{maps_per_family} maps per family and size"
    print(f"Running {extent}, {len(configs)} configurations, diagonal rule {args.diagonal}, "
          f"into {args.out}")
    # A run that stops (ExperimentError) is exit status 1, as cli.main classifies it.
    summary = run_experiment(
        args.out, dataset=dataset, families=args.families, sizes=args.sizes,
        maps_per_family=maps_per_family, configs=configs,
        diagonal=args.diagonal, seed=args.seed, split=args.split, workers=args.workers,
        scheduler=args.scheduler, export_maps=args.export_maps,
    )
    print(f"{summary.cases_run} maps planned now, {summary.cases_skipped} already done "
          f"({summary.cases_total} in all); {summary.rows} rows in {summary.db_path}; "
          f"{summary.wall_s:.1f} s")
    if args.no_report:
        return 0
    return _write_report(Path(args.out))


def _export(args: argparse.Namespace) -> int:
    count = export_csv(Path(args.out) / DB_NAME, args.csv)
    print(f"Wrote {count} rows to {args.csv}")
    return 0


def _report(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if not (out / DB_NAME).is_file():
        raise FileNotFoundError(f"{out / DB_NAME}: no results database (run 'rmbcore reproduce --out {out}' first)")
    return _write_report(out)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``prepare``, ``reproduce``, ``results`` and ``report`` to the ``rmbcore`` command line."""
    p = subparsers.add_parser(
        "prepare", help="write the paper's prepared maps and queries as MovingAI .map + .scen files",
        description="Tile, border and query the dataset's images as the paper does (docs/design.md §7) and write "
                    "OUT/maps/<size>/<family>/<index>.map with a .map.scen holding the A* optimal length.",
    )
    _add_selection(p)
    p.add_argument("--out", required=True, metavar="OUT", help="output folder (maps go to OUT/maps)")
    p.add_argument("--maps-per-family", type=positive_int, metavar="K",
                   help="only the first K maps of each family and size (default: all)")
    p.set_defaults(func=_prepare)

    p = subparsers.add_parser(
        "reproduce", help="run the paper's experiment (resumable) and write the report",
        description="Run every configuration on the prepared maps into OUT/results.sqlite, resuming a previous "
                    "run of the same settings, then write OUT/report.md. Without --full it runs "
                    f"{DEFAULT_MAPS_PER_FAMILY} maps per family and size.",
    )
    _add_selection(p)
    extent = p.add_mutually_exclusive_group()
    extent.add_argument("--maps-per-family", type=positive_int, metavar="K",
                        help=f"the first K maps of each family and size (default: {DEFAULT_MAPS_PER_FAMILY})")
    extent.add_argument("--full", action="store_true",
                        help="all maps: 800 / 400 / 200 per family, 7,000 queries")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output folder (default: {DEFAULT_OUT})")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask distributed scheduler (tcp://HOST:PORT) instead of local processes")
    p.add_argument("--configs", type=name_list(tuple(CONFIGS_BY_NAME), "configuration"), metavar="LIST",
                   help="comma-separated subset of the configurations (default: all)")
    p.add_argument("--no-report", action="store_true", help="only run the experiment; do not write the report")
    p.add_argument("--export-maps", action="store_true",
                   help="also write every map as MovingAI OUT/maps/<size>/<family>/<index>.map + .map.scen "
                        "(735 MB for --full; 'rmbcore prepare' writes the same files)")
    p.set_defaults(func=_reproduce)

    p = subparsers.add_parser("results", help="work with a results database")
    results = p.add_subparsers(dest="results_command", metavar="ACTION")
    p.set_defaults(func=lambda args, parser=p: parser.print_help(sys.stderr) or 2)
    e = results.add_parser("export", help="write the results rows as CSV")
    e.add_argument("--csv", required=True, metavar="FILE", help="CSV file to write")
    e.add_argument("--out", default=DEFAULT_OUT, metavar="OUT", help=f"output folder (default: {DEFAULT_OUT})")
    e.set_defaults(func=_export)

    p = subparsers.add_parser("report", help="write OUT/report.md with the tables and figures from OUT's results")
    p.add_argument("out", metavar="OUT", help="output folder of 'rmbcore reproduce'")
    p.set_defaults(func=_report)
