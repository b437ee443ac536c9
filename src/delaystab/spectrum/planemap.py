"""Margin maps of a vector delay system over its gain plane, by certified tracking.

Over a gain plane only the gains change, so with :math:`(R, q_1, q_2)` of
:meth:`~delaystab.model.system.DelaySystem.plane_functions` the characteristic
function of grid point :math:`p` is the scalar

.. math:: f_p(\\lambda) = R(\\lambda) + (g_{1p}q_1(\\lambda) + g_{2p}q_2(\\lambda))
          e^{-\\lambda\\tau_p},

with :math:`R, q_1, q_2` the same for every point. :func:`margin_map` walks the
grid row by row (rows: the first gain axis):

1. the first row, and every point whose certificate fails, goes through the
   reference :func:`~delaystab.spectrum.system.rightmost_system` (collocation,
   one stacked eigensolve, Newton on det Δ);
2. every other row starts Newton on det Δ from the ``candidates`` rightmost roots of
   the previous row's point (one vectorized step per row);
3. **certificate** of each point: with :math:`\\alpha_p` its rightmost tracked
   root, the argument principle counts the zeros of :math:`f_p` right of a line
   :math:`\\mathrm{Re}\\,\\lambda = \\sigma_p` a little left of :math:`\\alpha_p`; the
   point is certified when the count equals the number of its distinct tracked
   roots right of the line (a complex pair counts 2). The lines lie on a grid of
   levels, so the contour nodes, and :math:`R, q_1, q_2` on them, are shared by
   every point of a level. The contour is the rectangle :math:`[\\sigma, X]\\times
   [-h, h]`, :math:`X = h = r + 1`, with :math:`r` the root bound of
   :func:`plane_root_bound`. Where
   :math:`(\\max|g_1||q_1| + \\max|g_2||q_2|)|e^{-\\lambda\\tau_p}| \\le |R|/2` for
   the whole grid, :math:`1 + w_p`, :math:`w_p = (f_p - R)/R`, stays in the right
   half plane, so along such a run the change of :math:`\\arg f_p` is the (shared)
   change of :math:`\\arg R` plus :math:`\\operatorname{Arg}(1 + w_p)` at the run's
   ends minus at its start; elsewhere :math:`f_p` is sampled per point and each
   interval bisected until its phase increment is below π/4 (as
   :func:`~delaystab.spectrum.system.count_roots_right_of`).

A point is reported ``verified`` only with a passing certificate and a relative
residual (:func:`~delaystab.spectrum.system.relative_residual`) below 1e-8.
:func:`~delaystab.spectrum.system.rightmost_system` on the whole grid is the
reference this path is tested against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import matrix_balance

from ..model.system import DelaySystem
from .roots import RightmostResult
from .system import DEFAULT_NODES, relative_residual, rightmost_system

__all__ = ["MarginMap", "margin_map", "plane_root_bound"]

#: Spacing of the certificate lines Re λ = σ (levels), 1/s.
LEVEL_STEP = 0.1
#: The line lies at least this far left of the rightmost tracked root, 1/s.
LINE_GAP = 0.2
#: Spacing of the shared contour nodes in units of 1/τ_max (before bisection).
CONTOUR_STEP = 0.05


@dataclass(frozen=True, eq=False)
class MarginMap:
    """Rightmost roots over a gain grid with their certificates.

    Attributes
    ----------
    result : RightmostResult
        Shape ``(len(g1), len(g2))``; ``galerkin`` is NaN where the root was
        tracked (no collocation eigenvalue was computed there).
    certified : bool ndarray
        The argument-principle count right of ``line`` equals the number of
        distinct tracked roots there.
    verified : bool ndarray
        ``certified`` and the relative residual of the root below 1e-8.
    reference : bool ndarray
        The point went through the reference
        :func:`~delaystab.spectrum.system.rightmost_system`.
    line : float ndarray
        The certificate line σ (NaN where none was tried).
    relative_residual : float ndarray
        Relative residual of the reported root.
    """

    result: RightmostResult
    certified: np.ndarray
    verified: np.ndarray
    reference: np.ndarray
    line: np.ndarray
    relative_residual: np.ndarray


def plane_root_bound(system: DelaySystem, g1, g2, sigma) -> np.ndarray:
    """Radius r such that every root with Re λ ≥ σ of every gain point has
    :math:`|\\lambda| \\le r`.

    As :func:`~delaystab.spectrum.system.root_bound`, after the diagonal
    similarity :math:`S` that balances :math:`|E^{-1}A_0| + \\sum_k|E^{-1}A_k| +
    \\sum_j|E^{-1}B_j| + |E^{-1}b|\\max_p|g_p|^\\mathsf{T}` (roots are invariant
    under it; spectral norms of the scaled matrices are much smaller for states
    of unequal scale):

    .. math:: r = \\frac{\\|\\tilde A_0\\| + \\sum_k\\|\\tilde A_k\\|e^{-\\sigma\\tau_k}
              + \\max_p\\|S^{-1}E^{-1}b\\|\\,\\|Sg_p\\|e^{-\\sigma\\tau_p}}{1 - \\sum_j
              \\|\\tilde B_j\\|e^{-\\sigma\\sigma_j}},\\qquad
              g_p = g_{1p}c_1 + g_{2p}c_2,

    NaN where the denominator is not positive. ``g1``, ``g2``: the gain points
    (broadcast together), ``sigma``: one line or an array of lines.
    """
    if system.shape != ():
        raise ValueError(f"system: one system, got batch shape {system.shape}")
    if system.plane is None:
        raise ValueError("plane: the system has no gain plane")
    p = system.plane
    Einv = np.linalg.inv(system.E)
    A0 = Einv @ system.A0
    A = Einv @ system.A if system.delays else np.zeros((0, system.n, system.n))
    B = Einv @ system.B if system.neutral else np.zeros((0, system.n, system.n))
    b = Einv @ p.b
    g1, g2 = np.broadcast_arrays(np.asarray(g1, float), np.asarray(g2, float))
    G = g1.reshape(-1, 1) * p.c1 + g2.reshape(-1, 1) * p.c2
    gabs = np.abs(G).max(axis=0)
    M = np.abs(A0) + np.abs(A).sum(0) + np.abs(B).sum(0) + np.abs(b)[:, None] * gabs
    _, (scale, _) = matrix_balance(M, permute=False, separate=True)
    S, Si = scale, 1.0 / scale

    def norm(X: np.ndarray) -> np.ndarray:
        return np.linalg.norm(Si[:, None] * X * S, ord=2, axis=(-2, -1))

    sig = np.asarray(sigma, float)[..., None]
    top = norm(A0) + np.sum(norm(A) * np.exp(-sig * np.asarray(system.delays)), -1)
    kmax = np.linalg.norm(Si * b) * np.linalg.norm(G * S, axis=-1).max()
    top = top + kmax * np.exp(-sig[..., 0] * p.tau)
    a = np.sum(norm(B) * np.exp(-sig * np.asarray(system.neutral)), -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a < 1, top / (1 - a), np.nan)


@dataclass(frozen=True, eq=False)
class _Level:
    """Compressed contour of one line: nodes, shared R/q/e, far intervals."""

    lam: np.ndarray  # (M,)
    R: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    e: np.ndarray
    far: np.ndarray  # (M-1,) bool
    dR: np.ndarray  # (M-1,) arg R change along far intervals


class _Contours:
    """Certificate contours per level σ = j * LEVEL_STEP, built on demand."""

    def __init__(self, system: DelaySystem, g1, g2, spacing: float) -> None:
        self.system = system
        self.g1max = float(np.max(np.abs(g1)))
        self.g2max = float(np.max(np.abs(g2)))
        self.g1 = np.ravel(g1)
        self.g2 = np.ravel(g2)
        self.spacing = spacing
        self.cache: dict[int, _Level | None] = {}
        # every usable level padded to one width: lam, R, q1, q2, e (nodes) and
        # far, dR (intervals); padding repeats the last node (increment 0)
        self.row: dict[int, int] = {}
        self.table: tuple[np.ndarray, ...] = ()

    def _tabulate(self, new: list[tuple[int, _Level]]) -> None:
        levels = [x for _, x in new]
        width = max(len(x.lam) for x in levels)
        if self.table:
            width = max(width, self.table[0].shape[1])

        def pad(v: np.ndarray, w: int, fill) -> np.ndarray:
            return np.concatenate([v, np.full(w - len(v), fill, dtype=v.dtype)])

        def nodes(v: np.ndarray) -> np.ndarray:
            return pad(v, width, v[-1])

        def fresh(x: _Level) -> list[np.ndarray]:
            pts = [nodes(getattr(x, k)) for k in ("lam", "R", "q1", "q2", "e")]
            return [*pts, pad(x.far, width - 1, False), pad(x.dR, width - 1, 0.0)]

        rows = [fresh(x) for x in levels]
        block = [np.array(col) for col in zip(*rows, strict=True)]
        if self.table:
            old = []
            for k, t in enumerate(self.table):
                extra = width - (t.shape[1] + (1 if k >= 5 else 0))
                if k < 5:
                    t = np.concatenate([t, np.repeat(t[:, -1:], extra, axis=1)], 1)
                else:
                    t = np.concatenate(
                        [t, np.full((len(t), extra), t.dtype.type(0))], 1
                    )
                old.append(t)
            block = [np.concatenate([a, b]) for a, b in zip(old, block, strict=True)]
        start = len(self.row)
        for k, (j, _) in enumerate(new):
            self.row[j] = start + k
        self.table = tuple(block)

    def _edge(self, a: complex, b: complex) -> np.ndarray:
        n = max(int(np.ceil(abs(b - a) / self.spacing)), 8)
        return a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:-1]

    def build(self, levels: np.ndarray) -> None:
        todo = [int(j) for j in np.unique(levels) if int(j) not in self.cache]
        if not todo:
            return
        sig = np.asarray(todo, float) * LEVEL_STEP
        r = plane_root_bound(self.system, self.g1, self.g2, sig)
        paths = []
        for s, rj in zip(sig, r, strict=True):
            if not np.isfinite(rj):
                paths.append(None)
                continue
            h = rj + 1.0
            X = max(h, s + 1.0)
            lam = np.concatenate(
                [
                    self._edge(X, X + 1j * h),
                    self._edge(X + 1j * h, s + 1j * h),
                    self._edge(s + 1j * h, s),
                    [s + 0j],
                ]
            )
            paths.append(lam)
        sizes = [len(x) for x in paths if x is not None]
        if sizes:
            width = max(sizes)
            pad = np.array(
                [np.pad(x, (0, width - len(x)), mode="edge") for x in paths
                 if x is not None]
            )  # fmt: skip
            R, q1, q2 = self.system.plane_functions(pad)
            e = np.exp(-pad * self.system.plane.tau)
        row = 0
        new = []
        for j, lam in zip(todo, paths, strict=True):
            if lam is None:
                self.cache[j] = None
                continue
            m = len(lam)
            self.cache[j] = self._compress(
                lam, R[row, :m], q1[row, :m], q2[row, :m], e[row, :m]
            )
            new.append((j, self.cache[j]))
            row += 1
        if new:
            self._tabulate(new)

    def _compress(self, lam, R, q1, q2, e) -> _Level:
        bound = (self.g1max * np.abs(q1) + self.g2max * np.abs(q2)) * np.abs(e)
        with np.errstate(all="ignore"):
            dom = np.isfinite(R) & (bound <= 0.5 * np.abs(R)) & (R != 0)
            dR = np.angle(R[1:] / R[:-1])
        far = dom[1:] & dom[:-1] & (np.abs(dR) < np.pi / 4)
        keep = np.ones(len(lam), bool)
        keep[1:-1] = ~(far[:-1] & far[1:])
        idx = np.flatnonzero(keep)
        cum = np.concatenate([[0.0], np.cumsum(np.where(far, dR, 0.0))])
        far_c = far[idx[:-1]]
        dR_c = np.where(far_c, cum[idx[1:]] - cum[idx[:-1]], 0.0)
        return _Level(lam[idx], R[idx], q1[idx], q2[idx], e[idx], far_c, dR_c)

    def count(
        self,
        levels: np.ndarray,
        g1: np.ndarray,
        g2: np.ndarray,
        *,
        max_refine: int = 30,
    ) -> np.ndarray:
        """Zeros of f_p right of Re λ = levels_p * LEVEL_STEP (-1: undetermined)."""
        self.build(levels)
        P = len(levels)
        out = np.full(P, -1, dtype=int)
        usable = np.array([self.cache[int(j)] is not None for j in levels], bool)
        if not usable.any():
            return out
        pts = np.flatnonzero(usable)
        rows = np.array([self.row[int(j)] for j in levels[pts]])
        lam, R, q1, q2, e, far, dR = (t[rows] for t in self.table)
        a1, a2 = g1[pts, None], g2[pts, None]
        f = R + (a1 * q1 + a2 * q2) * e
        with np.errstate(all="ignore"):
            w = (f - R) / R
            inc_far = dR + np.angle((1 + w[:, 1:]) / (1 + w[:, :-1]))
            inc_dir = np.angle(f[:, 1:] / f[:, :-1])
        inc = np.where(far, inc_far, inc_dir)
        bad_far = far & ((np.real(1 + w[:, 1:]) <= 0) | (np.real(1 + w[:, :-1]) <= 0))
        failed = bad_far.any(axis=1) | ~np.isfinite(inc).all(axis=1)
        big = ~far & (np.abs(inc_dir) > np.pi / 4)
        total = np.where(big, 0.0, np.nan_to_num(inc)).sum(axis=1)
        # bisect the direct intervals with a large increment, per point
        ei, ii = np.nonzero(big)
        la, lb = lam[ei, ii], lam[ei, ii + 1]
        fa, fb = f[ei, ii], f[ei, ii + 1]
        for level in range(max_refine + 1):
            if ei.size == 0:
                break
            if level == max_refine:
                failed[ei] = True
                break
            mid = 0.5 * (la + lb)
            Rm, q1m, q2m = self.system.plane_functions(mid)
            fm = Rm + (a1[ei, 0] * q1m + a2[ei, 0] * q2m) * np.exp(
                -mid * self.system.plane.tau
            )
            ei = np.concatenate([ei, ei])
            la, lb = np.concatenate([la, mid]), np.concatenate([mid, lb])
            fa, fb = np.concatenate([fa, fm]), np.concatenate([fm, fb])
            with np.errstate(all="ignore"):
                d = np.angle(fb / fa)
            zero = ~np.isfinite(d) | (fa == 0) | (fb == 0)
            failed[ei[zero]] = True
            big = (np.abs(d) > np.pi / 4) & ~zero
            acc = ~big & ~zero
            np.add.at(total, ei[acc], d[acc])
            ei, la, lb, fa, fb = ei[big], la[big], lb[big], fa[big], fb[big]
        n = total / np.pi
        ok = ~failed & (np.abs(n - np.round(n)) < 0.1)
        out[pts] = np.where(ok, np.round(n).astype(int), -1)
        return out


def _newton(
    system: DelaySystem,
    g1: np.ndarray,
    g2: np.ndarray,
    starts: np.ndarray,
    *,
    maxiter: int = 16,
    tol: float = 1e-13,
) -> np.ndarray:
    """Newton on det Δ at gains ``(g1_p, g2_p)`` from ``starts`` (P, c).

    The step and stopping rule of :func:`~delaystab.spectrum.system.polish`,
    :math:`\\delta = -1/\\operatorname{tr}(\\Delta^{-1}\\Delta')`, stop at
    :math:`|\\delta| \\le \\mathrm{tol}(1 + |\\lambda|)`, but each iteration works
    only on the starts not yet converged, and at most ``maxiter`` times (a start
    from the neighbouring point's root needs about six; one that wanders is
    dropped, and the certificate of its point decides). Returns the roots with
    Im ≥ 0, NaN where a start did not converge.
    """
    P, c = starts.shape
    lam = np.array(starts, dtype=complex).ravel()
    owner = np.repeat(np.arange(P), c)
    active = np.flatnonzero(np.isfinite(lam))
    conv = np.zeros(lam.size, bool)
    for _ in range(maxiter):
        if active.size == 0:
            break
        part = system.with_gains(g1[owner[active]], g2[owner[active]])
        x = lam[active]
        M = part.matrix(x)
        dM = part.matrix_derivative(x)
        with np.errstate(all="ignore"):
            sing = None
            try:
                tr = np.trace(np.linalg.solve(M, dM), axis1=-2, axis2=-1)
            except np.linalg.LinAlgError:
                sing = np.linalg.det(M) == 0  # exactly at a root: step 0
                tr = np.full(x.shape, np.inf + 0j)
                tr[~sing] = np.trace(
                    np.linalg.solve(M[~sing], dM[~sing]), axis1=-2, axis2=-1
                )
            step = -1.0 / tr
        fin = np.isfinite(step)
        step = np.where(fin, step, 0.0)
        x = x + step
        lam[active] = x
        done = fin & (np.abs(step) <= tol * (1 + np.abs(x)))
        if sing is not None:
            done |= sing
        conv[active[done]] = True
        active = active[fin & ~done]
    lam = np.where(lam.imag < 0, lam.conj(), lam)
    return np.where(conv, lam, np.nan + 0j).reshape(P, c)


def _distinct(roots: np.ndarray) -> np.ndarray:
    """Roots (P, c) with duplicates set to NaN, sorted by decreasing real part."""
    r = roots.copy()
    c = r.shape[-1]
    for i in range(1, c):  # a loop over the few candidates, not over points
        near = np.abs(r[:, :i] - r[:, i : i + 1]) <= 1e-7 * (1 + np.abs(r[:, i, None]))
        r[near.any(axis=1), i] = np.nan
    key = np.where(np.isfinite(r), r.real, -np.inf)
    order = np.argsort(-key, axis=-1, kind="stable")
    return np.take_along_axis(r, order, -1)


def _weight(roots: np.ndarray) -> np.ndarray:
    """1 for a real root, 2 for a complex pair (Im > 0), 0 for NaN."""
    real = np.abs(roots.imag) <= 1e-9 * (1 + np.abs(roots))
    return np.where(np.isfinite(roots), np.where(real, 1, 2), 0)


def margin_map(
    system: DelaySystem,
    g1,
    g2,
    N: int = DEFAULT_NODES,
    *,
    candidates: int = 4,
) -> MarginMap:
    """Rightmost roots of ``system`` over the grid ``g1`` × ``g2`` of plane gains.

    Parameters
    ----------
    system : DelaySystem
        One system with a gain plane (its own gains are replaced).
    g1, g2 : array_like
        The gain axes (1-D); the grid has shape ``(len(g1), len(g2))`` and is
        walked along ``g1`` (rows).
    N : int
        Collocation intervals of the reference (first row and fallbacks).
    candidates : int
        Roots tracked per point (as many as the reference's candidates).

    Returns
    -------
    MarginMap
        Roots, certificates and which points went through the reference.
    """
    if system.plane is None:
        raise ValueError("plane: the model has no gain plane to chart")
    if system.shape != ():
        raise ValueError(f"system: one system, got batch shape {system.shape}")
    if candidates < 1:
        raise ValueError(f"candidates: got {candidates}; must be >= 1")
    a1 = np.asarray(g1, float).ravel()
    a2 = np.asarray(g2, float).ravel()
    if a1.size == 0 or a2.size == 0:
        raise ValueError("g1, g2: need at least one gain on each axis")
    G1, G2 = np.meshgrid(a1, a2, indexing="ij")
    n1, n2 = G1.shape
    c = candidates
    spacing = CONTOUR_STEP / max(system.tau_max, 1e-3)
    contours = _Contours(system, G1, G2, spacing)
    roots = np.full((n1, n2, c), np.nan + 0j)
    galerkin = np.full((n1, n2, c), np.nan + 0j)
    flagged = np.zeros((n1, n2), bool)
    certified = np.zeros((n1, n2), bool)
    reference = np.zeros((n1, n2), bool)
    line = np.full((n1, n2), np.nan)

    def certify(i: int, rts: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """Certificate of points ``pts`` of row i with distinct roots ``rts``."""
        alpha = rts[:, 0].real
        ok = np.isfinite(alpha)
        lev = np.floor((np.where(ok, alpha, 0.0) - LINE_GAP) / LEVEL_STEP)
        lev = lev.astype(int)
        sig = lev * LEVEL_STEP
        wts = _weight(rts)
        with np.errstate(invalid="ignore"):
            right = rts.real > sig[:, None]
            clear = np.abs(rts.real - sig[:, None]) > 1e-6 * (1 + np.abs(rts))
        tracked = np.sum(np.where(right, wts, 0), axis=1)
        clear = np.all(clear | ~np.isfinite(rts), axis=1)
        cnt = np.full(len(pts), -1)
        if ok.any():
            cnt[ok] = contours.count(lev[ok], G1[i, pts[ok]], G2[i, pts[ok]])
        line[i, pts] = np.where(ok, sig, np.nan)
        return ok & clear & (cnt >= 0) & (cnt == tracked)

    def run_reference(i: int, pts: np.ndarray) -> None:
        batch = system.with_gains(G1[i, pts], G2[i, pts])
        ref = rightmost_system(batch, N, k=c, candidates=c)
        rts = _distinct(ref.roots)
        roots[i, pts] = rts
        galerkin[i, pts] = ref.galerkin
        flagged[i, pts] = ref.flagged
        reference[i, pts] = True
        certified[i, pts] = certify(i, rts, pts)

    every = np.arange(n2)
    run_reference(0, every)
    for i in range(1, n1):  # one vectorized step per row
        rts = _distinct(_newton(system, G1[i], G2[i], roots[i - 1]))
        rts = np.where(np.abs(rts.imag) <= 1e-9 * (1 + np.abs(rts)), rts.real, rts)
        roots[i] = rts
        good = certify(i, rts, every)
        certified[i] = good
        if not good.all():
            run_reference(i, np.flatnonzero(~good))
    best = roots[..., 0]
    full = system.with_gains(G1, G2)
    res = np.where(np.isfinite(best), np.abs(full.det(np.nan_to_num(best))), np.nan)
    rel = relative_residual(full, np.nan_to_num(best))
    rel = np.where(np.isfinite(best), rel, np.nan)
    flagged = flagged | ~np.isfinite(best)
    result = RightmostResult(
        galerkin[..., :1] if c >= 1 else galerkin,
        roots[..., :1],
        res,
        best,
        flagged,
        np.broadcast_to(system.essential_abscissa(), (n1, n2)).copy(),
        N,
    )
    with np.errstate(invalid="ignore"):
        verified = certified & (rel < 1e-8)
    return MarginMap(result, certified, verified, reference, line, rel)
