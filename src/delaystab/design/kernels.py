r"""Compiled loops of the design searches (numba).

:func:`real_pair_trace` follows the tie of a real root and a complex pair along
decreasing common real part σ (:func:`~delaystab.design.valley.follow_real_pair`).
With :math:`G(\lambda) = R(\lambda)\,e^{\lambda\tau_e}` (:mod:`.structure`), both
roots on the line :math:`x + y\lambda = G(\lambda)` give

.. math::

    \mathrm{Re}\,G(\sigma + i\omega) = G(\sigma), \qquad
    \frac{\partial}{\partial\omega}\mathrm{Re}\,G(\sigma + i\omega)
        = -\mathrm{Im}\,G'(\sigma + i\omega),

solved for ω by Newton's method from the previous σ's ω, then
:math:`y = \mathrm{Im}\,G(\sigma + i\omega)/\omega`, :math:`x = G(\sigma) - y\sigma`.
A sequential continuation of scalar Newton steps: in numpy it costs ~50 µs of
call overhead per evaluation of G; here about one complex exponential per delay.
The numpy form (:func:`~delaystab.design.valley.real_pair_point`) is the
reference of the tests.

:func:`delta_derivatives` is :math:`\Delta^{(n)}(\lambda)` in closed form, the
inner function of every multiple-root solve (:func:`~delaystab.design.multiple.
refine`, which calls it some twenty times per solve with a handful of λ);
:func:`~delaystab.design.structure.derivatives_numpy` is its numpy form.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..spectrum.deltakernels import delta_d

__all__ = ["active_equations", "delta_derivatives", "real_pair_trace"]

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


@numba.njit(**_JIT)
def _g(c0, c1, P, D, A, taus, tau, lam):
    """G(λ) and G'(λ) of the equation without the exoskeleton term."""
    f, fp, _ = delta_d(c0, c1, P, D, A, taus, lam)
    e = np.exp(lam * tau)
    return f * e, (fp + tau * f) * e


@numba.njit(**_JIT)
def real_pair_trace(c0, c1, P, D, A, taus, tau, sigmas, omega, maxiter):
    """The real + pair tie at each σ of ``sigmas`` in turn, by continuation in ω.

    Parameters
    ----------
    c0, c1 : float
        The equation's undelayed coefficients (without the exoskeleton term).
    P, D, A : ndarray, shape (K,)
        Its delayed coefficients (the exoskeleton term's P and D are 0).
    taus : ndarray, shape (K,)
    tau : float
        The exoskeleton delay τ_e (s).
    sigmas : ndarray, shape (n,)
        Common real parts, in the order followed.
    omega : float
        ω of the pair at the previous σ (the first Newton start).
    maxiter : int
        Newton iterations per σ; not converged (step above 1e-12 (1 + ω): the
        rounding of F alone makes steps of ~1e-13 ω) by then
        ends the trace, as do a non-finite value, a zero derivative or ω ≤ 0.

    Returns
    -------
    count : int
        How many leading σ were traced.
    omegas, x, y : ndarray, shape (n,)
        ω and the model coefficients (x, y) of the tie (valid up to ``count``).
    """
    n = sigmas.shape[0]
    omegas = np.full(n, np.nan)
    xs = np.full(n, np.nan)
    ys = np.full(n, np.nan)
    w = omega
    for j in range(n):
        sg = sigmas[j]
        g0 = _g(c0, c1, P, D, A, taus, tau, complex(sg, 0.0))[0].real
        done = False
        for _ in range(maxiter):
            g, gp = _g(c0, c1, P, D, A, taus, tau, complex(sg, w))
            f = g.real - g0
            fp = -gp.imag
            if not (math.isfinite(f) and math.isfinite(fp)) or fp == 0.0:
                return j, omegas, xs, ys
            step = f / fp
            w -= step
            if w <= 0.0:
                return j, omegas, xs, ys
            if abs(step) <= 1e-12 * (1.0 + w):
                done = True
                break
        if not done:
            return j, omegas, xs, ys
        y = _g(c0, c1, P, D, A, taus, tau, complex(sg, w))[0].imag / w
        omegas[j] = w
        ys[j] = y
        xs[j] = g0 - y * sg
    return n, omegas, xs, ys


