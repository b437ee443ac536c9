"""The result type of a rightmost-root computation and the one rule that picks it.

Both engines of :func:`~delaystab.spectrum.rightmost.rightmost` (the reference
``"eig"`` path and the reduced ``"fast"`` path) hand their Newton-polished Galerkin
candidates to :func:`choose_rightmost` and then to :func:`resolve_clusters`, so
"which root is reported and when is it flagged" is written once.

Near a multiple root the Galerkin eigenvalues of a cluster of close exact roots
are perturbed by about the cluster's own size (a triple root spreads rounding
errors to their cube root), so Newton from each of them can land on the same
member twice and miss another one, possibly the rightmost. :func:`resolve_clusters`
notices that (fewer distinct polished roots near the reported one than Galerkin
eigenvalues there) and looks for the missing members by deflated Newton.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.dde import LinearDDE
from .characteristic import deflated_newton

__all__ = [
    "SAME_ROOT",
    "RightmostResult",
    "choose_rightmost",
    "resolve_clusters",
    "top_upper",
    "upper_half",
]

#: Two roots closer than ``SAME_ROOT * (1 + |λ|)`` count as one member of a
#: cluster: the margin within which :func:`delaystab.spectrum.missed_roots` does
#: not call a root missed.
SAME_ROOT = 1e-6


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
        all), or a cluster of Galerkin eigenvalues around the reported root could
        not be matched with as many distinct exact roots (:func:`resolve_clusters`):
        the reported root is the best surviving candidate, to be confirmed by
        :func:`delaystab.spectrum.rootcount.count_roots_right_of`.
    essential : float ndarray, batch
        Upper bound of the essential spectrum (``-inf`` for retarded equations).
    modes : int
        Galerkin order N.
    certified : bool ndarray, batch, or None
        Where the tracking engine (``method="fast"``,
        :func:`~delaystab.spectrum.track.rightmost_track`) certified the root
        without an eigensolve; ``None`` from the engines that do not track.
    """

    galerkin: np.ndarray
    roots: np.ndarray
    residual: np.ndarray
    root: np.ndarray
    flagged: np.ndarray
    essential: np.ndarray
    modes: int
    certified: np.ndarray | None = field(default=None, repr=False)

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
    valid = _valid(gal, pol_root, pol_conv, done, rtol)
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


def _valid(gal, pol_root, pol_conv, done, rtol) -> np.ndarray:
    """Polished, converged, and within ``rtol * (1 + |λ_G|)`` of its start."""
    near = np.abs(pol_root - gal) <= rtol * (1.0 + np.abs(gal))
    return done & pol_conv & near & np.isfinite(gal)


def _with_conjugates(z: np.ndarray, same: np.ndarray) -> np.ndarray:
    """``z`` and, for entries off the real axis by more than ``same``, their
    conjugates (NaN otherwise): every member of a conjugate-symmetric set."""
    real = np.abs(z.imag) <= same[..., None]
    return np.concatenate([z, np.where(real, np.nan + 0j, z.conj())], axis=-1)


def _distinct(z: np.ndarray, same: np.ndarray) -> np.ndarray:
    """Per row, how many finite entries of ``z`` differ by more than ``same``."""
    d = np.abs(z[..., :, None] - z[..., None, :])
    earlier = np.tril(np.ones(d.shape[-2:], bool), -1)
    dup = np.any((d <= same[..., None, None]) & earlier, axis=-1)
    return np.sum(np.isfinite(z) & ~dup, axis=-1)


