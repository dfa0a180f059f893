"""A short run of the parser fuzzer (tests/parser_fuzz.py; bench/fuzz_parsers.py runs it long): typed errors only."""

from __future__ import annotations

import importlib
import random

import pytest

pytest.importorskip("hypothesis")


@pytest.fixture(scope="module")
def fuzz():
    return importlib.import_module("parser_fuzz")


def test_short_fuzz_run(fuzz) -> None:
    # No deadline here (no timing assertions in the suite); the script's own SIGALRM budget
    # still turns a hang into a failure.
    summary = fuzz.run(examples=2000, seed=20261213, budget_s=30.0)
    assert summary["inputs"] >= 2000
    assert set(summary["per_target"]) == set(fuzz.GENERATORS)
    for target, outcomes in summary["outcomes"].items():
        # Both branches are exercised: some inputs parse, some are rejected with a typed error.
        assert outcomes.get("ok", 0) > 0 and sum(outcomes.values()) > outcomes.get("ok", 0), (target, outcomes)


def test_generators_are_deterministic(fuzz) -> None:
    for name, generate in fuzz.GENERATORS.items():
        assert generate(random.Random(7), b"\x01\x02\x03") == generate(random.Random(7), b"\x01\x02\x03"), name
