"""Compiled kernels of the tracking engine (numba): real polynomials of degree ~15.

Every function takes the coefficients of a real polynomial in ascending order,
``c[0] + c[1] z + ... + c[n] z^n`` with ``c[n] != 0``. The root counts are exact
integer certificates computed in floating point: the Routh–Hurwitz array of the
polynomial shifted to the line (or mapped from the disk) and scaled so that its
roots have unit geometric mean; a pivot that vanishes to rounding makes the count
undetermined (-1), never a guess. They are checked against ``numpy.roots`` in the
tests and against the eigenvalues of the reduced Galerkin matrices on every grid
point of the default study.
"""

from __future__ import annotations

import numba
import numpy as np

from .kernelmode import check

check()

__all__ = [
    "count_in_disk",
    "count_right",
    "counts_right",
    "horner",
    "newton_root",
    "poly_roots",
    "track_sweep",
]

_JIT = {"cache": True, "nogil": True}


@numba.njit(**_JIT)
def horner(c, z):
    """p(z) and p'(z)."""
    n = c.shape[0] - 1
    p = complex(c[n])
    dp = 0j
    for k in range(n - 1, -1, -1):
        dp = dp * z + p
        p = p * z + c[k]
    return p, dp


@numba.njit(**_JIT)
def _scale(c, z):
    """Sum of |c_k| |z|^k: the size of the terms of p(z) (rounding floor)."""
    az = abs(z)
    s = 0.0
    for k in range(c.shape[0] - 1, -1, -1):
        s = s * az + abs(c[k])
    return s


@numba.njit(**_JIT)
def newton_root(c, z0, maxiter):
    """Newton's method on p from ``z0``: (root, converged).

    Iterates until the step is below 1e-14 (1 + |z|) (or ``maxiter``); converged
    when then |p| is within 1e-9 of the size of its terms (a backward error, as
    for the Galerkin eigenvalues) or at its rounding floor.
    """
    z = z0
    for _ in range(maxiter):
        p, dp = horner(c, z)
        if p == 0:
            return z, True
        if dp == 0:
            return z, False
        step = p / dp
        z = z - step
        if abs(step) <= 1e-14 * (1.0 + abs(z)):
            break
    p, dp = horner(c, z)
    return z, abs(p) <= 1e-9 * _scale(c, z)


