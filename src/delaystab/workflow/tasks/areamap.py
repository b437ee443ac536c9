"""Task of the rule ``area_map_chunk``: one chunk of the Fig. 7 study."""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from typing import Any

from ...store.chunks import write_chunk
from ...study.areamap import chunk_attrs, chunk_fields, compute_chunk
from ...study.areamap_model import compute_chunk_model
from ...study.models import model_attrs
from ..specs import AreaMapChunkSpec, ModelChunkSpec, from_params
from .common import log, provenance

__all__ = ["run_area_map_chunk"]


def run_area_map_chunk(params: Mapping[str, Any], out, *, threads: int = 1) -> None:
    """Rule ``area_map_chunk``: compute one chunk and write its HDF5 file."""
    model = "model" in params
    spec = from_params(ModelChunkSpec if model else AreaMapChunkSpec, params)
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
    if model:
        # another model than the paper's scalar path: the system path
        results = compute_chunk_model(
            spec.model,
            json.loads(spec.reflex),
            spec.combos,
            threads=threads,
            modes=spec.modes,
            resolution=spec.resolution,
            window=spec.window,
            health_modes_offset=spec.health_modes_offset,
            design=spec.design if spec.design.enabled else None,
        )
    else:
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
                d.Kpe_opt,
                d.Kde_opt,
                d.alpha_opt,
                d.kind,
                d.verified,
                d.tau_e_lower,
                d.tau_e_upper,
                d.gain_lower,
                d.gain_upper,
            )
    attrs = chunk_attrs(
        spec.gains,
        spec.pair,
        spec.chunk,
        modes=spec.modes,
        resolution=spec.resolution,
        window=spec.window,
        config=provenance(spec),
    )
    if model:
        attrs.update(model_attrs(spec.model, json.loads(spec.reflex)))
    write_chunk(out, *chunk_fields(results), attrs)
    if spec.design.enabled and results:
        seconds = sum(r.design_seconds for r in results)
        log.info(
            "design: %.2f CPU-s of the chunk's combinations (%.1f ms each)",
            seconds,
            1e3 * seconds / len(results),
        )
    log.info("wrote %s in %.1f s", out, time.perf_counter() - t0)
