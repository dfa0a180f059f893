"""Runs the docstring examples of every rmbcore module as tests."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import rmbcore

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(rmbcore.__path__, "rmbcore.") if not m.name.endswith("__main__")
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    try:
        module = importlib.import_module(name)
    except ImportError as exc:  # an optional extra (e.g. dask) that is not installed
        pytest.skip(f"{name}: {exc}")
    failures, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert failures == 0
