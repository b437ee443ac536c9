r"""Compiled forms of the candidate selection and the lazy polish (numba).

For one rightmost root per equation (``k = 1``) the fast engine spends, on the
small batches of the design searches, far more in numpy call overhead than in
arithmetic: picking the candidates (:func:`~delaystab.spectrum.roots.top_upper`,
merged with the shared eigenvalues of :math:`\tilde B`), polishing them lazily on
the exact :math:`\Delta` and choosing among them
(:func:`~delaystab.spectrum.roots.choose_rightmost`) take a dozen array operations
each. These kernels walk one equation at a time and follow the numpy forms rule
for rule (same keys, same stable order, same tests, the same Newton iteration
:func:`~delaystab.spectrum.deltakernels.newton_one`), so they give the same
results; the tests compare them element by element.

Where a point's reported root has another candidate (or the conjugate of one)
within the validity radius, the cluster rules of
:func:`~delaystab.spectrum.roots.resolve_clusters` may change the answer:
:func:`polish_select` marks such points and the caller hands them to the numpy
form, which applies those rules.
"""

from __future__ import annotations

import numba
import numpy as np

from .deltakernels import newton_one
from .kernelmode import check

check()

__all__ = ["merge_top", "polish_select", "upper_top"]

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


@numba.njit(**_JIT)
def _stable_insert(keys, vals, n, key, val):
    """Insert (key, val) after every entry with a key <= ``key`` (stable order);
    ``n`` entries are in use."""
    j = n
    while j > 0 and keys[j - 1] > key:
        keys[j] = keys[j - 1]
        vals[j] = vals[j - 1]
        j -= 1
    keys[j] = key
    vals[j] = val


@numba.njit(**_JIT)
def upper_top(ev, k):
    """Per row of ``ev`` (m, n), its ``k`` rightmost entries with Im ≥ 0
    (decreasing real part, ties in their order; NaN padded): ``top_upper``."""
    m, n = ev.shape
    out = np.full((m, k), np.nan + 0j)
    keys = np.empty(n)
    vals = np.empty(n, np.complex128)
    for i in range(m):
        used = 0
        for j in range(n):
            z = ev[i, j]
            if z.imag >= 0:
                key = -z.real
                if key < np.inf:  # NaN and -inf real parts are not candidates
                    _stable_insert(keys, vals, used, key, z)
                    used += 1
        for t in range(min(k, used)):
            out[i, t] = vals[t]
    return out


@numba.njit(**_JIT)
def merge_top(a, b, k):
    """Per row, the ``k`` entries of largest real part of ``a[i]`` followed by
    the shared ``b``, by a stable sort (non-finite real parts last, as NaN)."""
    m, ka = a.shape
    kb = b.shape[0]
    out = np.full((m, k), np.nan + 0j)
    keys = np.empty(ka + kb)
    vals = np.empty(ka + kb, np.complex128)
    for i in range(m):
        used = 0
        for j in range(ka + kb):
            z = a[i, j] if j < ka else b[j - ka]
            key = -z.real if np.isfinite(z.real) else np.inf
            _stable_insert(keys, vals, used, key, z)
            used += 1
        for t in range(min(k, used)):
            out[i, t] = vals[t]
    return out


@numba.njit(**_JIT)
def _finite(z):
    return np.isfinite(z.real) and np.isfinite(z.imag)


@numba.njit(**_JIT)
def polish_select(gal, c0, c1, P, D, A, taus, rtol, tol, maxiter, floor_ulps):
    """The lazy polish and the choice of ``reduced.polish_lazy`` for ``k = 1``.

    Candidate 0 is polished where finite; candidate ``j > 0`` where it is finite
    and ``Re λ_j + rtol (1 + |λ_j|)`` exceeds the real part of the valid first
    root (-inf if none). A polished candidate is valid where it converged within
    ``rtol (1 + |λ_j|)`` of its start; the reported root is the valid root of
    largest real part (first on ties, Im ≥ 0 representative), ``flagged`` where
    candidate 0 is not valid, the first candidate with an infinite residual
    where none is.

    Returns
    -------
    best : complex (m,)
        The chosen valid root (NaN where none is): ``roots_sorted[:, 0]``.
    residual : float (m,)
    root : complex (m,)
    flagged : bool (m,)
    cluster : bool (m,)
        Another candidate or its conjugate lies within ``rtol (1 + |root|)`` of the
        root: the cluster rules apply (the caller recomputes these points).
    """
    m, nc = gal.shape
    best_out = np.full(m, np.nan + 0j)
    residual = np.full(m, np.inf)
    root_out = np.full(m, np.nan + 0j)
    flagged = np.zeros(m, np.bool_)
    cluster = np.zeros(m, np.bool_)
    pol = np.empty(nc, np.complex128)
    res = np.empty(nc)
    valid = np.zeros(nc, np.bool_)
    for i in range(m):
        Pi, Di, Ai = P[i], D[i], A[i]
        for j in range(nc):
            pol[j] = np.nan + 0j
            res[j] = np.inf
            valid[j] = False
        first = -np.inf
        for j in range(nc):
            g = gal[i, j]
            if not _finite(g):
                continue
            if j > 0 and not (g.real + rtol * (1.0 + abs(g)) > first):
                continue
            z, r, conv, _ = newton_one(
                c0[i], c1[i], Pi, Di, Ai, taus, g, tol, maxiter, floor_ulps
            )
            pol[j] = z
            res[j] = r
            valid[j] = conv and abs(z - g) <= rtol * (1.0 + abs(g))
            if j == 0 and valid[0]:
                first = z.real
        best = 0
        score = -np.inf
        for j in range(nc):
            if valid[j] and pol[j].real > score:
                best = j
                score = pol[j].real
        flagged[i] = not valid[0]
        if score == -np.inf:  # no valid candidate (valid roots are finite)
            root_out[i] = gal[i, 0]
            residual[i] = np.inf
        else:
            z = pol[best]
            z = z.conjugate() if z.imag < 0 else z
            best_out[i] = z
            root_out[i] = z
            residual[i] = res[best]
        rt = root_out[i]
        radius = rtol * (1.0 + abs(rt))
        r2 = radius**2
        near = 0
        for j in range(nc):
            g = gal[i, j]
            dx = (g.real - rt.real) ** 2
            if dx + (g.imag - rt.imag) ** 2 <= r2:
                near += 1
            if dx + (g.imag + rt.imag) ** 2 <= r2 and g.imag != 0:
                near += 1
        cluster[i] = near >= 2
    return best_out, residual, root_out, flagged, cluster
