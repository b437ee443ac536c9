"""Benchmarks that print figures (not timed tests)."""

from __future__ import annotations

import time

import numpy as np

from .galerkin import DEFAULT_MODES
from .models import assisted_model
from .stability import rightmost, rightmost_loop

__all__ = ["benchmark_area", "benchmark_chart"]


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


def benchmark_area(
    grids: tuple[int, ...] = (50, 100, 200, 400),
    modes: int = DEFAULT_MODES,
    gains: tuple[float, float] = (2.13, 0.69),
    tau_b: float = 0.2,
    tau_e: float = 0.1,
    repeats: int = 5,
) -> dict[str, float]:
    """Exact area (closed-form boundary) against grid areas at equal accuracy.

    Times :func:`~delaystab.regions.exoskeleton_region` (first quadrant, best of
    ``repeats``) and, for each ``n`` in ``grids``, the grid method: rightmost roots
    on an ``n × n`` grid over the stable set's bounding box (given to the grid for
    free) and :func:`~delaystab.regions.grid_area`. Errors are relative to a
    reference area from a 100× finer boundary sampling. The grid time needed to
    match the exact method's own error estimate is extrapolated from the largest
    grid with error ∝ n⁻² and time ∝ n².
    """
    from .regions import exoskeleton_model, exoskeleton_region, grid_area
    from .regions import stable_region as _stable_region

    exoskeleton_region(*gains, tau_b, tau_e)  # warm-up
    t_exact = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = exoskeleton_region(*gains, tau_b, tau_e)
        t_exact = min(t_exact, time.perf_counter() - t0)
    dde, term, axes = exoskeleton_model(*gains, tau_b, tau_e)
    ref = _stable_region(
        dde, term, window="first-quadrant", axes=axes, chord_tol=2e-8, max_refine=0
    ).area
    out: dict[str, float] = {
        "gains": list(gains),
        "tau_b": tau_b,
        "tau_e": tau_e,
        "exact_area": r.area,
        "exact_error_estimate_rel": r.relative_error,
        "exact_error_actual_rel": abs(r.area - ref) / ref,
        "exact_seconds": round(t_exact, 5),
    }
    x0, x1, y0, y1 = r.bbox
    last = None
    for n in grids:
        u = np.linspace(x0, x1, n)
        v = np.linspace(y0, y1, n)
        U, V = np.meshgrid(u, v, indexing="ij")
        t0 = time.perf_counter()
        m = rightmost(assisted_model(*gains, tau_b, U, V, tau_e), modes)
        a = grid_area(u, v, m.spectral_abscissa)
        dt = time.perf_counter() - t0
        err = abs(a - ref) / ref
        out[f"grid{n}_seconds"] = round(dt, 3)
        out[f"grid{n}_error_rel"] = err
        last = (n, dt, err)
    n, dt, err = last
    target = max(r.relative_error, 1e-12)
    n_eq = n * np.sqrt(err / target)
    t_eq = dt * (n_eq / n) ** 2
    out["grid_n_for_equal_accuracy"] = round(float(n_eq))
    out["grid_seconds_for_equal_accuracy"] = round(float(t_eq), 1)
    out["speedup_at_equal_accuracy"] = round(float(t_eq / t_exact))
    n5 = n * np.sqrt(err / 1e-5)
    out["grid_n_for_1e-5"] = round(float(n5))
    out["speedup_at_1e-5"] = round(float(dt * (n5 / n) ** 2 / t_exact))
    return out
