"""The witness walk behind :func:`~delaystab.geometry.tau_e_max.tau_e_max`.

Its state (the union of the τ_e gaps on which witness gain points are proven
stable, :class:`_Cover`) and its steps (:class:`Walk`: the exact first-quadrant
stable set at a delay, its most delay-tolerant points, the close of an interval);
see :func:`~delaystab.geometry.tau_e_max.tau_e_max` for the algorithm.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.ops import polylabel

from ..model.models import BodyConstants, assisted_model
from ..model.system import DelaySystem
from .arrangement import count_unstable
from .axes import GainAxes, exoskeleton_scale
from .crossings import CrossingSampler, PlaneCrossingSampler
from .planecurve import check_pd_plane, limit_coupling
from .quadrant import QuadrantCheck, SystemQuadrantCheck
from .regions import (
    coarse_region,
    exoskeleton_model,
    exoskeleton_region,
    stable_region,
)

__all__ = [
    "MAX_STEPS",
    "PATTERN_ROUNDS",
    "SPREAD",
    "STEP_BUDGET",
    "SystemWalk",
    "Walk",
    "exact_quadrant_part",
    "system_quadrant_part",
]

#: After this many steps in a row that neither shrink (the walk is not closing in
#: on an end) nor reach a scan spacing, probes three steps apart decide instead,
#: as the scan delays do in :func:`tau_e_max_scan`: the stable set moves faster
#: than any of its points stays stable.
STEP_BUDGET = 4

#: Most steps of one walk before the scan delays decide (a safety net).
MAX_STEPS = 60

#: Grid size of the candidate witnesses spread over a region (per polygon).
SPREAD = 7

#: Rounds of the pattern search for the most delay-tolerant point of a region.
PATTERN_ROUNDS = 4

#: (p, d) = (K_pe τ_e²/J, K_de τ_e/J) stable for the limit τ_e -> 0, a delayed PD
#: loop on a double integrator, μ² + (p + dμ)e^(-μ) = 0 (checked at each use).
LIMIT_STABLE = ((0.2, 0.6), (0.1, 0.4), (0.15, 0.8), (0.3, 0.9), (0.05, 0.3))


def exact_quadrant_part(Kpb_bar, Kdb_bar, tau_b, tau_e, constants, rtol):
    """The first-quadrant part of the exact stable set in the whole plane (None
    when it has no area). Where the plane's first frame is too thin to sample at
    its chord tolerance (a needle-shaped set), the quadrant's own exact set."""
    args = (Kpb_bar, Kdb_bar, tau_b, tau_e)
    return _exact_part(
        lambda window: exoskeleton_region(
            *args, window=window, constants=constants, rtol=rtol
        )
    )


def system_quadrant_part(system: DelaySystem, axes: GainAxes, rtol: float):
    """:func:`exact_quadrant_part` of the PD plane of one vector system (at its
    own plane delay)."""
    return _exact_part(
        lambda window: stable_region(system, None, window=window, axes=axes, rtol=rtol)
    )


def _exact_part(region_in):
    """:func:`exact_quadrant_part` from ``region_in(window)``, the exact set."""
    try:
        r = region_in("plane")
    except RuntimeError:
        q = region_in("first-quadrant")
        return None if q.empty else q.polygons
    if r.empty:
        return None
    x0, x1, y0, y1 = r.frame
    return _quadrant_part(r.polygons, (x0, y0, x1, y1))


class _Cover:
    """A union of open delay intervals on which a witness is stable."""

    def __init__(self) -> None:
        self.items: list[tuple[float, float, np.ndarray]] = []

    def add(self, a: float, b: float, point: np.ndarray) -> None:
        self.items.append((a, b, point))

    def holds(self, t: float) -> bool:
        return any(a < t < b for a, b, _ in self.items)

    def _component(self, t: float):
        """The items of the connected part of the union that holds ``t``."""
        items = sorted(self.items, key=lambda i: i[0])
        comp: list = []
        end = -np.inf
        for it in items:
            if comp and it[0] > end:  # a gap: close the current part
                if comp[0][0] < t < end:
                    return comp, end
                comp, end = [], -np.inf
            comp.append(it)
            end = max(end, it[1])
        if comp and comp[0][0] < t < end:
            return comp, end
        return [], None

    def edge(self, t: float, sign: int) -> float:
        """The end (``sign`` +1) or start (-1) of the part that holds ``t``;
        ``t`` itself when no witness covers it."""
        comp, end = self._component(t)
        if not comp:
            return t
        return end if sign > 0 else comp[0][0]

    def reaching(self, x: float, sign: int) -> tuple[float, float] | None:
        """The witness stable nearest to ``x`` from below (``sign`` +1: the one
        whose stable gap starting below ``x`` ends last) or from above (-1)."""
        if sign > 0:
            items = [i for i in self.items if i[0] < x]
            best = max(items, key=lambda i: i[1], default=None)
        else:
            items = [i for i in self.items if i[1] > x]
            best = min(items, key=lambda i: i[0], default=None)
        return None if best is None else (float(best[2][0]), float(best[2][1]))


