r"""Slow-but-right references of the spectrum's fast paths (what the tests compare).

Each function here computes what a production function computes, by a plainer
route: numpy instead of the numba kernels, LAPACK instead of the Hessenberg QR
iteration, one equation at a time instead of a batch. None of them runs in the
pipeline; the tests compare the production results against them.

========================================  =========================================
reference                                 production
========================================  =========================================
:func:`newton_polish_flat`                :func:`.characteristic.newton_polish_flat`
                                          (:func:`.deltakernels.newton_flat`)
:func:`select_candidates`,                :func:`.reduced.select_candidates`,
:func:`merged`                            :func:`.selectkernels.merge_top`
:func:`galerkin_candidates`               :func:`.reduced.galerkin_candidates`
:func:`polish_candidates`                 :func:`.reduced.polish_candidates`
                                          (:func:`.selectkernels.polish_select`)
:func:`count_roots_right_of`,             :func:`.rootcount.count_roots_right_of`
:func:`count_roots_per_point`             (:func:`.deltakernels.phase_totals`)
:func:`rightmost_loop`                    :func:`.rightmost.rightmost`
========================================  =========================================

The Newton iteration on the exact characteristic function

.. math::

    \Delta(\lambda) = -\lambda^2 + c_1\lambda + c_0
        - \sum_k (P_k + D_k\lambda + A_k\lambda^2)\,e^{-\lambda\tau_k},
    \qquad \lambda \leftarrow \lambda - \Delta(\lambda)/\Delta'(\lambda),

and the argument-principle count (the phase change of :math:`\Delta` along
:math:`\sigma + i\omega`, :math:`0 \le \omega \le R`) are the same rules as in
production; only the way they are evaluated differs.
"""

from __future__ import annotations

import numpy as np

from ..model.dde import LinearDDE
from .characteristic import (
    Coeffs,
    PolishResult,
    _newton_step,
    characteristic,
    term_scale,
)
from .galerkin import DEFAULT_MODES, galerkin_operator
from .reduced import ReducedOperator, polish_lazy
from .rootcount import _counts, _semicircle_radius, _work_check
from .roots import top_upper

__all__ = [
    "COUNT_BLOCK",
    "count_roots_per_point",
    "count_roots_right_of",
    "galerkin_candidates",
    "merged",
    "newton_polish_flat",
    "polish_candidates",
    "rightmost_loop",
    "select_candidates",
]


def newton_polish_flat(
    dde: LinearDDE, lam0, *, tol: float = 1e-13, maxiter: int = 60
) -> PolishResult:
    """Newton's method on Δ, one start per equation, in numpy (a working set).

    Reference of :func:`delaystab.spectrum.characteristic.newton_polish_flat`:
    the same iteration, stopping rule and convergence test, with the converged
    or failed starts leaving the working set after each vectorized step.
    """
    lam = np.array(lam0, dtype=complex)
    if dde.shape != lam.shape or lam.ndim != 1:
        raise ValueError(
            f"need a 1-D batch and one start per equation, got {dde.shape} and "
            f"{lam.shape}"
        )
    failed = np.zeros(lam.shape, dtype=bool)
    idx = np.arange(lam.size)
    sub, cur = dde, lam.copy()
    iterations = 0
    for iterations in range(1, maxiter + 1):  # noqa: B007 - reported afterwards
        if idx.size == 0:
            break
        step, floor = _newton_step(sub, cur)
        bad = ~np.isfinite(step)
        failed[idx[bad]] = True
        cur = cur - np.where(bad, 0.0, step)
        lam[idx] = cur
        keep = ~bad & ~floor & ~(np.abs(step) <= tol * (1.0 + np.abs(cur)))
        if not keep.all():
            idx, cur, sub = idx[keep], cur[keep], sub[keep]
        if idx.size == 0:
            break
    active = np.zeros(lam.shape, dtype=bool)
    active[idx] = True
    res = np.abs(characteristic(dde, lam))
    converged = (
        ~active & ~failed & np.isfinite(lam) & (res <= 1e-8 * term_scale(dde, lam))
    )
    return PolishResult(lam, res, converged, iterations)


