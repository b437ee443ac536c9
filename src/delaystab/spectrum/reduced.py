"""A faster exact rightmost-root engine: the Galerkin spectrum from a smaller matrix.

The Galerkin matrix of eq. 16,

.. math::

    L = \\begin{bmatrix} B & g\\,\\phi(0)^T \\\\ g\\,r_1 & B + g\\,r_2 \\end{bmatrix},

has more structure than a dense :math:`2N \\times 2N` matrix. With
:math:`R(\\lambda) = (\\lambda I - B)^{-1}` it is :math:`\\mathrm{blockdiag}(B, B)`
plus a rank-two term, so

.. math::

    \\det(\\lambda I - L) = \\det(\\lambda I - B)^2
        \\bigl[1 - r_2 R g - (\\phi(0)^T R g)(r_1 R g)\\bigr].

Two facts of the Lagrange-multiplier scheme make this collapse further:

* :math:`\\phi(0)^T B = c_2 - c_3 c_2/c_3 = 0` and :math:`\\phi(0)^T g = 1`, so
  :math:`\\phi(0)^T R g = 1/\\lambda`; :math:`B` maps everything into the hyperplane
  :math:`H = \\{x : \\phi(0)^T x = 0\\}`, which is therefore invariant. With an
  orthonormal basis :math:`Q` of :math:`H`, :math:`BQ = Q\\tilde B`
  (:math:`\\tilde B = Q^T B Q`, order :math:`N-1`), and
  :math:`\\det(\\lambda I - B) = \\lambda\\det(\\lambda I - \\tilde B)`.
* :math:`\\lambda R(\\lambda) = I + B R(\\lambda)` and :math:`Bg \\in H` give, for any
  row :math:`r`,
  :math:`\\lambda\\, r R g = r g + (rQ)(\\lambda I - \\tilde B)^{-1}\\tilde b`
  with :math:`\\tilde b = Q^T B g`.

Inserting :math:`r_1, r_2` (affine in the coefficients) yields the Galerkin
characteristic function

.. math::

    \\Delta_G(\\lambda) = -\\lambda^2 + \\alpha_1\\lambda + \\alpha_0
        - c\\,(\\lambda I - \\tilde B)^{-1}\\tilde b, \\qquad
    \\det(\\lambda I - L) = -\\det(\\lambda I - \\tilde B)^2\\,\\Delta_G(\\lambda),

with :math:`w_0 = \\sum_k P_k u_k`,
:math:`w_1 = \\sum_k (D_k u_k + A_k u'_k)` (:math:`u_k = \\phi(-\\tau_k)^T Q`,
:math:`u'_k = \\phi'(-\\tau_k)^T Q`, :math:`e_k = \\phi(-\\tau_k)^T g`,
:math:`e'_k = \\phi'(-\\tau_k)^T g`),

.. math::

    \\alpha_1 = c_1 - \\sum_k (D_k e_k + A_k e'_k), \\quad
    \\alpha_0 = c_0 - \\sum_k P_k e_k - w_1\\tilde b, \\quad
    c = w_0 + w_1\\tilde B.

Hence the :math:`2N` eigenvalues of :math:`L` are

* the :math:`N-1` eigenvalues of :math:`\\tilde B`, **the same for every equation**
  (they depend on the delays and :math:`N` only), computed once, and
* the :math:`N+1` eigenvalues of the real companion-like matrix

  .. math::

      T = \\begin{bmatrix} 0 & 1 & 0 \\\\ \\alpha_0 & \\alpha_1 & -c \\\\
          \\tilde b & 0 & \\tilde B \\end{bmatrix}

  (state :math:`[x, \\dot x, z]`, :math:`z = (\\lambda - \\tilde B)^{-1}\\tilde b\\,x`),
  whose only coefficient-dependent entries are its second row.

The transformation is orthogonal, so the eigenvalues are as well conditioned as
those of :math:`L`; the identity is exact, not an approximation. One stacked
:func:`numpy.linalg.eigvals` on :math:`(N+1)\\times(N+1)` matrices replaces the one
on :math:`2N \\times 2N` ones (15 instead of 28 at :math:`N = 14`), and the rest of
:func:`delaystab.spectrum.rightmost.rightmost` (candidates, Newton polish on the exact
:math:`\\Delta`, spurious-root flag) is kept with identical semantics; the polish is
done lazily, only for the candidates that can still be the rightmost root.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg import hessenberg

from ..model.dde import LinearDDE
from .characteristic import FLOOR_ULPS, kernel_arrays, newton_polish_flat
from .galerkin import CHUNK, DEFAULT_MODES, GalerkinOperator, galerkin_operator
from .hqrkernels import hessenberg_eigenvalues
from .roots import RightmostResult, choose_rightmost, resolve_clusters
from .selectkernels import merge_top, polish_select, upper_top

__all__ = [
    "ReducedOperator",
    "galerkin_candidates",
    "polish_candidates",
    "polish_lazy",
    "reduced_eigenvalues",
    "reduced_operator",
    "rightmost_fast",
    "rightmost_reduced",
    "select_candidates",
]


@dataclass(frozen=True, eq=False)
class ReducedOperator:
    """Parameter-independent parts of the reduced Galerkin matrix :math:`T`.

    Attributes
    ----------
    galerkin : GalerkinOperator
        The full operator it is derived from.
    Q : ndarray, shape (N, N-1)
        Orthonormal basis of the invariant hyperplane :math:`\\phi(0)^T x = 0`.
    Bt : ndarray, shape (N-1, N-1)
        :math:`\\tilde B = Q^T B Q`.
    bt : ndarray, shape (N-1,)
        :math:`\\tilde b = Q^T B g`.
    e, de : ndarray, shape (n_delays,)
        :math:`\\phi(-\\tau_k)^T g` and :math:`\\phi'(-\\tau_k)^T g`.
    u, du : ndarray, shape (n_delays, N-1)
        :math:`\\phi(-\\tau_k)^T Q` and :math:`\\phi'(-\\tau_k)^T Q`.
    uB, duB : ndarray, shape (n_delays, N-1)
        :math:`u_k \\tilde B` and :math:`u'_k \\tilde B`.
    ub, dub : ndarray, shape (n_delays,)
        :math:`u_k \\tilde b` and :math:`u'_k \\tilde b`.
    fixed : complex ndarray, shape (N-1,)
        Eigenvalues of :math:`\\tilde B`, sorted by decreasing real part: the
        eigenvalues that every Galerkin matrix of these delays and N shares.
    hQ, hbeta, hB : ndarray (N-1, N-1), float, ndarray (N-1, N-1)
        The Hessenberg reduction of :math:`\\tilde B` started from
        :math:`\\tilde b` (:math:`Q_h^T\\tilde b = \\beta e_1`,
        :math:`H_B = Q_h^T\\tilde B Q_h`), which makes every :math:`T` similar
        to an upper Hessenberg matrix (:mod:`.hqrkernels`).
    """

    galerkin: GalerkinOperator
    Q: np.ndarray
    Bt: np.ndarray
    bt: np.ndarray
    e: np.ndarray
    de: np.ndarray
    u: np.ndarray
    du: np.ndarray
    uB: np.ndarray
    duB: np.ndarray
    ub: np.ndarray
    dub: np.ndarray
    fixed: np.ndarray
    hQ: np.ndarray
    hbeta: float
    hB: np.ndarray

    @property
    def modes(self) -> int:
        return self.galerkin.modes

    @property
    def delays(self) -> tuple[float, ...]:
        return self.galerkin.delays

    @property
    def size(self) -> int:
        """Order of :math:`T`, :math:`N + 1`."""
        return self.galerkin.modes + 1

    def second_row(self, dde: LinearDDE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:math:`\\alpha_0, \\alpha_1` (batch) and :math:`-c` (batch + (N-1,))."""
        if tuple(dde.delays) != self.delays:
            raise ValueError(
                f"operator built for delays {self.delays}, equation has {dde.delays}"
            )
        P, D, A = dde.P, dde.D, dde.A
        alpha1 = dde.c1 - D @ self.e - A @ self.de
        alpha0 = dde.c0 - P @ self.e - D @ self.ub - A @ self.dub
        minus_c = -(P @ self.u + D @ self.uB + A @ self.duB)
        return alpha0, alpha1, minus_c

    def assemble(self, dde: LinearDDE, out: np.ndarray | None = None) -> np.ndarray:
        """The matrices :math:`T` for every equation: shape batch + (N+1, N+1)."""
        a0, a1, mc = self.second_row(dde)
        n = self.size
        T = np.empty((*dde.shape, n, n)) if out is None else out
        T[..., 0, :] = 0.0
        T[..., 0, 1] = 1.0
        T[..., 1, 0] = a0
        T[..., 1, 1] = a1
        T[..., 1, 2:] = mc
        T[..., 2:, 0] = self.bt
        T[..., 2:, 1] = 0.0
        T[..., 2:, 2:] = self.Bt
        return T

    def eigenvalues(self, dde: LinearDDE) -> np.ndarray:
        """The eigenvalues of every :math:`T` of a flat batch, shape (m, N + 1).

        From the similar upper Hessenberg matrices by the QR iteration
        (:func:`~delaystab.spectrum.hqrkernels.hessenberg_eigenvalues`; their
        order is not LAPACK's); a matrix on which it does not converge is solved
        by :func:`numpy.linalg.eigvals` (the reference).
        """
        a0, a1, mc = self.second_row(dde)
        first = np.empty((dde.size, self.size))
        first[:, 0] = a1
        first[:, 1] = a0
        np.matmul(mc, self.hQ, out=first[:, 2:])
        ev = hessenberg_eigenvalues(first, self.hbeta, self.hB)
        bad = np.flatnonzero(np.isnan(ev[:, 0]))
        if bad.size:
            ev[bad] = np.linalg.eigvals(self.assemble(dde[bad]))
        return ev


