"""The flat module paths of version 0.1, kept as deprecated aliases.

``import delaystab.regions`` (and the other 0.1 paths) still works: it gives a
module whose attributes are looked up in the modules that now hold them, and it
warns with a :class:`DeprecationWarning` naming the new place.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

__all__ = ["MOVED", "install"]

#: Old module (under ``delaystab.``) -> the modules that now hold its names.
MOVED: dict[str, tuple[str, ...]] = {
    "dde": ("model.dde",),
    "models": ("model.models",),
    "paper": ("model.paper",),
    "galerkin": ("spectrum.galerkin",),
    "characteristic": ("spectrum.characteristic", "spectrum.rootcount"),
    "stability": ("spectrum.rightmost", "spectrum.roots", "spectrum.galerkin"),
    "fastroots": ("spectrum.reduced",),
    "convergence": ("spectrum.convergence",),
    "boundary": ("geometry.dsubdivision", "geometry.axes"),
    "regions": (
        "geometry.regions",
        "geometry.tau_e_max",
        "geometry.grid_area",
        "geometry.arrangement",
    ),
    "provenance": ("store.provenance", "store.atomic"),
    "charts": ("study.charts", "store.atomic"),
    "boundary_data": ("study.boundaries",),
    "tables": ("study.tables",),
    "tasks": ("workflow.tasks",),
    "config": ("workflow.config",),
    "jobs": ("workflow.jobs",),
}


class _Alias(types.ModuleType):
    """A module that forwards attribute lookups to its new homes."""

    def __init__(self, name: str, targets: tuple[str, ...]) -> None:
        super().__init__(name, f"Deprecated alias of {', '.join(targets)}.")
        self._targets = targets

    def __getattr__(self, attr: str):
        for target in self._targets:
            module = importlib.import_module(target)
            if hasattr(module, attr):
                return getattr(module, attr)
        raise AttributeError(f"module {self.__name__!r} has no attribute {attr!r}")

    def __dir__(self):
        names = set()
        for target in self._targets:
            names |= set(dir(importlib.import_module(target)))
        return sorted(names)


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        package, _, leaf = fullname.rpartition(".")
        if package == "delaystab" and leaf in MOVED:
            return importlib.machinery.ModuleSpec(fullname, self)
        return None

    def create_module(self, spec):
        leaf = spec.name.rpartition(".")[2]
        targets = tuple(f"delaystab.{t}" for t in MOVED[leaf])
        warnings.warn(
            f"{spec.name} is deprecated; import from {', '.join(targets)}",
            DeprecationWarning,
            stacklevel=2,
        )
        return _Alias(spec.name, targets)

    def exec_module(self, module) -> None:
        return None


def install() -> None:
    """Register the aliases (idempotent)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())
