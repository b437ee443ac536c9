"""The Fig. 7 parameter study: one area-map combination, and a chunk of them.

One *combination* is a gain set (K̄pb, K̄db) with a reflex delay τ_b and an
exoskeleton delay τ_e. For each combination a job computes

* the stable set in the (K_pe, K_de) plane from the closed-form boundary
  (:func:`delaystab.geometry.exoskeleton_region`): its exact area and curves;
* a *margin map*: the rightmost root on a grid over a window fitted to that set;
* the grid area of the margin map (sub-cell accuracy), as a cross-check;
* numerical health: the largest polish residual, the agreement of N with N + 4 at
  sampled points, and the number of points whose rightmost Galerkin eigenvalue
  was spurious.

:func:`chunk_fields` lays a chunk's results out for
:func:`delaystab.store.chunks.write_chunk`.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ..geometry.grid_area import grid_area
from ..geometry.outline import boundary_polyline, padded_window, region_outline
from ..geometry.regions import exoskeleton_region
from ..model.models import BodyConstants, assisted_model
from ..spectrum.rightmost import missed_roots, rightmost
from ..store.chunks import ARRAYS, DESIGN, SCALARS, ChunkRecord, DesignRecord
from ..store.provenance import provenance_attrs
from .design_point import DesignSettings, combination_design

__all__ = [
    "ComboResult",
    "chunk_attrs",
    "chunk_fields",
    "combo_result",
    "compute_chunk",
    "compute_combination",
]


@dataclass(frozen=True, eq=False)
class ComboResult(ChunkRecord):
    """Everything computed for one (gains, τ_b, τ_e) combination: the datasets of
    its chunk-file entry (:class:`~delaystab.store.chunks.ChunkRecord`), its
    polylines and, with the design on, its
    :class:`~delaystab.store.chunks.DesignRecord`."""

    boundary: np.ndarray = field(repr=False)
    outline: np.ndarray = field(repr=False)
    design: DesignRecord | None = field(default=None, repr=False)
    #: CPU seconds of the design (0 without it); for the job's log, not written.
    design_seconds: float = 0.0


def compute_combination(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    *,
    modes: int,
    resolution: int,
    window: str,
    constants: BodyConstants,
    health_modes_offset: int,
    design: DesignSettings | None = None,
) -> ComboResult:
    """Exact region, margin map and health of one combination (see module doc);
    with enabled ``design`` settings also its optimum and margins
    (:func:`~delaystab.study.design.combination_design`, started from the map)."""
    c = constants
    region = exoskeleton_region(
        Kpb_bar, Kdb_bar, tau_b, tau_e, window=window, constants=c
    )
    x0, x1, y0, y1 = padded_window(region.bbox, nonnegative=window == "first-quadrant")
    kpe, kde = np.linspace(x0, x1, resolution), np.linspace(y0, y1, resolution)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    dde = assisted_model(Kpb_bar, Kdb_bar, tau_b, P, D, tau_e, c)
    res = rightmost(dde, modes)
    alpha = res.spectral_abscissa
    # N vs N + offset on a fixed 5 x 5 sub-grid
    idx = np.linspace(0, resolution - 1, 5).round().astype(int)
    sample = np.ix_(idx, idx)
    hi = rightmost(dde[sample], modes + health_modes_offset)
    both = ~res.flagged[sample] & ~hi.flagged
    dis = np.abs(alpha[sample] - hi.spectral_abscissa)[both]
    finite_res = res.residual[~res.flagged & np.isfinite(res.residual)]
    missed = missed_roots(dde, res)
    optimum = None
    design_seconds = 0.0
    if design is not None and design.enabled:
        verified = np.where(missed == 0, alpha, np.inf)
        start = time.process_time()
        optimum = combination_design(
            Kpb_bar,
            Kdb_bar,
            tau_b,
            tau_e,
            (kpe, kde, verified),
            settings=design,
            constants=c,
            modes=modes,
        )
        design_seconds = time.process_time() - start
    return combo_result(
        tau_b,
        tau_e,
        region,
        (kpe, kde, alpha, res.frequency),
        residuals=finite_res,
        disagreements=dis,
        flagged_points=int(res.flagged.sum()),
        unverified_points=int(np.count_nonzero(missed)),
        design=optimum,
        design_seconds=design_seconds,
    )


def combo_result(
    tau_b: float,
    tau_e: float,
    region,
    margin_map: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    *,
    residuals: np.ndarray,
    disagreements: np.ndarray,
    flagged_points: int,
    unverified_points: int,
    design: DesignRecord | None,
    design_seconds: float,
) -> ComboResult:
    """The :class:`ComboResult` of one combination, on either path: the exact
    ``region``, the ``margin_map`` (K_pe axis, K_de axis, spectral abscissa and
    frequency) with its grid area, and the health numbers (the largest of the
    finite ``residuals`` and ``disagreements``, 0 when there are none)."""
    kpe, kde, alpha, frequency = margin_map
    return ComboResult(
        tau_b=float(tau_b),
        tau_e=float(tau_e),
        area=float(region.area),
        area_error=float(region.error_estimate),
        area_grid=float(grid_area(kpe, kde, alpha)),
        empty=bool(region.empty),
        Kpe=kpe,
        Kde=kde,
        spectral_abscissa=alpha,
        frequency=frequency,
        max_residual=float(residuals.max()) if residuals.size else 0.0,
        mode_disagreement=float(disagreements.max()) if disagreements.size else 0.0,
        flagged_points=flagged_points,
        unverified_points=unverified_points,
        boundary=boundary_polyline(region),
        outline=region_outline(region, oriented=True),
        design=design,
        design_seconds=design_seconds,
    )


def _one(tb_te: tuple[float, float], Kpb_bar: float, Kdb_bar: float, kwargs):
    return compute_combination(Kpb_bar, Kdb_bar, tb_te[0], tb_te[1], **kwargs)


def compute_chunk(
    Kpb_bar: float,
    Kdb_bar: float,
    combos: Sequence[tuple[float, float]],
    *,
    threads: int = 1,
    **kwargs: Any,
) -> list[ComboResult]:
    """:func:`compute_combination` for every (τ_b, τ_e) of a chunk.

    ``threads`` worker threads share the combinations (the numba kernels release
    the GIL, and one process imports and loads them once; on one area-map chunk
    threads took no more wall time and about 5 % less CPU than forked worker
    processes, ``tests/perf/areamap_threads_vs_processes.py``). BLAS is pinned to
    one thread, so the numbers do not depend on ``threads`` (bit for bit).
    """
    one = partial(_one, Kpb_bar=Kpb_bar, Kdb_bar=Kdb_bar, kwargs=kwargs)
    with threadpool_limits(limits=1):
        if threads <= 1 or len(combos) <= 1:
            return [one(tt) for tt in combos]
        with ThreadPoolExecutor(max_workers=min(threads, len(combos))) as pool:
            return list(pool.map(one, combos))


def chunk_fields(
    results: Sequence[ComboResult],
) -> tuple[dict[str, np.ndarray], dict[str, list[np.ndarray]]]:
    """A chunk's results as the fields and polylines of its file."""
    fields = {name: np.array([getattr(r, name) for r in results]) for name in SCALARS}
    fields.update(
        {name: np.stack([getattr(r, name) for r in results]) for name in ARRAYS}
    )
    if results and all(r.design is not None for r in results):
        fields.update(
            {
                name: np.array([getattr(r.design, name) for r in results])
                for name in DESIGN
            }
        )
    polylines = {
        "boundary": [r.boundary for r in results],
        "outline": [r.outline for r in results],
    }
    return fields, polylines


def chunk_attrs(
    gains: str,
    pair: Sequence[float],
    chunk: int,
    *,
    modes: int,
    resolution: int,
    window: str,
    config: Mapping[str, Any] | None,
) -> dict[str, Any]:
    """Attributes of a chunk file (provenance included)."""
    return {
        "gains": gains,
        "Kpb_bar": float(pair[0]),
        "Kdb_bar": float(pair[1]),
        "chunk": int(chunk),
        "resolution": int(resolution),
        "window": window,
        **provenance_attrs(
            modes=modes, config=config, what=f"area map {gains} chunk {chunk}"
        ),
    }
