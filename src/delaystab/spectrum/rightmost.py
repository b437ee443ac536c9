"""Rightmost characteristic roots of a batch of DDEs: Galerkin, then exact.

The pipeline per chunk of equations is

1. assemble the Galerkin matrices :math:`L` (eq. 16) by broadcasting,
2. one stacked eigenvalue call,
3. Newton-polish the few rightmost Galerkin eigenvalues on the exact characteristic
   function :math:`\\Delta` (the iteration of
   :func:`~delaystab.spectrum.characteristic.newton_polish`, compiled),
4. keep, per equation, the rightmost polished root whose Newton iteration converged
   near its Galerkin start; flag the equation where the rightmost Galerkin eigenvalue
   did not survive (a spurious root, Kandala et al. 2020) or polishing failed.

Steps 1-2 have three interchangeable implementations (``rightmost(...,
method=...)``), named by the engine that runs: ``"eig"``, the reference, takes the
eigenvalues of the full :math:`2N \\times 2N` matrices; ``"reduced"``
(:func:`~delaystab.spectrum.reduced.rightmost_reduced`) gets the same eigenvalues
from :math:`(N+1) \\times (N+1)` matrices plus :math:`N - 1` eigenvalues that all
matrices of the same delays share, and polishes only the candidates that can still
be chosen; ``"fast"`` (the default) is the tracking engine
(:func:`~delaystab.spectrum.track.rightmost_track`), which follows the rightmost
eigenvalues along the grid and certifies them, and hands every point it cannot
certify to the reduced engine.

For neutral equations the essential spectrum (:meth:`LinearDDE.essential_abscissa`)
also bounds the spectral abscissa: with :math:`|A| \\ge 1` the equation is reported
unstable whatever the truncated matrix says.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE
from .characteristic import newton_polish_flat
from .galerkin import DEFAULT_MODES, galerkin_eigenvalues
from .reduced import rightmost_reduced
from .reference import rightmost_loop
from .rootcount import count_roots_right_of
from .roots import RightmostResult, choose_rightmost, resolve_clusters, upper_half
from .track import rightmost_track

__all__ = [
    "METHODS",
    "RightmostResult",
    "Verification",
    "galerkin_eigenvalues",
    "missed_roots",
    "rightmost",
    "rightmost_loop",
    "verify",
]

#: Values of the ``method`` keyword of :func:`rightmost`: the tracking engine
#: (default), the reduced eigensolve, the reference.
METHODS = ("fast", "reduced", "eig")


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
    method : {"fast", "reduced", "eig"}
        How the Galerkin eigenvalues are found. ``"eig"`` is the reference: one
        stacked :func:`numpy.linalg.eigvals` on the full :math:`2N \\times 2N`
        matrices :math:`L`. ``"reduced"`` gets the same eigenvalues from the
        :math:`(N+1) \\times (N+1)` matrices of :mod:`delaystab.spectrum.reduced`
        plus the :math:`N-1` eigenvalues every :math:`L` of the same delays shares,
        and polishes only the candidates that can still be chosen. ``"fast"``
        (default, :mod:`delaystab.spectrum.track`) follows the rightmost eigenvalues
        along the batch (a grid's rows) by Newton's method on the characteristic
        polynomial of the reduced matrix, certifies them with Routh–Hurwitz counts,
        and uses the reduced eigensolve wherever a certificate fails. All three
        have the same semantics (same root, ``flagged``, residual).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "fast":
        return rightmost_track(
            dde, modes, k=k, polish=polish, candidates=candidates, rtol=rtol
        )
    if method == "reduced":
        return rightmost_reduced(
            dde, modes, k=k, polish=polish, candidates=candidates, rtol=rtol
        )
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k!r}")
    ncand = max(k, candidates) if polish else k
    ev = galerkin_eigenvalues(dde, modes)
    gal = upper_half(ev, ncand)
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
    root, res, conv = _polish_each(dde, np.nan_to_num(gal, nan=0.0))
    args = (gal, root, res, conv, True, k, rtol)
    roots_sorted, residual, root, flagged = resolve_clusters(
        dde, *args, choose_rightmost(*args)
    )
    return RightmostResult(
        gal[..., :k], roots_sorted, residual, root, flagged, essential, modes
    )


def _polish_each(dde: LinearDDE, starts: np.ndarray):
    """Newton on Δ from every start (shape ``dde.shape + (c,)``): the iteration of
    :func:`~delaystab.spectrum.characteristic.newton_polish`, run start by start
    in its compiled form (:func:`~delaystab.spectrum.characteristic.
    newton_polish_flat`), so that a start that does not converge costs its own
    iterations only. Returns the roots, residuals and convergence flags."""
    flat = dde.ravel()
    c = starts.shape[-1]
    pr = newton_polish_flat(flat[np.repeat(np.arange(flat.size), c)], starts.ravel())
    shape = starts.shape
    return (
        pr.root.reshape(shape),
        pr.residual.reshape(shape),
        pr.converged.reshape(shape),
    )


def missed_roots(
    dde: LinearDDE, result: RightmostResult, mask=None, *, margin: float = 1e-6
) -> np.ndarray:
    """Exact roots to the right of each reported rightmost root (argument principle).

    For every equation where ``mask`` is true (default: where ``result.flagged``),
    count the roots of :math:`\\Delta` with real part above
    :math:`\\alpha + \\delta`, :math:`\\alpha` the reported spectral abscissa and
    :math:`\\delta` = ``margin`` · (1 + |α|), with
    :func:`~delaystab.spectrum.rootcount.count_roots_right_of` on the shifted equation
    (:meth:`LinearDDE.shifted`), which needs no Galerkin matrix. 0 confirms the
    reported root as the rightmost; a positive count means a root was missed;
    -1 means the count is undetermined (a root on the line). Unchecked
    equations get 0.
    """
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


@dataclass(frozen=True, eq=False)
class Verification:
    """What the argument principle confirms about a batch of rightmost roots.

    Attributes
    ----------
    unstable_roots : int ndarray
        Number of roots of :math:`\\Delta` with Re λ > 0 (-1: undetermined, a root
        within rounding of the imaginary axis, or an essential spectrum reaching it).
    missed : int ndarray
        Roots right of the reported spectral abscissa plus a margin
        (:func:`missed_roots`; -1: undetermined).
    verified : bool ndarray
        The reported root is a root (small residual), none lies to its right, and
        the stability verdict agrees with the count at Re λ = 0. Unstable by the
        essential spectrum (an :math:`|A| \\ge 1` neutral equation) counts as
        verified.
    """

    unstable_roots: np.ndarray
    missed: np.ndarray
    verified: np.ndarray


def verify(
    dde: LinearDDE, result: RightmostResult, *, margin: float = 1e-6
) -> Verification:
    """Check every reported rightmost root with the argument principle.

    Independent of the Galerkin matrices: the roots of the exact
    :math:`\\Delta` are counted right of Re λ = 0 (the verdict) and right of the
    reported spectral abscissa plus ``margin`` (1 + |α|) (nothing missed).
    """
    everywhere = np.ones(dde.shape, dtype=bool)
    missed = missed_roots(dde, result, everywhere, margin=margin)
    unstable = count_roots_right_of(dde, 0.0)
    essential = np.asarray(result.essential) >= 0
    residual_ok = np.isfinite(result.residual) & (result.residual < 1e-6)
    agrees = (unstable >= 0) & ((unstable == 0) == np.asarray(result.stable))
    verified = (missed == 0) & residual_ok & agrees
    verified = verified | (essential & ~np.asarray(result.stable))
    return Verification(unstable, missed, verified)
