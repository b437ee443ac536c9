"""Result files: the metadata registry, crash-safe writing, provenance, layouts.

Every writer and reader of the project takes names, units and long names from
:mod:`.registry`; :mod:`.atomic` writes every file complete or not at all;
:mod:`.provenance` says where a file came from; :mod:`.chunks` is the layout of an
area-map chunk file and :mod:`.readers` the documented readers of the results.
Nothing here computes.

The readers are imported on first use, so that a job that only writes HDF5 does
not import xarray.
"""

from __future__ import annotations

from typing import Any

__all__ = ["open_boundary", "open_margin_map", "open_outline"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import readers

        return getattr(readers, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
