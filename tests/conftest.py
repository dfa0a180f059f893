"""Shared fixtures: where the real data lives, and the --run-slow switch.

The datasets are read from ``../shared/datasets`` (relative to the project
root) or from the folders named by ``RMBCORE_SHARED_DATASETS``; tests that need
them skip with the reason when they are absent.
"""

from __future__ import annotations

import os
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
def movingai_dir() -> Path:
    if not any(MOVINGAI_DIR.glob("*.map")):
        pytest.skip(f"MovingAI maps not found in {MOVINGAI_DIR} (set RMBCORE_SHARED_DATASETS)")
    return MOVINGAI_DIR


@pytest.fixture(scope="session")
def paper_dataset_dir() -> Path:
    if not (PAPER_DATASET_DIR / "forest").is_dir():
        pytest.skip(f"motion_planning_datasets not found in {PAPER_DATASET_DIR} (set RMBCORE_SHARED_DATASETS)")
    return PAPER_DATASET_DIR
