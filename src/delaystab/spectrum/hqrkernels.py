r"""Eigenvalues of the reduced matrices by the Hessenberg QR algorithm (numba).

The reduced matrix :math:`T` of a point (:mod:`~delaystab.spectrum.reduced`) has
one point-dependent row; its other rows, :math:`[\tilde b \;\; 0 \;\; \tilde B]`,
are shared by every equation of the same delays. With the orthogonal :math:`Q`
of the Hessenberg reduction of :math:`\tilde B` started from :math:`\tilde b`
(:math:`Q^T\tilde b = \beta e_1`, :math:`H_B = Q^T\tilde B Q` upper Hessenberg,
computed once per operator) and the first two states swapped, :math:`T` is
similar to the upper Hessenberg matrix

.. math::

    H = \begin{pmatrix}
        \alpha_1 & \alpha_0 & -c^T Q \\
        1 & 0 & 0 \\
        0 & \beta e_1 & H_B
    \end{pmatrix},

whose first row alone depends on the point. So the Hessenberg reduction, the
larger part of a dense eigensolve of a matrix this small, is done once, and each
point needs only the QR iteration: :func:`hessenberg_eigenvalues`, the
Francis double-shift QR of EISPACK's ``hqr`` (eigenvalues only; Wilkinson's
exceptional shifts after 10 and 20 iterations). Where it does not converge in 30
iterations per eigenvalue (none seen) the row is NaN and the caller solves that
matrix with LAPACK (``numpy.linalg.eigvals``, the reference).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .kernelmode import check

check()

__all__ = ["hessenberg_eigenvalues", "hqr"]

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}

#: Iterations per eigenvalue before the QR iteration gives up.
_MAX_ITERATIONS = 30


@numba.njit(**_JIT)
def hqr(a, wr, wi):
    """Eigenvalues of the upper Hessenberg matrix ``a`` (overwritten) into
    ``wr`` + i ``wi``; False if the iteration did not converge."""
    n = a.shape[0]
    anorm = 0.0
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            anorm += abs(a[i, j])
    nn = n - 1
    t = 0.0
    x = y = z = w = p = q = r = s = 0.0
    while nn >= 0:
        its = 0
        while True:
            # a small subdiagonal element splits the matrix
            l = nn  # noqa: E741
            while l >= 1:
                s = abs(a[l - 1, l - 1]) + abs(a[l, l])
                if s == 0.0:
                    s = anorm
                if abs(a[l, l - 1]) + s == s:
                    a[l, l - 1] = 0.0
                    break
                l -= 1  # noqa: E741
            x = a[nn, nn]
            if l == nn:  # one root
                wr[nn] = x + t
                wi[nn] = 0.0
                nn -= 1
                break
            y = a[nn - 1, nn - 1]
            w = a[nn, nn - 1] * a[nn - 1, nn]
            if l == nn - 1:  # two roots
                p = 0.5 * (y - x)
                q = p * p + w
                z = math.sqrt(abs(q))
                x += t
                if q >= 0.0:
                    z = p + math.copysign(z, p)
                    wr[nn - 1] = x + z
                    wr[nn] = x + z
                    if z != 0.0:
                        wr[nn] = x - w / z
                    wi[nn - 1] = 0.0
                    wi[nn] = 0.0
                else:
                    wr[nn - 1] = x + p
                    wr[nn] = x + p
                    wi[nn - 1] = -z
                    wi[nn] = z
                nn -= 2
                break
            if its == _MAX_ITERATIONS:
                return False
            if its == 10 or its == 20:  # exceptional shift
                t += x
                for i in range(nn + 1):
                    a[i, i] -= x
                s = abs(a[nn, nn - 1]) + abs(a[nn - 1, nn - 2])
                x = 0.75 * s
                y = x
                w = -0.4375 * s * s
            its += 1
            # the shifts, and two consecutive small subdiagonal elements
            m = nn - 2
            while m >= l:
                z = a[m, m]
                r = x - z
                s = y - z
                p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                q = a[m + 1, m + 1] - z - r - s
                r = a[m + 2, m + 1]
                s = abs(p) + abs(q) + abs(r)
                p /= s
                q /= s
                r /= s
                if m == l:
                    break
                u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                if u + v == v:
                    break
                m -= 1
            for i in range(m + 2, nn + 1):
                a[i, i - 2] = 0.0
                if i != m + 2:
                    a[i, i - 3] = 0.0
            # a double QR step on rows l..nn and columns m..nn
            for k in range(m, nn):
                if k != m:
                    p = a[k, k - 1]
                    q = a[k + 1, k - 1]
                    r = 0.0
                    if k + 1 != nn:
                        r = a[k + 2, k - 1]
                    x = abs(p) + abs(q) + abs(r)
                    if x != 0.0:
                        p /= x
                        q /= x
                        r /= x
                s = math.copysign(math.sqrt(p * p + q * q + r * r), p)
                if s != 0.0:
                    if k == m:
                        if l != m:
                            a[k, k - 1] = -a[k, k - 1]
                    else:
                        a[k, k - 1] = -s * x
                    p += s
                    x = p / s
                    y = q / s
                    z = r / s
                    q /= p
                    r /= p
                    for j in range(k, nn + 1):
                        p = a[k, j] + q * a[k + 1, j]
                        if k + 1 != nn:
                            p += r * a[k + 2, j]
                            a[k + 2, j] -= p * z
                        a[k + 1, j] -= p * y
                        a[k, j] -= p * x
                    top = nn if nn < k + 3 else k + 3
                    for i in range(l, top + 1):
                        p = x * a[i, k] + y * a[i, k + 1]
                        if k + 1 != nn:
                            p += z * a[i, k + 2]
                            a[i, k + 2] -= p * r
                        a[i, k + 1] -= p * q
                        a[i, k] -= p
    return True


@numba.njit(**_JIT)
def hessenberg_eigenvalues(first, beta, HB):
    """The eigenvalues of every point's :math:`H` (see module doc).

    Parameters
    ----------
    first : ndarray, shape (m, N + 1)
        Each point's first row :math:`(\\alpha_1, \\alpha_0, -c^T Q)`.
    beta : float
        :math:`\\beta`, the entry (2, 1).
    HB : ndarray, shape (N - 1, N - 1)
        :math:`H_B`, upper Hessenberg.

    Returns
    -------
    ndarray, shape (m, N + 1), complex
        The eigenvalues in the order the iteration finds them; a row of NaN
        where it did not converge.
    """
    m, n = first.shape
    out = np.empty((m, n), np.complex128)
    a = np.zeros((n, n))
    wr = np.empty(n)
    wi = np.empty(n)
    for pt in range(m):
        for i in range(n):
            for j in range(n):
                a[i, j] = 0.0
        for j in range(n):
            a[0, j] = first[pt, j]
        a[1, 0] = 1.0
        a[2, 1] = beta
        for i in range(n - 2):
            for j in range(max(i - 1, 0), n - 2):
                a[2 + i, 2 + j] = HB[i, j]
        if hqr(a, wr, wi):
            for i in range(n):
                out[pt, i] = complex(wr[i], wi[i])
        else:
            for i in range(n):
                out[pt, i] = complex(np.nan, np.nan)
    return out
