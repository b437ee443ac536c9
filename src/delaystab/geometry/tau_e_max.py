"""The largest tolerable exoskeleton delay τ_e* and every stabilizable interval.

The set of exoskeleton delays for which a stabilizing first-quadrant gain pair
exists need not be one interval: it is scanned, and every change is bisected.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.ops import polylabel

from ..model.models import BodyConstants, assisted_model
from .arrangement import count_unstable
from .crossings import CrossingSampler
from .quadrant import QuadrantCheck
from .regions import coarse_region, exoskeleton_model, exoskeleton_region

__all__ = ["TAU_SCAN_MIN", "TauEMaxResult", "tau_e_max", "tau_e_max_scan"]

#: Lower end of the τ_e scan of :func:`tau_e_max` (s); see there for why.
TAU_SCAN_MIN = 1e-3


@dataclass(frozen=True)
class TauEMaxResult:
    """Largest tolerable exoskeleton delay and all stabilizable delay intervals.

    Attributes
    ----------
    tau_e_max : float or None
        End of the stabilizable interval that starts at :math:`\\tau_e \\to 0`
        (s); ``None`` when the first-quadrant stable set is non-empty on the whole
        scanned range up to ``tau_range[1]``.
    intervals : list of (float, float)
        Every interval of :math:`\\tau_e` in the scanned range on which the
        first-quadrant stable set is non-empty; the first starts at 0.0 (see
        :func:`tau_e_max`). Ends are bisected to ``tol``.
    tol : float
        Bisection tolerance (s).
    tau_range : (float, float)
        The range considered; the scan starts at ``tau_range[0]``.
    witness : (float, float) or None
        (K_pe, K_de) of the last gain point that certified the first interval: it
        is stable up to τ_e* (``None`` from the scanning reference).
    certified : bool
        Every stretch of every interval is covered by witnesses proven stable
        there, and every end by an empty stable set (or to ``tol`` of one); False
        where probes decided instead (see :func:`tau_e_max`).
    witnesses : list of (point or None, point or None)
        Per interval, the gain points (K_pe, K_de) proven stable nearest to its
        start and to its end (empty from the scanning reference); ``witness`` is
        the first interval's end witness.
    """

    tau_e_max: float | None
    intervals: list[tuple[float, float]]
    tol: float
    tau_range: tuple[float, float]
    witness: tuple[float, float] | None = None
    certified: bool = True
    witnesses: list[tuple[tuple[float, float] | None, tuple[float, float] | None]] = (
        field(default_factory=list)
    )


def _quadrant_nonempty(
    Kpb_bar, Kdb_bar, tau_b, tau_e, constants, rtol, witness=None
) -> tuple[bool, tuple[float, float] | None]:
    """Whether the first-quadrant stable set at ``tau_e`` is non-empty.

    A *witness*, a first-quadrant gain point found stable at another delay, is
    tried first: if the argument-principle count finds no unstable root there at
    ``tau_e``, the set is non-empty (a proof, not a guess) and no region is built.
    Otherwise the answer is decided on the stable set in the whole plane (a large,
    well resolved polygon) intersected with the quadrant, rather than on the
    quadrant's own arrangement: near the end of a stabilizable interval the
    quadrant's part is a sliver that the plane polygon resolves to its boundary
    accuracy. Returns the answer and a witness for the next call.
    """
    if witness is not None:
        dde, term, axes = exoskeleton_model(Kpb_bar, Kdb_bar, tau_b, tau_e, constants)
        if count_unstable(dde, term, axes, *witness) == 0:
            return True, witness
    part = _exact_quadrant_part(Kpb_bar, Kdb_bar, tau_b, tau_e, constants, rtol)
    if part is None:
        return False, None
    inner = part.point_on_surface()
    return True, (float(inner.x), float(inner.y))


def _exact_quadrant_part(Kpb_bar, Kdb_bar, tau_b, tau_e, constants, rtol):
    """The first-quadrant part of the exact stable set in the whole plane (None
    when it has no area). Where the plane's first frame is too thin to sample at
    its chord tolerance (a needle-shaped set), the quadrant's own exact set."""
    args = (Kpb_bar, Kdb_bar, tau_b, tau_e)
    try:
        r = exoskeleton_region(*args, window="plane", constants=constants, rtol=rtol)
    except RuntimeError:
        q = exoskeleton_region(*args, constants=constants, rtol=rtol)
        return None if q.empty else q.polygons
    if r.empty:
        return None
    x0, x1, y0, y1 = r.frame
    return _quadrant_part(r.polygons, (x0, y0, x1, y1))


