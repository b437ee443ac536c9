"""Spectrum of a vector delay system: collocation, Newton on det Δ, root count.

For a batch of :class:`~delaystab.model.system.DelaySystem`:

1. **Discretization** (pseudospectral collocation of the infinitesimal generator,
   Breda, Maset & Vermiglio, *SIAM J. Sci. Comput.* 27(2):482–495, 2005): the state
   :math:`\\varphi \\in C([-\\tau_{max}, 0], \\mathbb{R}^n)` is represented by its
   values :math:`u_m` at the N + 1 Chebyshev extremal nodes
   :math:`\\theta_m = \\tfrac{\\tau_{max}}{2}(\\cos(m\\pi/N) - 1)`. The generator
   acts as :math:`\\varphi'` on the nodes :math:`m \\ge 1`; at :math:`\\theta_0 = 0`
   the domain condition of the equation holds. With :math:`\\ell_m` the Lagrange
   basis and :math:`D` the differentiation matrix this is the generalized
   eigenproblem :math:`\\lambda M U = L U`,

   .. math::

       \\lambda\\Bigl[E u_0 - \\sum_j B_j \\sum_m \\ell_m(-\\sigma_j) u_m\\Bigr]
           &= A_0 u_0 + \\sum_k A_k\\sum_m \\ell_m(-\\tau_k) u_m
              - bg^\\mathsf{T}\\sum_m \\ell_m(-\\tau_p) u_m
              + \\sum_j B_j \\sum_{m\\ge 1}\\ell_m(-\\sigma_j)(D U)_m
              ,\\\\
       \\lambda u_m &= (D U)_m, \\qquad m = 1..N,

   (the neutral term's :math:`\\varphi'(-\\sigma_j)` split into the node 0 part,
   :math:`\\lambda u_0`, and the rest). :math:`M` is block upper triangular, so the
   problem reduces exactly to a standard one of size :math:`n(N+1)` by one solve
   with :math:`F = E - \\sum_j \\ell_0(-\\sigma_j) B_j`; all systems of a batch go
   through one stacked :func:`numpy.linalg.eigvals`.
2. **Polish**: Newton's method on :math:`\\det\\Delta(\\lambda)` with the step
   :math:`-1/\\operatorname{tr}(\\Delta^{-1}\\Delta')`, from the few rightmost
   eigenvalues; a polished root far from its start marks the start *spurious*.
3. **Count** (:func:`count_roots_right_of`): the argument principle on
   :math:`\\det\\Delta` along a rectangle that encloses every root right of a
   vertical line, independent of the discretization.
4. **Essential spectrum** of neutral systems:
   :meth:`~delaystab.model.system.DelaySystem.essential_abscissa`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import matrix_balance

from ..model.system import DelaySystem
from .roots import RightmostResult, top_upper

__all__ = [
    "DEFAULT_NODES",
    "SystemVerification",
    "balanced_root_bound",
    "chebyshev",
    "count_roots_right_of",
    "generator_matrix",
    "polish",
    "rightmost_system",
    "root_bound",
    "system_eigenvalues",
    "verify_system",
]

#: Default number N of collocation intervals (N + 1 nodes per state).
DEFAULT_NODES = 16


def chebyshev(N: int, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes, barycentric weights and differentiation matrix on ``[-tau, 0]``.

    :math:`\\theta_m = \\tfrac{\\tau}{2}(\\cos(m\\pi/N) - 1)`, m = 0..N
    (:math:`\\theta_0 = 0`, :math:`\\theta_N = -\\tau`); weights
    :math:`w_m = (-1)^m`, halved at both ends; :math:`D_{mj} = \\ell_j'(\\theta_m)`
    (Trefethen, *Spectral Methods in MATLAB*, 2000, program ``cheb``, scaled by
    :math:`2/\\tau`).
    """
    if N < 1:
        raise ValueError(f"nodes: got {N}; must be >= 1")
    m = np.arange(N + 1)
    x = np.cos(np.pi * m / N)
    c = np.where((m == 0) | (m == N), 2.0, 1.0) * (-1.0) ** m
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(N + 1))
    D -= np.diag(D.sum(axis=1))
    w = (-1.0) ** m * np.where((m == 0) | (m == N), 0.5, 1.0)
    return 0.5 * tau * (x - 1.0), w, D * (2.0 / tau)