class Walk:
    """Witnesses, exact stable sets and crossing delays of one wearer."""

    def __init__(self, Kpb_bar, Kdb_bar, tau_b, constants, rtol, tau_range, tol, grid):
        self.args = (Kpb_bar, Kdb_bar, tau_b)
        self.constants, self.rtol, self.tol = constants, rtol, tol
        self.lo, self.hi = tau_range
        self.grid = grid
        self.spacing = float(grid[1] - grid[0])
        # R(λ) of the exoskeleton term does not depend on τ_e: any τ_e != τ_b
        base = assisted_model(
            Kpb_bar, Kdb_bar, tau_b, 0.0, 0.0, 2.0 * tau_b + 1.0, constants
        )
        _, _, self.axes = exoskeleton_model(
            Kpb_bar, Kdb_bar, tau_b, 2.0 * tau_b + 1.0, constants
        )
        self.sampler = CrossingSampler(base, 1, self.hi)
        self.quick = QuadrantCheck(
            base, 1, self.axes, self.hi, self._model, sampler=self.sampler
        )
        self.cover = _Cover()
        self.certified = True

    def _model(self, tau_e: float):
        return exoskeleton_model(*self.args, tau_e, self.constants)

    def _exact(self, tau_e: float):
        return exact_quadrant_part(*self.args, tau_e, self.constants, self.rtol)

    def _limit_points(self, t: float) -> np.ndarray:
        """(K_pe, K_de) of :data:`LIMIT_STABLE` at the delay ``t``."""
        J = (self.constants or BodyConstants()).inertia
        pd = np.array(LIMIT_STABLE)
        return np.column_stack([pd[:, 0] * J / t**2, pd[:, 1] * J / t])

    # -- the stable sets
    def part(self, tau_e: float, *, confirm: bool = True):
        """The first-quadrant stable set at ``tau_e`` (None when empty).

        The quadrant's set at the coarse chord tolerance (enough to spread
        witness candidates over; every witness is then checked exactly); with
        ``confirm``, an empty verdict is checked on the set in the whole plane
        intersected with the quadrant (coarse, then exact), which resolves a
        sliver along an edge to the plane polygon's accuracy (the walks' ends
        need it; the scan for later intervals does not).
        """
        dde, term, axes = self._model(tau_e)
        quick = coarse_region(dde, term, axes, "first-quadrant")
        if not quick.is_empty:
            return quick
        if not confirm:
            return None
        try:  # a quick look at the whole plane's set first
            plane = coarse_region(dde, term, axes, "plane")
        except RuntimeError:  # its frame needs too many samples at this tolerance
            plane = None
        part = None if plane is None else _quadrant_part(plane, plane.bounds)
        if part is not None:
            return part
        return self._exact(tau_e)

    def nonempty(self, t: float) -> bool:
        """Whether the set at a scan delay is non-empty (witnesses are added)."""
        if self.cover.holds(t):
            return True
        if self.quick is not None and self.quick.empty(t):
            return False
        part = self.part(t, confirm=False)
        return part is not None and self.seed(part, t, 0) and self.cover.holds(t)

    # -- witnesses
    def certify(self, points: np.ndarray, t: float) -> bool:
        """Add the points found stable at ``t`` (argument principle) with every
        delay gap on which they are stable; whether any was."""
        dde, term, axes = self._model(t)
        ok = count_unstable(dde, term, axes, points[:, 0], points[:, 1]) == 0
        if not ok.any():
            return False
        x, y = self.axes.to_model(points[ok, 0], points[ok, 1])
        for p, gaps in zip(
            points[ok], self.sampler.stable_intervals(x, y, t), strict=True
        ):
            for a, b in gaps:
                self.cover.add(a, b, p)
        return True

    def reach(self, points: np.ndarray, t: float) -> np.ndarray:
        """(n, 2): the gap around ``t`` of each point if it is stable at ``t``."""
        x, y = self.axes.to_model(points[:, 0], points[:, 1])
        out = np.tile([t, t], (len(points), 1)).astype(float)
        for j, gaps in enumerate(self.sampler.stable_intervals(x, y, t)):
            for a, b in gaps:
                if a <= t <= b:
                    out[j] = (a, b)
        return out

    def seed(self, part, t: float, sign: int, refine: bool = True) -> bool:
        """Certify the points of ``part`` (stable at ``t``) that reach farthest
        after ``t`` (``sign`` +1), before it (-1) or both (0); ``refine``: the
        best is improved by a pattern search first."""
        points = _spread(part)
        if not len(points):
            return False
        reach = self.reach(points, t)
        chosen = []
        for s in (+1, -1) if sign == 0 else (sign,):
            key = reach[:, 1] if s > 0 else -reach[:, 0]
            order = np.argsort(-key, kind="stable")[:3]
            if refine:
                best = self._pattern(part, points[order[0]], t, s, key[order[0]])
                chosen.append(best)
            chosen.extend(points[order])
        return self.certify(np.array(chosen), t)

    def _pattern(self, part, point, t, sign, value):
        """A shrinking pattern search inside ``part`` for a point that reaches
        farther than ``point`` (``value``: its reach, negated backwards)."""
        if isinstance(part, _Points) or not np.isfinite(value):
            return point
        x0, y0, x1, y1 = part.bounds
        h = np.array([x1 - x0, y1 - y0]) / 16.0
        offsets = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b])
        for _ in range(PATTERN_ROUNDS):
            trial = point + offsets * h
            trial = trial[shapely.contains_xy(part, trial[:, 0], trial[:, 1])]
            if trial.size:
                r = self.reach(trial, t)
                key = r[:, 1] if sign > 0 else -r[:, 0]
                k = int(np.argmax(key))
                if key[k] > value:
                    point, value = trial[k], key[k]
                    continue
            h = h / 2.0
        return point

    def start(self) -> float | None:
        """A delay at or below ``lo`` at which a witness is certified."""
        t = self.lo
        # one is usually enough (counts at such gains are costly)
        for p in self._limit_points(t):
            if self.certify(p[None, :], t) and self.cover.holds(t):
                return t
        while t >= 1e-7:
            part = self.part(t)
            if part is not None and self.seed(part, t, +1) and self.cover.holds(t):
                return t
            t /= 10.0
        return None

    # -- the walk
    def close(self, t: float, sign: int) -> float | None:
        """The end (``sign`` +1; None: none before ``hi``) or start (-1) of the
        stabilizable interval that holds the covered delay ``t``."""
        u = self.cover.edge(t, sign)
        steps = slow = 0
        last = np.inf
        while True:
            if sign > 0 and u >= self.hi:
                return None
            if sign < 0 and u <= 0.0:
                return 0.0
            part = self.part(u)
            if part is None:
                return u
            grown = self.seed(part, u, sign) and self.cover.holds(u)
            new = self.cover.edge(u, sign) if grown else u
            steps += 1
            step = abs(new - u)
            if not grown or step < self.tol / 100.0:
                new = self._probe(u, sign)  # stalled: look just beyond
                if new is None:
                    return u
            else:
                # steps that do not shrink (no end ahead) and are short of the
                # scan spacing: the set moves faster than its points stay stable
                slow = slow + 1 if step >= 0.5 * last and step < self.spacing else 0
                if slow >= STEP_BUDGET or steps >= MAX_STEPS:
                    return self._scan(new, sign, min(self.spacing, 3.0 * step))
            last = step
            u = new

    def _probe(self, u: float, sign: int) -> float | None:
        """``tol`` beyond a stalled end: the new edge, or None when the set is
        empty there (the end is ``u`` to ``tol``)."""
        m = u + sign * self.tol
        if not (0.0 < m < self.hi) or not self._holds_or_seeds(m, sign):
            return None
        self.certified = False
        return self.cover.edge(m, sign)

    def _scan(self, u: float, sign: int, delta: float) -> float | None:
        """From the covered edge ``u`` on, probes every ``delta`` decide, as the
        scan delays do in :func:`tau_e_max_scan`: the first empty one brackets
        the end with the last non-empty one, bisected to ``tol`` / 100 (a
        non-empty probe moves the bracket to its witnesses' edge)."""
        self.certified = False
        farther = max if sign > 0 else min
        a = u
        while True:
            if sign > 0 and a >= self.hi:
                return None
            if sign < 0 and a <= 0.0:
                return 0.0
            g = min(max(a + sign * delta, 0.0), self.hi)
            if g > 0.0 and self._holds_or_seeds(g, sign, refine=False):
                a = farther(g, self.cover.edge(g, sign))
                continue
            b = g  # non-empty up to a, empty at b
            while abs(b - a) > self.tol / 100.0 and sign * (b - a) > 0:
                m = 0.5 * (a + b)
                if self._holds_or_seeds(m, sign, refine=False):
                    a = farther(m, self.cover.edge(m, sign))
                else:
                    b = m
            if sign * (b - a) > 0:
                return 0.5 * (a + b)
            # a witness covers b after all (a sliver the regions missed): go on

    def _holds_or_seeds(self, t: float, sign: int, refine: bool = True) -> bool:
        """Whether a witness covers ``t`` or the set there has one (added)."""
        if self.cover.holds(t):
            return True
        part = self.part(t)
        return (
            part is not None
            and self.seed(part, t, sign, refine=refine)
            and self.cover.holds(t)
        )


