"""The ``rmbcore`` command line.

Subcommands are registered by the modules that implement them; each module
exposes ``register(subparsers)`` and sets ``func`` on its parser. Exit codes:

* 0 success (for ``plan``: a path was found);
* 1 ``plan``: no path; ``reproduce``: the run stopped (a worker died), what
  finished is saved and a rerun resumes;
* 2 bad input: a value, option or file that cannot be used (missing,
  malformed, a corrupt ``results.sqlite``, an output folder another run holds);
* 3 out of resources: out of memory, disk full, an I/O error;
* 4 internal error: an exception rmbcore did not expect (a bug; please report it);
* 130 interrupted (Ctrl-C).

Every error is one line on stderr, ``rmbcore: ...: message``; ``--debug``
shows the traceback instead.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import sys
from collections.abc import Sequence

from ..registry import EVERY_PLANNER_READS, OPTIONS, PLANNERS

# Modules that add subcommands, in the order --help lists them.
_COMMAND_MODULES = ("rmbcore.cli.plan", "rmbcore.cli.experiment", "rmbcore.cli.selection", "rmbcore.cli.ros")


def _algorithms(args: argparse.Namespace) -> int:
    """Print the registry: each planner, its description and what it can do, then the options."""
    width = max(len(name) for name in PLANNERS)
    for name, spec in PLANNERS.items():
        print(f"{name:<{width}}  {spec.description}")
        print(f"{'':<{width}}  optimal {'yes' if spec.optimal else 'no'}; diagonal {', '.join(spec.diagonal)}; "
              f"costs {spec.costs}{'; per-grid table' if spec.per_grid_table else ''}; "
              f"options {', '.join(spec.options) or '-'}")
    print("\noptions (every planner reads " + ", ".join(EVERY_PLANNER_READS) + "):")
    width = max(len(name) for name in OPTIONS)
    for name, option in OPTIONS.items():
        values = (f"{option.min:g} to {option.max:g}" if option.kind == "number" else
                  f"{option.min} to {option.max}" if option.kind == "integer" else
                  ", ".join(option.choices) if option.kind == "choice" else "true or false")
        print(f"{name:<{width}}  default {option.default}; {values}; {option.description}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rmbcore", description="Grid path planning for robots.",
        epilog="exit status: 0 done (plan: a path was found); 1 plan: no path, reproduce: the run stopped "
               "(rerun to resume); 2 bad input; 3 out of memory or disk; 4 internal error; 130 interrupted",
    )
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
        return EXIT_INTERRUPTED
    except Exception as exc:
        if args.debug:
            raise
        code, label = classify_error(exc)
        print(f"rmbcore: {label}: {_one_line(exc, code == EXIT_INTERNAL)}", file=sys.stderr)
        return code


EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2
EXIT_RESOURCES = 3
EXIT_INTERNAL = 4
EXIT_INTERRUPTED = 130

# OSError numbers that say the machine, not the input, failed.
_RESOURCE_ERRNOS = frozenset(
    getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EFBIG", "EIO", "ENOMEM", "EROFS", "EMFILE", "ENFILE")
    if hasattr(errno, name)
)


def classify_error(exc: BaseException) -> tuple[int, str]:
    """The exit code and message label of an exception that ended a command.

    >>> classify_error(ValueError("bad")), classify_error(MemoryError())
    ((2, 'error'), (3, 'out of memory'))
    >>> classify_error(OSError(errno.ENOSPC, "No space left on device"))
    (3, 'out of resources')
    >>> classify_error(ZeroDivisionError("x"))
    (4, 'internal error (a bug; rerun with --debug and report the traceback)')
    """
    import sqlite3

    try:
        from ..paper.experiment import ExperimentError, OutputInUseError
    except ImportError:  # the error classification must not fail itself
        ExperimentError = OutputInUseError = ()  # type: ignore[assignment,misc]  # noqa: N806

    if isinstance(exc, ExperimentError):
        return EXIT_NO_PATH, "error"
    if isinstance(exc, MemoryError):
        return EXIT_RESOURCES, "out of memory"
    if isinstance(exc, OSError):
        if exc.errno in _RESOURCE_ERRNOS:
            return EXIT_RESOURCES, "out of resources"
        return EXIT_BAD_INPUT, "error"
    if isinstance(exc, sqlite3.DatabaseError):
        name = getattr(exc, "sqlite_errorname", "")
        resources = ("SQLITE_FULL", "SQLITE_IOERR", "SQLITE_NOMEM")
        if name.startswith(resources) or any(t in str(exc) for t in ("is full", "disk I/O error", "out of memory")):
            return EXIT_RESOURCES, "out of resources"
        return EXIT_BAD_INPUT, "database error"
    if isinstance(exc, (ValueError, TypeError, IndexError, KeyError, OutputInUseError)):
        return EXIT_BAD_INPUT, "error"
    return EXIT_INTERNAL, "internal error (a bug; rerun with --debug and report the traceback)"


def _one_line(exc: BaseException, internal: bool) -> str:
    text = " ".join(str(exc).split())
    if isinstance(exc, MemoryError):
        text = "the computer ran out of memory" + (f" ({text})" if text else "")
    elif internal or not text:
        text = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    return text if len(text) <= 1000 else text[:997] + "..."


if __name__ == "__main__":
    sys.exit(main())
