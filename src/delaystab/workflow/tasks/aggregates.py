"""Tasks of the aggregating rules ``aggregate_areas`` and ``aggregate_design``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ...store.atomic import write_csv, write_netcdf
from ...study.aggregate import (
    AREAS_HEADER,
    HEALTH_HEADER,
    aggregate,
    areas_table,
    health_table,
)
from ...study.design import DESIGN_HEADER, design_dataset, design_rows
from ...study.health import exceeded
from ...study.models import model_attrs
from ..specs import (
    AggregateSpec,
    DesignAggregateSpec,
    ModelAggregateSpec,
    ModelDesignAggregateSpec,
    from_params,
)
from .common import log, provenance

__all__ = ["run_aggregate", "run_aggregate_design"]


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
    spec = from_params(
        ModelAggregateSpec if "model" in params else AggregateSpec, params
    )
    gains = dict(spec.gains)
    ds = aggregate(
        chunks,
        gains,
        np.asarray(spec.tau_b),
        np.asarray(spec.tau_e),
        tolerances=spec.health,
        resolution=spec.resolution,
        config=provenance(spec),
        modes=spec.modes,
        results_dir=Path(out_nc).parent,
    )
    if isinstance(spec, ModelAggregateSpec):
        ds.attrs.update(model_attrs(spec.model))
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
    spec = from_params(
        ModelDesignAggregateSpec if "model" in params else DesignAggregateSpec,
        params,
    )
    ds = design_dataset(
        chunks,
        dict(spec.gains),
        np.asarray(spec.tau_b),
        np.asarray(spec.tau_e),
        settings=spec.design,
        config=provenance(spec),
        modes=spec.modes,
    )
    if isinstance(spec, ModelDesignAggregateSpec):
        ds.attrs.update(model_attrs(spec.model))
    bad = int((ds.verified.values == 0).sum())
    log.info(
        "design: %d combinations, %d optimum(s) not verified at alpha + 1e-6",
        ds.verified.size,
        bad,
    )
    write_netcdf(ds, out_nc)
    write_csv(out_csv, DESIGN_HEADER, design_rows(ds))
    return ds