def _lagrange(nodes: np.ndarray, w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """:math:`\\ell_m(t)` for every t (rows) and node m (columns), barycentric."""
    t = np.asarray(t, float)[:, None]
    diff = t - nodes[None, :]
    hit = diff == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        q = w / diff
        out = q / q.sum(axis=1, keepdims=True)
    rows = hit.any(axis=1)
    out[rows] = hit[rows].astype(float)
    return out


def generator_matrix(system: DelaySystem, N: int = DEFAULT_NODES) -> np.ndarray:
    """The collocated generator, shape ``(*batch, n(N+1), n(N+1))``.

    Unknowns ordered node by node, :math:`U = (u_0, \\dots, u_N)`. An ODE (no
    delay) gives :math:`E^{-1}(A_0 - bg^\\mathsf{T})`.
    """
    n = system.n
    K = system.plane_matrix()
    if system.tau_max == 0:
        return np.linalg.solve(system.E, system.A0 - K)
    theta, w, D = chebyshev(N, system.tau_max)
    size = n * (N + 1)
    # row 0: C_j = δ_j0 A0 + Σ_k ℓ_j(-τ_k) A_k - ℓ_j(-τ_p) K + Σ_i w_ij B_i
    C = np.zeros((*system.shape, N + 1, n, n))
    C[..., 0, :, :] = system.A0
    if system.delays:
        ell = _lagrange(theta, w, -np.asarray(system.delays))  # (K, N+1)
        C += np.einsum("kj,...kab->...jab", ell, system.A)
    if system.plane is not None:
        ell = _lagrange(theta, w, [-system.plane.tau])[0]
        C -= ell[:, None, None] * K[..., None, :, :]
    F = np.broadcast_to(system.E, (*system.shape, n, n))
    if system.neutral:
        ell = _lagrange(theta, w, -np.asarray(system.neutral))  # (J, N+1)
        wts = ell[:, 1:] @ D[1:, :]  # (J, N+1)
        C += np.einsum("ij,...iab->...jab", wts, system.B)
        F = F - np.einsum("i,...iab->...ab", ell[:, 0], system.B)
    row0 = np.moveaxis(C, -3, -2).reshape((*system.shape, n, size))
    if system.neutral or not np.array_equal(system.E, np.eye(n)):
        try:
            row0 = np.linalg.solve(F, row0)
        except np.linalg.LinAlgError:
            raise ValueError(
                "E: E - sum_j l_0(-sigma_j) B_j is singular; the neutral system "
                "cannot be discretized with these nodes"
            ) from None
    L = np.empty((*system.shape, size, size))
    L[..., :n, :] = row0
    L[..., n:, :] = np.kron(D[1:, :], np.eye(n))
    return L


def system_eigenvalues(system: DelaySystem, N: int = DEFAULT_NODES) -> np.ndarray:
    """Eigenvalues of :func:`generator_matrix`, decreasing real part (last axis)."""
    ev = np.linalg.eigvals(generator_matrix(system, N))
    order = np.argsort(-ev.real, axis=-1, kind="stable")
    return np.take_along_axis(ev, order, axis=-1)


def polish(
    system: DelaySystem, starts, *, maxiter: int = 60, tol: float = 1e-13
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton's method on :math:`\\det\\Delta` from ``starts`` (shape ``batch + T``).

    Step :math:`\\delta = -1/\\operatorname{tr}(\\Delta(\\lambda)^{-1}
    \\Delta'(\\lambda))`; a start stops when :math:`|\\delta| \\le
    \\mathrm{tol}\\,(1 + |\\lambda|)`. Returns the roots (Im ≥ 0, the system is
    real), :math:`|\\det\\Delta|` there, and the convergence flags (NaN starts do
    not converge).
    """
    lam = np.array(starts, dtype=complex)
    bad = ~np.isfinite(lam)
    lam[bad] = 0.0
    done = np.zeros(lam.shape, bool)
    for _ in range(maxiter):
        step, _ = system.newton_step(lam)
        ok = np.isfinite(step)
        upd = ~done & ok
        lam = np.where(upd, lam + np.where(ok, step, 0), lam)
        done |= upd & (np.abs(step) <= tol * (1 + np.abs(lam)))
        if done[~bad].all():
            break
    lam = np.where(lam.imag < 0, lam.conj(), lam)
    res = np.abs(system.det(lam))
    conv = done & ~bad
    return np.where(conv, lam, np.nan + 0j), np.where(conv, res, np.nan), conv


def rightmost_system(
    system: DelaySystem,
    N: int = DEFAULT_NODES,
    *,
    k: int = 1,
    candidates: int = 4,
    rtol: float = 1e-2,
    chunk: int = 1024,
) -> RightmostResult:
    """Rightmost characteristic roots of every system of a batch.

    The ``candidates`` rightmost eigenvalues (Im ≥ 0) of :func:`generator_matrix`
    are polished by :func:`polish`; a polished root farther than
    ``rtol * (1 + |λ_N|)`` from its start ``λ_N`` is discarded (the start was
    spurious). The reported root is the rightmost survivor; ``flagged`` marks the
    systems whose rightmost eigenvalue did not survive. ``residual`` is
    :math:`|\\det\\Delta|` at the root (for a scalar model in the form of
    :meth:`DelaySystem.from_linear_dde` the same as :math:`|\\Delta|`). A batch
    larger than ``chunk`` systems goes through in blocks of ``chunk`` (bounded
    memory: each system needs an :math:`n(N+1)` square matrix).
    """
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k!r}")
    if system.size > chunk:
        flat = system.ravel()
        parts = [
            rightmost_system(flat[i : i + chunk], N, k=k, candidates=candidates,
                             rtol=rtol, chunk=chunk)
            for i in range(0, flat.size, chunk)
        ]  # fmt: skip
        shape = system.shape

        def cat(name: str, tail: tuple[int, ...] = ()) -> np.ndarray:
            joined = np.concatenate([getattr(p, name) for p in parts])
            return joined.reshape(*shape, *tail)

        return RightmostResult(
            cat("galerkin", (k,)),
            cat("roots", (k,)),
            cat("residual"),
            cat("root"),
            cat("flagged"),
            cat("essential"),
            N,
        )
    c = max(k, candidates)
    ev = system_eigenvalues(system, N)
    gal = top_upper(ev, c)
    root, res, conv = polish(system, gal)
    near = np.abs(root - gal) <= rtol * (1 + np.abs(gal))
    good = conv & near
    key = np.where(good, root.real, -np.inf)
    order = np.argsort(-key, axis=-1, kind="stable")
    roots_sorted = np.take_along_axis(np.where(good, root, np.nan + 0j), order, -1)
    res_sorted = np.take_along_axis(np.where(good, res, np.nan), order, -1)
    best = roots_sorted[..., 0]
    residual = res_sorted[..., 0]
    flagged = ~good[..., 0] | ~np.isfinite(best)
    return RightmostResult(
        gal[..., :k],
        roots_sorted[..., :k],
        residual,
        best,
        flagged,
        system.essential_abscissa(),
        N,
    )


# --------------------------------------------------------------- root count
def _norm2(a: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a, ord=2, axis=(-2, -1))


def root_bound(system: DelaySystem, sigma) -> np.ndarray:
    """Radius r: every root with Re λ ≥ σ has :math:`|\\lambda| \\le r`.

    From :math:`\\lambda(I - \\sum_j E^{-1}B_je^{-\\lambda\\sigma_j})v =
    E^{-1}(A_0 + \\sum_k A_k e^{-\\lambda\\tau_k} - K e^{-\\lambda\\tau_p})v` and
    :math:`|e^{-\\lambda\\tau}| \\le e^{-\\sigma\\tau}`:

    .. math:: r = \\frac{\\|E^{-1}A_0\\| + \\sum_k\\|E^{-1}A_k\\|e^{-\\sigma\\tau_k}
              + \\|E^{-1}K\\|e^{-\\sigma\\tau_p}}{1 - a},\\quad
              a = \\sum_j\\|E^{-1}B_j\\|e^{-\\sigma\\sigma_j}

    (spectral norms); NaN where :math:`a \\ge 1` (the essential spectrum may reach
    the line: no finite bound).
    """
    E = system.E
    sigma = np.broadcast_to(np.asarray(sigma, float), system.shape)
    sk = sigma[..., None]
    b0 = _norm2(np.linalg.solve(E, system.A0))
    if system.delays:
        nk = _norm2(np.linalg.solve(E, system.A))
        b0 = b0 + np.sum(nk * np.exp(-sk * np.asarray(system.delays)), axis=-1)
    if system.plane is not None:
        b0 = b0 + _norm2(np.linalg.solve(E, system.plane_matrix())) * np.exp(
            -sigma * system.plane.tau
        )
    a = np.zeros(system.shape)
    if system.neutral:
        nj = _norm2(np.linalg.solve(E, system.B))
        a = np.sum(nj * np.exp(-sk * np.asarray(system.neutral)), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a < 1, b0 / (1 - a), np.nan)


def balanced_root_bound(system: DelaySystem, sigma) -> np.ndarray:
    """:func:`root_bound` of the system after one diagonal similarity
    :math:`S^{-1}(\\cdot)S` of all its matrices (every root with Re λ ≥ σ has
    :math:`|\\lambda| \\le r`).

    :math:`S` balances the sum over the batch of :math:`|E^{-1}A_0| +
    \\sum_k|E^{-1}A_k| + |E^{-1}K| + \\sum_j|E^{-1}B_j|` (LAPACK's ``gebal``); the
    roots do not change, and the spectral norms of states of unequal scale (a
    torque next to angles) shrink by orders of magnitude, and with them the
    contour of :func:`count_roots_right_of`.
    """
    E = system.E
    sigma = np.broadcast_to(np.asarray(sigma, float), system.shape)
    sk = sigma[..., None]
    A0 = np.linalg.solve(E, system.A0)
    A = np.linalg.solve(E, system.A) if system.delays else None
    K = np.linalg.solve(E, system.plane_matrix()) if system.plane is not None else None
    B = np.linalg.solve(E, system.B) if system.neutral else None
    M = np.abs(A0).reshape(-1, system.n, system.n).max(axis=0)
    for X in (A, K, B):
        if X is not None:
            M = M + np.abs(X).reshape(-1, system.n, system.n).max(axis=0)
    _, (S, _) = matrix_balance(M, permute=False, separate=True)
    Si = 1.0 / S

    def norm(X: np.ndarray) -> np.ndarray:
        return _norm2(Si[:, None] * X * S)

    b0 = norm(A0)
    if A is not None:
        nk = norm(A)
        b0 = b0 + np.sum(nk * np.exp(-sk * np.asarray(system.delays)), axis=-1)
    if K is not None:
        b0 = b0 + norm(K) * np.exp(-sigma * system.plane.tau)
    a = np.zeros(system.shape)
    if B is not None:
        nj = norm(B)
        a = np.sum(nj * np.exp(-sk * np.asarray(system.neutral)), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a < 1, b0 / (1 - a), np.nan)


def _path(s: np.ndarray, sigma, X: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Upper half of the rectangle [σ, X] × [-h, h], counterclockwise from (X, 0)
    to (σ, 0), by arc length s."""
    W = X - sigma
    lam = np.where(
        s <= h,
        X + 1j * s,
        np.where(s <= h + W, X - (s - h) + 1j * h, sigma + 1j * (h - (s - h - W))),
    )
    return lam


def count_roots_right_of(
    system: DelaySystem,
    sigma=0.0,
    *,
    max_step: float = 0.05,
    max_refine: int = 30,
    max_samples: int = 1_000_000,
) -> np.ndarray:
    """Number of roots of :math:`\\det\\Delta` with real part greater than ``sigma``.

    The argument principle on the rectangle :math:`[\\sigma, r+1] \\times
    [-(r+1), r+1]`, r of :func:`balanced_root_bound`, which holds every such root. The
    system is real, so :math:`\\det\\Delta(\\bar\\lambda) =
    \\overline{\\det\\Delta(\\lambda)}` and the count is :math:`1/\\pi` times the
    change of :math:`\\arg\\det\\Delta` along the upper half of the contour. It is
    sampled every ``max_step``/τ_max (at most) and each interval is bisected until
    its phase increment is below π/4.

    Parameters
    ----------
    system : DelaySystem
        A batch of systems.
    sigma : float or array_like
        The vertical line Re λ = σ (one per system allowed, broadcast).
    max_step : float
        Largest initial sampling step in units of 1/τ_max.
    max_refine : int
        Bisection depth for intervals with a large phase increment.
    max_samples : int
        Work limit per system: a contour that needs more initial samples than this
        (a huge root bound, e.g. a neutral system with its essential spectrum just
        left of the line) gets -1 instead of hours of work; the refinement stops
        (-1 for what is left) beyond 4 times this many intervals in all.

    Returns
    -------
    ndarray of int
        The count per system; ``-1`` where undetermined (a root on or within
        rounding of the line, refinement exhausted, or a neutral system with no
        root bound, :func:`root_bound`).
    """
    flat = system.ravel()
    sig = np.broadcast_to(np.asarray(sigma, float), system.shape).ravel()
    if not np.isfinite(sig).all():
        raise ValueError("sigma: must be finite")
    r = balanced_root_bound(flat, sig)
    out = np.full(flat.size, -1, dtype=int)
    finite = np.isfinite(r)
    out[finite & (r < sig)] = 0
    todo = np.flatnonzero(finite & (r >= sig))
    if todo.size == 0:
        return out.reshape(system.shape)
    sg = sig[todo]
    X = r[todo] + 1.0
    h = r[todo] + 1.0
    length = 2 * h + (X - sg)
    tau = max(system.tau_max, 1e-3)
    spacing = max_step / tau
    counts = np.maximum(np.ceil(length / spacing), 64)
    heavy = counts > max_samples
    if heavy.any():  # refused: undetermined
        todo, X, h, length, counts, sg = (
            a[~heavy] for a in (todo, X, h, length, counts, sg)
        )
        if todo.size == 0:
            return out.reshape(system.shape)
    counts = counts.astype(int)
    # initial intervals: element e, [s_a, s_b]
    elem = np.repeat(np.arange(todo.size), counts)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pos = np.arange(elem.size) - start[elem]
    sa = pos * (length[elem] / counts[elem])
    sb = (pos + 1) * (length[elem] / counts[elem])
    sb = np.where(pos == counts[elem] - 1, length[elem], sb)

    def f(e, s):
        lam = _path(s, sg[e], X[e], h[e])
        return flat[todo[e]].det(lam)

    fa, fb = f(elem, sa), f(elem, sb)
    total = np.zeros(todo.size)
    failed = np.zeros(todo.size, bool)
    for level in range(max_refine + 1):
        with np.errstate(invalid="ignore"):
            inc = np.angle(fb / fa)
        zero = (fa == 0) | (fb == 0) | ~np.isfinite(inc)
        failed[elem[zero]] = True
        big = (np.abs(inc) > np.pi / 4) & ~zero
        accept = ~big & ~zero
        np.add.at(total, elem[accept], inc[accept])
        if not big.any():
            break
        if level == max_refine or 2 * big.sum() > 4 * max_samples:
            failed[elem[big]] = True
            break
        e, a, b, A, B = elem[big], sa[big], sb[big], fa[big], fb[big]
        mid = 0.5 * (a + b)
        fm = f(e, mid)
        elem = np.concatenate([e, e])
        sa = np.concatenate([a, mid])
        sb = np.concatenate([mid, b])
        fa = np.concatenate([A, fm])
        fb = np.concatenate([fm, B])
    n = total / np.pi
    ok = ~failed & (np.abs(n - np.round(n)) < 0.1)
    out[todo] = np.where(ok, np.round(n).astype(int), -1)
    return out.reshape(system.shape)


@dataclass(frozen=True, eq=False)
class SystemVerification:
    """What the argument principle confirms about rightmost roots of a batch.

    Attributes
    ----------
    unstable_roots : int ndarray
        Roots of :math:`\\det\\Delta` with Re λ > 0 (-1: undetermined).
    missed : int ndarray
        Roots right of the reported spectral abscissa plus a margin (-1:
        undetermined).
    verified : bool ndarray
        The root is a root (relative residual below 1e-8), nothing lies to its
        right, and the verdict agrees with the count at Re λ = 0; a neutral
        system whose essential spectrum reaches Re λ ≥ 0 counts as verified
        unstable.
    """

    unstable_roots: np.ndarray
    missed: np.ndarray
    verified: np.ndarray


def relative_residual(system: DelaySystem, lam) -> np.ndarray:
    """:math:`|\\det\\Delta(\\lambda)| / \\prod_i \\|\\Delta_{i\\cdot}\\|`, scale-free
    (Hadamard's inequality bounds it by 1)."""
    M = system.matrix(lam)
    rows = np.prod(np.linalg.norm(M, axis=-1), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(np.linalg.det(M)) / rows


def verify_system(
    system: DelaySystem, result: RightmostResult, *, margin: float = 1e-6
) -> SystemVerification:
    """Check every reported rightmost root with :func:`count_roots_right_of`."""
    flat = system.ravel()
    alpha = np.asarray(result.spectral_abscissa).ravel()
    root = np.asarray(result.root).ravel()
    unstable = count_roots_right_of(flat, 0.0)
    missed = np.full(flat.size, -1, dtype=int)
    fin = np.isfinite(alpha)
    if fin.any():
        line = alpha[fin] + margin * (1 + np.abs(alpha[fin]))
        missed[fin] = count_roots_right_of(flat[fin], line)
    rel = np.where(np.isfinite(root), relative_residual(flat, np.nan_to_num(root)), 1)
    essential = np.asarray(result.essential).ravel() >= 0
    stable = np.asarray(result.stable).ravel()
    agrees = (unstable >= 0) & ((unstable == 0) == stable)
    verified = (missed == 0) & (rel < 1e-8) & agrees
    verified = verified | (essential & ~stable)
    shape = system.shape
    return SystemVerification(
        unstable.reshape(shape), missed.reshape(shape), verified.reshape(shape)
    )
