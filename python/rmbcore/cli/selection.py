"""``rmbcore select-n MAPS...``: the paper's optimal-RMB selection (Eqs. 5-7) on your own maps.

Runs :func:`rmbcore.paper.select_n.select_n`: RMB A* with n = 1..N on the queries of
every map (MovingAI ``.scen`` scenarios, or ``--queries K`` seeded random
reachable pairs for maps without one), prints the ranged table and the
selected n, and writes CSV/JSON with ``--out``.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..paper.select_n import DEFAULT_MAX_N, DEFAULT_SCENARIOS, select_n
from ..paper.selection import PARAMETERS
from ..registry import OPTIONS
from .experiment import name_list, positive_int


def _scenarios(text: str) -> int | None:
    return None if text == "all" else positive_int(text)


def _option(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with VALUE read as an integer, a float, true/false, or else text."""
    key, sep, value = text.partition("=")
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE (a plan() option), got {text!r}")
    lowered = value.lower()
    if lowered in ("true", "false"):
        return key, lowered == "true"
    for kind in (int, float):
        try:
            return key, kind(value)
        except ValueError:
            pass
    return key, value


def _run(args: argparse.Namespace) -> int:
    extra = dict(args.option or [])
    if args.successors is not None:  # only when given: plan() without the option keeps its own default
        extra["successors"] = args.successors
    for key in ("algorithm", "n", "alpha", "diagonal", "heuristic", "complete"):
        if key in extra:
            raise ValueError(f"--option {key}=...: {key} has its own flag (or is fixed: algorithm rmb, n 1..N)")
    table = select_n(  # a run that stops (ExperimentError) is exit status 1, as cli.main classifies it
        args.maps, max_n=args.max_n, queries=args.queries, scenarios=args.scenarios, seed=args.seed,
        alpha=args.alpha, diagonal=args.diagonal, heuristic=args.heuristic, complete=args.complete,
        parameters=args.parameters, group=args.group, workers=args.workers, scheduler=args.scheduler,
        **extra,
    )
    settings = table.settings
    print(f"{len(settings['maps'])} maps, {settings['queries']} queries, RMB A* n = 1..{args.max_n}; "
          + ", ".join(f"{k}={v}" for k, v in settings["options"].items()))
    print(table.format())
    if args.out:
        for path in table.write(args.out):
            print(f"Wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``select-n`` to the ``rmbcore`` command line."""
    p = subparsers.add_parser(
        "select-n", help="choose the RMB motion block n for your maps (the paper's Eqs. 5-7)",
        description="Run RMB A* with n = 1..N on every query of the maps, mean search cells, path cost and time "
                    "per map and n, range them (Eq. 5), average them (Eq. 6) and select the n with the smallest "
                    "mean over the maps (Eq. 7). MovingAI maps use their .map.scen scenarios; other maps (ROS "
                    "YAML, images, .npy) need --queries K.",
    )
    p.add_argument("maps", nargs="+", metavar="MAPS", help="map files or folders (searched recursively)")
    p.add_argument("--max-n", type=positive_int, default=DEFAULT_MAX_N, metavar="N",
                   help=f"try n = 1..N (default {DEFAULT_MAX_N})")
    p.add_argument("--queries", type=positive_int, metavar="K",
                   help="K seeded random reachable start/goal pairs per map without a .scen")
    p.add_argument("--scenarios", type=_scenarios, default=DEFAULT_SCENARIOS, metavar="K",
                   help=f"at most K scenarios per .scen, a seeded spread over its buckets (default "
                        f"{DEFAULT_SCENARIOS}; 'all' for every one)")
    p.add_argument("--seed", type=int, default=0, help="seed of the scenario spread and random queries (0)")
    o = OPTIONS  # defaults and choices: the registry's
    p.add_argument("--alpha", type=float, default=o["alpha"].default,
                   help=f"RMB adaptive-cost weight ({o['alpha'].default:g})")
    p.add_argument("--diagonal", choices=o["diagonal"].choices, default=o["diagonal"].default,
                   help=f"diagonal rule (default {o['diagonal'].default})")
    p.add_argument("--heuristic", choices=o["heuristic"].choices, default=o["heuristic"].default,
                   help=f"heuristic (default {o['heuristic'].default})")
    strict = p.add_mutually_exclusive_group()
    strict.add_argument("--complete", dest="complete", action="store_true", default=True,
                        help="fall back to short moves so a path is found whenever one exists (default)")
    strict.add_argument("--strict", dest="complete", action="store_false",
                        help="the paper's strict motion block (may answer not_found)")
    p.add_argument("--successors", metavar="NAME", help="RMB successor rule, passed to plan() when given")
    p.add_argument("--option", type=_option, action="append", metavar="KEY=VALUE",
                   help="any other plan() option, e.g. --option weight=1.5 (repeatable)")
    p.add_argument("--parameters", type=name_list(PARAMETERS, "parameter"), default=list(PARAMETERS),
                   metavar="LIST", help="Eq. 6's parameters, some of: expanded,cost,time_s (default all three)")
    p.add_argument("--group", choices=("map", "folder"), default="map",
                   help="a map type of Eq. 7 is each map (default) or each folder of maps")
    p.add_argument("--workers", type=positive_int, metavar="N", help="local worker processes (default: CPU count)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask distributed scheduler (tcp://HOST:PORT) instead of local processes")
    p.add_argument("--out", metavar="PATH", help="write the table: X.json, X.csv, or a folder for both")
    p.set_defaults(func=_run)
