r"""Slow-but-right references of the design's kernels (what the tests compare).

========================================  =========================================
reference                                 production
========================================  =========================================
:func:`derivatives`                       :func:`.structure.derivatives`
                                          (:func:`.kernels.delta_derivatives`)
:func:`equations`                         ``multiple._equations``
                                          (:func:`.kernels.active_equations`)
:func:`real_pair_point`                   one step of
                                          :func:`.kernels.real_pair_trace`
========================================  =========================================

None of them runs in the pipeline.
"""

from __future__ import annotations

from math import comb

import numpy as np

from ..model.dde import LinearDDE
from .multiple import ActiveSet
from .structure import ExoPlane

__all__ = ["derivatives", "equations", "real_pair_point"]


def derivatives(dde: LinearDDE, lam, order: int) -> np.ndarray:
    """:math:`\\Delta^{(n)}(\\lambda)` for :math:`n = 0..` ``order``.

    With :math:`q_k = P_k + D_k\\lambda + A_k\\lambda^2`,

    .. math::

        \\frac{d^n}{d\\lambda^n} q_k e^{-\\lambda\\tau_k}
        = \\sum_{i=0}^{\\min(n, 2)} \\binom{n}{i} q_k^{(i)}(\\lambda)
          (-\\tau_k)^{n-i} e^{-\\lambda\\tau_k}.

    ``dde`` is one equation; ``lam`` any shape. Returns shape
    ``(order + 1,) + lam.shape``.
    """
    lam = np.asarray(lam, dtype=complex)
    taus = np.asarray(dde.delays)
    P, D, A = (np.asarray(a, float).reshape(-1) for a in (dde.P, dde.D, dde.A))
    lk = lam[..., None]
    q = (P + (D + A * lk) * lk, D + 2.0 * A * lk, 2.0 * A + 0.0 * lk)
    e = np.exp(-lk * taus)
    out = []
    for n in range(order + 1):
        delayed = sum(
            comb(n, i) * q[i] * (-taus) ** (n - i) for i in range(min(n, 2) + 1)
        )
        poly = (
            -(lam**2) + float(dde.c1) * lam + float(dde.c0)
            if n == 0
            else (
                -2.0 * lam + float(dde.c1)
                if n == 1
                else np.full(lam.shape, -2.0 * (n == 2))
            )
        )
        out.append(poly - np.sum(delayed * e, axis=-1))
    return np.array(out)


def equations(plane, kpe, kde, sigma, omegas, s: ActiveSet) -> np.ndarray:
    """The residuals of an active set (:func:`delaystab.design.multiple._equations`,
    one call of :func:`.kernels.active_equations`) assembled in numpy from
    :meth:`~delaystab.design.structure.ExoPlane.derivatives`: Re Δ⁽ⁿ⁾(σ) for
    n < ``s.real``, then Re and Im Δ⁽ⁿ⁾(σ + iω_j) for n < p_j (1/s²)."""
    out = []
    if s.real:
        out += list(plane.derivatives(kpe, kde, sigma, s.real - 1).real)
    for w, p in zip(omegas, s.pairs, strict=True):
        d = plane.derivatives(kpe, kde, sigma + 1j * w, p - 1)
        out += [*d.real, *d.imag]
    return np.array(out, dtype=float)


def real_pair_point(plane: ExoPlane, sigma: float, omega: float):
    r"""The tie of a real root σ and a pair σ ± iω, by Newton in ω from ``omega``.

    Both roots on the line :math:`x + y\lambda = G(\lambda)` give
    :math:`\mathrm{Re}\,G(\sigma + i\omega) = G(\sigma)` (solved, with
    derivative :math:`-\mathrm{Im}\,G'(\sigma + i\omega)`), then
    :math:`y = \mathrm{Im}\,G(\sigma + i\omega)/\omega`,
    :math:`x = G(\sigma) - y\sigma`. Returns (ω, K_pe, K_de) or ``None``.
    The numpy form of one step of :func:`delaystab.design.kernels.
    real_pair_trace` (its reference).
    """
    g0 = float(plane.G(sigma).real[0])
    w = float(omega)
    for _ in range(30):
        g = plane.G(sigma + 1j * w, 1)
        f = float(g[0].real) - g0
        fp = -float(g[1].imag)
        if not (np.isfinite(f) and np.isfinite(fp)) or fp == 0.0:
            return None
        step = f / fp
        w -= step
        if w <= 0:
            return None
        if abs(step) <= 1e-12 * (1.0 + w):
            break
    else:
        return None
    y = float(plane.G(sigma + 1j * w).imag[0]) / w
    kpe, kde = plane.axes.to_user(g0 - y * sigma, y)
    return w, float(kpe), float(kde)
