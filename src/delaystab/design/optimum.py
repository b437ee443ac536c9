"""Optimal exoskeleton gains: the smallest spectral abscissa, found and verified.

α(K_pe, K_de) is nonsmooth: at an optimum several roots share the rightmost real
part. :func:`optimal_gains` compares

* the best point of a margin map (α on a grid over the stable set's bounding box,
  or the map the area-map job already computed);
* the exact multiple-root points of :mod:`~delaystab.design.multiple`: triple
  real roots and, in the first quadrant, double real roots on the edges;
* a local nonsmooth search (a pattern search on the verified α,
  :func:`~delaystab.design.verify.verified_abscissa`, from the best of those),
  whose end point's active set of roots is then solved exactly
  (:func:`~delaystab.design.multiple.refine`),

and reports the best, with the kind of optimum it is. The reported α is checked
by :func:`~delaystab.design.verify.certify` and is never below what the Galerkin
paths find at the reported gains. :func:`optimal_gains_system` runs the same
search on a vector system with a PD gain plane
(:class:`~delaystab.design.structure.SystemPlane`).
"""

from __future__ import annotations

import numpy as np

from ..geometry.outline import padded_window
from ..geometry.regions import StableRegion, exoskeleton_region, stable_region
from ..model.models import BodyConstants
from ..model.system import DelaySystem
from ..spectrum.planemap import margin_map
from ..spectrum.system import DEFAULT_NODES
from .multiple import (
    ActiveSet,
    Candidate,
    active_set,
    edge_double_roots,
    kind_name,
    refine,
    triple_roots,
)
from .results import Optimum
from .structure import DesignPlane, SystemPlane, exo_plane, system_plane
from .valley import follow_real_pair, follow_valley

__all__ = [
    "optimal_gains",
    "optimal_gains_system",
    "pattern_search",
    "pattern_searches",
]

#: A search has converged when its stencil's half-width is below this relative to
#: the gains (its end is then solved exactly by the active set found there).
_CONVERGED = 1e-5


def pattern_search(f, x0, f0, step, lower, upper, *, points: int, rounds: int):
    """Minimize ``f`` (vectorized over points) by a shrinking stencil search.

    Each round evaluates a ``points`` × ``points`` stencil of half-width ``step``
    around the best point (clipped to the bounds); it moves to a better point,
    and the stencil shrinks by 3 when the best point is inside it (or nothing is
    better). Derivative-free, so kinks of α do not stall it the way they stall a
    gradient method. Returns the best point and value.
    """
    xs, fs = pattern_searches(
        f, [x0], [f0], step, lower, upper, points=points, rounds=rounds
    )
    return xs[0], fs[0]


