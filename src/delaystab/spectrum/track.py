r"""The tracking engine: rightmost roots along a grid, certified without eigensolves.

Neighbouring points of a gain grid have nearly the same spectrum. For every point
the two rightmost eigenvalues of the reduced Galerkin matrix :math:`T`
(:mod:`~delaystab.spectrum.reduced`) are followed by Newton's method on its
characteristic polynomial :math:`p = \det(\lambda I - T)`
(:mod:`~delaystab.spectrum.charpoly`), started from the neighbour's, and two exact
integer certificates decide whether they can stand in for the eigensolve:

* a Routh–Hurwitz count on :math:`p(\lambda)` mapped from the disk
  :math:`|\lambda| < R` shows that all :math:`N + 1` eigenvalues of :math:`T` lie
  in it;
* a Routh–Hurwitz count on :math:`p(\sigma + \mu)` shows that right of
  :math:`\sigma = \alpha - \mathrm{rtol}\,(1 + R)` there are no eigenvalues but the
  tracked ones, :math:`\alpha` the real part of the polished rightmost root.

Then every Galerkin eigenvalue that the reference selection could still choose
(a candidate counts only if :math:`\mathrm{Re}\,\lambda_G + \mathrm{rtol}\,(1 +
|\lambda_G|) > \alpha`, and :math:`|\lambda_G| \le R`) is known: the tracked ones,
plus the eigenvalues of :math:`\tilde B` that every matrix shares. They go through
the same Newton polish on the exact :math:`\Delta` and the same selection
(:func:`~delaystab.spectrum.reduced.polish_candidates`), so the result is the
reference's. Points that fail a certificate, or whose top candidate is spurious
(``flagged``: the reference then polishes candidates the tracking does not know),
are computed by the reduced eigensolve; so is everything that is not a batch of at
least :data:`MIN_POINTS` equations.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model.dde import LinearDDE
from .charpoly import charpoly, poly_basis
from .galerkin import CHUNK, DEFAULT_MODES
from .polykernels import band_certificate, track_sweep
from .reduced import fixed_top, polish_candidates, rightmost_reduced
from .roots import RightmostResult, top_upper
from .selectkernels import merge_top

__all__ = ["MIN_POINTS", "TRACKED", "rightmost_track"]

#: Smaller batches go straight to the reduced eigensolve.
MIN_POINTS = 64

#: How many of the rightmost eigenvalues of T (one per conjugate pair) are tracked.
TRACKED = 4


def _eig_top(red, part: LinearDDE, k: int) -> np.ndarray:
    """The ``k`` rightmost upper-half eigenvalues of T (NaN padded), from the
    reduced path's eigensolve (:meth:`~.reduced.ReducedOperator.eigenvalues`)."""
    return top_upper(red.eigenvalues(part), k)


def _radius(red, ev: np.ndarray) -> float:
    """A disk radius for the certificates: 1.25 times the largest modulus of the
    eigenvalues ``ev`` of T at the first point and of B̃, plus 1 (each point
    proves that all of its eigenvalues lie inside)."""
    top = max(float(np.max(np.abs(ev))), float(np.max(np.abs(red.fixed))))
    return 1.25 * top + 1.0


def _candidates(tracked: np.ndarray, red, ncand: int) -> np.ndarray:
    """The ``ncand`` rightmost of the tracked roots and the shared eigenvalues."""
    return merge_top(tracked, fixed_top(red, ncand), ncand)