@numba.njit(**_JIT)
def delta_derivatives(c0, c1, P, D, A, taus, lam, order):
    r"""Δ⁽ⁿ⁾(λ), n = 0..``order``, of one equation at every λ of ``lam`` (1-D).

    With :math:`q_k = P_k + D_k\lambda + A_k\lambda^2`,
    :math:`\frac{d^n}{d\lambda^n} q_k e^{-\lambda\tau_k} = \sum_{i \le \min(n,2)}
    \binom{n}{i} q_k^{(i)} (-\tau_k)^{n-i} e^{-\lambda\tau_k}`.
    Returns shape (order + 1, len(lam)), complex.
    """
    m = lam.shape[0]
    out = np.zeros((order + 1, m), np.complex128)
    pw = np.empty(order + 1)
    for j in range(m):
        z = lam[j]
        out[0, j] = -(z * z) + c1 * z + c0
        if order >= 1:
            out[1, j] = -2.0 * z + c1
        if order >= 2:
            out[2, j] = -2.0
        for k in range(taus.shape[0]):
            e = np.exp(-z * taus[k])
            q0 = P[k] + (D[k] + A[k] * z) * z
            q1 = D[k] + 2.0 * A[k] * z
            q2 = 2.0 * A[k]
            pw[0] = 1.0
            for n in range(1, order + 1):
                pw[n] = -taus[k] * pw[n - 1]  # (-tau)^n
            for n in range(order + 1):
                term = q0 * pw[n]
                if n >= 1:
                    term += n * q1 * pw[n - 1]
                if n >= 2:
                    term += 0.5 * n * (n - 1) * q2 * pw[n - 2]
                out[n, j] -= term * e
    return out


@numba.njit(**_JIT)
def active_equations(c0, c1, P, D, A, taus, tau, x, y, sigma, omegas, real, pairs):
    r"""The residuals of an active set (:func:`~delaystab.design.multiple.refine`).

    With the exoskeleton term's coefficients :math:`(x, y)` and
    :math:`t = -\tau_e`,
    :math:`\Delta^{(n)} = R^{(n)} - [(x + y\lambda) t^n + n y t^{n-1}]
    e^{-\lambda\tau_e}` (:meth:`~delaystab.design.structure.ExoPlane.derivatives`;
    ``c0 … taus`` is the equation without the term). The residuals are
    :math:`\mathrm{Re}\,\Delta^{(n)}(\sigma)` for n < ``real``, then per pair j
    :math:`\mathrm{Re}` and :math:`\mathrm{Im}\,\Delta^{(n)}(\sigma + i\omega_j)`
    for n < ``pairs[j]``: the real vector of ``multiple._equations``, in one call.
    """
    size = real + 2 * np.sum(pairs)
    out = np.empty(size)
    lam = np.empty(1, np.complex128)
    t = -tau
    pos = 0
    for j in range(-1, pairs.shape[0]):
        if j < 0:
            if real == 0:
                continue
            z = complex(sigma, 0.0)
            count = real
        else:
            z = complex(sigma, omegas[j])
            count = pairs[j]
        lam[0] = z
        R = delta_derivatives(c0, c1, P, D, A, taus, lam, count - 1)
        e = np.exp(-z * tau)
        for n in range(count):
            lead = n * y * math.pow(t, n - 1) if n else 0.0
            d = R[n, 0] - ((x + y * z) * math.pow(t, n) + lead) * e
            out[pos + n] = d.real
            if j >= 0:  # a pair: its imaginary parts follow its real parts
                out[pos + count + n] = d.imag
        pos += count if j < 0 else 2 * count
    return out