def _hyperplane_basis(phi0: np.ndarray) -> np.ndarray:
    """Orthonormal basis (N, N-1) of the orthogonal complement of ``phi0``."""
    n = phi0.size
    # Householder reflector mapping e_1 to phi0/|phi0|: its other columns span the
    # complement exactly and orthonormally.
    v = phi0 / np.linalg.norm(phi0)
    w = v.copy()
    w[0] += np.copysign(1.0, v[0])
    w /= np.linalg.norm(w)
    H = np.eye(n) - 2.0 * np.outer(w, w)
    return H[:, 1:]


@lru_cache(maxsize=64)
def _reduced(delays: tuple[float, ...], modes: int) -> ReducedOperator:
    op = galerkin_operator(delays, modes)
    Q = _hyperplane_basis(op.phi0)
    Bt = Q.T @ op.B @ Q
    bt = Q.T @ (op.B @ op.g)
    e = op.phi_tau @ op.g
    de = op.dphi_tau @ op.g
    u = op.phi_tau @ Q
    du = op.dphi_tau @ Q
    fixed = np.linalg.eigvals(Bt)
    fixed = fixed[np.argsort(-fixed.real, kind="stable")]
    # the Hessenberg reduction of [[0, 0], [bt, Bt]] leaves its first row and
    # column alone: Q_h^T bt = beta e_1, Q_h^T Bt Q_h upper Hessenberg
    start = np.zeros((Bt.shape[0] + 1,) * 2)
    start[1:, 0], start[1:, 1:] = bt, Bt
    H, Qh = hessenberg(start, calc_q=True)
    hQ, hB = np.ascontiguousarray(Qh[1:, 1:]), np.triu(H[1:, 1:], -1)
    arrs = (Q, Bt, bt, e, de, u, du, u @ Bt, du @ Bt, u @ bt, du @ bt, fixed, hQ)
    for arr in (*arrs, hB):
        arr.setflags(write=False)
    return ReducedOperator(op, *arrs, float(H[1, 0]), hB)


