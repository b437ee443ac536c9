"""The result type of a rightmost-root computation and the one rule that picks it.

Both engines of :func:`~delaystab.spectrum.rightmost.rightmost` (the reference
``"eig"`` path and the reduced ``"fast"`` path) hand their Newton-polished Galerkin
candidates to :func:`choose_rightmost`, so "which root is reported and when is it
flagged" is written once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RightmostResult", "choose_rightmost", "top_upper", "upper_half"]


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
        :func:`delaystab.spectrum.rootcount.count_roots_right_of`.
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


def upper_half(ev: np.ndarray, k: int) -> np.ndarray:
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


def top_upper(ev: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` rightmost entries with Im ≥ 0 of unsorted ``ev`` (NaN padded)."""
    key = np.where(ev.imag >= 0, -ev.real, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")[..., :k]
    sel = np.take_along_axis(ev, order, axis=-1)
    ok = np.take_along_axis(key, order, axis=-1) < np.inf
    if sel.shape[-1] < k:
        pad = np.full((*sel.shape[:-1], k - sel.shape[-1]), np.nan + 0j)
        sel = np.concatenate([sel, pad], axis=-1)
        ok = np.concatenate([ok, np.zeros(pad.shape, bool)], axis=-1)
    return np.where(ok, sel, np.nan + 0j)


def choose_rightmost(
    gal: np.ndarray,
    pol_root: np.ndarray,
    pol_res: np.ndarray,
    pol_conv: np.ndarray,
    done: np.ndarray | bool,
    k: int,
    rtol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pick the reported root among Newton-polished Galerkin candidates.

    A candidate :math:`\\lambda_G` is *valid* where it was polished (``done``), the
    iteration converged, and the polished root lies within
    ``rtol * (1 + |λ_G|)`` of it (farther means the start was spurious). The
    reported root is the valid root of largest real part (its Im ≥ 0
    representative); an equation is ``flagged`` where its first (rightmost)
    candidate is not valid; with no valid candidate the first Galerkin eigenvalue
    is reported with an infinite residual.

    Parameters
    ----------
    gal : complex ndarray, batch + (m,)
        Candidates, decreasing real part (NaN padded).
    pol_root, pol_res, pol_conv : ndarray, batch + (m,)
        Polished roots, their residuals and convergence flags.
    done : bool ndarray or bool
        Which candidates were polished; the caller guarantees that the others
        cannot be the rightmost valid root.
    k : int
        How many roots to return in ``roots_sorted``.
    rtol : float
        Relative distance beyond which a polished root counts as another root.

    Returns
    -------
    roots_sorted, residual, root, flagged
        The ``k`` rightmost valid roots (decreasing real part), and per equation the
        residual at the reported root, the root, and the flag.
    """
    near = np.abs(pol_root - gal) <= rtol * (1.0 + np.abs(gal))
    valid = done & pol_conv & near & np.isfinite(gal)
    roots = np.where(valid, pol_root, np.nan + 0j)
    # Im >= 0 representative of each polished root
    roots = np.where(roots.imag < 0, roots.conj(), roots)
    score = np.where(valid, roots.real, -np.inf)
    best = np.argmax(score, axis=-1)[..., None]
    root = np.take_along_axis(roots, best, axis=-1)[..., 0]
    residual = np.take_along_axis(pol_res, best, axis=-1)[..., 0]
    flagged = ~valid[..., 0]
    none = ~np.any(valid, axis=-1)
    root = np.where(none, gal[..., 0], root)
    residual = np.where(none, np.inf, residual)
    order = np.argsort(-score, axis=-1, kind="stable")
    roots_sorted = np.take_along_axis(roots, order, axis=-1)[..., :k]
    return roots_sorted, residual, root, flagged
