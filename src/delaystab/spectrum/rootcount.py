"""Counting the roots of the characteristic function right of a vertical line.

The argument principle on a half-disc applied to the exact :math:`\\Delta` of
:mod:`~delaystab.spectrum.characteristic`: no Galerkin matrix is involved, so the
count is the independent check of every rightmost root the Galerkin path reports
and of every face of a stable region.
"""

from __future__ import annotations

import numpy as np

from ..model.dde import LinearDDE
from .characteristic import kernel_arrays
from .deltakernels import phase_totals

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

    Notes
    -----
    The samples are walked in :func:`~delaystab.spectrum.deltakernels.
    phase_totals`, the whole batch in one call (memory O(1) per equation);
    :func:`delaystab.spectrum.reference.count_roots_right_of` applies the same
    rules in blocks of numpy arrays (the tests require the same counts).
    """
    flat = dde.ravel()
    R, _ = _semicircle_radius(flat, sigma)
    out = np.full(flat.size, -1, dtype=int)
    ok = np.flatnonzero(np.isfinite(R))
    if ok.size:
        sub = flat[ok]
        nsamp = _work_check(sub, R[ok], max_step, max_samples)
        total, end = phase_totals(
            *kernel_arrays(sub),
            float(sigma),
            np.ascontiguousarray(R[ok], dtype=float),
            np.ascontiguousarray(nsamp, dtype=np.int64),
            int(max_refine),
        )
        out[ok] = _counts(sigma, R[ok], end, total, np.zeros(total.shape, bool))
    return out.reshape(dde.shape)


def _work_check(
    flat: LinearDDE, R: np.ndarray, max_step: float, max_samples: float | None
) -> np.ndarray:
    """Samples per equation along the line, :math:`\\lceil R\\,\\tau_{max} /`
    ``max_step`` :math:`\\rceil + 64`; a :class:`WorkLimitError` if their total
    exceeds ``max_samples``."""
    tmax = float(np.asarray(flat.delays).max())
    nsamp = np.ceil(R * tmax / max_step).astype(int) + 64
    total = float(np.sum(nsamp, dtype=float))
    if max_samples is not None and total > max_samples:
        raise WorkLimitError(
            f"the root count needs {total:.2g} samples of the characteristic function "
            f"(limit {max_samples:.0g}): the gains (up to |P| = "
            f"{float(np.abs(flat.P).max()):.3g} 1/s^2) and the longest delay "
            f"({tmax:g} s) are too large together"
        )
    return nsamp


def _counts(sigma, R, end, total, on_line) -> np.ndarray:
    """The count from the phase change along the line and Δ at its top end."""
    lam_end = sigma + 1j * R
    bracket = end / -(lam_end**2)
    value = (2.0 * np.angle(lam_end) + np.angle(bracket) - total) / np.pi
    with np.errstate(invalid="ignore"):
        count = np.round(value)
        good = np.isfinite(value) & (np.abs(value - count) <= 1e-3) & ~on_line
    return np.where(good, count, -1).astype(int)