def reduced_operator(delays, modes: int = DEFAULT_MODES) -> ReducedOperator:
    """The cached reduced operator for ``delays`` and ``modes``."""
    op = galerkin_operator(delays, modes)  # validates modes and delays
    return _reduced(op.delays, op.modes)


def reduced_eigenvalues(dde: LinearDDE, modes: int = DEFAULT_MODES) -> np.ndarray:
    """All :math:`2N` Galerkin eigenvalues, from :math:`T` and :math:`\\tilde B`.

    The same set as :func:`delaystab.spectrum.galerkin.galerkin_eigenvalues` (sorted by
    decreasing real part, shape batch + (2N,)), computed from the
    :math:`(N+1) \\times (N+1)` matrices :math:`T` plus the shared eigenvalues of
    :math:`\\tilde B`. For tests and diagnostics; :func:`rightmost_reduced` only keeps
    the few rightmost ones.
    """
    red = reduced_operator(dde.delays, modes)
    flat = dde.ravel()
    out = np.empty((flat.size, 2 * red.modes), dtype=complex)
    for start in range(0, flat.size, CHUNK):
        part = flat[start : start + CHUNK]
        ev = np.linalg.eigvals(red.assemble(part))
        ev = np.concatenate(
            [ev, np.broadcast_to(red.fixed, (part.size, red.modes - 1))], axis=-1
        )
        order = np.argsort(-ev.real, axis=-1, kind="stable")
        out[start : start + part.size] = np.take_along_axis(ev, order, axis=-1)
    return out.reshape((*dde.shape, 2 * red.modes))


