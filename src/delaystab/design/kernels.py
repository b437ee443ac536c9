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
The numpy form (:func:`~delaystab.design.reference.real_pair_point`) is its
reference.

:func:`delta_derivatives` is :math:`\Delta^{(n)}(\lambda)` in closed form, the
inner function of every multiple-root solve (:func:`~delaystab.design.multiple.
refine`, which calls it some twenty times per solve with a handful of λ);
:func:`~delaystab.design.reference.derivatives` is its numpy form.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..spectrum.deltakernels import delta_d

__all__ = [
    "active_equations",
    "delta_derivatives",
    "real_pair_trace",
    "solve_active",
]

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


@numba.njit(**_JIT)
def _active_system(system, z, F, J):
    r"""Residuals ``F`` and Jacobian ``J`` of an active set at unknowns ``z``.

    ``system`` = (c0, c1, P, D, A, taus, τ_e, s_x, s_y, o_x, o_y, σ, nw, real,
    pairs, free): the equation without the exoskeleton term, the gain axes, the
    fixed σ (NaN: σ is unknown) and the active set (see :func:`solve_active`).
    ``z`` = (σ if ``sigma`` is NaN, the ``nw`` ω_j, the free gains in user units);
    ``free`` (2,) says which of (K_pe, K_de) are free (a fixed gain is 0).
    :math:`\partial\Delta^{(n)}/\partial\sigma = \Delta^{(n+1)}`,
    :math:`\partial\Delta^{(n)}/\partial\omega_j = i\,\Delta^{(n+1)}`,
    :math:`\partial\Delta^{(n)}/\partial x = -t^n e^{-\lambda\tau}`,
    :math:`\partial\Delta^{(n)}/\partial y = -(\lambda t^n + n t^{n-1})
    e^{-\lambda\tau}`, with :math:`t = -\tau_e` and the user gains
    :math:`K = s\,(\text{coefficient} - o)`.
    """
    c0, c1, P, D, A, taus, tau, sx, sy, ox, oy, sigma, nw, real, pairs, free = system
    n_s = 1 if math.isnan(sigma) else 0
    sg = z[0] if n_s else sigma
    pos = n_s + nw
    kpe = 0.0
    kde = 0.0
    gcol_p = -1
    gcol_d = -1
    if free[0]:
        kpe = z[pos]
        gcol_p = pos
        pos += 1
    if free[1]:
        kde = z[pos]
        gcol_d = pos
        pos += 1
    x = kpe / sx + ox
    y = kde / sy + oy
    t = -tau
    lam = np.empty(1, np.complex128)
    size = F.shape[0]
    for i in range(size):
        for j in range(size):
            J[i, j] = 0.0
    row = 0
    for j in range(-1, pairs.shape[0]):
        if j < 0:
            if real == 0:
                continue
            lz = complex(sg, 0.0)
            count = real
        else:
            lz = complex(sg, z[n_s + j])
            count = pairs[j]
        lam[0] = lz
        R = delta_derivatives(c0, c1, P, D, A, taus, lam, count)
        e = np.exp(-lz * tau)
        for n in range(count + 1):
            tn = math.pow(t, n)
            lead = n * math.pow(t, n - 1) if n else 0.0
            d = R[n, 0] - ((x + y * lz) * tn + y * lead) * e
            R[n, 0] = d  # Δ⁽ⁿ⁾ with the exoskeleton term
        for n in range(count):
            tn = math.pow(t, n)
            lead = n * math.pow(t, n - 1) if n else 0.0
            dx = -tn * e
            dy = -(lz * tn + lead) * e
            d, d1 = R[n, 0], R[n + 1, 0]
            rows = (row + n, row + count + n) if j >= 0 else (row + n, -1)
            for part in range(2 if j >= 0 else 1):
                r = rows[part]
                F[r] = d.real if part == 0 else d.imag
                if n_s:
                    J[r, 0] = d1.real if part == 0 else d1.imag
                if j >= 0:  # ∂/∂ω_j = i Δ⁽ⁿ⁺¹⁾
                    J[r, n_s + j] = -d1.imag if part == 0 else d1.real
                if gcol_p >= 0:
                    J[r, gcol_p] = (dx.real if part == 0 else dx.imag) / sx
                if gcol_d >= 0:
                    J[r, gcol_d] = (dy.real if part == 0 else dy.imag) / sy
        row += count if j < 0 else 2 * count


