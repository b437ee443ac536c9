"""Tasks of the rules ``chart``, ``table_1`` and ``table_convergence``."""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from typing import Any

import xarray as xr

from ...model.models import reflex_model
from ...store.atomic import write_csv, write_netcdf
from ...study.charts import exoskeleton_panel, pendulum_chart, reflex_chart
from ...study.model_chart import model_panel
from ...study.models import combination_system, model_attrs
from ...study.tables import (
    CONVERGENCE_HEADER,
    TABLE1_HEADER,
    convergence_rows,
    table1_rows,
)
from ..specs import (
    ConvergenceSpec,
    ModelPanelChartSpec,
    PanelChartSpec,
    PendulumChartSpec,
    ReflexChartSpec,
    from_params,
)
from .common import log, provenance

__all__ = ["chart_dataset", "run_chart", "run_convergence", "run_table1"]


def chart_dataset(params: Mapping[str, Any]) -> xr.Dataset:
    """Margin map and closed-form boundary of one chart of Figs. 2-5."""
    kind = {"fig2": PendulumChartSpec, "fig3b": ReflexChartSpec}.get(
        params["name"], ModelPanelChartSpec if "model" in params else PanelChartSpec
    )
    spec = from_params(kind, params)
    common = {
        "resolution": spec.resolution,
        "modes": spec.modes,
        "config": provenance(spec),
    }
    if isinstance(spec, PendulumChartSpec):
        return pendulum_chart(spec.Kab, spec.tau, spec.window, **common)
    if isinstance(spec, ReflexChartSpec):
        return reflex_chart(
            spec.tau_b,
            spec.window,
            dict(spec.points),
            constants=spec.constants,
            **common,
        )
    if isinstance(spec, ModelPanelChartSpec):
        reflex = json.loads(spec.reflex)
        system = combination_system(spec.model, reflex, spec.tau_b, spec.tau_e)
        return model_panel(
            spec.name,
            spec.gains,
            system,
            spec.tau_b,
            spec.tau_e,
            description=model_attrs(spec.model, reflex),
            **common,
        )
    return exoskeleton_panel(
        spec.name,
        spec.gains,
        spec.pair,
        spec.tau_b,
        spec.tau_e,
        constants=spec.constants,
        **common,
    )


def run_chart(params: Mapping[str, Any], out) -> None:
    """Rule ``chart``."""
    t0 = time.perf_counter()
    ds = chart_dataset(params)
    write_netcdf(ds, out)
    log.info(
        "chart %s: %d points, stable area %.6g, %.1f s",
        params["name"],
        ds.spectral_abscissa.size,
        ds.attrs["stable_area"],
        time.perf_counter() - t0,
    )


def run_table1(out) -> None:
    """Rule ``table_1``."""
    write_csv(out, TABLE1_HEADER, table1_rows())


def run_convergence(params: Mapping[str, Any], out) -> None:
    """Rule ``table_convergence``: Fig. 3(a), |Δ(λ_N)| against N at P0."""
    spec = from_params(ConvergenceSpec, params)
    dde = reflex_model(spec.pair[0], spec.pair[1], spec.tau_b, spec.constants)
    write_csv(out, CONVERGENCE_HEADER, convergence_rows(dde, spec.modes))