def galerkin_candidates(dde: LinearDDE, red: ReducedOperator, k: int) -> np.ndarray:
    """The ``k`` rightmost Galerkin eigenvalues with Im ≥ 0 of a (flat) batch.

    The same selection as the reference path (:func:`delaystab.spectrum.rightmost`
    on the eigenvalues of :math:`L`): the union of the eigenvalues of :math:`T` and
    the shared eigenvalues of :math:`\\tilde B`, decreasing real part, NaN padded.
    The eigenvalues of :math:`T` come from the QR iteration on the similar
    Hessenberg matrices (:meth:`ReducedOperator.eigenvalues`), the selection from
    :func:`select_candidates`. :func:`delaystab.spectrum.reference.
    galerkin_candidates` (LAPACK and numpy) agrees to rounding
    (``tests/unit/spectrum/test_hqrkernels.py``).
    """
    return select_candidates(red.eigenvalues(dde), red, k)


def select_candidates(ev: np.ndarray, red: ReducedOperator, k: int) -> np.ndarray:
    """The ``k`` rightmost of the eigenvalues ``ev`` of :math:`T` (Im ≥ 0) merged
    with the shared eigenvalues of :math:`\\tilde B` (:func:`fixed_top`), in the
    kernels of :mod:`~delaystab.spectrum.selectkernels`; the numpy form is
    :func:`delaystab.spectrum.reference.select_candidates` (identical results)."""
    return merge_top(upper_top(ev, k), fixed_top(red, k), k)


@lru_cache(maxsize=256)
def fixed_top(red: ReducedOperator, k: int) -> np.ndarray:
    """The ``k`` rightmost eigenvalues of :math:`\\tilde B` with Im ≥ 0 (NaN
    padded), as the selection kernels take them; the same for every batch."""
    top = upper_top(red.fixed[None, :], k)[0]
    top.setflags(write=False)
    return top


def polish_candidates(part: LinearDDE, gal: np.ndarray, k: int, rtol: float):
    """Lazy Newton polish of the candidates ``gal`` (m, ncand) of a flat chunk,
    and the choice of the rightmost root.

    The rules are :func:`polish_lazy`'s. For ``k = 1`` the polish and the choice
    run in :func:`~delaystab.spectrum.selectkernels.polish_select`, and only the
    points with a possible root cluster go through :func:`polish_lazy` (which
    applies the cluster rules); for ``k > 1`` :func:`polish_lazy` runs everywhere.
    Returns ``(roots, residual, root, flagged)``.
    """
    if k != 1:
        return polish_lazy(part, gal, k, rtol)
    best, residual, root, flagged, cluster = polish_select(
        np.ascontiguousarray(gal, dtype=complex),
        *kernel_arrays(part),
        float(rtol),
        1e-13,
        60,
        FLOOR_ULPS,
    )
    rows = np.flatnonzero(cluster)
    if rows.size:
        again = polish_lazy(part[rows], gal[rows], 1, rtol)
        best[rows], residual[rows], root[rows], flagged[rows] = (
            again[0][:, 0],
            *again[1:],
        )
    return best[:, None], residual, root, flagged