def tau_e_max_scan(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    *,
    tau_range: tuple[float, float] = (TAU_SCAN_MIN, 1.0),
    tol: float = 1e-5,
    constants: BodyConstants | None = None,
    scan_points: int,
    rtol: float = 1e-6,
) -> TauEMaxResult:
    """τ_e* by scanning and bisection: the slow, obviously right reference.

    :math:`\\tau_e^*` is the end of the stabilizable interval that starts at small
    :math:`\\tau_e`: the supremum of :math:`\\tau` such that the first-quadrant
    stable set (:math:`K_{pe}, K_{de} \\ge 0`) is non-empty for every
    :math:`\\tau_e \\in (0, \\tau]`. The set of stabilizable delays need not be one
    interval, so :math:`\\tau_e` is first scanned on ``scan_points`` uniform points
    of ``tau_range`` and then every change found is bisected to ``tol``.

    Parameters
    ----------
    Kpb_bar, Kdb_bar : float
        Reflex activation gains.
    tau_b : float
        Reflex delay in s.
    tau_range : (float, float)
        Scanned delays in s. The lower end must be positive: the regions grow like
        :math:`1/\\tau_e^2` as :math:`\\tau_e \\to 0`, and the scan starts at a small
        :math:`\\tau_e` (default 1 ms, where the region spans ~10⁷ N·m/rad).
    tol : float
        Bisection tolerance in s.
    constants : BodyConstants, optional
    scan_points : int
        Number of scan points; intervals shorter than the scan step can be missed.
    rtol : float
        Area tolerance of the region computations (sets their boundary accuracy).

    Returns
    -------
    TauEMaxResult

    Notes
    -----
    Why the first interval starts at 0: with :math:`\\lambda = \\mu/\\tau_e`,
    :math:`p = K_{pe}\\tau_e^2/J`, :math:`d = K_{de}\\tau_e/J`, the characteristic
    equation becomes
    :math:`\\mu^2 + (p + d\\mu)e^{-\\mu} = \\tau_e^2[E - (T/J)(\\bar K_{pb} +
    \\bar K_{db}\\mu/\\tau_e)e^{-\\mu\\tau_b/\\tau_e}]`, whose right side vanishes
    uniformly on :math:`\\mathrm{Re}\\,\\mu \\ge 0` as :math:`\\tau_e \\to 0`. The
    limit, a delayed PD loop on a double integrator, is stable for e.g.
    :math:`p = 0.2, d = 0.6`, so for every small enough :math:`\\tau_e` the
    corresponding first-quadrant gains are stabilizing. The scan checks the rest
    from ``tau_range[0]`` on.
    """
    lo, hi = (float(t) for t in tau_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"tau_range must satisfy 0 < start < end, got {tau_range}")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be positive, got {tol!r}")
    if scan_points < 2:
        raise ValueError(f"scan_points must be >= 2, got {scan_points}")

    probe = _Probe(Kpb_bar, Kdb_bar, tau_b, constants, rtol, tol)
    taus = np.linspace(lo, hi, int(scan_points))
    flags = [probe(float(t)) for t in taus]
    intervals = _intervals(probe, taus, flags)
    if flags[0]:
        # stabilizable as tau_e -> 0 (see Notes): the first interval starts at 0
        intervals[0] = (0.0, intervals[0][1])
        first_end = None if intervals[0][1] >= hi else intervals[0][1]
    else:
        # Not stabilizable at the scan's start: look for the short first interval
        # by decades below it.
        t = lo / 10.0
        while t >= 1e-7 and not probe(t):
            t /= 10.0
        if t >= 1e-7:
            first_end = probe.bisect(t, lo, True)
            intervals.insert(0, (0.0, first_end))
        else:
            first_end = 0.0
    return TauEMaxResult(
        first_end,
        [(float(a), float(b)) for a, b in intervals],
        float(tol),
        (lo, hi),
        certified=False,
    )


class _Probe:
    """Non-emptiness of the first-quadrant stable set as a function of τ_e, with
    the last witness carried from call to call, and bisection of a change."""

    def __init__(self, Kpb_bar, Kdb_bar, tau_b, constants, rtol, tol) -> None:
        self.args = (Kpb_bar, Kdb_bar, tau_b)
        self.constants, self.rtol, self.tol = constants, rtol, tol
        self.witness: tuple[float, float] | None = None

    def __call__(self, tau_e: float) -> bool:
        found, point = _quadrant_nonempty(
            *self.args, tau_e, self.constants, self.rtol, self.witness
        )
        if point is not None:
            self.witness = point
        return found

    def bisect(self, a: float, b: float, fa: bool) -> float:
        """The change of the answer in [a, b] (``fa`` at a), to ``tol``."""
        while b - a > self.tol:
            m = 0.5 * (a + b)
            if self(m) == fa:
                a = m
            else:
                b = m
        return 0.5 * (a + b)


def _intervals(probe: _Probe, taus: np.ndarray, flags: list[bool]) -> list:
    """The stabilizable intervals of a scan, every change bisected."""
    intervals: list[tuple[float, float]] = []
    start = float(taus[0]) if flags[0] else None
    for i in range(len(taus) - 1):
        if flags[i] != flags[i + 1]:
            edge = probe.bisect(float(taus[i]), float(taus[i + 1]), flags[i])
            if flags[i]:
                intervals.append((start, edge))
            else:
                start = edge
    if flags[-1]:
        intervals.append((start, float(taus[-1])))
    return intervals


# ------------------------------------------------------- the witness walk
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