def rightmost_track(
    dde: LinearDDE,
    modes: int = DEFAULT_MODES,
    *,
    k: int = 1,
    polish: bool = True,
    candidates: int = 4,
    rtol: float = 1e-2,
) -> RightmostResult:
    """Rightmost roots of a batch by tracking along the grid (see module docstring).

    Same parameters, result and semantics as
    :func:`~delaystab.spectrum.reduced.rightmost_reduced`, to which it hands every
    point it cannot certify (and everything for ``k > 1``, ``polish=False`` or a
    batch of fewer than :data:`MIN_POINTS` equations). The batch's last axis is the
    grid's rows: consecutive points along it, and the starts of consecutive rows,
    should be neighbours. The result's ``certified`` says which points the
    tracking certified (the others went through the reduced eigensolve).
    """
    if k != 1 or not polish or dde.size < MIN_POINTS:
        res = rightmost_reduced(
            dde, modes, k=k, polish=polish, candidates=candidates, rtol=rtol
        )
        return replace(res, certified=np.zeros(dde.shape, dtype=bool))
    ncand = max(k, candidates)
    basis = poly_basis(dde.delays, modes)
    red = basis.reduced
    flat = dde.ravel()
    m = flat.size
    row = dde.shape[-1] if len(dde.shape) >= 2 else m
    pc = charpoly(flat, basis)
    ev0 = red.eigenvalues(flat[:1])
    radius = _radius(red, ev0)
    width = rtol * (1.0 + radius)
    # the sweep certifies a band wider by `slack`: where the polished root lies
    # within `slack` of its Galerkin start (nearly always) no second count is needed
    slack = 1e-6 * (1.0 + radius)
    seeds = np.full((m, TRACKED), np.nan + 0j)
    anchor = np.zeros(m, dtype=bool)
    seeds[0], anchor[0] = top_upper(ev0, TRACKED)[0], True
    tracked, ok, _ = track_sweep(pc, row, seeds, anchor, width + slack, radius)
    # a second sweep restarts from the eigenvalues of T where the first could not
    # certify even from all roots of p (a root within rounding of the band edge)
    lost = np.flatnonzero(~ok)
    exact = np.full((m, ncand), np.nan + 0j)  # eigenvalues known from a solve
    solved = np.zeros(m, dtype=bool)
    if lost.size:
        for start in range(0, lost.size, CHUNK):
            idx = lost[start : start + CHUNK]
            top = _eig_top(red, flat[idx], max(ncand, TRACKED))
            seeds[idx] = top[:, :TRACKED]
            exact[idx] = top[:, :ncand]
        solved[lost] = True
        anchor[lost] = True
        tracked, ok, _ = track_sweep(pc, row, seeds, anchor, width + slack, radius)

    gal = np.full((m, 1), np.nan + 0j)
    roots = np.full((m, 1), np.nan + 0j)
    residual = np.full(m, np.inf)
    root = np.full(m, np.nan + 0j)
    flagged = np.ones(m, dtype=bool)
    good = np.flatnonzero(ok)
    for start in range(0, good.size, CHUNK):
        idx = good[start : start + CHUNK]
        g = _candidates(tracked[idx], red, ncand)
        gal[idx] = g[:, :1]
        roots[idx], residual[idx], root[idx], flagged[idx] = polish_candidates(
            flat[idx], g, 1, rtol
        )
    certified = ok & ~flagged
    recount = certified & (root.real < tracked[:, 0].real - slack)
    sigma = np.where(recount, root.real - width, np.nan)
    certified &= ~recount | band_certificate(pc, tracked, sigma)
    rest = np.flatnonzero(~certified)
    unsolved = rest[~solved[rest]]
    for start in range(0, unsolved.size, CHUNK):
        idx = unsolved[start : start + CHUNK]
        exact[idx] = _eig_top(red, flat[idx], ncand)
    for start in range(0, rest.size, CHUNK):
        idx = rest[start : start + CHUNK]
        g = _candidates(exact[idx], red, ncand)  # = the reduced path's
        gal[idx] = g[:, :1]
        roots[idx], residual[idx], root[idx], flagged[idx] = polish_candidates(
            flat[idx], g, 1, rtol
        )
    shape = dde.shape
    return RightmostResult(
        gal.reshape((*shape, 1)),
        roots.reshape((*shape, 1)),
        residual.reshape(shape),
        root.reshape(shape),
        flagged.reshape(shape),
        dde.essential_abscissa(),
        modes,
        certified.reshape(shape),
    )
