"""Compiled kernels on the exact characteristic function (numba).

Two loops that numpy can only run as many small array operations, which cost more
in call overhead than in arithmetic for the batches the engines hand them:
:func:`newton_flat`, Newton's method on Δ with one start per equation (the polish
of every Galerkin candidate), and :func:`phase_totals`, the phase of Δ along a
vertical line (the argument-principle count). Both walk one equation at a time in
registers and follow the numpy forms rule for rule; the tests compare them.

:func:`~delaystab.spectrum.rootcount.count_roots_right_of` needs, per equation,
the total change of :math:`\\arg\\Delta(\\sigma + i\\omega)` over
:math:`0 \\le \\omega \\le R`, with

.. math::

    \\Delta(\\lambda) = -\\lambda^2 + c_1\\lambda + c_0
        - \\sum_k (P_k + D_k\\lambda + A_k\\lambda^2)\\,e^{-\\lambda\\tau_k},

sampled at :math:`\\omega_j = jR/n` and bisected wherever one increment exceeds
π/4. The numpy form of the same rules (:func:`~delaystab.spectrum.rootcount.
_count_block`) materializes every sample of a block and its exponentials; this
kernel walks the samples of one equation at a time in registers, so the count
costs about one complex exponential per sample and delay. Same samples, same
thresholds, same undetermined cases (NaN), so both give the same counts; the
tests compare them on random batches and on the hard cases.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .kernelmode import check

check()

__all__ = ["delta_d", "newton_flat", "newton_one", "phase_totals"]

# numpy's error model for real arithmetic (inf/NaN, no exception); complex division
# by zero still raises in numba, so the kernels test for it
_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}

#: An increment larger than this (rad) is bisected.
_BISECT = math.pi / 4.0


@numba.njit(**_JIT)
def _delta(c0, c1, P, D, A, taus, lam):
    """Δ(λ) and the size of its terms at λ (see ``term_scale``)."""
    m = abs(lam)
    s = m * m + abs(c1) * m + abs(c0)
    delayed = 0j
    decay_re = lam.real
    for k in range(taus.shape[0]):
        e = np.exp(-lam * taus[k])
        delayed += (P[k] + (D[k] + A[k] * lam) * lam) * e
        s += (abs(P[k]) + (abs(D[k]) + abs(A[k]) * m) * m) * math.exp(
            -decay_re * taus[k]
        )
    return -(lam * lam) + c1 * lam + c0 - delayed, s


@numba.njit(**_JIT)
def _delta_d(c0, c1, P, D, A, taus, lam):
    """Δ(λ), Δ'(λ) and the size of Δ's terms at λ."""
    m = abs(lam)
    s = m * m + abs(c1) * m + abs(c0)
    delayed = 0j
    ddelayed = 0j
    for k in range(taus.shape[0]):
        e = np.exp(-lam * taus[k])
        q = P[k] + (D[k] + A[k] * lam) * lam
        delayed += q * e
        ddelayed += (D[k] + 2.0 * A[k] * lam - taus[k] * q) * e
        s += (abs(P[k]) + (abs(D[k]) + abs(A[k]) * m) * m) * math.exp(
            -lam.real * taus[k]
        )
    f = -(lam * lam) + c1 * lam + c0 - delayed
    return f, -2.0 * lam + c1 - ddelayed, s


#: Δ(λ), Δ'(λ) and the size of Δ's terms at λ, for kernels of other subpackages.
delta_d = _delta_d


@numba.njit(**_JIT)
def newton_one(c0, c1, P, D, A, taus, z, tol, maxiter, floor_ulps):
    """Newton's method on one equation's Δ from ``z``: (root, |Δ| there,
    converged, iterations used); the rules of :func:`newton_flat`."""
    eps = np.finfo(np.float64).eps
    stopped = False
    failed = False
    it = 0
    for it in range(1, maxiter + 1):  # noqa: B007 - reported afterwards
        f, fp, s = _delta_d(c0, c1, P, D, A, taus, z)
        floor = abs(f) <= floor_ulps * eps * s
        if fp == 0:  # numpy: f / 0 is not finite; numba would raise
            failed = True
            break
        step = f / fp
        size = abs(step)
        limit = 10.0 * (1.0 + abs(z))
        if size > limit:
            step = step * (limit / size)
        if not (np.isfinite(step.real) and np.isfinite(step.imag)):
            failed = True
            break
        z = z - step
        if floor or abs(step) <= tol * (1.0 + abs(z)):
            stopped = True
            break
    f, s = _delta(c0, c1, P, D, A, taus, z)
    res = abs(f)
    conv = (
        stopped
        and not failed
        and np.isfinite(z.real)
        and np.isfinite(z.imag)
        and res <= 1e-8 * s
    )
    return z, res, conv, it


@numba.njit(**_JIT)
def newton_flat(c0, c1, P, D, A, taus, lam0, tol, maxiter, floor_ulps):
    """Newton's method on Δ, one start per equation (``newton_polish_flat``).

    Per start, the iteration of :func:`~delaystab.spectrum.characteristic.
    newton_polish`: the step Δ/Δ′, damped to at most 10 (1 + |λ|); a start whose
    step is not finite fails (and keeps its last iterate); it stops after a step
    of at most ``tol`` (1 + |λ|) or once |Δ| is at its rounding floor
    (``floor_ulps`` ε times the size of its terms). Converged: stopped, not
    failed, finite, and |Δ| at most 1e-8 of the size of its terms.

    Returns
    -------
    lam : complex (m,)
    residual : float (m,)
        |Δ(λ)| at the last iterate.
    converged : bool (m,)
    iterations : int
        The largest number of iterations a start used.
    """
    m = lam0.shape[0]
    lam = lam0.copy()
    res = np.empty(m)
    conv = np.zeros(m, np.bool_)
    most = 0
    for i in range(m):
        z, r, ok, it = newton_one(
            c0[i], c1[i], P[i], D[i], A[i], taus, lam0[i], tol, maxiter, floor_ulps
        )
        most = max(most, it)
        lam[i] = z
        res[i] = r
        conv[i] = ok
    return lam, res, conv, most


@numba.njit(**_JIT)
def _angle(z):
    return math.atan2(z.imag, z.real)


@numba.njit(**_JIT)
def phase_totals(c0, c1, P, D, A, taus, sigma, R, n, max_refine):
    """Per equation: the phase change of Δ(σ + iω) over [0, R], and Δ(σ + iR).

    Parameters
    ----------
    c0, c1 : float arrays (m,)
    P, D, A : float arrays (m, K)
    taus : float array (K,)
    sigma : float
    R : float array (m,)
        Upper end of the ω range per equation.
    n : int array (m,)
        Number of sample intervals per equation (ω_j = j R / n).
    max_refine : int
        Largest bisection depth of one increment.

    Returns
    -------
    total : float array (m,)
        The phase change (rad); NaN where undetermined: a sample with
        :math:`|\\Delta| \\le 10^{-12}` of its terms (a root on the line), a
        bisection point with :math:`|\\Delta| \\le 10^{-14}` of its terms, or an
        increment still above π/4 after ``max_refine`` bisections.
    end : complex array (m,)
        Δ(σ + iR).
    """
    m = c0.shape[0]
    total = np.empty(m)
    end = np.empty(m, dtype=np.complex128)
    # bisection stack: (w0, w1, f0, f1, depth left)
    sw0 = np.empty(max_refine + 2)
    sw1 = np.empty(max_refine + 2)
    sf0 = np.empty(max_refine + 2, dtype=np.complex128)
    sf1 = np.empty(max_refine + 2, dtype=np.complex128)
    sd = np.empty(max_refine + 2, dtype=np.int64)
    for i in range(m):
        a0, a1 = c0[i], c1[i]
        Pi, Di, Ai = P[i], D[i], A[i]
        h = R[i] / n[i]
        f_prev, s = _delta(a0, a1, Pi, Di, Ai, taus, complex(sigma, 0.0))
        bad = abs(f_prev) <= 1e-12 * s
        acc = 0.0
        w_prev = 0.0
        for j in range(1, n[i] + 1):
            if bad:
                break
            w = R[i] if j == n[i] else j * h
            f, s = _delta(a0, a1, Pi, Di, Ai, taus, complex(sigma, w))
            if abs(f) <= 1e-12 * s:
                bad = True
                break
            d = _angle(f / f_prev)
            if abs(d) <= _BISECT:
                acc += d
            else:
                top = 0
                sw0[0], sw1[0], sf0[0], sf1[0], sd[0] = w_prev, w, f_prev, f, max_refine
                while top >= 0:
                    x0, x1, g0, g1, depth = (
                        sw0[top],
                        sw1[top],
                        sf0[top],
                        sf1[top],
                        sd[top],
                    )
                    top -= 1
                    dd = _angle(g1 / g0)
                    if abs(dd) <= _BISECT:
                        acc += dd
                        continue
                    if depth == 0:
                        bad = True
                        break
                    xm = 0.5 * (x0 + x1)
                    gm, sm = _delta(a0, a1, Pi, Di, Ai, taus, complex(sigma, xm))
                    if abs(gm) <= 1e-14 * sm:
                        bad = True
                        break
                    # right half below the left one, so the left is taken first
                    top += 1
                    sw0[top], sw1[top], sf0[top], sf1[top], sd[top] = (
                        xm,
                        x1,
                        gm,
                        g1,
                        depth - 1,
                    )
                    top += 1
                    sw0[top], sw1[top], sf0[top], sf1[top], sd[top] = (
                        x0,
                        xm,
                        g0,
                        gm,
                        depth - 1,
                    )
            f_prev, w_prev = f, w
        total[i] = math.nan if bad else acc
        end[i] = _delta(a0, a1, Pi, Di, Ai, taus, complex(sigma, R[i]))[0]
    return total, end
