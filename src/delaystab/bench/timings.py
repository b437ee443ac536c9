"""The benchmark functions behind the ``bench*`` commands (timings, not tests).

They time the package's public functions from outside; nothing in the numerical
layers keeps counts or clocks for them.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from ..design.margins import margins
from ..design.optimum import optimal_gains
from ..geometry.grid_area import grid_area
from ..geometry.regions import exoskeleton_model, exoskeleton_region, stable_region
from ..geometry.tau_e_max import tau_e_max, tau_e_max_scan
from ..model.models import assisted_model
from ..model.paper import REFLEX_POINTS
from ..spectrum.galerkin import DEFAULT_MODES, galerkin_eigenvalues
from ..spectrum.reference import rightmost_loop
from ..spectrum.rightmost import METHODS, rightmost
from ..timedomain.model import Gains, NonlinearModel
from ..timedomain.simulate import simulate

__all__ = [
    "benchmark_area",
    "benchmark_chart",
    "benchmark_design",
    "benchmark_simulation",
    "benchmark_tau_e_max",
]


def _best_time(func: Callable[[], object], repeat: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        out = func()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _flat(res):
    """A result with its batch flattened (the engines' grids vs flat references)."""
    return type(res)(
        res.galerkin.reshape(-1, res.galerkin.shape[-1]),
        res.roots.reshape(-1, res.roots.shape[-1]),
        res.residual.reshape(-1),
        res.root.reshape(-1),
        res.flagged.reshape(-1),
        np.asarray(res.essential).reshape(-1),
        res.modes,
        None if res.certified is None else res.certified.reshape(-1),
    )


def benchmark_chart(
    n: int = 300,
    modes: int = DEFAULT_MODES,
    loop_points: int = 3000,
    kpe_max: float = 1500.0,
    kde_max: float = 300.0,
    *,
    threads: int | None = 1,
    repeat: int = 1,
) -> dict[str, float]:
    """Points per second of the rightmost root on an ``n × n`` exoskeleton-gain chart.

    The chart is P0 (K̄pb = 2.13, K̄db = 0.69), τ_b = 0.2 s, τ_e = 0.1 s over
    K_pe ∈ [0, kpe_max], K_de ∈ [0, kde_max] (what the ``chart`` command computes).
    Timed in one run, each on the whole grid unless said otherwise:

    * ``reference``: :func:`~delaystab.spectrum.rightmost` with ``method="eig"``
      (stacked eigenvalues of the full :math:`2N \\times 2N` matrices, then Newton
      polish of 4 candidates);
    * ``reference_eigvals_only``: the stacked :func:`numpy.linalg.eigvals` of the
      full matrices alone (no polish, no selection): a lower bound of any path
      built on them;
    * ``reduced``: ``method="reduced"`` (:mod:`delaystab.spectrum.reduced`: the
      same eigenvalues from the (N+1)-matrices), polish included;
    * ``fast``: ``method="fast"``, the default (:mod:`delaystab.spectrum.track`:
      continuation along the grid's rows with Routh–Hurwitz certificates, the
      reduced eigensolve where a certificate fails), polish included;
    * ``loop``: the plain per-point loop of
      :func:`~delaystab.spectrum.reference.rightmost_loop` on ``loop_points``
      points of the grid (0 skips it).

    ``certified_fraction`` is the share of points the fast path certified (the
    rest went through the reduced eigensolve). Errors are of the fast path against
    the reference: the largest difference of
    the spectral abscissae, the number of points whose root (up to conjugation) or
    ``flagged`` differs, and the largest residual :math:`|\\Delta|` at the fast
    path's roots.

    Parameters
    ----------
    threads : int or None
        BLAS/OpenMP threads during the timings (threadpoolctl); ``None`` leaves
        them as they are.
    repeat : int
        Each timing is the best of ``repeat`` runs.
    """
    kpe, kde = np.meshgrid(
        np.linspace(0, kpe_max, n), np.linspace(0, kde_max, n), indexing="ij"
    )
    grid = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1)
    dde = grid.ravel()
    rng = np.random.default_rng(0)
    npts = dde.size
    with threadpool_limits(limits=threads):
        # warm the caches (operators, compiled kernels) so every path is timed
        # on equal terms
        for method in METHODS:
            rightmost(grid[:9, :9], modes, method=method)
        t_ref, ref = _best_time(lambda: rightmost(dde, modes, method="eig"), repeat)
        t_eig, _ = _best_time(lambda: galerkin_eigenvalues(dde, modes), repeat)
        t_red, _ = _best_time(lambda: rightmost(grid, modes, method="reduced"), repeat)
        t_fast, fast = _best_time(lambda: rightmost(grid, modes, method="fast"), repeat)
        fast = _flat(fast)
        out: dict[str, float] = {
            "grid_points": int(npts),
            "modes": int(modes),
            "threads": -1 if threads is None else int(threads),
            "reference_points_per_s": round(npts / t_ref, 1),
            "reference_eigvals_only_points_per_s": round(npts / t_eig, 1),
            "reduced_points_per_s": round(npts / t_red, 1),
            "fast_points_per_s": round(npts / t_fast, 1),
            "speedup_fast_over_reference": round(t_ref / t_fast, 2),
            "speedup_fast_over_eigvals_only": round(t_eig / t_fast, 2),
            "speedup_fast_over_reduced": round(t_red / t_fast, 2),
            "certified_fraction": round(float(np.mean(fast.certified)), 5),
        }
        if loop_points > 0:
            size = min(loop_points, npts)
            idx = np.sort(rng.choice(npts, size=size, replace=False))
            sample = dde[idx]
            t_loop, loop = _best_time(lambda: rightmost_loop(sample, modes), 1)
            out["loop_points_per_s"] = round(size / t_loop, 1)
            out["max_abs_loop_minus_fast_galerkin"] = float(
                np.max(np.abs(loop - fast.galerkin[idx, 0]))
            )
    same_root = np.isclose(fast.root, ref.root, rtol=0, atol=1e-8) | np.isclose(
        fast.root, ref.root.conj(), rtol=0, atol=1e-8
    )
    out.update(
        {
            "worst_abs_error_spectral_abscissa": float(
                np.max(np.abs(fast.spectral_abscissa - ref.spectral_abscissa))
            ),
            "points_root_differs": int(np.sum(~same_root)),
            "points_flagged_differs": int(np.sum(fast.flagged != ref.flagged)),
            "max_residual_fast": float(np.max(fast.residual)),
            "flagged_points": int(ref.flagged.sum()),
        }
    )
    return out


