"""Benchmarks that print figures (not timed tests)."""

from __future__ import annotations

import time

import numpy as np

from .galerkin import DEFAULT_MODES
from .models import assisted_model
from .stability import rightmost, rightmost_loop

__all__ = ["benchmark_chart"]


def benchmark_chart(
    n: int = 300,
    modes: int = DEFAULT_MODES,
    loop_points: int = 3000,
    kpe_max: float = 1500.0,
    kde_max: float = 300.0,
) -> dict[str, float]:
    """Points per second of the rightmost root on an ``n × n`` exoskeleton-gain chart.

    The chart is P0 (K̄pb = 2.13, K̄db = 0.69), τ_b = 0.2 s, τ_e = 0.1 s over
    K_pe ∈ [0, kpe_max], K_de ∈ [0, kde_max]. Times (a) the plain per-point loop
    (:func:`~delaystab.stability.rightmost_loop`) on ``loop_points`` points of the
    grid and (b) the vectorized path (stacked eigenvalues, no polish) and (c) the
    vectorized path with Newton polishing on the whole grid; reports the worst
    difference between loop and vectorized values and the worst distance of the
    Galerkin rightmost root from its polished value.
    """
    kpe, kde = np.meshgrid(
        np.linspace(0, kpe_max, n), np.linspace(0, kde_max, n), indexing="ij"
    )
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1).ravel()
    rng = np.random.default_rng(0)
    idx = np.sort(rng.choice(dde.size, size=min(loop_points, dde.size), replace=False))
    sample = dde[idx]
    t0 = time.perf_counter()
    loop = rightmost_loop(sample, modes)
    t_loop = time.perf_counter() - t0
    t0 = time.perf_counter()
    vec = rightmost(dde, modes, polish=False)
    t_vec = time.perf_counter() - t0
    t0 = time.perf_counter()
    pol = rightmost(dde, modes)
    t_pol = time.perf_counter() - t0
    ok = ~pol.flagged
    return {
        "grid_points": int(dde.size),
        "modes": int(modes),
        "loop_points_per_s": round(sample.size / t_loop, 1),
        "vectorized_points_per_s": round(dde.size / t_vec, 1),
        "vectorized_polished_points_per_s": round(dde.size / t_pol, 1),
        "speedup_vectorized_over_loop": round(
            (dde.size / t_vec) / (sample.size / t_loop), 2
        ),
        "max_abs_loop_minus_vectorized": float(np.max(np.abs(loop - vec.root[idx]))),
        "max_abs_galerkin_minus_polished": float(
            np.max(np.abs(vec.root[ok] - pol.root[ok]))
        ),
        "flagged_points": int(pol.flagged.sum()),
    }
