"""The exact characteristic function: Newton polishing and root counting.

For the representation of :mod:`delaystab.dde`,

.. math::

    \\Delta(\\lambda) = -\\lambda^2 + c_1\\lambda + c_0
        - \\sum_k (P_k + D_k\\lambda + A_k\\lambda^2)\\,e^{-\\lambda\\tau_k}.

The roots of :math:`\\Delta` are the exact characteristic roots of the DDE; the
Galerkin eigenvalues approximate them. This module refines Galerkin eigenvalues by
Newton's method on :math:`\\Delta` and counts the roots to the right of a vertical
line with the argument principle, which needs no Galerkin matrix at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dde import LinearDDE

__all__ = [
    "PolishResult",
    "characteristic",
    "characteristic_derivative",
    "count_roots_right_of",
    "newton_polish",
    "newton_polish_flat",
]


def _expanded(dde: LinearDDE, extra: int):
    """Coefficients with ``extra`` singleton axes after the batch axes."""
    nb = len(dde.shape)

    def ex(a: np.ndarray, trailing: int) -> np.ndarray:
        s = a.shape
        return a.reshape(s[:nb] + (1,) * extra + s[nb : nb + trailing])

    return ex(dde.c0, 0), ex(dde.c1, 0), ex(dde.P, 1), ex(dde.D, 1), ex(dde.A, 1)


class _Coeffs:
    """The coefficients of a flat batch without :class:`LinearDDE`'s validation.

    Internal: cheap re-indexing inside loops (the refinement of
    :func:`count_roots_right_of`); :func:`characteristic` and :func:`_scale` accept
    it in place of a :class:`LinearDDE`.
    """

    __slots__ = ("A", "D", "P", "c0", "c1", "delays", "shape")

    def __init__(self, c0, c1, P, D, A, delays) -> None:
        self.c0, self.c1, self.P, self.D, self.A = c0, c1, P, D, A
        self.delays = delays
        self.shape = c0.shape

    @classmethod
    def of(cls, dde: LinearDDE) -> _Coeffs:
        return cls(dde.c0, dde.c1, dde.P, dde.D, dde.A, dde.delays)

    def take(self, idx: np.ndarray) -> _Coeffs:
        return _Coeffs(
            self.c0[idx],
            self.c1[idx],
            self.P[idx],
            self.D[idx],
            self.A[idx],
            self.delays,
        )


def _extra_axes(dde: LinearDDE, lam: np.ndarray) -> int:
    """How many evaluation axes ``lam`` has after the batch axes."""
    return max(lam.ndim - len(dde.shape), 0)


def characteristic(dde: LinearDDE, lam) -> np.ndarray:
    """:math:`\\Delta(\\lambda)` for ``lam`` of shape ``dde.shape + T`` (any T)."""
    lam = np.asarray(lam, dtype=complex)
    c0, c1, P, D, A = _expanded(dde, _extra_axes(dde, lam))
    taus = np.asarray(dde.delays)
    lk = lam[..., None]
    delayed = np.sum((P + (D + A * lk) * lk) * np.exp(-lk * taus), axis=-1)
    return -(lam**2) + c1 * lam + c0 - delayed


def characteristic_derivative(dde: LinearDDE, lam) -> np.ndarray:
    """:math:`\\Delta'(\\lambda)` for ``lam`` of shape ``dde.shape + T``."""
    lam = np.asarray(lam, dtype=complex)
    _, c1, P, D, A = _expanded(dde, _extra_axes(dde, lam))
    taus = np.asarray(dde.delays)
    lk = lam[..., None]
    poly = P + (D + A * lk) * lk
    dpoly = D + 2.0 * A * lk
    delayed = np.sum((dpoly - taus * poly) * np.exp(-lk * taus), axis=-1)
    return -2.0 * lam + c1 - delayed


def _scale(dde: LinearDDE, lam: np.ndarray) -> np.ndarray:
    """A natural size of the terms of Δ at λ, for relative residuals."""
    c0, c1, P, D, A = _expanded(dde, _extra_axes(dde, lam))
    m = np.abs(lam)
    taus = np.asarray(dde.delays)
    dec = np.exp(-lam.real[..., None] * taus)
    terms = np.sum(
        (np.abs(P) + (np.abs(D) + np.abs(A) * m[..., None]) * m[..., None]) * dec,
        axis=-1,
    )
    return m**2 + np.abs(c1) * m + np.abs(c0) + terms


@dataclass(frozen=True, eq=False)
class PolishResult:
    """Newton-polished roots of :math:`\\Delta`.

    Attributes
    ----------
    root : complex ndarray
        The polished roots (same shape as the starting values).
    residual : float ndarray
        :math:`|\\Delta(\\lambda)|` at the polished roots.
    converged : bool ndarray
        Newton's step fell below the tolerance within ``maxiter`` iterations.
    iterations : int
        Iterations used (the largest over the batch).
    """

    root: np.ndarray
    residual: np.ndarray
    converged: np.ndarray
    iterations: int


#: |Δ| at or below this many units of rounding of its terms (ε · _scale) is as
#: small as Δ can be evaluated: Newton stops there (see :func:`newton_polish`).
FLOOR_ULPS = 32.0


def _newton_step(dde: LinearDDE, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The (damped) Newton step :math:`\\Delta/\\Delta'` at ``lam``, and whether
    :math:`|\\Delta(\\lambda)|` is down to the rounding floor."""
    f = characteristic(dde, lam)
    fp = characteristic_derivative(dde, lam)
    floor = np.abs(f) <= FLOOR_ULPS * np.finfo(float).eps * _scale(dde, lam)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = f / fp
        # Damp huge steps (a start far from any root) to keep iterates finite.
        size = np.abs(step)
        limit = 10.0 * (1.0 + np.abs(lam))
        return np.where(size > limit, step * (limit / size), step), floor