@numba.njit(**_JIT)
def _routh(d, work):
    """Sign changes of the first column of the Routh array of the descending
    coefficients ``d``; -1 where a pivot vanishes to rounding (undetermined).

    ``work`` is scratch space of at least ``3 * (len(d) // 2 + 2)`` floats.
    """
    n = d.shape[0] - 1
    L = n // 2 + 2
    r0 = work[:L]
    r1 = work[L : 2 * L]
    new = work[2 * L : 3 * L]
    for k in range(L):
        r0[k] = 0.0
        r1[k] = 0.0
    for k in range(0, n + 1, 2):
        r0[k // 2] = d[k]
    for k in range(1, n + 1, 2):
        r1[k // 2] = d[k]
    prev = r0[0]
    if prev == 0.0:
        return -1
    changes = 0
    for _ in range(n):
        piv = r1[0]
        mx = 0.0
        for k in range(L):
            mx = max(mx, abs(r1[k]))
        if mx == 0.0 or abs(piv) <= 1e-11 * mx:
            return -1
        if (piv > 0.0) != (prev > 0.0):
            changes += 1
        prev = piv
        ratio = r0[0] / piv
        for k in range(L - 1):
            new[k] = r0[k + 1] - ratio * r1[k + 1]
        new[L - 1] = 0.0
        mx = 0.0
        for k in range(L):
            r0[k] = r1[k]
            r1[k] = new[k]
            mx = max(mx, abs(r0[k]), abs(r1[k]))
        if mx > 0.0:
            inv = 1.0 / mx
            for k in range(L):
                r0[k] *= inv
                r1[k] *= inv
    return changes


@numba.njit(**_JIT)
def _root_scale(c):
    """The geometric mean of the roots' moduli, |c_0 / c_n|^(1/n) (1 where it is
    0, infinite or undefined)."""
    n = c.shape[0] - 1
    if c[0] == 0.0 or c[n] == 0.0:
        return 1.0
    s = abs(c[0] / c[n]) ** (1.0 / n)
    return s if s > 0.0 and np.isfinite(s) else 1.0


@numba.njit(**_JIT)
def _scale_to_descending(f, d):
    """``d`` = descending coefficients of f(s mu), s the geometric mean of the
    roots' moduli, normalized to max 1 (the Routh array's conditioning)."""
    n = f.shape[0] - 1
    s = _root_scale(f)
    sk = 1.0
    m = 0.0
    for k in range(n + 1):  # power k
        d[n - k] = f[k] * sk
        m = max(m, abs(d[n - k]))
        sk *= s
    if m > 0.0:
        inv = 1.0 / m
        for k in range(n + 1):
            d[k] *= inv


@numba.njit(**_JIT)
def count_right(c, sigma, work):
    """Number of roots with Re z > sigma (Routh–Hurwitz on p(sigma + mu)); -1 if
    undetermined (a root on or within rounding of the line).

    ``work``: scratch of at least ``4 (n + 1) + 8`` floats (n the degree).
    """
    n = c.shape[0] - 1
    f = work[: n + 1]
    for k in range(n + 1):
        f[k] = c[k]
    for i in range(n):  # Taylor shift by sigma
        for j in range(n - 1, i - 1, -1):
            f[j] += sigma * f[j + 1]
    d = work[n + 1 : 2 * (n + 1)]
    _scale_to_descending(f, d)
    return _routh(d, work[2 * (n + 1) :])


@numba.njit(**_JIT)
def count_in_disk(c, radius, work):
    """Number of roots with |z| < radius; -1 if undetermined.

    The Moebius map z = r (1 + w) / (1 - w) takes the disk to Re w < 0:
    g(w) = sum_k c_k r^k (1 + w)^k (1 - w)^(n - k), built by
    A_k = A_(k-1) (1 - w) + c_k r^k (1 + w)^k in O(n^2), then Routh on g.
    ``work``: scratch of at least ``5 (n + 1) + 8`` floats.
    """
    n = c.shape[0] - 1
    A = work[: n + 1]
    E = work[n + 1 : 2 * (n + 1)]  # (1 + w)^k
    for j in range(n + 1):
        A[j] = 0.0
        E[j] = 0.0
    E[0] = 1.0
    A[0] = c[0]
    rk = 1.0
    for k in range(1, n + 1):
        rk *= radius
        for j in range(k, 0, -1):  # E <- E (1 + w); A <- A (1 - w)
            E[j] += E[j - 1]
            A[j] -= A[j - 1]
        ck = c[k] * rk
        for j in range(k + 1):
            A[j] += ck * E[j]
    if A[n] == 0.0:
        return -1
    d = work[2 * (n + 1) : 3 * (n + 1)]
    _scale_to_descending(A, d)
    right = _routh(d, work[3 * (n + 1) :])
    if right < 0:
        return -1
    return n - right  # |z| < r  <=>  Re w < 0


@numba.njit(**_JIT)
def _upper(z):
    return z.conjugate() if z.imag < 0 else z


@numba.njit(**_JIT)
def _multiplicity(z):
    """1 for a real root, 2 for a conjugate pair (Im >= 0 representative)."""
    return 2 if abs(z.imag) > 1e-12 * (1.0 + abs(z)) else 1


@numba.njit(**_JIT)
def _known_right(tracked, sigma):
    """How many of the tracked roots (with their conjugates) lie right of sigma."""
    n = 0
    for z in tracked:
        if np.isfinite(z.real) and z.real > sigma:
            n += _multiplicity(z)
    return n


@numba.njit(**_JIT)
def poly_roots(c):
    """All roots of p: eigenvalues of the companion matrix of p(s w) / (c_n s^n),
    s the geometric mean of the roots' moduli (so the matrix is balanced in size),
    then one Newton polish each on p. Complex arithmetic throughout (LAPACK zgeev).
    """
    n = c.shape[0] - 1
    s = _root_scale(c)
    M = np.zeros((n, n), np.complex128)
    sk = 1.0
    for k in range(n):  # monic scaled coefficients: c_k s^k / (c_n s^n)
        M[0, n - 1 - k] = -c[k] * sk
        sk *= s
    for j in range(n):
        M[0, j] /= c[n] * sk
    for j in range(1, n):
        M[j, j - 1] = 1.0
    w = np.linalg.eigvals(M)
    out = np.empty(n, np.complex128)
    for j in range(n):
        z, _ = newton_root(c, w[j] * s, 8)
        out[j] = z if np.isfinite(z.real) and np.isfinite(z.imag) else w[j] * s
    return out


@numba.njit(**_JIT)
def _top_starts(c, start):
    """``start`` <- the rightmost roots of p (Im >= 0 representatives, decreasing
    real part, NaN padded): the reseed of a point the tracking lost."""
    z = poly_roots(c)
    k = start.shape[0]
    for t in range(k):
        start[t] = np.nan + 0j
    got = 0
    used = np.zeros(z.shape[0], np.bool_)
    for _ in range(k):
        best = -1
        for j in range(z.shape[0]):
            if used[j] or z[j].imag < -1e-12 * (1.0 + abs(z[j])):
                continue
            if best < 0 or z[j].real > z[best].real:
                best = j
        if best < 0:
            break
        used[best] = True
        start[got] = _upper(z[best])
        got += 1


@numba.njit(**_JIT)
def _track_point(c, start, out, width, radius, work):
    """Newton from ``start`` to ``out`` (sorted, duplicates dropped) and the two
    certificates of :func:`track_sweep`; whether the point is certified."""
    k = start.shape[0]
    degree = c.shape[0] - 1
    for t in range(k):
        out[t] = np.nan + 0j
    got = 0
    for t in range(k):
        z0 = start[t]
        if not np.isfinite(z0.real):
            continue
        z, conv = newton_root(c, z0, 60)
        if not conv:
            return False
        z = _upper(z)
        dup = False
        for u in range(got):
            if abs(z - out[u]) <= 1e-6 * (1.0 + abs(z)):
                dup = True
        if not dup:
            out[got] = z
            got += 1
    if got == 0:
        return False
    for t in range(got):  # insertion sort by decreasing real part
        u = t
        while u > 0 and out[u].real > out[u - 1].real:
            out[u], out[u - 1] = out[u - 1], out[u]
            u -= 1
    if count_in_disk(c, radius, work) != degree:
        return False
    sigma = out[0].real - width
    return count_right(c, sigma, work) == _known_right(out, sigma)


@numba.njit(**_JIT)
def track_sweep(pc, row, seeds, anchor, width, radius):
    """Follow the ``k`` rightmost roots of every polynomial of a grid.

    Point ``i`` starts Newton's method from the roots of point ``i - 1`` (of
    ``i - row`` at the start of a row; of the last certified point when that one
    failed), or from ``seeds[i]`` where ``anchor[i]``. Its roots are sorted by
    decreasing real part, duplicates dropped (NaN). It is certified (``ok``) when
    every start converges, all roots lie in the disk of ``radius`` (a Routh count
    on the Moebius image), and the Routh count right of ``Re a - width`` (``a``
    the rightmost tracked root) equals the tracked roots there: then ``a`` is the
    rightmost root and every root within ``width`` of it is tracked. A point that
    fails from its neighbour's roots (a root entered the band from the left, two
    starts fell on one root) is tried once more from the rightmost of all roots
    of its polynomial (:func:`poly_roots`), so that tracking resumes from there.
    The certificates, not the starts, decide ``ok``.

    Parameters
    ----------
    pc : float (n, d + 1)
        Ascending coefficients, one polynomial per point.
    row : int
        Points per grid row.
    seeds : complex (n, k)
        Starts at the anchors (Im >= 0 representatives; NaN: none).
    anchor : bool (n,)
    width, radius : float

    Returns
    -------
    roots : complex (n, k)
    ok : bool (n,)
    reseeded : int
        How many points needed the reseed.
    """
    n, deg1 = pc.shape
    k = seeds.shape[1]
    work = np.empty(6 * deg1 + 16)
    roots = np.full((n, k), np.nan + 0j)
    ok = np.zeros(n, np.bool_)
    last = -1
    reseeded = 0
    start = np.empty(k, np.complex128)
    for i in range(n):
        have = True
        if anchor[i] or i == 0:
            for t in range(k):
                start[t] = seeds[i, t]
        else:
            j = i - row if i % row == 0 else i - 1
            if not ok[j]:
                j = last
            if j < 0:
                have = False
            else:
                for t in range(k):
                    start[t] = roots[j, t]
        c = pc[i]
        if have and _track_point(c, start, roots[i], width, radius, work):
            ok[i] = True
            last = i
            continue
        _top_starts(c, start)
        reseeded += 1
        if _track_point(c, start, roots[i], width, radius, work):
            ok[i] = True
            last = i
    return roots, ok, reseeded


@numba.njit(**_JIT)
def band_certificate(pc, roots, sigma):
    """Whether the Routh count right of ``sigma[i]`` equals the tracked roots there
    (every root that could be chosen is known)."""
    n = pc.shape[0]
    out = np.zeros(n, np.bool_)
    work = np.empty(6 * pc.shape[1] + 16)
    for i in range(n):
        if np.isfinite(sigma[i]):
            got = count_right(pc[i], sigma[i], work)
            out[i] = got >= 0 and got == _known_right(roots[i], sigma[i])
    return out


@numba.njit(**_JIT)
def counts_right(pc, sigma):
    """:func:`count_right` of every row of ``pc`` (one polynomial per row) right
    of its own ``sigma[i]``; -1 where undetermined or ``sigma[i]`` is not finite."""
    n = pc.shape[0]
    out = np.full(n, -1, np.int64)
    work = np.empty(6 * pc.shape[1] + 16)
    for i in range(n):
        if np.isfinite(sigma[i]):
            out[i] = count_right(pc[i], sigma[i], work)
    return out
