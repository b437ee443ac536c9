"""The Fig. 7 study on any linear model: one combination on a DelaySystem.

The same products as :func:`delaystab.study.areamap.compute_combination` (the
paper's scalar path), for a :class:`~delaystab.model.system.DelaySystem` with a
PD gain plane :math:`(K_{pe}, K_{de})` (:func:`~delaystab.study.models.
combination_system`):

* the exact stable set in the plane (:func:`delaystab.geometry.regions.
  stable_region` on the system; faces counted on :math:`\\det\\Delta`), its area
  and curves;
* the margin map over the same padded window and resolution, by certified
  tracking (:func:`delaystab.spectrum.planemap.margin_map`), and its grid area;
* health: the largest *relative* residual of the map's roots
  (:func:`~delaystab.spectrum.system.relative_residual`: the units of
  :math:`|\\det\\Delta|` depend on the model), the agreement of the collocation
  with N and N + ``health_modes_offset`` nodes at a 5 × 5 sub-grid
  (:func:`~delaystab.spectrum.system.rightmost_system`), the points whose
  rightmost collocation eigenvalue was spurious, and the points the map's
  certificate did not verify;

* with the design on, the gains of fastest decay started from the verified map
  and their margins (:func:`~delaystab.study.design_point.
  combination_design_system`).

The result is a :class:`~delaystab.study.areamap.ComboResult`, written in the
chunk layout of the scalar path.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ..geometry.outline import padded_window
from ..geometry.regions import stable_region
from ..model.system import DelaySystem
from ..spectrum.planemap import margin_map
from ..spectrum.system import rightmost_system
from .areamap import ComboResult, combo_result
from .design_point import DesignSettings, combination_design_system
from .models import ModelSpec, combination_system, plane_axes

__all__ = ["compute_chunk_model", "compute_combination_system", "plane_axes"]


def compute_combination_system(
    system: DelaySystem,
    tau_b: float,
    tau_e: float,
    *,
    modes: int,
    resolution: int,
    window: str,
    health_modes_offset: int,
    design: DesignSettings | None = None,
) -> ComboResult:
    """Exact region, margin map and health of one combination of a model.

    Parameters
    ----------
    system : DelaySystem
        One system with a PD gain plane (its gains are ignored).
    tau_b, tau_e : float
        The combination's delays (s), recorded in the result.
    modes : int
        Collocation intervals N of the reference roots.
    resolution : int
        Margin-map points per gain axis.
    window : {"first-quadrant", "plane"}
        Where the stable set is taken.
    health_modes_offset : int
        The health check compares N with N + this.
    design : DesignSettings, optional
        Enabled settings: also the optimum and its margins, started from the
        map's verified points (the plane delay is τ_e, the one non-plane delay
        τ_b).

    Returns
    -------
    ComboResult
    """
    region = stable_region(system, None, window=window, axes=plane_axes())
    x0, x1, y0, y1 = padded_window(region.bbox, nonnegative=window == "first-quadrant")
    kpe, kde = np.linspace(x0, x1, resolution), np.linspace(y0, y1, resolution)
    fast = margin_map(system, kpe, kde, modes)
    res = fast.result
    alpha = res.spectral_abscissa
    idx = np.linspace(0, resolution - 1, 5).round().astype(int)
    P, D = np.meshgrid(kpe[idx], kde[idx], indexing="ij")
    sample = system.with_gains(P, D)
    lo = rightmost_system(sample, modes)
    hi = rightmost_system(sample, modes + health_modes_offset)
    both = ~lo.flagged & ~hi.flagged
    dis = np.abs(lo.spectral_abscissa - hi.spectral_abscissa)[both]
    rel = fast.relative_residual[np.isfinite(fast.relative_residual)]
    optimum, design_seconds = None, 0.0
    if design is not None and design.enabled:
        start = time.process_time()
        optimum = combination_design_system(
            system,
            (kpe, kde, np.where(fast.verified, alpha, np.inf)),
            settings=design,
            nodes=modes,
        )
        design_seconds = time.process_time() - start
    return combo_result(
        tau_b,
        tau_e,
        region,
        (kpe, kde, alpha, res.frequency),
        residuals=rel,
        disagreements=dis,
        flagged_points=int(res.flagged.sum()),
        unverified_points=int(np.count_nonzero(~fast.verified)),
        design=optimum,
        design_seconds=design_seconds,
    )


def compute_chunk_model(
    model: ModelSpec,
    reflex: Mapping[str, Any],
    combos: Sequence[tuple[float, float]],
    *,
    threads: int = 1,
    **kwargs: Any,
) -> list[ComboResult]:
    """:func:`compute_combination_system` for every (τ_b, τ_e) of a chunk, each
    system built by :func:`~delaystab.study.models.combination_system`;
    ``threads`` worker threads share the combinations and BLAS runs on one
    thread, as on the scalar path (the numbers do not depend on ``threads``)."""

    def one(tb_te: tuple[float, float]) -> ComboResult:
        tb, te = tb_te
        system = combination_system(model, reflex, tb, te)
        return compute_combination_system(system, tb, te, **kwargs)

    with threadpool_limits(limits=1):
        if threads <= 1 or len(combos) <= 1:
            return [one(tt) for tt in combos]
        with ThreadPoolExecutor(max_workers=min(threads, len(combos))) as pool:
            return list(pool.map(one, combos))