def benchmark_area(
    grids: tuple[int, ...] = (50, 100, 200, 400),
    modes: int = DEFAULT_MODES,
    gains: tuple[float, float] = (2.13, 0.69),
    tau_b: float = 0.2,
    tau_e: float = 0.1,
    repeats: int = 5,
) -> dict[str, float]:
    """Exact area (closed-form boundary) against grid areas at equal accuracy.

    Times :func:`~delaystab.geometry.exoskeleton_region` (first quadrant, best of
    ``repeats``) and, for each ``n`` in ``grids``, the grid method: rightmost roots
    on an ``n × n`` grid over the stable set's bounding box (given to the grid for
    free) and :func:`~delaystab.geometry.grid_area`. Errors are relative to a
    reference area from a 100× finer boundary sampling. The grid time needed to
    match the exact method's own error estimate is extrapolated from the largest
    grid with error ∝ n⁻² and time ∝ n².
    """
    exoskeleton_region(*gains, tau_b, tau_e)  # warm-up
    t_exact = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = exoskeleton_region(*gains, tau_b, tau_e)
        t_exact = min(t_exact, time.perf_counter() - t0)
    dde, term, axes = exoskeleton_model(*gains, tau_b, tau_e)
    ref = stable_region(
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


def benchmark_tau_e_max(
    tau_bs: tuple[float, ...] = (0.2, 0.256),
    gains: tuple[str, ...] = ("P0", "P1", "P2", "P3"),
    scan_points: int = 100,
) -> dict[str, float]:
    """Seconds per call of τ_e* and its intervals: the witness walk
    (:func:`~delaystab.geometry.tau_e_max.tau_e_max`) against the scan with
    bisection by full region constructions that it replaced
    (:func:`~delaystab.geometry.tau_e_max.tau_e_max_scan` at the same defaults),
    for the paper's reflex gain sets at the delays ``tau_bs``; and the largest
    difference of their interval ends (the scan's own accuracy is its ``tol``,
    1e-5 s; the walk's witnesses are stable up to its ends).

    CPU seconds (``time.process_time``), so the figure does not depend on the
    machine's other load.
    """
    t_walk = t_scan = 0.0
    worst, calls, certified = 0.0, 0, 0
    for name in gains:
        kpb, kdb = REFLEX_POINTS[name]
        for tb in tau_bs:
            t0 = time.process_time()
            new = tau_e_max(kpb, kdb, tb, scan_points=scan_points)
            t1 = time.process_time()
            old = tau_e_max_scan(kpb, kdb, tb, scan_points=scan_points)
            t2 = time.process_time()
            t_walk, t_scan = t_walk + (t1 - t0), t_scan + (t2 - t1)
            calls += 1
            certified += int(new.certified)
            if len(new.intervals) != len(old.intervals):
                worst = float("inf")
                continue
            for (a, b), (c, d) in zip(new.intervals, old.intervals, strict=True):
                worst = max(worst, abs(a - c), abs(b - d))
    return {
        "tau_e_max_calls": calls,
        "tau_e_max_scan_s_per_call": round(t_scan / calls, 4),
        "tau_e_max_walk_s_per_call": round(t_walk / calls, 4),
        "speedup_tau_e_max_walk_over_scan": round(t_scan / t_walk, 2),
        "tau_e_max_worst_abs_difference_s": worst,
        "tau_e_max_certified_calls": certified,
    }


def benchmark_simulation(
    trajectories: int = 2000,
    t_end: float = 30.0,
    max_step: float = 0.005,
    *,
    threads: int | None = 1,
    seed: int = 0,
) -> dict[str, float]:
    """Trajectories per second of :func:`delaystab.timedomain.simulate`.

    ``trajectories`` trajectories of the nonlinear model at P1 (K̄pb = 1.8,
    K̄db = 1.0, τ_b = 0.2 s) with an exoskeleton (τ_e = 0.1 s, torque limit
    20 N·m) at random gains K_pe ∈ [0, 900], K_de ∈ [0, 600] (the Fig. 5(a)
    window), from a held lean of 0.05 rad, over ``t_end`` s, summaries only (no
    time series). Also a single trajectory, whose time is the per-step overhead.
    Trajectories that fall are dropped from the batch, as in the basin search.
    """
    rng = np.random.default_rng(seed)
    model = NonlinearModel(0.2, 0.1)
    gains = Gains(
        1.8,
        1.0,
        rng.uniform(0, 900, trajectories),
        rng.uniform(0, 600, trajectories),
        20.0,
    )
    kw = {"t_end": t_end, "max_step": max_step, "theta_fall": 0.14}
    with threadpool_limits(limits=threads):
        simulate(model, gains[:8], 0.05, t_end=1.0, max_step=max_step)  # warm-up
        t_batch, sim = _best_time(lambda: simulate(model, gains, 0.05, **kw), 1)
        t_one, _ = _best_time(lambda: simulate(model, gains[:1], 0.05, **kw), 1)
    steps = round(t_end / sim.step)
    return {
        "trajectories": int(trajectories),
        "t_end_s": float(t_end),
        "step_s": float(sim.step),
        "threads": -1 if threads is None else int(threads),
        "fell": int(sim.fell.sum()),
        "seconds": round(t_batch, 3),
        "trajectories_per_s": round(trajectories / t_batch, 1),
        "trajectory_steps_per_s": round(trajectories * steps / t_batch),
        "single_trajectory_seconds": round(t_one, 3),
        "per_step_overhead_us": round(1e6 * t_one / steps, 1),
    }


def benchmark_design(
    *,
    modes: int,
    grid: int,
    rounds: int,
    starts: int,
    tau_max: float,
    gain_max: float,
    repeat: int = 3,
    threads: int | None = 1,
) -> dict[str, object]:
    """Seconds per ``design`` call and per ``margins`` call (best of ``repeat``).

    ``design``: :func:`~delaystab.design.optimal_gains` at P1 (K̄pb, K̄db = 1.8,
    1.0), τ_b = 0.2 s, τ_e = 0.1 s, in the first quadrant and in the plane (the
    exact region, the starting map, the searches and the certificate included).
    ``margins``: :func:`~delaystab.design.margins` at P0, τ_b = 0.2 s,
    τ_e = 0.05 s, (K_pe, K_de) = (500, 300) (the issue's example).
    """
    out: dict[str, object] = {
        "modes": modes,
        "threads": -1 if threads is None else threads,
    }
    kw = {"modes": modes, "grid": grid, "rounds": rounds, "starts": starts}
    with threadpool_limits(limits=threads):
        for window in ("first-quadrant", "plane"):
            t, o = _best_time(
                lambda w=window: optimal_gains(1.8, 1.0, 0.2, 0.1, window=w, **kw),
                repeat,
            )
            out[f"design_{window}_seconds"] = round(t, 4)
            out[f"design_{window}_alpha"] = o.spectral_abscissa
            out[f"design_{window}_kind"] = o.kind
            out[f"design_{window}_verified"] = o.verified
        t, m = _best_time(
            lambda: margins(
                2.13, 0.69, 0.2, 0.05, 500.0, 300.0, tau_max=tau_max, gain_max=gain_max
            ),
            repeat,
        )
    out["margins_seconds"] = round(t, 5)
    out["margins"] = m.as_dict()
    return out
