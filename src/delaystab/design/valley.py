"""Following a valley of α: a tie of rightmost roots one condition short of square.

Where two branches of roots tie for rightmost in the interior (a real root and a
pair, two pairs), the tie is a curve in the gain plane along which α is smooth;
a local search stalls in such a valley. Parameterized by the common real part
σ (for a fixed σ the tie is a square system in the ω_j and the gains), the curve
is followed towards smaller σ while the tied roots stay the rightmost and the
gains stay in the window; the end, bisected, is where a further root joins the
tie or the curve meets an edge: a square active set, solved exactly.
"""

from __future__ import annotations

import numpy as np

from ..spectrum.rightmost import rightmost
from .multiple import ActiveSet, Candidate, active_set, refine
from .structure import ExoPlane
from .verify import verified_abscissa

__all__ = ["follow_valley"]


def _ok(plane, c: Candidate | None, window: str, modes: int) -> bool:
    """On the curve, in the window, and the tie is the rightmost."""
    if c is None or (window == "first-quadrant" and (c.Kpe < 0 or c.Kde < 0)):
        return False
    a = float(verified_abscissa(plane.model(c.Kpe, c.Kde), modes))
    return a <= c.sigma + 1e-7 * (1 + abs(c.sigma))


def follow_valley(
    plane: ExoPlane,
    s: ActiveSet,
    start: Candidate,
    window: str,
    modes: int,
    *,
    steps: int = 24,
) -> Candidate | None:
    """The end of the valley of active set ``s`` below ``start`` (σ decreasing),
    solved as the square active set found there; ``None`` if it cannot be."""
    good, d = start, 1e-3 * (1 + abs(start.sigma))
    bad_sigma = None
    for _ in range(steps):  # doubling steps down the valley
        c = _at(plane, s, good, good.sigma - d)
        if _ok(plane, c, window, modes):
            good, d = c, 2.0 * d
        else:
            bad_sigma = good.sigma - d
            break
    if bad_sigma is None:
        return None
    for _ in range(40):  # bisect its end in σ (the exact solve finishes it)
        mid = 0.5 * (good.sigma + bad_sigma)
        c = _at(plane, s, good, mid)
        if _ok(plane, c, window, modes):
            good = c
        else:
            bad_sigma = mid
        if good.sigma - bad_sigma <= 1e-7 * (1 + abs(good.sigma)):
            break
    return _close(plane, good, window, modes)


def _at(plane, s: ActiveSet, prev: Candidate, sigma: float) -> Candidate | None:
    omegas = [z.imag for z in prev.roots if z.imag > 0]
    return refine(plane, prev.Kpe, prev.Kde, s, sigma, omegas, fix_sigma=True)


def _close(plane, end: Candidate, window: str, modes: int) -> Candidate | None:
    """The square active set at the end of a valley, solved from there."""
    r = rightmost(plane.model(end.Kpe, end.Kde), modes, k=6, candidates=8)
    fixed = ()
    if window == "first-quadrant":
        tol = 1e-4 * max(abs(end.Kpe), abs(end.Kde), 1.0)
        fixed = tuple(
            n for n, v in (("Kpe", end.Kpe), ("Kde", end.Kde)) if abs(v) <= tol
        )
    for t in (1e-6, 1e-5, 1e-4, 1e-3):
        s, sigma, omegas = active_set(
            np.asarray(r.roots), end.sigma, t * (1 + abs(end.sigma)), 1e-2, fixed
        )
        if s.square:
            c = refine(plane, end.Kpe, end.Kde, s, sigma, omegas)
            if c is not None:
                return c
    return end
