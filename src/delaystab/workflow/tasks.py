"""One function per workflow rule: what the thin scripts in ``scripts/`` call.

Each takes the rule's ``params.spec`` (the plain-data form of its spec, see
:mod:`~delaystab.workflow.specs`) and its input and output paths, computes through
the package, and writes every output atomically (a killed job leaves no
half-written file).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..figures import draw_figure
from ..model.models import reflex_model
from ..store.atomic import write_csv, write_netcdf
from ..store.chunks import write_chunk
from ..study.aggregate import (
    AREAS_HEADER,
    HEALTH_HEADER,
    aggregate,
    areas_table,
    health_table,
)
from ..study.areamap import chunk_attrs, chunk_fields, compute_chunk
from ..study.charts import exoskeleton_panel, pendulum_chart, reflex_chart
from ..study.design import DESIGN_HEADER, design_dataset, design_rows
from ..study.health import exceeded
from ..study.recovery import (
    RECOVERY_HEADER,
    BasinSettings,
    aggregate_recovery,
    recovery_chunk,
    recovery_rows,
)
from ..study.sway import ModelOptions, SwayPanel, SwaySettings, sway_dataset
from ..study.tables import (
    CONVERGENCE_HEADER,
    TABLE1_HEADER,
    convergence_rows,
    table1_rows,
)
from ..study.tau_e_max import TAU_E_MAX_HEADER, tau_e_max_dataset, tau_e_max_rows
from ..timedomain.recovery import OUTCOMES, Criteria
from .specs import (
    AggregateSpec,
    AreaMapChunkSpec,
    ConvergenceSpec,
    DesignAggregateSpec,
    FigureSpec,
    NonlinearSettings,
    PanelChartSpec,
    PendulumChartSpec,
    RecoveryAggregateSpec,
    RecoveryChunkSpec,
    ReflexChartSpec,
    SwaySpec,
    TauEMaxSpec,
    from_params,
)

__all__ = [
    "run_aggregate",
    "run_aggregate_design",
    "run_area_map_chunk",
    "run_chart",
    "run_convergence",
    "run_figure",
    "run_recovery_aggregate",
    "run_recovery_chunk",
    "run_sway",
    "run_table1",
    "run_table_tau_e_max",
    "run_tau_e_max",
]

log = logging.getLogger("delaystab")


def _provenance(spec: Any) -> dict[str, Any]:
    """The spec as the ``config`` recorded in a file's provenance attributes."""
    return dataclasses.asdict(spec)


# --------------------------------------------------------------- area map
def run_area_map_chunk(params: Mapping[str, Any], out, *, threads: int = 1) -> None:
    """Rule ``area_map_chunk``: compute one chunk and write its HDF5 file."""
    spec = from_params(AreaMapChunkSpec, params)
    t0 = time.perf_counter()
    log.info(
        "gain set %s %s, chunk %s: %d combinations, N = %d, %d x %d maps, %d threads",
        spec.gains,
        spec.pair,
        spec.chunk,
        len(spec.combos),
        spec.modes,
        spec.resolution,
        spec.resolution,
        threads,
    )
    results = compute_chunk(
        spec.pair[0],
        spec.pair[1],
        spec.combos,
        threads=threads,
        modes=spec.modes,
        resolution=spec.resolution,
        window=spec.window,
        constants=spec.constants,
        health_modes_offset=spec.health_modes_offset,
        design=spec.design if spec.design.enabled else None,
    )
    for r in results:
        log.info(
            "tau_b=%.5f tau_e=%.5f area=%.6g (grid %.6g) residual=%.1e "
            "N-vs-N+k=%.1e flagged=%d",
            r.tau_b,
            r.tau_e,
            r.area,
            r.area_grid,
            r.max_residual,
            r.mode_disagreement,
            r.flagged_points,
        )
        if r.design is not None:
            d = r.design
            log.info(
                "  optimum K_pe=%.6g K_de=%.6g alpha=%.8g (%s, verified %d); "
                "tau_e in (%g, %g) s, gain factor in (%g, %g)",
                d["Kpe_opt"],
                d["Kde_opt"],
                d["alpha_opt"],
                d["kind"],
                d["verified"],
                d["tau_e_lower"],
                d["tau_e_upper"],
                d["gain_lower"],
                d["gain_upper"],
            )
    attrs = chunk_attrs(
        spec.gains,
        spec.pair,
        spec.chunk,
        modes=spec.modes,
        resolution=spec.resolution,
        window=spec.window,
        config=_provenance(spec),
    )
    write_chunk(out, *chunk_fields(results), attrs)
    log.info("wrote %s in %.1f s", out, time.perf_counter() - t0)


