"""One function per workflow rule: what the thin scripts in ``scripts/`` call.

Each takes the rule's ``params.spec`` (the plain-data form of its spec, see
:mod:`~delaystab.workflow.specs`) and its input and output paths, computes through
the package, and writes every output atomically (a killed job leaves no
half-written file).

The functions live in one module per kind of rule and are imported on first use
(``from delaystab.workflow.tasks import run_chart`` loads only the chart tasks),
so that a job starts without importing what other rules need (matplotlib for an
area-map job, the geometry for a figure):

* :mod:`.areamap`: ``area_map_chunk``;
* :mod:`.aggregates`: ``aggregate_areas``, ``aggregate_design``;
* :mod:`.charts`: ``chart``, ``table_1``, ``table_convergence``;
* :mod:`.tau_e`: ``tau_e_max``, ``table_tau_e_max``;
* :mod:`.nonlinear`: ``sway``, ``recovery_chunk``, ``aggregate_recovery``;
* :mod:`.sway_stats`: ``sway_stats``;
* :mod:`.figures`: ``figure_*``.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Task -> the module of this package that holds it.
MODULES = {
    "run_area_map_chunk": "areamap",
    "run_aggregate": "aggregates",
    "run_aggregate_design": "aggregates",
    "chart_dataset": "charts",
    "run_chart": "charts",
    "run_convergence": "charts",
    "run_table1": "charts",
    "run_tau_e_max": "tau_e",
    "run_table_tau_e_max": "tau_e",
    "run_sway": "nonlinear",
    "run_recovery_chunk": "nonlinear",
    "run_recovery_aggregate": "nonlinear",
    "run_sway_stats": "sway_stats",
    "run_figure": "figures",
}

__all__ = sorted(MODULES)


def __getattr__(name: str) -> Any:
    module = MODULES.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{module}", __name__), name)


def __dir__() -> list[str]:
    return sorted({*globals(), *MODULES})
