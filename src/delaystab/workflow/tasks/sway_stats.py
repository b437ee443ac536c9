"""Task of the ``sway_stats`` rule: the sway maps under noise and their table."""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from typing import Any

from ...store.atomic import write_csv, write_netcdf
from ...study.sway_model import model_sway_stats_dataset
from ...study.sway_stats import (
    SWAY_HEADER,
    SwayStatsPanel,
    SwayStatsSettings,
    sway_rows,
    sway_stats_dataset,
)
from ..specs import ModelSwayStatsSpec, SwayStatsSpec, from_params
from .common import log, provenance

__all__ = ["run_sway_stats"]


def run_sway_stats(params: Mapping[str, Any], nc, csv) -> None:
    """Rule ``sway_stats``: ``results/sway_stats.nc`` and ``tables/sway.csv``
    (of the study's model when the spec carries one)."""
    kind = ModelSwayStatsSpec if "model" in params else SwayStatsSpec
    spec = from_params(kind, params)
    t0, c0 = time.perf_counter(), time.process_time()
    settings = SwayStatsSettings(
        constants=spec.constants,
        modes=spec.modes,
        resolution=spec.resolution,
        intensity=spec.intensity,
        noise_tau=spec.noise_tau,
        output=spec.output,
        band=spec.band,
        design_rounds=spec.design_rounds,
        design_starts=spec.design_starts,
    )
    panels = [SwayStatsPanel(*p) for p in spec.panels]
    if isinstance(spec, ModelSwayStatsSpec):
        reflex = {g: json.loads(r) for g, r in spec.reflex}
        ds = model_sway_stats_dataset(
            spec.model, reflex, panels, settings, config=provenance(spec)
        )
    else:
        ds = sway_stats_dataset(panels, settings, config=provenance(spec))
    rows = sway_rows(ds)
    for r in rows:
        log.info(
            "%s: least RMS %.4g at (%.4g, %.4g); fastest decay at (%.4g, %.4g), "
            "RMS there %.4g",
            r[0], r[8], r[6], r[7], r[10], r[11], r[13],
        )  # fmt: skip
    write_netcdf(ds, nc)
    write_csv(csv, SWAY_HEADER, rows)
    log.info(
        "wrote %s and %s in %.1f s (%.1f CPU-s)",
        nc,
        csv,
        time.perf_counter() - t0,
        time.process_time() - c0,
    )
