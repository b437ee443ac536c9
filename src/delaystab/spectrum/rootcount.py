"""Counting the roots of the characteristic function right of a vertical line.

The argument principle on a half-disc applied to the exact :math:`\\Delta` of
:mod:`~delaystab.spectrum.characteristic`: no Galerkin matrix is involved, so the
count is the independent check of every rightmost root the Galerkin path reports
and of every face of a stable region.
"""

from __future__ import annotations

import numpy as np

from ..model.dde import LinearDDE
from .characteristic import Coeffs, characteristic, kernel_arrays, term_scale
from .native import phase_totals

__all__ = ["MAX_COUNT_SAMPLES", "WorkLimitError", "count_roots_right_of"]

#: A work limit for :func:`count_roots_right_of` calls that ask for one
#: (``max_samples``): 10⁸ samples of Δ take about 30 s on one core.
MAX_COUNT_SAMPLES = 1e8


class WorkLimitError(ValueError):
    """A computation would take more work than its documented limit."""


def _semicircle_radius(dde: LinearDDE, sigma: float) -> np.ndarray:
    """Radius R such that on the arc :math:`|\\lambda - \\sigma| = R`,
    Re λ ≥ σ, Δ is dominated by :math:`-\\lambda^2(1 + \\sum A_k e^{-\\lambda\\tau_k})`.

    Requires :math:`a = \\sum |A_k| e^{-\\sigma\\tau_k} < 1`. With
    :math:`|\\lambda| \\le R + |\\sigma|` the remainder is bounded by
    :math:`b_0 + b_1 |\\lambda|`; R solves :math:`(1-a)R^2/2 = b_0 + b_1(R + |\\sigma|)`
    so that the bracket stays within the disc :math:`|z - 1| \\le (1 + a)/2 < 1`.
    """
    taus = np.asarray(dde.delays)
    dec = np.exp(-sigma * taus)
    a = np.sum(np.abs(dde.A) * dec, axis=-1)
    b0 = np.abs(dde.c0) + np.sum(np.abs(dde.P) * dec, axis=-1)
    b1 = np.abs(dde.c1) + np.sum(np.abs(dde.D) * dec, axis=-1)
    s = abs(sigma)
    q = (1.0 - a) / 2.0
    # |lambda| lies in [R - s, R + s] on the arc; with u = R - s the remainder bound
    # (b0 + b1 (u + 2 s)) / u^2 must not exceed q.
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (b1 + np.sqrt(b1**2 + 4.0 * q * (b0 + 2.0 * b1 * s))) / (2.0 * q)
    return np.where(a < 1, s + 1.1 * u + 1.0, np.nan), a