class SystemWalk(Walk):
    """The witness walk on the PD plane of one vector system, over its plane
    delay :math:`\\tau_p`; the gains are the plane's own :math:`(g_1, g_2)`.

    As :class:`Walk` with the root counts on :math:`\\det\\Delta`, the crossing
    delays of :class:`~delaystab.geometry.crossings.PlaneCrossingSampler` and the
    exact sets of :func:`~delaystab.geometry.regions.stable_region` on the system
    and the quick emptiness check of
    :class:`~delaystab.geometry.quadrant.SystemQuadrantCheck`.
    The limit witnesses of :data:`LIMIT_STABLE` are scaled with
    :math:`1/\\kappa` (:func:`~delaystab.geometry.planecurve.limit_coupling`) for
    :math:`J`: as
    :math:`\\tau_p \\to 0` the plane loop at :math:`\\lambda = \\mu/\\tau_p`
    reads :math:`\\mu^2 + \\kappa(g_1\\tau_p^2 + g_2\\tau_p\\mu)e^{-\\mu}
    \\approx 0`. They are only candidates: each is proven by a root count.
    """

    def __init__(self, system: DelaySystem, rtol, tau_range, tol, grid):
        self.system = check_pd_plane(system)
        self.args = ()
        self.constants, self.rtol, self.tol = None, rtol, tol
        self.lo, self.hi = tau_range
        self.grid = grid
        self.spacing = float(grid[1] - grid[0])
        names = exoskeleton_scale()
        self.axes = GainAxes((1.0, 1.0), names=names.names, units=names.units)
        self.sampler = PlaneCrossingSampler(self.system, self.hi)
        self.quick = SystemQuadrantCheck(
            self.system, self.axes, self.hi, self._model, sampler=self.sampler
        )
        self.cover = _Cover()
        self.certified = True
        self.kappa = limit_coupling(self.system)

    def _model(self, tau_e: float):
        return self.system.with_plane_tau(tau_e), None, self.axes

    def _exact(self, tau_e: float):
        return system_quadrant_part(
            self.system.with_plane_tau(tau_e), self.axes, self.rtol
        )

    def _limit_points(self, t: float) -> np.ndarray:
        if not self.kappa > 0:
            return np.zeros((0, 2))
        pd = np.array(LIMIT_STABLE)
        J = 1.0 / self.kappa
        return np.column_stack([pd[:, 0] * J / t**2, pd[:, 1] * J / t])