def pattern_searches(
    f, x0s, f0s, step, lower, upper, *, points: int, rounds: int, worse=None
):
    """:func:`pattern_search` from several starts at once, in lockstep.

    Every search follows its own rule as if run alone; each round evaluates the
    stencils of all searches not yet converged in one call of ``f`` (one batch
    for the engine). ``step`` is (2,) or one row per start; a start whose step
    is 0 in one coordinate searches along the line of the other (a stencil of
    ``points`` points: a search along an edge of the window). Returns the best
    points (n, 2) and values (n,).

    ``worse(u, v, t)``, optional, is a cheap integer score that grows where
    ``f(u, v) > t`` (e.g. a count of roots right of ``t``): a round only needs
    the points better than the search's best value, so a stencil point scoring
    higher than the search's own centre (whose value is that best) at the same
    ``t`` is not evaluated. A boolean test (True: surely worse) is the score 0/1;
    one that fails at the centre excludes nothing there, nor does a negative
    (undetermined) score at the centre.
    """
    x = np.array(x0s, float).reshape(-1, 2)
    fx = np.array(f0s, float).reshape(-1)
    h = np.broadcast_to(np.asarray(step, float), x.shape).copy()
    offs = np.linspace(-1.0, 1.0, points)
    grid_u, grid_v = (a.ravel() for a in np.meshgrid(offs, offs, indexing="ij"))
    zero_line = np.zeros(points)
    active = np.ones(x.shape[0], bool)
    # fx[s] is f at x[s] once the search has moved or evaluated its centre (a
    # start's value may come from elsewhere, e.g. the margin map): its centre's
    # stencil point (offset 0, the middle one) is then not evaluated again
    known = np.zeros(x.shape[0], bool)
    middle = (points * points) // 2
    for _ in range(rounds):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        # every stencil at once: a line of ``points`` along an edge (a step 0
        # in the other coordinate), else the square; clipped to the bounds
        shapes = [
            (offs, zero_line, True)
            if h[s, 1] == 0.0
            else (zero_line, offs, True)
            if h[s, 0] == 0.0
            else (grid_u, grid_v, False)
            for s in idx
        ]
        du, dv, lines = zip(*shapes, strict=True)
        sizes = [d.size for d in du]
        each = np.repeat(idx, sizes)
        us = np.clip(x[each, 0] + np.concatenate(du) * h[each, 0], lower[0], upper[0])
        vs = np.clip(x[each, 1] + np.concatenate(dv) * h[each, 1], lower[1], upper[1])
        vals = np.full(us.size, np.inf)
        todo = np.ones(us.size, bool)
        if worse is not None:
            # one call: the stencils, then their centres, at the searches' best
            thr = np.repeat(fx[idx], sizes)
            cu = np.concatenate([us, x[idx, 0]])
            cv = np.concatenate([vs, x[idx, 1]])
            score = np.asarray(worse(cu, cv, np.concatenate([thr, fx[idx]])), int)
            centre = np.repeat(score[us.size :], sizes)
            todo = (centre < 0) | (score[: us.size] <= centre)
        starts = np.cumsum([0, *sizes[:-1]])
        centres = starts + np.where(lines, points // 2, middle)
        again = known[idx]
        vals[centres[again]] = fx[idx[again]]
        todo[centres[again]] = False
        if todo.any():
            vals[todo] = np.asarray(f(us[todo], vs[todo]))
        known[idx] = True  # each centre is now f there, or the search moves
        for s, at, size, line in zip(idx, starts, sizes, lines, strict=True):
            v = vals[at : at + size]
            i = int(np.argmin(v))
            if line:
                border = i in (0, points - 1)
            else:
                border = i // points in (0, points - 1) or i % points in (0, points - 1)
            if v[i] < fx[s]:
                x[s] = us[at + i], vs[at + i]
                fx[s] = v[i]
                if not border:
                    h[s] = h[s] / 3.0
            else:
                h[s] = h[s] / 3.0
            if np.all(h[s] <= _CONVERGED * (1.0 + np.abs(x[s]))):
                active[s] = False
    return x, fx


def _bounds(window: str) -> tuple[np.ndarray, np.ndarray]:
    lo = 0.0 if window == "first-quadrant" else -np.inf
    return np.array([lo, lo]), np.array([np.inf, np.inf])


def _fixed(kpe: float, kde: float, window: str) -> tuple[str, ...]:
    if window != "first-quadrant":
        return ()
    return tuple(n for n, v in (("Kpe", kpe), ("Kde", kde)) if v == 0.0)


def _start_axes(region: StableRegion, window, grid):
    """The axes of a ``grid`` × ``grid`` map over the stable set's padded
    bounding box."""
    box = region.frame if region.empty else region.bbox
    x0, x1, y0, y1 = padded_window(box, nonnegative=window == "first-quadrant")
    return np.linspace(x0, x1, grid), np.linspace(y0, y1, grid)


def _start_map(plane, region: StableRegion, window, grid, modes):
    """α on a ``grid`` × ``grid`` map over the stable set's padded bounding box."""
    kpe, kde = _start_axes(region, window, grid)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    return kpe, kde, plane.abscissa(P, D, modes)


def _start_map_system(plane: SystemPlane, region: StableRegion, window, grid, nodes):
    """:func:`_start_map` of a vector system by the certified tracking of
    :func:`~delaystab.spectrum.planemap.margin_map` (+inf where not verified)."""
    kpe, kde = _start_axes(region, window, grid)
    x, y = plane.axes.to_model(kpe, kde)
    m = margin_map(plane.system, x, y, nodes)
    alpha = np.where(m.verified, m.result.spectral_abscissa, np.inf)
    return kpe, kde, alpha


def _local_minima(alpha: np.ndarray, n: int) -> list[tuple[int, int]]:
    """Up to ``n`` grid points no larger than their 8 neighbours, lowest first."""
    a = np.where(np.isfinite(alpha), alpha, np.inf)
    pad = np.pad(a, 1, constant_values=np.inf)
    rows, cols = a.shape
    is_min = np.isfinite(a)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                is_min &= a <= pad[1 + di : 1 + di + rows, 1 + dj : 1 + dj + cols]
    idx = np.argwhere(is_min)
    idx = idx[np.argsort(a[is_min], kind="stable")][:n]
    if idx.size == 0:
        idx = np.array([np.unravel_index(int(np.argmin(a)), a.shape)])
    return [(int(i), int(j)) for i, j in idx]


def _searched(plane: DesignPlane, kpe, kde, alpha, window, modes, rounds, starts):
    """Pattern searches from the best local minima of the map, and the exact
    multiple-root points their ends lead to."""
    lower, upper = _bounds(window)
    step = np.array([np.ptp(kpe), np.ptp(kde)]) / max(len(kpe) - 1, 1)

    def f(u, v):
        return plane.abscissa(u, v, modes)

    starts_ij = _local_minima(alpha, starts)
    x0s = [(kpe[i], kde[j]) for i, j in starts_ij]
    f0s = [alpha[i, j] for i, j in starts_ij]
    steps = [step] * len(x0s)
    if window == "first-quadrant" and kpe[0] == 0.0 and kde[0] == 0.0:
        # and along each edge from its best map point: an optimum on an edge
        # (one gain 0) is often reached by no search through the interior
        a = np.where(np.isfinite(alpha), alpha, np.inf)
        n, m = int(np.argmin(a[:, 0])), int(np.argmin(a[0, :]))
        for x0, f0, d in (
            ((kpe[n], 0.0), a[n, 0], (step[0], 0.0)),  # K_de = 0, along K_pe
            ((0.0, kde[m]), a[0, m], (0.0, step[1])),  # K_pe = 0, along K_de
        ):
            if np.isfinite(f0):
                x0s.append(x0)
                f0s.append(f0)
                steps.append(np.array(d))
    xs, fxs = pattern_searches(
        f,
        x0s,
        f0s,
        np.array(steps),
        lower,
        upper,
        points=5,
        rounds=rounds,
        worse=plane.worse(modes),
    )
    out = []
    for x, fx in zip(xs, fxs, strict=True):
        out.append(("search", float(x[0]), float(x[1]), float(fx), None))
        out += [
            ("exact", c.Kpe, c.Kde, c.sigma, c)
            for c in _exact_near(plane, x, fx, window, modes)
        ]
    return out


def _exact_near(plane: DesignPlane, x, fx, window, modes) -> list[Candidate]:
    """Square active sets at a searched point, solved; a set one condition short
    is a valley, followed to its end (:func:`.valley.follow_valley`)."""
    if not np.isfinite(fx):
        return []
    roots = plane.roots(x[0], x[1], modes)
    fixed = _fixed(float(x[0]), float(x[1]), window)
    out, tried = [], set()
    for tol in (1e-6, 1e-4, 1e-3, 1e-2):
        s, sigma, omegas = active_set(roots, fx, tol * (1 + abs(fx)), 1e-2, fixed)
        if s in tried:
            continue
        tried.add(s)
        if s.square:
            c = refine(plane, float(x[0]), float(x[1]), s, sigma, omegas)
        else:
            c = refine(
                plane, float(x[0]), float(x[1]), s, sigma, omegas, fix_sigma=True
            )
            if c is not None and s == ActiveSet(1, (1,)):
                c = follow_real_pair(plane, c, window, modes)
            elif c is not None:
                c = follow_valley(plane, s, c, window, modes)
        if c is not None:
            out.append(c)
    return out


def _usable(c: Candidate, window: str) -> bool:
    """Finite gains inside the window."""
    if not (np.isfinite(c.Kpe) and np.isfinite(c.Kde)):
        return False
    return window == "plane" or (c.Kpe >= 0.0 and c.Kde >= 0.0)


def optimal_gains(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    *,
    window: str = "first-quadrant",
    constants: BodyConstants | None = None,
    modes: int,
    grid: int,
    rounds: int,
    starts: int = 3,
    start_map: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    region: StableRegion | None = None,
) -> Optimum:
    """Exoskeleton gains of the smallest spectral abscissa (fastest decay).

    Parameters
    ----------
    Kpb_bar, Kdb_bar, tau_b, tau_e : float
        The wearer's reflex gains and delay, the device's delay (s).
    window : {"first-quadrant", "plane"}
        Gains K_pe, K_de ≥ 0 (the paper's domain) or the whole plane.
    constants : BodyConstants, optional
    modes : int
        Galerkin order N of the rightmost-root engine.
    grid : int
        Points per axis of the starting margin map (ignored with ``start_map``).
    rounds : int
        Largest number of rounds of each pattern search.
    starts : int
        Pattern searches start from this many local minima of the map.
    start_map : (Kpe, Kde, alpha), optional
        A margin map already computed (axes and α of shape (len(Kpe), len(Kde))).
    region : StableRegion, optional
        The exact stable set in ``window``, if already computed (sets the map's
        window and the range of the multiple-root scans).

    Returns
    -------
    Optimum
    """
    plane = exo_plane(Kpb_bar, Kdb_bar, tau_b, tau_e, constants)
    if start_map is None:
        if region is None:
            region = exoskeleton_region(
                Kpb_bar, Kdb_bar, tau_b, tau_e, window=window, constants=constants
            )
        start_map = _start_map(plane, region, window, grid, modes)
    return _optimize(plane, start_map, window, modes, rounds, starts)


def optimal_gains_system(
    system: DelaySystem,
    *,
    window: str = "first-quadrant",
    grid: int,
    rounds: int,
    starts: int = 3,
    start_map: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    region: StableRegion | None = None,
    nodes: int = DEFAULT_NODES,
) -> Optimum:
    """:func:`optimal_gains` for any vector system with a PD gain plane.

    The same algorithm on the :class:`~delaystab.design.structure.SystemPlane` of
    ``system`` (its plane gains, e.g. :math:`(K_{pe}, K_{de})` of the built-in
    models, are the searched gains; its plane delay is τ_e): the start map by
    :func:`~delaystab.spectrum.planemap.margin_map` over the exact stable set's
    window (:func:`~delaystab.geometry.regions.stable_region`), the rightmost
    roots by :func:`~delaystab.spectrum.system.rightmost_system` with ``nodes``
    collocation intervals, the certificate by the count on det Δ.

    Raises
    ------
    ValueError
        If the system is a batch, has no plane or its plane is not a PD plane.
    """
    plane = system_plane(system)
    if start_map is None:
        if region is None:
            region = stable_region(plane.system, None, window=window, axes=plane.axes)
        start_map = _start_map_system(plane, region, window, grid, nodes)
    return _optimize(plane, start_map, window, nodes, rounds, starts)


def _optimize(plane: DesignPlane, start_map, window, modes, rounds, starts) -> Optimum:
    """The candidates of :func:`optimal_gains` from a start map, and the best."""
    kpe, kde, alpha = (np.asarray(a, float) for a in start_map)
    lo = float(np.nanmin(np.where(np.isfinite(alpha), alpha, np.nan))) - 5.0
    exact = (*triple_roots(plane, lo, 2.0), *edge_double_roots(plane, lo, 2.0))
    i, j = np.unravel_index(int(np.argmin(alpha)), alpha.shape)
    points = [("map", float(kpe[i]), float(kde[j]), float(alpha[i, j]), None)]
    points += [("exact", c.Kpe, c.Kde, c.sigma, c) for c in exact]
    points += _searched(plane, kpe, kde, alpha, window, modes, rounds, starts)
    # exact solves may land outside the window (or fail to finite gains)
    points = [p for p in points if p[4] is None or _usable(p[4], window)]
    return _best(plane, _without_duplicates(points), window, modes)


def _without_duplicates(points: list) -> list:
    """The candidates without a map or search point that an exact solve also
    found (same gains to 1e-12): the exact one says what kind of point it is."""
    exact = np.array([(p[1], p[2]) for p in points if p[0] == "exact"]).reshape(-1, 2)

    def found(p) -> bool:
        tol = 1e-12 * (1.0 + np.abs(np.array(p[1:3])))
        return bool(np.any(np.all(np.abs(exact - p[1:3]) <= tol, axis=1)))

    return [p for p in points if p[0] == "exact" or not found(p)]


def _best(plane: DesignPlane, points, window: str, modes: int) -> Optimum:
    """The candidate of smallest certified α.

    Candidates are ranked by the verified α, an exact multiple root by its σ
    (the engines may neither resolve nor verify its cluster) unless the engines
    see a root clearly right of it (it is not the rightmost there). They are
    certified lazily in that order until the best certified α is no larger than
    the next rank; certification only raises α (:func:`.verify.certify`).
    """
    u = np.array([p[1] for p in points])
    v = np.array([p[2] for p in points])
    alpha = plane.abscissa(u, v, modes)
    rank = []
    for (what, _, _, sigma, _), a in zip(points, alpha, strict=True):
        tol = 1e-3 * (1 + abs(sigma))  # a cluster is resolved to ~(ε·scale)^(1/3)
        if what == "exact":
            rank.append(np.inf if np.isfinite(a) and a > sigma + tol else sigma)
        else:
            rank.append(a)
    order = np.argsort(rank, kind="stable")
    best = None
    for n, k in enumerate(order):
        what, kpe, kde, sigma, cand = points[k]
        if not np.isfinite(rank[k]):
            break
        a, ver = plane.certify(kpe, kde, sigma if what == "exact" else rank[k], modes)
        if what == "exact" and a > sigma + 1e-3 * (1 + abs(sigma)):
            continue  # another root is the rightmost at these gains
        if ver.margin is not None and (best is None or a < best[0]):
            best = (a, kpe, kde, ver, cand)
        nxt = rank[order[n + 1]] if n + 1 < len(order) else np.inf
        if best is not None and best[0] <= nxt:
            break
    if best is None:  # nothing certified: the best map point, as it is
        kpe, kde = points[0][1], points[0][2]
        a, ver = plane.certify(kpe, kde, float(alpha[0]), modes)
        best = (a, kpe, kde, ver, None)
    a, kpe, kde, ver, cand = best
    return _optimum(plane, kpe, kde, a, ver, cand, window, modes, len(points))


def _optimum(plane, kpe, kde, alpha, ver, cand, window, modes, n) -> Optimum:
    if cand is not None:
        return Optimum(
            kpe, kde, alpha, cand.kind, ver, window, cand.residual, cand.roots, n
        )
    roots = plane.roots(kpe, kde, modes)
    s, _, _ = active_set(
        roots,
        alpha,
        1e-6 * (1 + abs(alpha)),
        1e-2,
        _fixed(kpe, kde, window),
    )
    kind = kind_name(s) + " (local search)"
    roots = tuple(
        complex(z)
        for z in roots
        if np.isfinite(z) and z.real >= alpha - 1e-6 * (1 + abs(alpha))
    )
    return Optimum(kpe, kde, alpha, kind, ver, window, float("nan"), roots, n)