def tau_e_max(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    *,
    tau_range: tuple[float, float] = (TAU_SCAN_MIN, 1.0),
    tol: float = 1e-5,
    constants: BodyConstants | None = None,
    scan_points: int,
    rtol: float = 1e-6,
) -> TauEMaxResult:
    """Largest tolerable exoskeleton delay and every stabilizable interval.

    :math:`\\tau_e^*` is the supremum of :math:`\\tau` such that the
    first-quadrant stable set (:math:`K_{pe}, K_{de} \\ge 0`) is non-empty for
    every :math:`\\tau_e \\in (0, \\tau]`; it is found by a *witness walk*, not
    by bisection. A gain point stable at one delay is stable on the whole gap
    between its crossing delays that holds it, and on every other gap where the
    crossing directions bring its unstable count back to 0
    (:mod:`~delaystab.geometry.crossings`: closed form, no root counts). The
    union of these gaps over the witnesses found so far is a proven part of the
    stabilizable set. At the end :math:`u` of the part that holds the current
    delay the stable set is built: empty means the interval ends at :math:`u`
    (to the accuracy of the crossing delays, ~1e-12 s); otherwise its most
    delay-tolerant points are added as witnesses and the walk goes on. Each end
    of a later interval is walked the same way (backwards for its start).

    Later intervals are found at the ``scan_points`` uniform delays of
    ``tau_range`` beyond :math:`\\tau_e^*` that no witness covers (most empty
    ones are settled by :class:`~delaystab.geometry.quadrant.QuadrantCheck`
    without building the set): an interval shorter than that spacing can be
    missed (τ_e* itself cannot). Where the stable set moves faster than any of
    its points stays stable (:data:`STEP_BUDGET` steps in a row that neither
    shrink nor reach the scan spacing), probes three steps apart decide there, as
    the scan delays do in :func:`tau_e_max_scan`, with the end bisected to
    ``tol`` / 100, and the result says so (``certified`` False).

    Parameters
    ----------
    Kpb_bar, Kdb_bar : float
        Reflex activation gains.
    tau_b : float
        Reflex delay in s.
    tau_range : (float, float)
        Delays considered (s); the walk starts at ``tau_range[0]``.
    tol : float
        Accuracy (s) of an end the walk does not reach exactly: it probes ``tol``
        beyond where it stalls, and bisects between probes to ``tol`` / 100.
    constants : BodyConstants, optional
    scan_points : int
        Delays tested for later intervals.
    rtol : float
        Area tolerance of the region computations (their boundary accuracy).

    Returns
    -------
    TauEMaxResult
        As :func:`tau_e_max_scan` (the scanning reference), with the witnesses
        and whether every stretch was proven (``certified``).
    """
    lo, hi = (float(t) for t in tau_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"tau_range must satisfy 0 < start < end, got {tau_range}")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be positive, got {tol!r}")
    if scan_points < 2:
        raise ValueError(f"scan_points must be >= 2, got {scan_points}")
    grid = np.linspace(lo, hi, int(scan_points))
    walk = _Walk(Kpb_bar, Kdb_bar, tau_b, constants, rtol, (lo, hi), tol, grid)
    start = walk.start()
    if start is None:  # not stabilizable down to 0.1 µs
        return TauEMaxResult(0.0, [], float(tol), (lo, hi), None, True)
    end = walk.close(start, +1)
    intervals = [(0.0, hi if end is None else end)]
    witnesses = [(None, walk.cover.reaching(intervals[0][1], +1))]
    t = end
    while t is not None:
        g = next((g for g in grid if g > t and walk.nonempty(float(g))), None)
        if g is None:
            break
        begin = walk.close(float(g), -1)
        t = walk.close(float(g), +1)
        intervals.append((begin, hi if t is None else t))
        witnesses.append(
            (walk.cover.reaching(begin, -1), walk.cover.reaching(intervals[-1][1], +1))
        )
    return TauEMaxResult(
        end,
        [(float(a), float(b)) for a, b in intervals],
        float(tol),
        (lo, hi),
        witnesses[0][1],
        walk.certified,
        witnesses,
    )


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


class _Walk:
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
        dde, term, axes = exoskeleton_model(*self.args, tau_e, self.constants)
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
        return _exact_quadrant_part(*self.args, tau_e, self.constants, self.rtol)

    def nonempty(self, t: float) -> bool:
        """Whether the set at a scan delay is non-empty (witnesses are added)."""
        if self.cover.holds(t):
            return True
        if self.quick.empty(t):
            return False
        part = self.part(t, confirm=False)
        return part is not None and self.seed(part, t, 0) and self.cover.holds(t)

    # -- witnesses
    def certify(self, points: np.ndarray, t: float) -> bool:
        """Add the points found stable at ``t`` (argument principle) with every
        delay gap on which they are stable; whether any was."""
        dde, term, axes = exoskeleton_model(*self.args, t, self.constants)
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
        J = (self.constants or BodyConstants()).inertia
        pd = np.array(LIMIT_STABLE)
        t = self.lo
        pts = np.column_stack([pd[:, 0] * J / t**2, pd[:, 1] * J / t])
        for p in pts:  # one is usually enough (counts at such gains are costly)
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