def _quadrant_part(polygons, bounds):
    """The part of a stable set in the first quadrant, or None when it has no
    area there (relative to its frame ``bounds`` = (x0, y0, x1, y1))."""
    if polygons.is_empty:
        return None
    x0, y0, x1, y1 = bounds
    if x1 <= 0 or y1 <= 0:
        return None
    part = polygons.intersection(box(0.0, 0.0, x1 + 1.0, y1 + 1.0))
    if not part.area > 1e-13 * (x1 - x0) * (y1 - y0):
        return None
    return part


class _Points:
    """Witness candidates given directly (no polygon)."""

    def __init__(self, points: np.ndarray) -> None:
        self.points = points


def _spread(part, n: int = SPREAD) -> np.ndarray:
    """Gain points spread over a (multi)polygon: an ``n × n`` grid over each
    polygon's box (the points inside), its pole of inaccessibility, and points
    between that and its outline."""
    if isinstance(part, _Points):
        return part.points
    polys = [p for p in getattr(part, "geoms", [part]) if isinstance(p, Polygon)]
    out = []
    for poly in polys:
        if poly.is_empty or poly.area <= 0:
            continue
        c = polylabel(poly, tolerance=1e-2 * np.sqrt(poly.area))
        center = np.array([c.x, c.y])
        out.append(center[None, :])
        x0, y0, x1, y1 = poly.bounds
        gx, gy = np.meshgrid(np.linspace(x0, x1, n), np.linspace(y0, y1, n))
        grid = np.column_stack([gx.ravel(), gy.ravel()])
        ring = np.asarray(poly.exterior.coords)[:-1]
        ring = ring[:: max(1, len(ring) // n)]
        pulled = np.concatenate([center + f * (ring - center) for f in (0.5, 0.9)])
        both = np.concatenate([grid, pulled])
        out.append(both[shapely.contains_xy(poly, both[:, 0], both[:, 1])])
    return np.concatenate(out) if out else np.zeros((0, 2))
