"""The ``rmbcore`` command line.

Subcommands are registered by the modules that implement them; each module
exposes ``register(subparsers)`` and sets ``func`` on its parser. Exit codes:
0 success (for ``plan``: a path was found), 1 no path, 2 bad input (a one-line
message naming the file or value; ``--debug`` shows the traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from . import ALGORITHMS

# Modules that add subcommands, in the order --help lists them.
_COMMAND_MODULES = ("rmbcore.cli_plan", "rmbcore.cli_experiment", "rmbcore.cli_ros")


def _algorithms(args: argparse.Namespace) -> int:
    width = max(len(name) for name in ALGORITHMS)
    for name, description in ALGORITHMS.items():
        print(f"{name:<{width}}  {description}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rmbcore", description="Grid path planning for robots.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser("algorithms", help="list the planners, one line each")
    p.set_defaults(func=_algorithms)
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("rmbcore: interrupted", file=sys.stderr)
        return 130
    except (ValueError, TypeError, IndexError, KeyError, OSError) as exc:
        if args.debug:
            raise
        print(f"rmbcore: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