@numba.njit(**_JIT)
def _solve_small(J, F, out):
    """``out = J⁻¹ F`` by Gaussian elimination with partial pivoting (n ≤ 4);
    False if ``J`` is singular to working precision."""
    n = F.shape[0]
    M = np.empty((n, n + 1))
    for i in range(n):
        for j in range(n):
            M[i, j] = J[i, j]
        M[i, n] = F[i]
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(M[i, c]) > abs(M[p, c]):
                p = i
        if not (abs(M[p, c]) > 0.0) or not math.isfinite(M[p, c]):
            return False
        if p != c:
            for j in range(n + 1):
                M[c, j], M[p, j] = M[p, j], M[c, j]
        for i in range(c + 1, n):
            f = M[i, c] / M[c, c]
            for j in range(c, n + 1):
                M[i, j] -= f * M[c, j]
    for i in range(n - 1, -1, -1):
        s = M[i, n]
        for j in range(i + 1, n):
            s -= M[i, j] * out[j]
        out[i] = s / M[i, i]
        if not math.isfinite(out[i]):
            return False
    return True


@numba.njit(**_JIT)
def solve_active(
    c0,
    c1,
    P,
    D,
    A,
    taus,
    tau,
    sx,
    sy,
    ox,
    oy,
    z0,
    sigma,
    nw,
    real,
    pairs,
    free,
    maxiter,
):
    r"""Newton's method on a square active set (:func:`~delaystab.design.multiple.
    refine`), with the analytic Jacobian of :func:`_active_system`.

    Unknowns ``z0`` = (σ unless ``sigma`` is given (not NaN), the ``nw`` ω_j, the
    free gains in user units; ``free`` (2,) flags K_pe, K_de). A step is halved
    (up to 30 times) until the largest residual does not grow by more than a
    factor 2; the iteration stops when a step is below 4 ulps of the unknowns
    or after ``maxiter`` iterations.

    Returns
    -------
    z : ndarray
        The iterate of smallest residual.
    residual : float
        max |F| there (1/s²); +inf if the iteration broke down at the start
        (singular Jacobian, non-finite values).
    """
    n = z0.shape[0]
    z = z0.copy()
    F = np.empty(n)
    J = np.empty((n, n))
    step = np.empty(n)
    trial = np.empty(n)
    Ft = np.empty(n)
    Jt = np.empty((n, n))
    system = (c0, c1, P, D, A, taus, tau, sx, sy, ox, oy, sigma, nw, real, pairs, free)
    _active_system(system, z, F, J)
    res = 0.0
    for i in range(n):
        res = max(res, abs(F[i]))
    if not math.isfinite(res):
        return z, math.inf
    best = z.copy()
    best_res = res
    for _ in range(maxiter):
        if res == 0.0:
            break
        if not _solve_small(J, F, step):
            break
        lam = 1.0
        accepted = False
        for _h in range(30):
            for i in range(n):
                trial[i] = z[i] - lam * step[i]
            _active_system(system, trial, Ft, Jt)
            rt = 0.0
            for i in range(n):
                rt = max(rt, abs(Ft[i]))
            if math.isfinite(rt) and rt <= 2.0 * res:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            break
        small = True
        for i in range(n):
            if abs(z[i] - trial[i]) > 4.0 * 2.220446049250313e-16 * abs(z[i]):
                small = False
            z[i] = trial[i]
            F[i] = Ft[i]
            for j in range(n):
                J[i, j] = Jt[i, j]
        res = rt
        if res < best_res:
            best_res = res
            for i in range(n):
                best[i] = z[i]
        if small:
            break
    return best, best_res
