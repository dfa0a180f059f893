"""The module paths of rmbcore 0.1.0, before the package was grouped into subpackages.

One table, old path -> new module(s); each old path is made on first import, by
a finder on ``sys.meta_path``. An old path with one new module is that module
itself (``rmbcore.movingai is rmbcore.maps.movingai``); one whose names now
live in several modules is a module that reads each name from the first of
them that has it. Nothing inside rmbcore imports an old path (but the ROS node,
``rmbcore.ros``, until it moves). The list is in CHANGELOG.md.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
from typing import Any

#: Old module path -> the modules its names now live in (first match wins).
MOVED: dict[str, tuple[str, ...]] = {
    "rmbcore._planning": ("rmbcore.planning.api", "rmbcore.planning.options"),
    "rmbcore.batch": ("rmbcore.planning.batch",),
    "rmbcore.cancel": ("rmbcore.planning.cancel",),
    "rmbcore.smooth": ("rmbcore.planning.smoothing",),
    "rmbcore.geometry": ("rmbcore.planning.world", "rmbcore.costmaps.inflation"),
    "rmbcore.costmap": ("rmbcore.costmaps.model", "rmbcore.costmaps.codes"),
    "rmbcore.inflation": ("rmbcore.costmaps.inflation",),
    "rmbcore.movingai": ("rmbcore.maps.movingai",),
    "rmbcore.datasets": ("rmbcore.paper.datasets",),
    "rmbcore.generators": ("rmbcore.paper.generators",),
    "rmbcore.experiment": ("rmbcore.paper.experiment",),
    "rmbcore.runner": ("rmbcore.paper.runner",),
    "rmbcore.results": ("rmbcore.paper.results",),
    "rmbcore.selection": ("rmbcore.paper.selection", "rmbcore.paper.select_n"),
    "rmbcore.select_n": ("rmbcore.paper.select_n",),
    "rmbcore.report": ("rmbcore.paper.report", "rmbcore.paper.report_data", "rmbcore.paper.report_tables",
                       "rmbcore.paper.report_figures", "rmbcore.paper.selection", "rmbcore.paper.datasets",
                       "rmbcore.paper.experiment"),
    "rmbcore.report_data": ("rmbcore.paper.report_data",),
    "rmbcore.report_figures": ("rmbcore.paper.report_figures",),
    "rmbcore.report_tables": ("rmbcore.paper.report_tables",),
    "rmbcore.cli_plan": ("rmbcore.cli.plan",),
    "rmbcore.cli_experiment": ("rmbcore.cli.experiment",),
    "rmbcore.cli_selection": ("rmbcore.cli.selection",),
    "rmbcore.cli_ros": ("rmbcore.cli.ros",),
}


class _Merged(types.ModuleType):
    """An old module whose names now live in several modules."""

    def __init__(self, name: str, homes: tuple[str, ...]) -> None:
        super().__init__(name, f"rmbcore 0.1.0's {name}, now in {', '.join(homes)}")
        self.__homes = [importlib.import_module(home) for home in homes]

    def __getattr__(self, name: str) -> Any:
        for home in self.__homes:
            if hasattr(home, name):
                return getattr(home, name)
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted({n for home in self.__homes for n in dir(home)})


class _Loader(importlib.abc.Loader):
    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        homes = MOVED[spec.name]
        if len(homes) > 1:
            return _Merged(spec.name, homes)
        module = importlib.import_module(homes[0])
        self._spec = module.__spec__  # the import system sets __spec__: the module keeps its own
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        if not isinstance(module, _Merged):
            module.__spec__ = self._spec


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Loader())


class _Package(types.ModuleType):
    """rmbcore's own module type: importing an old path (``rmbcore.costmap``) binds no module over a
    public name of the same spelling (the function :func:`rmbcore.costmap`)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if f"{self.__name__}.{name}" in MOVED and isinstance(value, types.ModuleType) and name in self.__dict__:
            return
        super().__setattr__(name, value)


def install(package: types.ModuleType) -> None:
    """Make the old paths importable below ``package`` (rmbcore)."""
    package.__class__ = _Package
    if not any(isinstance(finder, _Finder) for finder in sys.meta_path):
        sys.meta_path.append(_Finder())
