"""Shared paths for the armplan Python tests (run from the source tree after `pip install .`)."""
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def scenario():
    return lambda name: str(SCENARIOS / f"{name}.yaml")


@pytest.fixture
def cli():
    """The arm_plan binary to compare with (ARMPLAN_CLI, or build/arm_plan if it exists)."""
    path = os.environ.get("ARMPLAN_CLI") or str(ROOT / "build" / "arm_plan")
    if not os.path.exists(path):
        pytest.skip("no arm_plan binary: set ARMPLAN_CLI")
    return path