def run_aggregate(
    params: Mapping[str, Any],
    chunks: Mapping[str, Sequence[str]],
    out_nc,
    out_csv,
    out_health,
) -> xr.Dataset:
    """Rule ``aggregate_areas``: ``areas.nc``, the areas table, the health table.

    Combinations whose numbers exceed a health tolerance are logged and printed as
    warnings, flagged in the ``health`` variable, and listed in ``out_health``.
    """
    spec = from_params(AggregateSpec, params)
    gains = dict(spec.gains)
    ds = aggregate(
        chunks,
        gains,
        np.asarray(spec.tau_b),
        np.asarray(spec.tau_e),
        tolerances=spec.health,
        resolution=spec.resolution,
        config=_provenance(spec),
        modes=spec.modes,
        results_dir=Path(out_nc).parent,
    )
    bad = np.argwhere(ds.health.values != 0)
    for g, i, j in bad:
        mask = int(ds.health.values[g, i, j])
        msg = (
            f"WARNING numerical health: gains={ds.gains.values[g]} "
            f"tau_b={ds.tau_b.values[i]:.6g} tau_e={ds.tau_e.values[j]:.6g} exceeds "
            f"tolerances (mask {mask}: {' '.join(exceeded(mask))})"
        )
        log.warning(msg)
        print(msg, flush=True)
    if bad.size:
        print(
            f"WARNING: {len(bad)} combination(s) exceed numerical-health tolerances;"
            f" see the 'health' variable of {out_nc}",
            flush=True,
        )
    write_netcdf(ds, out_nc)
    write_csv(out_csv, AREAS_HEADER, areas_table(ds))
    write_csv(out_health, HEALTH_HEADER, health_table(ds))
    return ds


def run_aggregate_design(
    params: Mapping[str, Any], chunks: Mapping[str, Sequence[str]], out_nc, out_csv
) -> xr.Dataset:
    """Rule ``aggregate_design``: ``design.nc`` and ``tables/design.csv``."""
    spec = from_params(DesignAggregateSpec, params)
    ds = design_dataset(
        chunks,
        dict(spec.gains),
        np.asarray(spec.tau_b),
        np.asarray(spec.tau_e),
        settings=spec.design,
        config=_provenance(spec),
        modes=spec.modes,
    )
    bad = int((ds.verified.values == 0).sum())
    log.info(
        "design: %d combinations, %d optimum(s) not verified at alpha + 1e-6",
        ds.verified.size,
        bad,
    )
    write_netcdf(ds, out_nc)
    write_csv(out_csv, DESIGN_HEADER, design_rows(ds))
    return ds