def merged(top: np.ndarray, fixed: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` entries of largest real part of each row of ``top`` followed by
    the shared ``fixed`` (stable order; non-finite real parts last): the numpy
    form of :func:`delaystab.spectrum.selectkernels.merge_top`."""
    both = np.concatenate(
        [top, np.broadcast_to(fixed, (*top.shape[:-1], fixed.size))], axis=-1
    )
    key = np.where(np.isfinite(both.real), -both.real, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")[..., :k]
    return np.take_along_axis(both, order, axis=-1)


def select_candidates(ev: np.ndarray, red: ReducedOperator, k: int) -> np.ndarray:
    """The ``k`` rightmost of the eigenvalues ``ev`` of :math:`T` (Im ≥ 0) and the
    shared eigenvalues of :math:`\\tilde B`, in numpy: reference of
    :func:`delaystab.spectrum.reduced.select_candidates`."""
    return merged(top_upper(ev, k), top_upper(red.fixed, k), k)


def galerkin_candidates(dde: LinearDDE, red: ReducedOperator, k: int) -> np.ndarray:
    """The ``k`` rightmost Galerkin eigenvalues with Im ≥ 0 of a flat batch, from
    :func:`numpy.linalg.eigvals` of :math:`T` (LAPACK) and the numpy selection:
    reference of :func:`delaystab.spectrum.reduced.galerkin_candidates` (which
    agrees to rounding: its eigenvalues come from the Hessenberg QR iteration)."""
    return select_candidates(np.linalg.eigvals(red.assemble(dde)), red, k)


def polish_candidates(part: LinearDDE, gal: np.ndarray, k: int, rtol: float):
    """The lazy Newton polish and choice of :func:`delaystab.spectrum.reduced.
    polish_candidates` in numpy for every point (its cluster rules included):
    :func:`~delaystab.spectrum.reduced.polish_lazy`, which production runs only
    for ``k > 1`` and for the points with a possible root cluster."""
    return polish_lazy(part, gal, k, rtol)


#: Samples per vectorized block of :func:`count_roots_right_of` (bounds memory).
COUNT_BLOCK = 1 << 18


def count_roots_right_of(
    dde: LinearDDE,
    sigma: float = 0.0,
    *,
    max_step: float = 0.05,
    max_refine: int = 40,
    max_samples: float | None = None,
) -> np.ndarray:
    """:func:`delaystab.spectrum.rootcount.count_roots_right_of` by numpy blocks.

    Points are grouped into blocks of at most :data:`COUNT_BLOCK` samples; within
    a block every point has its own samples :math:`\\omega_j = j R / n` (shorter
    rows padded with their last sample, whose phase increments are 0). Intervals
    whose phase increment exceeds π/4 are bisected for the whole block together,
    level by level, as :func:`count_roots_per_point` does one by one.

    Raises
    ------
    WorkLimitError
        As the production function.
    """
    flat = dde.ravel()
    R, _ = _semicircle_radius(flat, sigma)
    out = np.full(flat.size, -1, dtype=int)
    ok = np.flatnonzero(np.isfinite(R))
    if ok.size:
        sub = flat[ok]
        nsamp = _work_check(sub, R[ok], max_step, max_samples)
        out[ok] = _count_blocks(sub, float(sigma), R[ok], nsamp, max_refine)
    return out.reshape(dde.shape)


def _count_blocks(flat, sigma, R, nsamp, max_refine) -> np.ndarray:
    out = np.full(flat.size, -1, dtype=int)
    order = np.argsort(nsamp, kind="stable")
    start = 0
    while start < order.size:
        stop = start + 1
        while stop < order.size and (stop + 1 - start) * (
            nsamp[order[stop]] + 1
        ) <= max(COUNT_BLOCK, nsamp[order[start]] + 1):
            stop += 1
        idx = order[start:stop]
        out[idx] = _count_block(flat[idx], sigma, R[idx], nsamp[idx], max_refine)
        start = stop
    return out


def _count_block(
    sub: LinearDDE, sigma: float, R: np.ndarray, n: np.ndarray, max_refine: int
) -> np.ndarray:
    coeffs = Coeffs.of(sub)
    j = np.arange(int(n.max()) + 1)
    # linspace(0, R, n + 1) per row, padded with R
    w = np.where(j >= n[:, None], R[:, None], j * (R / n)[:, None])
    f = characteristic(sub, sigma + 1j * w)
    on_line = np.any(np.abs(f) <= 1e-12 * term_scale(sub, sigma + 1j * w), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        dphi = np.angle(f[:, 1:] / f[:, :-1])
    bad = np.abs(dphi) > np.pi / 4
    bad &= ~on_line[:, None]
    total = np.sum(np.where(bad, 0.0, dphi), axis=-1)
    pi, ji = np.nonzero(bad)
    w0, w1 = w[pi, ji], w[pi, ji + 1]
    f0, f1 = f[pi, ji], f[pi, ji + 1]
    depth = max_refine
    while pi.size:
        if depth == 0:
            total[pi] = np.nan
            break
        wm = 0.5 * (w0 + w1)
        part = coeffs.take(pi)
        lam_m = sigma + 1j * wm
        fm = characteristic(part, lam_m)
        zero = np.abs(fm) <= 1e-14 * term_scale(part, lam_m)
        total[pi[zero]] = np.nan
        keep = ~zero
        pi, w0, w1, wm, f0, f1, fm = (a[keep] for a in (pi, w0, w1, wm, f0, f1, fm))
        dl = np.angle(fm / f0)
        dr = np.angle(f1 / fm)
        gl, gr = np.abs(dl) <= np.pi / 4, np.abs(dr) <= np.pi / 4
        np.add.at(total, pi[gl], dl[gl])
        np.add.at(total, pi[gr], dr[gr])
        pi = np.concatenate([pi[~gl], pi[~gr]])
        w0, w1 = np.concatenate([w0[~gl], wm[~gr]]), np.concatenate([wm[~gl], w1[~gr]])
        f0, f1 = np.concatenate([f0[~gl], fm[~gr]]), np.concatenate([fm[~gl], f1[~gr]])
        depth -= 1
    end = characteristic(sub, sigma + 1j * R)
    return _counts(sigma, R, end, total, on_line)


def count_roots_per_point(
    dde: LinearDDE, sigma: float = 0.0, *, max_step: float = 0.05, max_refine: int = 40
) -> np.ndarray:
    """The root count right of ``sigma``, one equation at a time (the plainest
    form: its own samples, recursive bisection of every large phase step)."""
    flat = dde.ravel()
    R, _ = _semicircle_radius(flat, sigma)
    out = np.full(flat.size, -1, dtype=int)
    taus = np.asarray(dde.delays)
    for i in np.flatnonzero(np.isfinite(R)):
        out[i] = _count_one(flat[i], sigma, float(R[i]), taus, max_step, max_refine)
    return out.reshape(dde.shape)


def _count_one(
    one: LinearDDE,
    sigma: float,
    R: float,
    taus: np.ndarray,
    max_step: float,
    max_refine: int,
) -> int:
    tmax = float(taus.max())
    n = int(np.ceil(R * tmax / max_step)) + 64
    w = np.linspace(0.0, R, n + 1)
    f = characteristic(one, sigma + 1j * w)
    scale = term_scale(one, sigma + 1j * w)
    if np.any(np.abs(f) <= 1e-12 * scale):
        return -1
    dphi = np.angle(f[1:] / f[:-1])
    bad = np.flatnonzero(np.abs(dphi) > np.pi / 4)
    total = float(np.sum(np.delete(dphi, bad)))
    for j in bad:
        total += _refined_increment(
            one, sigma, w[j], w[j + 1], f[j], f[j + 1], max_refine
        )
        if not np.isfinite(total):
            return -1
    lam_end = sigma + 1j * R
    bracket = characteristic(one, lam_end) / -(lam_end**2)
    theta = np.angle(lam_end)
    value = (2.0 * theta + np.angle(bracket) - total) / np.pi
    count = round(value)
    if abs(value - count) > 1e-3:
        return -1
    return int(count)


def _refined_increment(one, sigma, w0, w1, f0, f1, depth) -> float:
    """Phase increment of Δ(σ+iω) over [w0, w1], bisecting until it is small."""
    d = np.angle(f1 / f0)
    if abs(d) <= np.pi / 4:
        return float(d)
    if depth == 0:
        return float("nan")
    wm = 0.5 * (w0 + w1)
    fm = complex(characteristic(one, np.asarray(sigma + 1j * wm)))
    if abs(fm) <= 1e-14 * float(term_scale(one, np.asarray(sigma + 1j * wm))):
        return float("nan")
    return _refined_increment(
        one, sigma, w0, wm, f0, fm, depth - 1
    ) + _refined_increment(one, sigma, wm, w1, fm, f1, depth - 1)


def rightmost_loop(dde: LinearDDE, modes: int = DEFAULT_MODES) -> np.ndarray:
    """The rightmost Galerkin eigenvalue, one equation at a time.

    A plain per-point loop (assemble :math:`L`, :func:`numpy.linalg.eigvals`, take
    the eigenvalue of largest real part with Im ≥ 0): the slow but obviously right
    reference of :func:`delaystab.spectrum.rightmost.rightmost`'s Galerkin
    eigenvalue, for tests and benchmarks.
    """
    flat = dde.ravel()
    op = galerkin_operator(dde.delays, modes)
    out = np.empty(flat.size, dtype=complex)
    for i in range(flat.size):
        ev = np.linalg.eigvals(op.assemble(flat[i]))
        ev = ev[ev.imag >= 0]
        out[i] = ev[np.argmax(ev.real)]
    return out.reshape(dde.shape)
