"""Tasks of the rules ``tau_e_max`` and ``table_tau_e_max``."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import xarray as xr

from ...store.atomic import write_csv, write_netcdf
from ...study.tau_e_max import (
    TAU_E_MAX_HEADER,
    model_tau_e_max_dataset,
    tau_e_max_dataset,
    tau_e_max_rows,
)
from ..specs import ModelTauEMaxSpec, TauEMaxSpec, from_params
from .common import log, provenance

__all__ = ["run_table_tau_e_max", "run_tau_e_max"]


def run_tau_e_max(params: Mapping[str, Any], out) -> None:
    """Rule ``tau_e_max``: τ_e* and the stabilizable intervals against τ_b (on a
    model study: the plane delay τ_p* of the model's system, same layout)."""
    model = "model" in params
    spec = from_params(ModelTauEMaxSpec if model else TauEMaxSpec, params)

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

    if isinstance(spec, ModelTauEMaxSpec):
        ds = model_tau_e_max_dataset(
            spec.model,
            json.loads(spec.reflex),
            spec.gains,
            spec.pair,
            spec.tau_b,
            scan_points=spec.scan_points,
            config=provenance(spec),
            log=report,
        )
    else:
        ds = tau_e_max_dataset(
            spec.gains,
            spec.pair,
            spec.tau_b,
            scan_points=spec.scan_points,
            constants=spec.constants,
            config=provenance(spec),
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