def polish_lazy(part: LinearDDE, gal: np.ndarray, k: int, rtol: float):
    """Lazy Newton polish of the candidates ``gal`` (m, ncand), in numpy.

    The first candidate is polished everywhere. Another candidate ``j`` is polished
    only where it could still be chosen: the first one did not survive, or the
    polished root it could reach (within ``rtol * (1 + |λ_j|)`` of ``λ_j``, the
    validity test) could lie to the right of the first one's. With ``k > 1`` all
    candidates are polished (their roots are reported). Then
    :func:`~delaystab.spectrum.roots.choose_rightmost` and
    :func:`~delaystab.spectrum.roots.resolve_clusters` decide. What
    :func:`polish_candidates` runs for ``k > 1`` and for possible clusters, and,
    applied to every point, its reference.
    """
    pol_root = np.full(gal.shape, np.nan + 0j)
    pol_res = np.full(gal.shape, np.inf)
    pol_conv = np.zeros(gal.shape, bool)
    done = np.zeros(gal.shape, bool)
    finite = np.isfinite(gal)

    def run(rows: np.ndarray, cols: np.ndarray) -> None:
        if rows.size == 0:
            return
        pr = newton_polish_flat(part[rows], gal[rows, cols])
        pol_root[rows, cols] = pr.root
        pol_res[rows, cols] = pr.residual
        pol_conv[rows, cols] = pr.converged
        done[rows, cols] = True

    if k > 1:
        rows, cols = np.nonzero(finite)
        run(rows, cols)
    else:
        rows = np.flatnonzero(finite[:, 0])
        run(rows, np.zeros(rows.size, dtype=int))
        near0 = np.abs(pol_root[:, 0] - gal[:, 0]) <= rtol * (1.0 + np.abs(gal[:, 0]))
        valid0 = done[:, 0] & pol_conv[:, 0] & near0 & finite[:, 0]
        first = np.where(valid0, pol_root[:, 0].real, -np.inf)
        reach = gal.real + rtol * (1.0 + np.abs(gal))
        need = finite & (reach > first[:, None])
        need[:, 0] = False
        rows, cols = np.nonzero(need)
        run(rows, cols)
    args = (gal, pol_root, pol_res, pol_conv, done, k, rtol)
    return resolve_clusters(part, *args, choose_rightmost(*args))


def rightmost_reduced(
    dde: LinearDDE,
    modes: int = DEFAULT_MODES,
    *,
    k: int = 1,
    polish: bool = True,
    candidates: int = 4,
    rtol: float = 1e-2,
) -> RightmostResult:
    """Rightmost roots of every equation of a batch, from the reduced matrices.

    Same parameters, result and semantics as the reference
    :func:`delaystab.spectrum.rightmost.rightmost` (``method="eig"``): the Galerkin
    eigenvalues are the same (those of :math:`T` plus the shared ones of
    :math:`\\tilde B`, see the module docstring), the same ``candidates`` rightmost
    ones with Im ≥ 0 are Newton-polished on the exact :math:`\\Delta` by the same
    iteration, and the same rule picks the root and sets ``flagged``. Candidates
    that cannot be chosen are not polished.

    Returns
    -------
    RightmostResult
    """
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k!r}")
    ncand = max(k, candidates) if polish else k
    red = reduced_operator(dde.delays, modes)
    essential = dde.essential_abscissa()
    flat = dde.ravel()
    m = flat.size
    gal = np.empty((m, k), dtype=complex)
    roots = np.empty((m, k), dtype=complex)
    residual = np.empty(m)
    root = np.empty(m, dtype=complex)
    flagged = np.zeros(m, dtype=bool)
    for start in range(0, m, CHUNK):
        part = flat if m <= CHUNK else flat[start : start + CHUNK]
        sl = slice(start, start + part.size)
        g = galerkin_candidates(part, red, ncand)
        gal[sl] = g[:, :k]
        if not polish:
            roots[sl] = g[:, :k]
            residual[sl] = np.nan
            root[sl] = g[:, 0]
            continue
        roots[sl], residual[sl], root[sl], flagged[sl] = polish_candidates(
            part, g, k, rtol
        )
    shape = dde.shape
    return RightmostResult(
        gal.reshape((*shape, k)),
        roots.reshape((*shape, k)),
        residual.reshape(shape),
        root.reshape(shape),
        flagged.reshape(shape),
        essential,
        modes,
    )


def rightmost_fast(*args, **kwargs) -> RightmostResult:
    """Deprecated name of :func:`rightmost_reduced` (``method="reduced"``; the
    ``"fast"`` method is the tracking engine of :mod:`delaystab.spectrum.track`)."""
    warnings.warn(
        "delaystab.spectrum.reduced.rightmost_fast is deprecated: it is "
        "rightmost_reduced (method='reduced'); method='fast' is the tracking engine",
        DeprecationWarning,
        stacklevel=2,
    )
    return rightmost_reduced(*args, **kwargs)
