"""A short run of the parser fuzzer (bench/fuzz_parsers.py): only documented, typed errors come out."""

from __future__ import annotations

import importlib.util
import random
import sys
from pathlib import Path

import pytest

pytest.importorskip("hypothesis")

FUZZ_SCRIPT = Path(__file__).resolve().parent.parent / "bench" / "fuzz_parsers.py"


@pytest.fixture(scope="module")
def fuzz():
    spec = importlib.util.spec_from_file_location("fuzz_parsers", FUZZ_SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["fuzz_parsers"] = module
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop("fuzz_parsers", None)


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