# ------------------------------------------------------------------ charts
def chart_dataset(params: Mapping[str, Any]) -> xr.Dataset:
    """Margin map and closed-form boundary of one chart of Figs. 2-5."""
    kind = {"fig2": PendulumChartSpec, "fig3b": ReflexChartSpec}.get(
        params["name"], PanelChartSpec
    )
    spec = from_params(kind, params)
    common = {
        "resolution": spec.resolution,
        "modes": spec.modes,
        "config": _provenance(spec),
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


# --------------------------------------------------------------- tau_e_max
def run_tau_e_max(params: Mapping[str, Any], out) -> None:
    """Rule ``tau_e_max``: τ_e* and the stabilizable intervals against τ_b."""
    spec = from_params(TauEMaxSpec, params)

    def report(tb: float, r) -> None:
        log.info(
            "%s tau_b=%.5f: tau_e*=%s intervals=%s %s, witness %s",
            spec.gains,
            tb,
            r.tau_e_max,
            r.intervals,
            "certified" if r.certified else "NOT certified (decided by probes)",
            r.witness,
        )

    ds = tau_e_max_dataset(
        spec.gains,
        spec.pair,
        spec.tau_b,
        scan_points=spec.scan_points,
        constants=spec.constants,
        config=_provenance(spec),
        log=report,
    )
    write_netcdf(ds, out)


def run_table_tau_e_max(files: Sequence[str], out) -> None:
    """Rule ``table_tau_e_max``: one CSV row per (gain set, τ_b)."""
    rows = []
    for path in files:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            rows += tau_e_max_rows(ds)
    write_csv(out, TAU_E_MAX_HEADER, rows)


# ------------------------------------------------------------------ tables
def run_table1(out) -> None:
    """Rule ``table_1``."""
    write_csv(out, TABLE1_HEADER, table1_rows())


def run_convergence(params: Mapping[str, Any], out) -> None:
    """Rule ``table_convergence``: Fig. 3(a), |Δ(λ_N)| against N at P0."""
    spec = from_params(ConvergenceSpec, params)
    dde = reflex_model(spec.pair[0], spec.pair[1], spec.tau_b, spec.constants)
    write_csv(out, CONVERGENCE_HEADER, convergence_rows(dde, spec.modes))


# --------------------------------------------------------------- nonlinear
#: Spec fields of the basin search (all but the first also go to BasinSettings).
_BASIN_KEYS = ("horizon", "scan_points", "tol", "refine", "reference_lean")


def _criteria(s: NonlinearSettings, horizon: float) -> Criteria:
    return Criteria(s.theta_fall, horizon, s.window, s.decision_margin)


def _options(s: NonlinearSettings) -> ModelOptions:
    return ModelOptions(s.velocity_model, s.gravity)


def run_sway(params: Mapping[str, Any], out) -> None:
    """Rule ``sway``: the sway after a lean at every panel of Fig. 4 or 5."""
    spec = from_params(SwaySpec, params)
    t0 = time.perf_counter()
    settings = SwaySettings(
        constants=spec.constants,
        options=_options(spec.settings),
        theta0=spec.theta0,
        t_end=spec.t_end,
        dt_out=spec.dt_out,
        max_step=spec.settings.max_step,
        torque_limit=spec.torque_limit,
        gain_resolution=spec.gain_resolution,
        modes=spec.modes,
    )
    ds = sway_dataset(
        spec.figure,
        [SwayPanel(*p) for p in spec.panels],
        settings,
        _criteria(spec.settings, spec.t_end),
        config=_provenance(spec),
    )
    for i, panel in enumerate(ds.panel.values):
        for j, case in enumerate(ds.case.values):
            o, ol = ds.outcome.values[i, j], ds.outcome_linear.values[i, j]
            log.info("%s %s: %s (linear: %s)", panel, case, OUTCOMES[o], OUTCOMES[ol])
    write_netcdf(ds, out)
    log.info("wrote %s in %.1f s", out, time.perf_counter() - t0)


def _chunk_of(spec: RecoveryChunkSpec) -> tuple:
    return spec.gains, spec.chunk, spec.start, spec.stop


def run_recovery_chunk(params: Mapping[str, Any], out) -> None:
    """Rule ``recovery_chunk``: the basins of one chunk of a Fig. 5 panel's map."""
    spec = from_params(RecoveryChunkSpec, params)
    t0 = time.perf_counter()
    log.info("recovery %s chunk %d: points %d..%d", *_chunk_of(spec))
    ds = recovery_chunk(
        spec.gains,
        spec.pair,
        spec.tau_b,
        spec.tau_e,
        chunk=spec.chunk,
        start=spec.start,
        stop=spec.stop,
        resolution=spec.resolution,
        torque_limits=spec.torque_limits,
        constants=spec.constants,
        options=_options(spec.settings),
        criteria=_criteria(spec.settings, spec.horizon),
        settings=BasinSettings(
            **{k: getattr(spec, k) for k in _BASIN_KEYS[1:]},
            max_step=spec.settings.max_step,
            step_check_points=spec.step_check_points,
        ),
        modes=spec.modes,
        config=_provenance(spec),
    )
    log.info(
        "step %.4g s; half-step check: %d of %d points changed; %.1f s",
        ds.attrs["step"],
        ds.attrs["step_check_changed"],
        ds.attrs["step_check_points"],
        time.perf_counter() - t0,
    )
    write_netcdf(ds, out)


def run_recovery_aggregate(
    params: Mapping[str, Any], chunks: Mapping[str, Sequence[str]], out_nc, out_csv
) -> xr.Dataset:
    """Rule ``aggregate_recovery``: ``recovery.nc`` and its summary table."""
    spec = from_params(RecoveryAggregateSpec, params)
    ds = aggregate_recovery(
        chunks,
        spec.panels,
        torque_limits=spec.torque_limits,
        resolution=spec.resolution,
        constants=spec.constants,
        attributes={
            **dataclasses.asdict(spec.settings),
            **{k: getattr(spec, k) for k in _BASIN_KEYS},
            "torque_limit_comment": "inf: no torque limit (the paper's exoskeleton)",
        },
        config=_provenance(spec),
    )
    if ds.attrs["step_check_changed"]:
        msg = (
            f"WARNING recovery: {ds.attrs['step_check_changed']} of "
            f"{ds.attrs['step_check_points']} rechecked basins changed with half "
            "the step; lower nonlinear.max_step"
        )
        log.warning(msg)
        print(msg, flush=True)
    write_netcdf(ds, out_nc)
    write_csv(out_csv, RECOVERY_HEADER, recovery_rows(ds))
    return ds


# ----------------------------------------------------------------- figures
def run_figure(
    params: Mapping[str, Any], inputs: Mapping[str, Any], outputs: Sequence[str]
) -> None:
    """Rules ``figure_*``: draw one figure from its inputs in every format."""
    spec = from_params(FigureSpec, params)
    draw_figure(spec.name, list(outputs), spec.dpi, **dict(inputs), **spec.options)
