"""Shared fixtures: where the real data lives, and the --run-slow switch.

The datasets are read from ``../shared/datasets`` (relative to the project
root) or from the folders named by ``RMBCORE_SHARED_DATASETS``; tests that need
them skip with the reason when they are absent.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED_DATASETS = Path(os.environ.get("RMBCORE_SHARED_DATASETS", ROOT.parent / "shared" / "datasets"))
MOVINGAI_DIR = SHARED_DATASETS / "movingai"
PAPER_DATASET_DIR = SHARED_DATASETS / "motion_planning_datasets"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--run-slow", action="store_true", help="also run the long experiments marked slow")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--run-slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --run-slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def cxx_command() -> list[str]:
    """A C++17 compiler command with the core's and Eigen's include paths, warnings as errors."""
    cxx = shutil.which("g++") or shutil.which("c++")
    if not cxx:
        pytest.skip("no C++ compiler on this machine")
    candidates = [Path("/usr/include/eigen3")]
    try:
        import cmeel  # the cmeel-eigen wheel (a test dependency) puts Eigen under cmeel.prefix

        candidates.insert(0, Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "include" / "eigen3")
    except ImportError:
        pass
    eigen = next((p for p in candidates if (p / "Eigen" / "Core").exists()), None)
    assert eigen, f"Eigen headers not found in {[str(p) for p in candidates]}: pip install '.[test]' brings them"
    return [cxx, "-std=c++17", "-O1", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
            f"-I{ROOT / 'include'}", f"-isystem{eigen}"]


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    if not any(MOVINGAI_DIR.glob("*.map")):
        pytest.skip(f"MovingAI maps not found in {MOVINGAI_DIR} (set RMBCORE_SHARED_DATASETS)")
    return MOVINGAI_DIR


@pytest.fixture(scope="session")
def paper_dataset_dir() -> Path:
    if not (PAPER_DATASET_DIR / "forest").is_dir():
        pytest.skip(f"motion_planning_datasets not found in {PAPER_DATASET_DIR} (set RMBCORE_SHARED_DATASETS)")
    return PAPER_DATASET_DIR
