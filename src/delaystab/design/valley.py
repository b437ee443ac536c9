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

from .multiple import ActiveSet, Candidate, active_set, refine
from .structure import DesignPlane

__all__ = ["follow_real_pair", "follow_valley"]


def _ok(plane, c: Candidate | None, window: str, modes: int) -> bool:
    """On the curve, in the window, and the tie is the rightmost."""
    if c is None or (window == "first-quadrant" and (c.Kpe < 0 or c.Kde < 0)):
        return False
    a = float(plane.abscissa(c.Kpe, c.Kde, modes))
    return a <= c.sigma + 1e-7 * (1 + abs(c.sigma))


def follow_valley(
    plane: DesignPlane,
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
    # bisect its end in σ: first coarsely, as the exact solve of the square set
    # found there finishes it; on to 1e-7 only where that solve fails
    for rel in _END_TOLERANCES:
        for _ in range(40):
            if good.sigma - bad_sigma <= rel * (1 + abs(good.sigma)):
                break
            mid = 0.5 * (good.sigma + bad_sigma)
            c = _at(plane, s, good, mid)
            if _ok(plane, c, window, modes):
                good = c
            else:
                bad_sigma = mid
        end = _close(plane, good, window, modes)
        if end is not good:
            return end
    return good


#: The bracket of a valley's end is narrowed to these relative widths in turn,
#: until the square active set there can be solved.
_END_TOLERANCES = (1e-4, 1e-7)


def _at(plane, s: ActiveSet, prev: Candidate, sigma: float) -> Candidate | None:
    omegas = [z.imag for z in prev.roots if z.imag > 0]
    return refine(plane, prev.Kpe, prev.Kde, s, sigma, omegas, fix_sigma=True)


def _close(plane, end: Candidate, window: str, modes: int) -> Candidate | None:
    """The square active set at the end of a valley, solved from there."""
    roots = plane.roots(end.Kpe, end.Kde, modes)
    fixed = ()
    if window == "first-quadrant":
        tol = 1e-4 * max(abs(end.Kpe), abs(end.Kde), 1.0)
        fixed = tuple(
            n for n, v in (("Kpe", end.Kpe), ("Kde", end.Kde)) if abs(v) <= tol
        )
    for t in (1e-6, 1e-5, 1e-4, 1e-3):
        s, sigma, omegas = active_set(
            roots, end.sigma, t * (1 + abs(end.sigma)), 1e-2, fixed
        )
        if s.square:
            c = refine(plane, end.Kpe, end.Kde, s, sigma, omegas)
            if c is not None:
                return c
    return end


def real_pair_minimum(plane: DesignPlane, sigma: float, omega: float):
    r"""The lowest point of a real + pair valley: a fold of its σ-parameterization.

    Along the tie, :math:`F(\sigma, \omega) = \mathrm{Re}\,G(\sigma + i\omega)
    - G(\sigma) = 0` (:func:`.kernels.real_pair_trace`); σ, which is α on the valley, is
    smallest where the curve's tangent is vertical in σ,
    :math:`\partial F/\partial\omega = -\mathrm{Im}\,G'(\sigma + i\omega) = 0`:
    a square system in (σ, ω), where the continuation in ω breaks down. Newton's
    method with the Jacobian

    .. math::

        \begin{pmatrix}
        \mathrm{Re}\,G'(\lambda) - G'(\sigma) & -\mathrm{Im}\,G'(\lambda) \\
        \mathrm{Im}\,G''(\lambda) & \mathrm{Re}\,G''(\lambda)
        \end{pmatrix}, \qquad \lambda = \sigma + i\omega,

    from a point of the valley near it. Returns (σ, ω, K_pe, K_de, residual) with
    the residual max |Δ| of both roots at those gains (1/s²), or ``None`` if it
    does not converge (relative step 1e-12) to ω > 0.
    """
    with np.errstate(all="ignore"):
        return _real_pair_minimum(plane, float(sigma), float(omega))


def _real_pair_minimum(plane: DesignPlane, sg: float, w: float):
    for _ in range(40):
        g0 = plane.G(sg, 1).real
        g = plane.G(complex(sg, w), 2)
        F = np.array([g[0].real - g0[0], g[1].imag])
        J = np.array([[g[1].real - g0[1], -g[1].imag], [g[2].imag, g[2].real]])
        if not (np.all(np.isfinite(F)) and np.all(np.isfinite(J))):
            return None
        try:
            step = np.linalg.solve(J, F)
        except np.linalg.LinAlgError:
            return None
        sg, w = sg - float(step[0]), w - float(step[1])
        if w <= 0.0:
            return None
        if np.all(np.abs(step) <= 1e-12 * (1.0 + np.abs([sg, w]))):
            break
    else:
        return None
    g0 = float(plane.G(sg).real[0])
    y = float(plane.G(complex(sg, w)).imag[0]) / w
    kpe, kde = (float(v) for v in plane.axes.to_user(g0 - y * sg, y))
    d = plane.derivatives(kpe, kde, np.array([sg, complex(sg, w)]), 0)[0]
    return sg, w, kpe, kde, float(np.max(np.abs(d)))


def _trace(plane, sigmas, omega, limit: float):
    """Continuation of the real + pair tie over decreasing ``sigmas``: the
    points (σ, ω, K_pe, K_de) found, until Newton fails or the gains exceed
    ``limit`` (:func:`.kernels.real_pair_trace`)."""
    sigmas = np.ascontiguousarray(sigmas, dtype=float)
    n, w, x, y = plane.real_pair_trace(sigmas, float(omega), 30)
    kpe, kde = (np.asarray(a, float) for a in plane.axes.to_user(x[:n], y[:n]))
    over = np.flatnonzero(np.maximum(np.abs(kpe), np.abs(kde)) > limit)
    if over.size:
        n = int(over[0])
    return [
        (float(sigmas[i]), float(w[i]), float(kpe[i]), float(kde[i])) for i in range(n)
    ]


def _status(plane, pts, window: str, modes: int) -> np.ndarray:
    """Per traced tie: 0 rightmost and in the window, 1 not the rightmost,
    2 outside the first quadrant through K_pe < 0, 3 through K_de < 0."""
    if not pts:
        return np.zeros(0, int)
    sg, _, kpe, kde = (np.array(c) for c in zip(*pts, strict=True))
    out = np.zeros(sg.size, int)
    if window == "first-quadrant":
        out[kde < 0] = 3
        out[kpe < 0] = 2
    inside = out == 0
    if inside.any():
        a = plane.abscissa(kpe[inside], kde[inside], modes)
        s = sg[inside]
        out[np.flatnonzero(inside)[a > s + 1e-7 * (1.0 + np.abs(s))]] = 1
    return out


def _minimum(plane, good, window: str, modes: int) -> Candidate | None:
    """:func:`real_pair_minimum` from the last good tie, if it is one: below it,
    in the window, solved to 1e-10 and the rightmost there."""
    m = real_pair_minimum(plane, good[0], good[1])
    if m is None:
        return None
    sg, w, kpe, kde, res = m
    scale = 1.0 + abs(good[0])
    small = res <= 1e-10 * plane.residual_scale
    if not (small and sg <= good[0] + 1e-9 * scale and abs(w - good[1]) < 1.0):
        return None
    c = Candidate(kpe, kde, sg, (complex(sg), complex(sg, w)), _VALLEY_MIN, res)
    return c if _ok(plane, c, window, modes) else None


#: The kind of a valley's lowest point (an optimum with a tie one condition short).
_VALLEY_MIN = "real root + complex pair, valley minimum"


def follow_real_pair(
    plane: DesignPlane,
    start: Candidate,
    window: str,
    modes: int,
    *,
    steps: int = 27,
    refinements: int = 4,
    points: int = 16,
) -> Candidate | None:
    """:func:`follow_valley` for the common valley, a real root tied with a pair
    inside the window, vectorized: the tie is traced by continuation in ω
    (no linear algebra), the traced points are checked in one batch per round,
    and the end is bracketed by ``refinements`` rounds of ``points`` more; an end
    on an edge is then solved as the edge's square tie, any other end as the
    square active set found there."""
    omega = max(z.imag for z in start.roots)
    d = 1e-6 * (1.0 + abs(start.sigma))
    limit = 1e3 * (1.0 + max(abs(start.Kpe), abs(start.Kde)))
    sigmas = start.sigma - d * 2.0 ** np.arange(steps)
    pts = _trace(plane, sigmas, omega, limit)
    st = _status(plane, pts, window, modes)
    good = (start.sigma, omega, start.Kpe, start.Kde)
    # the end is bracketed between the last good tie and ``bad`` (a σ), where the
    # tie is not the rightmost or leaves the window (``why`` 1-3) or where the
    # continuation broke down (``why`` None: the tie changes there, e.g. the
    # pair meets the real axis; it may also leave the window just before)
    if np.any(st):
        k = int(np.flatnonzero(st)[0])
        good = pts[k - 1] if k else good
        bad, why = pts[k][0], int(st[k])
    elif len(pts) < steps:
        good = pts[-1] if pts else good
        bad, why = float(sigmas[len(pts)]), None
    else:
        return None  # no end within the traced range
    for _ in range(refinements):
        grid = np.linspace(good[0], bad, points + 2)[1:-1]
        sub = _trace(plane, grid, good[1], limit)
        ss = _status(plane, sub, window, modes)
        nz = np.flatnonzero(ss)
        if nz.size:
            good = sub[nz[0] - 1] if nz[0] else good
            bad, why = sub[nz[0]][0], int(ss[nz[0]])
        elif len(sub) < grid.size:
            good = sub[-1] if sub else good
            bad = float(grid[len(sub)])
        else:
            good = sub[-1]
    sg, w, kpe, kde = good
    if why in (2, 3):  # the valley leaves the quadrant: the tie on that edge
        edge = ("Kpe",) if why == 2 else ("Kde",)
        c = refine(plane, kpe, kde, ActiveSet(1, (1,), edge), sg, [w])
        if c is not None:
            return c
    if why is None:  # the continuation broke down: often the valley's lowest point
        c = _minimum(plane, good, window, modes)
        if c is not None:
            return c
    end = Candidate(kpe, kde, sg, (complex(sg), complex(sg, w)), start.kind, 0.0)
    return _close(plane, end, window, modes)
