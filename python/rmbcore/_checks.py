"""The one validation rule of rmbcore, as a few helpers every module uses (docs/design.md §9).

A value of the wrong type is a :class:`OptionTypeError` — a ``TypeError``,
and an :class:`~rmbcore.errors.InvalidOptionError` too, as such errors were
before the rule was one — and a value of the right type outside its domain is
an :class:`~rmbcore.errors.InvalidOptionError` (a ``ValueError``). Both name
the value. bool is not an integer here, and an integral float is not one
either: ``n=2.0`` is a type error, as in :func:`rmbcore.plan`.

>>> integer(3, "max_n", minimum=1)
3
>>> integer(2.5, "maps_per_family", minimum=1, none="all")
Traceback (most recent call last):
...
rmbcore._checks.OptionTypeError: maps_per_family must be an integer >= 1 or None (all), got 2.5
>>> number(-1, "radius", minimum=0)
Traceback (most recent call last):
...
rmbcore._core.InvalidOptionError: radius must be a number >= 0, got -1
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import InvalidOptionError

__all__ = ["OptionTypeError", "choice", "flag", "integer", "is_flag", "is_integer", "is_number", "number", "seed"]


class OptionTypeError(TypeError, InvalidOptionError):
    """A value of the wrong type: a ``TypeError`` (the rule) and an ``InvalidOptionError`` (as it was)."""


def is_integer(value: Any) -> bool:
    """The type rule of an integer: Python's or numpy's, not bool (nor an integral float)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def is_number(value: Any) -> bool:
    """The type rule of a number: an integer or a float, Python's or numpy's, not bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def is_flag(value: Any) -> bool:
    """The type rule of a flag: True or False, Python's or numpy's."""
    return isinstance(value, (bool, np.bool_))


def _bounds(minimum: float | None, maximum: float | None) -> str:
    if minimum is not None and maximum is not None:
        return f" in {minimum:g}..{maximum:g}"
    if minimum is not None:
        return f" >= {minimum:g}"
    if maximum is not None:
        return f" <= {maximum:g}"
    return ""


def _or_none(none: bool | str) -> str:
    if none is True:
        return " or None"
    return f" or None ({none})" if none else ""


def integer(value: Any, what: str, *, minimum: int | None = None, maximum: int | None = None,
            none: bool | str = False) -> Any:
    """``value`` as an ``int`` in ``[minimum, maximum]``; ``None`` passes when ``none`` (a str: what it means)."""
    if value is None and none:
        return None
    expected = f"{what} must be an integer{_bounds(minimum, maximum)}{_or_none(none)}, got {value!r}"
    if not is_integer(value):
        raise OptionTypeError(expected)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise InvalidOptionError(expected)
    return int(value)


def number(value: Any, what: str, *, minimum: float | None = None, maximum: float | None = None,
           finite: bool = True, none: bool | str = False) -> Any:
    """``value`` as a ``float`` within ``[minimum, maximum]`` (finite unless ``finite=False``: NaN then passes)."""
    if value is None and none:
        return None
    expected = f"{what} must be a number{_bounds(minimum, maximum)}{_or_none(none)}, got {value!r}"
    if not is_number(value):
        raise OptionTypeError(expected)
    try:
        v = float(value)
    except OverflowError:  # an int of 400 digits
        v = math.inf if value > 0 else -math.inf
    if finite and not math.isfinite(v):
        raise InvalidOptionError(f"{what} must be finite, got {value!r}")
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        raise InvalidOptionError(expected)
    return v


def flag(value: Any, what: str) -> bool:
    """``value`` as a ``bool``: True or False (numpy's too), nothing else."""
    if not is_flag(value):
        raise OptionTypeError(f"{what} must be True or False, got {value!r}")
    return bool(value)


def choice(value: Any, what: str, choices: Sequence[str]) -> str:
    """``value`` if it is one of ``choices`` (strings)."""
    if not isinstance(value, str):
        raise OptionTypeError(f"{what} must be one of: {', '.join(choices)}; got {value!r}")
    if value not in choices:
        raise InvalidOptionError(f"unknown {what} {value!r}; expected one of: {', '.join(choices)}")
    return value


def seed(value: Any, what: str = "seed") -> int:
    """A random seed: an integer >= 0 (numpy's ``default_rng`` takes no negative one)."""
    return integer(value, what, minimum=0)