def count_roots_right_of(
    dde: LinearDDE,
    sigma: float = 0.0,
    *,
    max_step: float = 0.05,
    max_refine: int = 40,
    max_samples: float | None = None,
    compiled: bool = True,
) -> np.ndarray:
    """Number of roots of :math:`\\Delta` with real part greater than ``sigma``.

    The argument principle on the boundary of the half-disc
    :math:`\\{\\mathrm{Re}\\,\\lambda > \\sigma, |\\lambda - \\sigma| < R\\}`. On the
    arc :math:`\\Delta = -\\lambda^2 b(\\lambda)` with
    :math:`b = 1 + \\sum_k A_k e^{-\\lambda\\tau_k} + \\rho` and :math:`|b - 1| < 1`
    (R is chosen so), so the arc contributes the argument change of
    :math:`\\lambda^2`, :math:`4\\vartheta` with :math:`\\vartheta = \\arg(\\sigma +
    iR)`, plus the principal argument change of :math:`b`. The vertical segment is
    sampled with adaptive refinement until every phase increment is below π/4, and
    conjugate symmetry halves it:

    .. math::

        n = \\frac{1}{\\pi}\\Bigl[2\\vartheta + \\arg b(\\sigma + iR)
            - \\Delta_{\\omega\\in[0,R]}\\arg\\Delta(\\sigma + i\\omega)\\Bigr].

    Parameters
    ----------
    dde : LinearDDE
        Batch of equations.
    sigma : float
        The vertical line Re λ = σ.
    max_step : float
        Largest sampling step in units of :math:`1/\\tau_{max}` (phase of the delay
        terms changes at most by this between samples).
    max_refine : int
        Bisection depth for intervals with a large phase increment.
    max_samples : float, optional
        Refuse (:class:`WorkLimitError`) a batch that needs more samples than this
        on the vertical line; ``None``: no limit.
    compiled : bool
        Walk the samples in the compiled kernel of
        :mod:`~delaystab.spectrum.deltakernels` (default) or, ``False``, in blocks
        of numpy arrays: the reference form of the same rules (same counts).

    Returns
    -------
    ndarray of int
        The count per equation; ``-1`` where it cannot be determined: a root on the
        line, or a neutral equation whose essential spectrum reaches the line
        (:math:`\\sum_k |A_k| e^{-\\sigma\\tau_k} \\ge 1`: infinitely many roots).

    Raises
    ------
    WorkLimitError
        If ``max_samples`` is given and the batch needs more samples of Δ (huge
        gains together with long delays, where an answer would take hours).
    """
    flat = dde.ravel()
    R, _ = _semicircle_radius(flat, sigma)
    out = np.full(flat.size, -1, dtype=int)
    ok = np.flatnonzero(np.isfinite(R))
    taus = np.asarray(dde.delays)
    if ok.size:
        out[ok] = _count_batch(
            flat[ok],
            float(sigma),
            R[ok],
            taus,
            max_step,
            max_refine,
            max_samples,
            compiled=compiled,
        )
    return out.reshape(dde.shape)


#: Samples per vectorized block of :func:`count_roots_right_of` (bounds memory).
COUNT_BLOCK = 1 << 18


def _count_batch(
    flat: LinearDDE,
    sigma: float,
    R: np.ndarray,
    taus: np.ndarray,
    max_step: float,
    max_refine: int,
    max_samples: float | None = None,
    *,
    compiled: bool = True,
) -> np.ndarray:
    """:func:`_count_one` for a flat batch at once (same samples, same rules).

    ``compiled``: one call of :func:`~delaystab.spectrum.deltakernels.phase_totals`
    for the whole batch (memory O(1) per equation); otherwise the numpy blocks
    below.

    Points are grouped into blocks of at most :data:`COUNT_BLOCK` samples; within a
    block every point has its own samples ``ω_j = j R / n`` (shorter rows padded
    with their last sample, whose phase increments are 0). Intervals whose phase
    increment exceeds π/4 are bisected for the whole block together, level by
    level, as :func:`_refined_increment` does one by one.
    """
    tmax = float(taus.max())
    nsamp = np.ceil(R * tmax / max_step).astype(int) + 64
    total = float(np.sum(nsamp, dtype=float))
    if max_samples is not None and total > max_samples:
        raise WorkLimitError(
            f"the root count needs {total:.2g} samples of the characteristic function "
            f"(limit {max_samples:.0g}): the gains (up to |P| = "
            f"{float(np.abs(flat.P).max()):.3g} 1/s^2) and the longest delay "
            f"({tmax:g} s) are too large together"
        )
    if compiled:
        return _count_compiled(flat, sigma, R, nsamp, max_refine)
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


def _count_compiled(flat, sigma, R, nsamp, max_refine) -> np.ndarray:
    total, end = phase_totals(
        *kernel_arrays(flat),
        float(sigma),
        np.ascontiguousarray(R, dtype=float),
        np.ascontiguousarray(nsamp, dtype=np.int64),
        int(max_refine),
    )
    return _counts(sigma, R, end, total, np.zeros(total.shape, bool))


def _counts(sigma, R, end, total, on_line) -> np.ndarray:
    """The count from the phase change along the line and Δ at its top end."""
    lam_end = sigma + 1j * R
    bracket = end / -(lam_end**2)
    value = (2.0 * np.angle(lam_end) + np.angle(bracket) - total) / np.pi
    with np.errstate(invalid="ignore"):
        count = np.round(value)
        good = np.isfinite(value) & (np.abs(value - count) <= 1e-3) & ~on_line
    return np.where(good, count, -1).astype(int)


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
