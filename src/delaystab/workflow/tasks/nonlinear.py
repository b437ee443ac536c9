"""Tasks of the nonlinear model's rules: ``sway``, ``recovery_chunk``,
``aggregate_recovery``."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence
from typing import Any

import xarray as xr

from ...store.atomic import write_csv, write_netcdf
from ...study.recovery import (
    RECOVERY_HEADER,
    BasinSettings,
    aggregate_recovery,
    recovery_chunk,
    recovery_rows,
)
from ...study.sway import ModelOptions, SwayPanel, SwaySettings, sway_dataset
from ...timedomain.recovery import OUTCOMES, Criteria
from ..specs import (
    NonlinearSettings,
    RecoveryAggregateSpec,
    RecoveryChunkSpec,
    SwaySpec,
    from_params,
)
from .common import log, provenance

__all__ = ["run_recovery_aggregate", "run_recovery_chunk", "run_sway"]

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
        config=provenance(spec),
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
        config=provenance(spec),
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
        config=provenance(spec),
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
