"""Rightmost characteristic roots of a batch of DDEs: Galerkin, then exact.

The pipeline per chunk of equations is

1. assemble the Galerkin matrices :math:`L` (eq. 16) by broadcasting,
2. one stacked eigenvalue call,
3. Newton-polish the few rightmost Galerkin eigenvalues on the exact characteristic
   function :math:`\\Delta`,
4. keep, per equation, the rightmost polished root whose Newton iteration converged
   near its Galerkin start; flag the equation where the rightmost Galerkin eigenvalue
   did not survive (a spurious root, Kandala et al. 2020) or polishing failed.

Step 2 has two interchangeable implementations (``rightmost(..., method=...)``):
``"eig"``, the reference, takes the eigenvalues of the full :math:`2N \\times 2N`
matrices; ``"fast"`` (the default, :mod:`delaystab.fastroots`) gets the same
eigenvalues from :math:`(N+1) \\times (N+1)` matrices plus :math:`N - 1` eigenvalues
that all matrices of the same delays share, and polishes only the candidates that
can still be chosen.

For neutral equations the essential spectrum (:meth:`LinearDDE.essential_abscissa`)
also bounds the spectral abscissa: with :math:`|A| \\ge 1` the equation is reported
unstable whatever the truncated matrix says.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .characteristic import newton_polish
from .dde import LinearDDE
from .galerkin import DEFAULT_MODES, galerkin_operator

__all__ = [
    "METHODS",
    "RightmostResult",
    "galerkin_eigenvalues",
    "missed_roots",
    "rightmost",
    "rightmost_loop",
]

#: Equations per stacked eigenvalue call; bounds memory to a few tens of MB.
CHUNK = 2048

#: Values of the ``method`` keyword of :func:`rightmost`.
METHODS = ("fast", "eig")


def galerkin_eigenvalues(dde: LinearDDE, modes: int = DEFAULT_MODES) -> np.ndarray:
    """All eigenvalues of the Galerkin matrices, sorted by decreasing real part.

    Returns shape ``dde.shape + (2N,)``. The batch is processed in chunks of
    :data:`CHUNK` equations with one stacked :func:`numpy.linalg.eigvals` each.
    """
    op = galerkin_operator(dde.delays, modes)
    flat = dde.ravel()
    out = np.empty((flat.size, op.size), dtype=complex)
    buf = None
    for start in range(0, flat.size, CHUNK):
        part = flat[start : start + CHUNK]
        if buf is None or buf.shape[0] != part.size:
            buf = np.empty((part.size, op.size, op.size))
        ev = np.linalg.eigvals(op.assemble(part, out=buf))
        order = np.argsort(-ev.real, axis=-1, kind="stable")
        out[start : start + part.size] = np.take_along_axis(ev, order, axis=-1)
    return out.reshape((*dde.shape, op.size))


def _upper_half(ev: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` rightmost eigenvalues with Im ≥ 0 (one per conjugate pair).

    ``ev`` is sorted by decreasing real part along the last axis. Where fewer than
    ``k`` exist the tail is NaN.
    """
    keep = ev.imag >= 0
    # stable sort: kept entries first, in their (descending real) order
    order = np.argsort(~keep, axis=-1, kind="stable")
    sel = np.take_along_axis(ev, order, axis=-1)[..., :k]
    nkeep = keep.sum(axis=-1)[..., None]
    return np.where(np.arange(k) < nkeep, sel, np.nan + 0j)


@dataclass(frozen=True, eq=False)
class RightmostResult:
    """Rightmost roots of a batch of equations.

    Attributes
    ----------
    galerkin : complex ndarray, batch + (k,)
        The ``k`` rightmost Galerkin eigenvalues (Im ≥ 0), decreasing real part.
    roots : complex ndarray, batch + (k,)
        The exact roots they polish to (NaN where polishing failed); without
        polishing, a copy of ``galerkin``.
    residual : float ndarray, batch
        :math:`|\\Delta|` at the reported rightmost root.
    root : complex ndarray, batch
        The rightmost exact root found (Im ≥ 0).
    flagged : bool ndarray, batch
        The rightmost Galerkin eigenvalue was spurious (polished far away or not at
        all): the reported root is the best surviving candidate, to be confirmed by
        :func:`delaystab.characteristic.count_roots_right_of`.
    essential : float ndarray, batch
        Upper bound of the essential spectrum (``-inf`` for retarded equations).
    modes : int
        Galerkin order N.
    """

    galerkin: np.ndarray
    roots: np.ndarray
    residual: np.ndarray
    root: np.ndarray
    flagged: np.ndarray
    essential: np.ndarray
    modes: int

    @property
    def spectral_abscissa(self) -> np.ndarray:
        """Re of the rightmost root, or the essential bound when that is larger."""
        return np.maximum(self.root.real, self.essential)

    @property
    def frequency(self) -> np.ndarray:
        """|Im| of the rightmost root in rad/s."""
        return np.abs(self.root.imag)

    @property
    def stable(self) -> np.ndarray:
        """Asymptotic stability: spectral abscissa < 0."""
        return self.spectral_abscissa < 0


