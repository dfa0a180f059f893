"""The package's import graph (docs/design.md §1): no circle, every import points down the layers,
the paper's experiment is imported only by the command line and the top-level re-exports, and no
module inside the package imports a path that only rmbcore._compat keeps alive."""

from __future__ import annotations

import ast
import graphlib
import importlib
import types
from pathlib import Path

import pytest

import rmbcore
from rmbcore import _compat

ROOT = Path(rmbcore.__file__).resolve().parent
#: Modules allowed to import a path only rmbcore._compat keeps (none: the ROS package uses the new ones).
OLD_PATHS_ALLOWED: set[str] = set()


def module_files() -> dict[str, Path]:
    files = {}
    for path in ROOT.rglob("*.py"):
        name = ".".join(path.relative_to(ROOT.parent).with_suffix("").parts)
        files[name.removesuffix(".__init__")] = path
    return files


def relative_imports(name: str, path: Path) -> list[str]:
    """The absolute modules of every ``from .x import y`` in a file (at any depth: lazy ones too)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            parts = package.split(".")
            base = ".".join(parts[: len(parts) - node.level + 1])
            module = ".".join(x for x in (base, node.module) if x)
            if node.module is None:  # from . import x: x a submodule, or a name of the package
                found += [f"{module}.{a.name}" for a in node.names]
            else:
                found += [module] + [f"{module}.{a.name}" for a in node.names]
    return found


FILES = module_files()
GRAPH = {name: {d for d in relative_imports(name, path) if d in FILES and d != name} for name, path in FILES.items()}

#: The layers, lowest first: a module imports only from its own layer and the layers below.
LAYERS = [
    {"rmbcore.errors", "rmbcore._checks", "rmbcore._files", "rmbcore._grid", "rmbcore._compat"},
    {"rmbcore.maps"},
    {"rmbcore.costmaps"},
    {"rmbcore.planning", "rmbcore.registry"},
    {"rmbcore.plot"},
    {"rmbcore.paper"},
    {"rmbcore.cli", "rmbcore.ros", "rmbcore.__main__", "rmbcore"},
]


def layer(name: str) -> int:
    for i, members in enumerate(LAYERS):
        if name in members or any(name.startswith(m + ".") for m in members if m != "rmbcore"):
            return i
    raise AssertionError(f"{name} is in no layer of this test")


def test_the_graph_is_the_package() -> None:
    assert {"rmbcore", "rmbcore.planning.api", "rmbcore.costmaps.static_layer", "rmbcore.paper.report"} <= set(GRAPH)
    assert "rmbcore.costmaps.model" in GRAPH["rmbcore.costmaps"]
    assert "rmbcore.maps.model" in GRAPH["rmbcore.costmaps.model"]


def test_no_import_circle() -> None:
    try:
        list(graphlib.TopologicalSorter(GRAPH).static_order())
    except graphlib.CycleError as error:
        pytest.fail("import circle: " + " -> ".join(error.args[1]))


def test_the_cycle_check_sees_a_circle() -> None:
    graph = {k: set(v) for k, v in GRAPH.items()}
    graph["rmbcore.maps.model"].add("rmbcore.costmaps.model")  # the circle of 0.1.0: maps <-> costmap
    with pytest.raises(graphlib.CycleError):
        list(graphlib.TopologicalSorter(graph).static_order())


@pytest.mark.parametrize("name", sorted(GRAPH))
def test_imports_point_down(name: str) -> None:
    up = {d for d in GRAPH[name] if layer(d) > layer(name)}
    assert not up, f"{name} imports a higher layer: {sorted(up)}"


def test_paper_is_imported_only_by_the_command_line_and_the_top_level() -> None:
    for name, deps in GRAPH.items():
        if name == "rmbcore" or name.startswith(("rmbcore.paper", "rmbcore.cli")):
            continue
        assert not {d for d in deps if d.startswith("rmbcore.paper")}, name


def test_maps_import_no_costmap() -> None:
    for name, deps in GRAPH.items():
        if name.startswith("rmbcore.maps"):
            assert not {d for d in deps if d.startswith("rmbcore.costmaps")}, name


@pytest.mark.parametrize("name", sorted(set(FILES) - OLD_PATHS_ALLOWED))
def test_no_module_uses_an_old_path(name: str) -> None:
    old = {d for d in relative_imports(name, FILES[name]) if d in _compat.MOVED}
    text = FILES[name].read_text(encoding="utf-8")
    old |= {path for path in _compat.MOVED if f'"{path}"' in text and name != "rmbcore._compat"}
    assert not old, f"{name} uses 0.1.0's paths {sorted(old)}"


BENCH = Path(__file__).resolve().parent.parent / "bench"  # the checkout's bench scripts, beside tests/


def absolute_rmbcore_imports(path: Path) -> set[str]:
    """The rmbcore modules a script imports by absolute path (``from rmbcore import x``: rmbcore.x)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("rmbcore")}
        elif isinstance(node, ast.ImportFrom) and not node.level and (node.module or "").startswith("rmbcore"):
            module = node.module
            found |= {module} | {f"{module}.{a.name}" for a in node.names if _module_name(module, a.name)}
    return found


def _module_name(package: str, name: str) -> bool:
    """Whether ``from package import name`` names a module (rmbcore.costmap the function is no module)."""
    value = getattr(importlib.import_module(package), name, None)
    return value is None or isinstance(value, types.ModuleType)


@pytest.mark.skipif(not BENCH.is_dir(), reason="no bench/ beside tests/")
@pytest.mark.parametrize("script", sorted(p.name for p in BENCH.glob("*.py")) if BENCH.is_dir() else [])
def test_no_bench_script_uses_an_old_path(script: str) -> None:
    old = absolute_rmbcore_imports(BENCH / script) & set(_compat.MOVED)
    assert not old, f"bench/{script} uses 0.1.0's paths {sorted(old)}"