def newton_polish(
    dde: LinearDDE, lam0, *, tol: float = 1e-13, maxiter: int = 60
) -> PolishResult:
    """Refine approximate roots by Newton's method on :math:`\\Delta`, vectorized.

    Parameters
    ----------
    dde : LinearDDE
        Batch of equations.
    lam0 : array_like, complex
        Starting values, shape ``dde.shape + T``: several starts per equation allowed.
    tol : float
        Relative step size :math:`|\\delta| \\le tol\\,(1 + |\\lambda|)` that counts as
        converged.
    maxiter : int
        Iteration limit.

    Notes
    -----
    An iterate also stops (after its last step) once :math:`|\\Delta|` is at the
    rounding floor, :data:`FLOOR_ULPS` units of ε times the size of Δ's terms.
    Near a multiple or close pair of roots :math:`\\Delta'` is small and the
    steps there are rounding noise that can stay above ``tol`` for ever; without
    this rule such roots were reported as not converged (and the rightmost root
    near a real/complex transition could be missed).
    """
    lam = np.array(lam0, dtype=complex)
    active = np.ones(lam.shape, dtype=bool)
    failed = np.zeros(lam.shape, dtype=bool)
    iterations = 0
    for iterations in range(1, maxiter + 1):  # noqa: B007 - reported afterwards
        step, floor = _newton_step(dde, lam)
        failed |= active & ~np.isfinite(step)
        active &= ~failed
        step = np.where(active, step, 0.0)
        lam = lam - step
        small = floor | (np.abs(step) <= tol * (1.0 + np.abs(lam)))
        active &= ~small
        if not active.any():
            break
    res = np.abs(characteristic(dde, lam))
    converged = ~active & ~failed & np.isfinite(lam) & (res <= 1e-8 * _scale(dde, lam))
    return PolishResult(lam, res, converged, iterations)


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
    dde: LinearDDE, sigma: float = 0.0, *, max_step: float = 0.05, max_refine: int = 40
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

    Returns
    -------
    ndarray of int
        The count per equation; ``-1`` where it cannot be determined: a root on the
        line, or a neutral equation whose essential spectrum reaches the line
        (:math:`\\sum_k |A_k| e^{-\\sigma\\tau_k} \\ge 1`: infinitely many roots).
    """
    flat = dde.ravel()
    R, _ = _semicircle_radius(flat, sigma)
    out = np.full(flat.size, -1, dtype=int)
    ok = np.flatnonzero(np.isfinite(R))
    taus = np.asarray(dde.delays)
    if ok.size:
        out[ok] = _count_batch(
            flat[ok], float(sigma), R[ok], taus, max_step, max_refine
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
) -> np.ndarray:
    """:func:`_count_one` for a flat batch at once (same samples, same rules).

    Points are grouped into blocks of at most :data:`COUNT_BLOCK` samples; within a
    block every point has its own samples ``ω_j = j R / n`` (shorter rows padded
    with their last sample, whose phase increments are 0). Intervals whose phase
    increment exceeds π/4 are bisected for the whole block together, level by
    level, as :func:`_refined_increment` does one by one.
    """
    tmax = float(taus.max())
    nsamp = np.ceil(R * tmax / max_step).astype(int) + 64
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
    coeffs = _Coeffs.of(sub)
    j = np.arange(int(n.max()) + 1)
    # linspace(0, R, n + 1) per row, padded with R
    w = np.where(j >= n[:, None], R[:, None], j * (R / n)[:, None])
    f = characteristic(sub, sigma + 1j * w)
    on_line = np.any(np.abs(f) <= 1e-12 * _scale(sub, sigma + 1j * w), axis=-1)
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
        zero = np.abs(fm) <= 1e-14 * _scale(part, lam_m)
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
    lam_end = sigma + 1j * R
    bracket = characteristic(sub, lam_end) / -(lam_end**2)
    value = (2.0 * np.angle(lam_end) + np.angle(bracket) - total) / np.pi
    with np.errstate(invalid="ignore"):
        count = np.round(value)
        good = np.isfinite(value) & (np.abs(value - count) <= 1e-3) & ~on_line
    return np.where(good, count, -1).astype(int)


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
    scale = _scale(one, sigma + 1j * w)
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
    if abs(fm) <= 1e-14 * float(_scale(one, np.asarray(sigma + 1j * wm))):
        return float("nan")
    return _refined_increment(
        one, sigma, w0, wm, f0, fm, depth - 1
    ) + _refined_increment(one, sigma, wm, w1, fm, f1, depth - 1)


def newton_polish_flat(
    dde: LinearDDE, lam0, *, tol: float = 1e-13, maxiter: int = 60
) -> PolishResult:
    """:func:`newton_polish` for one start per equation, iterating only the active.

    ``dde`` has a 1-D batch and ``lam0`` its shape. Element by element this is the
    same iteration, stopping rule and convergence test as :func:`newton_polish`
    (same results), but converged or failed starts leave the working set, so the
    cost follows the number of iterations each start needs, not the slowest one's.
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
    converged = ~active & ~failed & np.isfinite(lam) & (res <= 1e-8 * _scale(dde, lam))
    return PolishResult(lam, res, converged, iterations)