def rightmost(
    dde: LinearDDE,
    modes: int = DEFAULT_MODES,
    *,
    k: int = 1,
    polish: bool = True,
    candidates: int = 4,
    rtol: float = 1e-2,
    method: str = "fast",
) -> RightmostResult:
    """Rightmost characteristic roots of every equation of a batch.

    Parameters
    ----------
    dde : LinearDDE
        A batch of equations sharing their delays.
    modes : int
        Galerkin order N (basis functions per state).
    k : int
        How many rightmost roots (one per conjugate pair) to return in ``roots``.
    polish : bool
        Newton-polish on the exact characteristic function.
    candidates : int
        How many rightmost Galerkin eigenvalues are polished to find the rightmost
        exact root when the first is spurious (at least ``k``).
    rtol : float
        A polished root farther than ``rtol * (1 + |λ_G|)`` from its Galerkin start
        ``λ_G`` counts as a different root (the start was spurious).
    method : {"fast", "eig"}
        How the Galerkin eigenvalues are computed. ``"eig"`` is the reference: one
        stacked :func:`numpy.linalg.eigvals` on the full :math:`2N \\times 2N`
        matrices :math:`L`. ``"fast"`` (default) gets the same eigenvalues from the
        :math:`(N+1) \\times (N+1)` matrices of :mod:`delaystab.fastroots` plus the
        :math:`N-1` eigenvalues every :math:`L` of the same delays shares, and
        polishes only the candidates that can still be chosen; the result has the
        same semantics (same root, ``flagged``, residual).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "fast":
        from .fastroots import rightmost_fast

        return rightmost_fast(
            dde, modes, k=k, polish=polish, candidates=candidates, rtol=rtol
        )
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k!r}")
    ncand = max(k, candidates) if polish else k
    ev = galerkin_eigenvalues(dde, modes)
    gal = _upper_half(ev, ncand)
    essential = dde.essential_abscissa()
    if not polish:
        top = gal[..., 0]
        return RightmostResult(
            gal[..., :k],
            gal[..., :k].copy(),
            np.full(dde.shape, np.nan),
            top,
            np.zeros(dde.shape, bool),
            essential,
            modes,
        )
    pol = newton_polish(dde, np.nan_to_num(gal, nan=0.0))
    near = np.abs(pol.root - gal) <= rtol * (1.0 + np.abs(gal))
    valid = pol.converged & near & np.isfinite(gal)
    roots = np.where(valid, pol.root, np.nan + 0j)
    # Im >= 0 representative of each polished root
    roots = np.where(roots.imag < 0, roots.conj(), roots)
    score = np.where(valid, roots.real, -np.inf)
    best = np.argmax(score, axis=-1)[..., None]
    root = np.take_along_axis(roots, best, axis=-1)[..., 0]
    residual = np.take_along_axis(pol.residual, best, axis=-1)[..., 0]
    flagged = ~valid[..., 0]
    none = ~np.any(valid, axis=-1)
    root = np.where(none, gal[..., 0], root)
    residual = np.where(none, np.inf, residual)
    order = np.argsort(-np.where(valid, roots.real, -np.inf), axis=-1, kind="stable")
    roots_sorted = np.take_along_axis(roots, order, axis=-1)[..., :k]
    return RightmostResult(
        gal[..., :k], roots_sorted, residual, root, flagged, essential, modes
    )


def rightmost_loop(dde: LinearDDE, modes: int = DEFAULT_MODES) -> np.ndarray:
    """Reference: the rightmost Galerkin eigenvalue, one equation at a time.

    A plain per-point loop (assemble, :func:`numpy.linalg.eigvals`, take the
    eigenvalue of largest real part with Im ≥ 0); kept as the slow but obviously
    right reference for tests and benchmarks.
    """
    flat = dde.ravel()
    op = galerkin_operator(dde.delays, modes)
    out = np.empty(flat.size, dtype=complex)
    for i in range(flat.size):
        ev = np.linalg.eigvals(op.assemble(flat[i]))
        ev = ev[ev.imag >= 0]
        out[i] = ev[np.argmax(ev.real)]
    return out.reshape(dde.shape)


def missed_roots(
    dde: LinearDDE, result: RightmostResult, mask=None, *, margin: float = 1e-6
) -> np.ndarray:
    """Exact roots to the right of each reported rightmost root (argument principle).

    For every equation where ``mask`` is true (default: where ``result.flagged``),
    count the roots of :math:`\\Delta` with real part above
    :math:`\\alpha + \\delta`, :math:`\\alpha` the reported spectral abscissa and
    :math:`\\delta` = ``margin`` · (1 + |α|), with
    :func:`~delaystab.characteristic.count_roots_right_of` on the shifted equation
    (:meth:`LinearDDE.shifted`), which needs no Galerkin matrix. 0 confirms the
    reported root as the rightmost; a positive count means a root was missed;
    -1 means the count is undetermined (a root on the line). Unchecked
    equations get 0.
    """
    from .characteristic import count_roots_right_of

    mask = result.flagged if mask is None else np.asarray(mask, bool)
    alpha = result.spectral_abscissa
    out = np.zeros(dde.shape, dtype=int)
    check = mask & np.isfinite(alpha)
    out[mask & ~np.isfinite(alpha)] = -1
    if np.any(check):
        sub = dde[check] if dde.shape else dde
        a = alpha[check]
        out[check] = count_roots_right_of(sub.shifted(a + margin * (1 + np.abs(a))))
    return out