def _members(gal: np.ndarray, root: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """The Galerkin eigenvalues (both members of each pair) within ``radius`` of
    ``root``, NaN elsewhere; shape rows + (2m,)."""
    both = np.concatenate([gal, np.where(gal.imag != 0, gal.conj(), np.nan)], axis=-1)
    inside = np.abs(both - root[..., None]) <= radius[..., None]
    return np.where(inside, both, np.nan + 0j)


def resolve_clusters(
    dde: LinearDDE,
    gal: np.ndarray,
    pol_root: np.ndarray,
    pol_res: np.ndarray,
    pol_conv: np.ndarray,
    done: np.ndarray | bool,
    k: int,
    rtol: float,
    chosen: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""Report the rightmost member of a cluster of roots, or flag the equation.

    The *cluster* of the reported root :math:`\lambda^*` is the set of Galerkin
    candidates (both members of each conjugate pair) within
    :math:`r = ` ``rtol`` :math:`\cdot (1 + |\lambda^*|)` of it, the radius of
    the validity test of :func:`choose_rightmost`. Where it holds more members than
    there are distinct valid polished roots in it (two roots are distinct when
    farther apart than :data:`SAME_ROOT` :math:`\cdot (1 + |\lambda^*|)`), a
    member was missed: from every member, Newton's method on :math:`\Delta`
    deflated by the roots found (:func:`~delaystab.spectrum.characteristic.
    deflated_newton`) looks for another root in the cluster, one new root per
    round, until the counts match or no start finds one. The new roots join the
    candidates and :func:`choose_rightmost` picks again; where the counts still
    differ the equation is ``flagged``. Only these few equations cost anything
    beyond a comparison of the candidates.

    Parameters
    ----------
    dde : LinearDDE
        The equations (batch shape = ``gal.shape[:-1]``).
    gal, pol_root, pol_res, pol_conv, done, k, rtol
        As for :func:`choose_rightmost`.
    chosen : tuple
        What :func:`choose_rightmost` returned for these arguments.

    Returns
    -------
    roots_sorted, residual, root, flagged
        ``chosen``, updated where a cluster was resolved or flagged.
    """
    m = gal.shape[-1]
    g = gal.reshape(-1, m)
    rt = chosen[2].reshape(-1)
    radius = rtol * (1.0 + np.abs(rt))
    # cheap screen: another candidate (or the conjugate of one) near the root
    dx = (g.real - rt.real[:, None]) ** 2
    r2 = (radius**2)[:, None]
    d = dx + (g.imag - rt.imag[:, None]) ** 2 <= r2
    dc = (dx + (g.imag + rt.imag[:, None]) ** 2 <= r2) & (g.imag != 0)
    rows = np.flatnonzero(np.count_nonzero(d, axis=-1) + np.count_nonzero(dc, -1) >= 2)
    if rows.size == 0:  # the common case: nothing else near the reported root
        return chosen

    def sub(a: np.ndarray) -> np.ndarray:
        return np.broadcast_to(a, gal.shape).reshape(-1, m)[rows]

    members = _members(g[rows], rt[rows], radius[rows])
    n_members = np.sum(np.isfinite(members), axis=-1)
    valid = _valid(g[rows], sub(pol_root), sub(pol_conv), sub(done), rtol)
    same = SAME_ROOT * (1.0 + np.abs(rt[rows]))
    found = np.where(valid, sub(pol_root), np.nan + 0j)
    found = np.where(found.imag < 0, found.conj(), found)
    near = np.abs(found - rt[rows, None]) <= radius[rows, None]
    found = _with_conjugates(np.where(near, found, np.nan + 0j), same)
    short = valid.any(axis=-1) & (n_members > _distinct(found, same))
    if not short.any():
        return chosen
    new, new_res, missing = _deflate(
        dde.ravel()[rows[short]],
        members[short],
        found[short],
        rt[rows[short]],
        radius[rows[short]],
        same[short],
        n_members[short],
    )
    # the new roots join the candidates of their equations; pick again
    has = np.isfinite(new)
    aug = [sub(a)[short] for a in (gal, pol_root, pol_res, pol_conv, done)]
    for i, extra in enumerate((new, new, new_res, has, has)):
        aug[i] = np.concatenate([aug[i], extra], axis=-1)
    rs, res, rt_new, _ = choose_rightmost(*aug, k, rtol)
    roots_sorted, residual, root, flagged = (np.array(a) for a in chosen)
    rows = rows[short]
    roots_sorted.reshape(-1, roots_sorted.shape[-1])[rows] = rs
    residual.reshape(-1)[rows] = res
    root.reshape(-1)[rows] = rt_new
    flagged.reshape(-1)[rows] |= missing
    return roots_sorted, residual, root, flagged


def _deflate(sub, starts, found, centre, radius, same, n_members):
    """Deflated-Newton rounds for the rows of a short cluster (see
    :func:`resolve_clusters`): the new roots (Im ≥ 0, NaN padded), their
    residuals, and whether members are still missing."""
    rounds = int(n_members.max())
    new = np.full((centre.size, rounds), np.nan + 0j)
    new_res = np.full(new.shape, np.inf)
    active = np.ones(centre.size, bool)
    for r in range(rounds):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        pr = deflated_newton(sub[idx], starts[idx], found[idx])
        z = np.where(pr.root.imag < 0, pr.root.conj(), pr.root)
        dist = np.abs(found[idx][:, None, :] - z[..., None])
        fresh = (
            pr.converged
            & (np.abs(z - centre[idx, None]) <= 2.0 * radius[idx, None])
            & ~np.any(dist <= same[idx, None, None], axis=-1)
        )
        score = np.where(fresh, z.real, -np.inf)
        best = np.argmax(score, axis=-1)
        got = np.isfinite(np.take_along_axis(score, best[:, None], -1)[:, 0])
        pick = np.take_along_axis(z, best[:, None], -1)[:, 0]
        pres = np.take_along_axis(pr.residual, best[:, None], -1)[:, 0]
        hit = idx[got]
        new[hit, r] = pick[got]
        new_res[hit, r] = pres[got]
        add = _with_conjugates(pick[got, None], same[hit])
        found = np.concatenate([found, np.full((found.shape[0], 2), np.nan + 0j)], -1)
        found[hit, -2:] = add
        active[idx[~got]] = False
        active[hit] = n_members[hit] > _distinct(found[hit], same[hit])
    missing = n_members > _distinct(found, same)
    return new, new_res, missing
