"""rmbcore 0.1.0's module paths still import, through rmbcore._compat's one table."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

import rmbcore
from rmbcore import _compat

# Names a caller of 0.1.0 imported from each old path (the ROS node's imports among them).
OLD_NAMES = {
    "rmbcore._planning": ["ALGORITHMS", "Planner", "make_options", "PlanResult"],
    "rmbcore.batch": ["plan_many"],
    "rmbcore.cancel": ["CancelToken"],
    "rmbcore.smooth": ["smooth"],
    "rmbcore.geometry": ["cell_to_world", "world_to_cell", "inflate", "plan_world", "InflatedCellError"],
    "rmbcore.costmap": ["costmap", "Costmap", "traversal_costs", "LETHAL_OBSTACLE", "NO_INFORMATION"],
    "rmbcore.inflation": ["squared_distance_transform", "inflate", "distance_transform"],
    "rmbcore.movingai": ["read_map", "read_scen", "write_map"],
    "rmbcore.selection": ["ranged", "optimal_rmb", "select_n", "DEFAULT_MAX_N"],
    "rmbcore.report": ["write_report", "table_ii", "ranged", "FAMILIES", "rmb_config"],
    "rmbcore.cli_plan": ["parse_cell"],
}


def test_every_old_path_imports_and_keeps_its_names() -> None:
    assert set(OLD_NAMES) <= set(_compat.MOVED)
    for old in _compat.MOVED:
        module = importlib.import_module(old)
        for name in OLD_NAMES.get(old, []):
            assert getattr(module, name) is not None, (old, name)
    # One home: an old path with one new module is that module, so patching either patches both.
    assert importlib.import_module("rmbcore.movingai") is importlib.import_module("rmbcore.maps.movingai")
    assert importlib.import_module("rmbcore.inflation").__name__ == "rmbcore.costmaps.inflation"
    assert importlib.import_module("rmbcore.costmaps.inflation").__spec__.name == "rmbcore.costmaps.inflation"
    from rmbcore.costmap import costmap  # the old module path, as the ROS node spells it

    assert callable(rmbcore.costmap) and rmbcore.costmap is costmap  # no module bound over the function
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        _ = importlib.import_module("rmbcore.report").nothing


def test_old_paths_in_a_fresh_interpreter() -> None:
    code = ("import rmbcore.costmap, rmbcore.geometry as g, rmbcore;"
            "from rmbcore.costmap import costmap;"
            "assert callable(rmbcore.costmap), rmbcore.costmap;"
            "from rmbcore._planning import ALGORITHMS, Planner;"
            "from rmbcore.cancel import CancelToken;"
            "print(g.inflate.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "rmbcore.costmaps.inflation"
