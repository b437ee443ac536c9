"""The largest tolerable exoskeleton delay τ_e* and every stabilizable interval.

The set of exoskeleton delays for which a stabilizing first-quadrant gain pair
exists need not be one interval. :func:`tau_e_max` finds its ends by a witness walk
(:mod:`~delaystab.geometry.tau_e_walk`); :func:`tau_e_max_scan`, the algorithm it
replaced (a scan, every change bisected by region constructions), is kept as the
reference of the tests and the benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..model.models import BodyConstants
from ..model.system import DelaySystem
from .arrangement import count_unstable
from .planecurve import check_pd_plane
from .regions import exoskeleton_model
from .tau_e_walk import SystemWalk, Walk, exact_quadrant_part

__all__ = [
    "TAU_SCAN_MIN",
    "TauEMaxResult",
    "plane_search_refusal",
    "plane_tau_max",
    "tau_e_max",
    "tau_e_max_scan",
]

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
    part = exact_quadrant_part(Kpb_bar, Kdb_bar, tau_b, tau_e, constants, rtol)
    if part is None:
        return False, None
    inner = part.point_on_surface()
    return True, (float(inner.x), float(inner.y))


def _checked(tau_range, tol: float, scan_points: int) -> tuple[float, float]:
    """The arguments both τ_e* algorithms share, checked; the range's ends."""
    lo, hi = (float(t) for t in tau_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"tau_range must satisfy 0 < start < end, got {tau_range}")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be positive, got {tol!r}")
    if scan_points < 2:
        raise ValueError(f"scan_points must be >= 2, got {scan_points}")
    return lo, hi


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
    lo, hi = _checked(tau_range, tol, scan_points)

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
    its points stays stable (:data:`~delaystab.geometry.tau_e_walk.STEP_BUDGET`
    steps in a row that neither shrink nor reach the scan spacing), probes three
    steps apart decide there, as the scan delays do in :func:`tau_e_max_scan`,
    with the end bisected to ``tol`` / 100, and the result says so
    (``certified`` False).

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
    lo, hi = _checked(tau_range, tol, scan_points)
    grid = np.linspace(lo, hi, int(scan_points))
    walk = Walk(Kpb_bar, Kdb_bar, tau_b, constants, rtol, (lo, hi), tol, grid)
    start = walk.start()
    if start is None:  # not stabilizable down to 0.1 µs
        return TauEMaxResult(0.0, [], float(tol), (lo, hi), None, True)
    end = walk.close(start, +1)
    intervals = [(0.0, hi if end is None else end)]
    witnesses = [(None, walk.cover.reaching(intervals[0][1], +1))]
    return _later_intervals(walk, grid, end, end, intervals, witnesses, tol)


def _later_intervals(walk, grid, t, end, intervals, witnesses, tol) -> TauEMaxResult:
    """The intervals after the covered delay ``t`` at the scan delays ``grid``,
    each walked to both ends, and the result (``end``: τ_e*)."""
    lo, hi = walk.lo, walk.hi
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
        witnesses[0][1] if witnesses else None,
        walk.certified,
        witnesses,
    )


# ------------------------------------------------- the plane of any model
def plane_tau_max(
    system: DelaySystem,
    *,
    window: str = "first-quadrant",
    tau_range: tuple[float, float] = (TAU_SCAN_MIN, 1.0),
    tol: float = 1e-5,
    scan_points: int = 100,
    rtol: float = 1e-6,
) -> TauEMaxResult:
    """The largest tolerable plane delay :math:`\\tau_p^*` of a vector system.

    For a :class:`~delaystab.model.system.DelaySystem` with a PD gain plane,

    .. math::

        \\det\\Delta(\\lambda) = R(\\lambda) + (g_1 + \\lambda g_2)\\,
            q_1(\\lambda)\\,e^{-\\lambda\\tau_p},

    :math:`\\tau_p^*` is the supremum of :math:`\\tau` such that the
    first-quadrant stable set (:math:`g_1, g_2 \\ge 0`, for the built-in models
    :math:`K_{pe}, K_{de} \\ge 0`) is non-empty for every
    :math:`\\tau_p \\in (0, \\tau]`. It is found by the witness walk of
    :func:`tau_e_max` (:class:`~delaystab.geometry.tau_e_walk.SystemWalk`):
    witnesses are proven stable by the argument principle on
    :math:`\\det\\Delta` (:func:`~delaystab.spectrum.system.count_roots_right_of`),
    their stable delay gaps come from the crossing delays of
    :class:`~delaystab.geometry.crossings.PlaneCrossingSampler`, and every end is
    an empty exact stable set (:func:`~delaystab.geometry.regions.stable_region`
    on the system). ``certified`` means what it means there.

    Unlike the scalar model, a system need not be stabilizable as
    :math:`\\tau_p \\to 0` (e.g. a body whose other joints the plane's input
    cannot hold): the first interval is walked backwards from the first witness
    too, and when it does not reach 0 (or no witness is found down to 0.1 µs),
    :math:`\\tau_p^*` is 0.0 and the intervals found at the scan delays are
    listed as they are.

    Parameters
    ----------
    system : DelaySystem
        One retarded system with a PD gain plane
        (:func:`~delaystab.geometry.planecurve.check_pd_plane`) whose output
        :math:`c_1` does not respond to the input :math:`b` at first order
        (:math:`c_1^\\mathsf{T}E^{-1}b = 0`); its plane gains and delay are
        ignored.
    window : {"first-quadrant"}
        Where the gains are taken (:math:`g_1, g_2 \\ge 0`).
    tau_range, tol, scan_points, rtol
        As :func:`tau_e_max`.

    Returns
    -------
    TauEMaxResult
        With ``tau_e_max`` the plane delay :math:`\\tau_p^*` (s) and the
        witnesses in :math:`(g_1, g_2)`.
    """
    if window != "first-quadrant":
        raise ValueError(f"window: got {window!r}; must be 'first-quadrant'")
    if not isinstance(system, DelaySystem):
        raise TypeError(f"system: must be a DelaySystem, got {type(system).__name__}")
    _check_searchable(system)
    lo, hi = _checked(tau_range, tol, scan_points)
    grid = np.linspace(lo, hi, int(scan_points))
    walk = SystemWalk(system, rtol, (lo, hi), tol, grid)
    start = walk.start()
    if start is None:  # no witness down to 0.1 µs: only later intervals
        r = _later_intervals(walk, grid, 0.0, 0.0, [], [], tol)
    else:
        begin = walk.cover.edge(start, -1)
        if begin > 0.0:
            begin = walk.close(start, -1)
        end = walk.close(start, +1)
        intervals = [(begin, hi if end is None else end)]
        witnesses = [
            (walk.cover.reaching(begin, -1) if begin > 0.0 else None,
             walk.cover.reaching(intervals[0][1], +1))
        ]  # fmt: skip
        r = _later_intervals(walk, grid, end, end, intervals, witnesses, tol)
    # tau_p*: the end of the interval that starts at 0 (None: it reaches hi)
    first = next((i for i, (a, _) in enumerate(r.intervals) if a == 0.0), None)
    if first is None:
        return replace(r, tau_e_max=0.0, witness=None)
    b = r.intervals[first][1]
    return replace(r, tau_e_max=None if b >= hi else b, witness=r.witnesses[first][1])


def _check_searchable(system: DelaySystem) -> None:
    """Raise ValueError unless :func:`plane_tau_max` can search ``system``."""
    if system.plane is None:
        raise ValueError("plane: the system has no gain plane (nothing to search)")
    check_pd_plane(system)
    if system.is_neutral:
        raise ValueError(
            "neutral: the plane delay search takes retarded systems only (no "
            "frequency bound for the crossing delays of a neutral system)"
        )
    p = system.plane
    v = np.linalg.solve(system.E, p.b)
    if abs(p.c1 @ v) > 1e-12 * np.linalg.norm(p.c1) * np.linalg.norm(v):
        raise ValueError(
            "plane: c1^T E^-1 b != 0 (the output responds to the input at first "
            "order): no frequency bound for the crossing delays"
        )
    if float(system.with_gains(0.0, 0.0).essential_abscissa()) >= 0:
        raise ValueError("neutral: the essential spectrum reaches Re >= 0")


def plane_search_refusal(system: DelaySystem) -> str:
    """Why :func:`plane_tau_max` refuses ``system`` (its error message), or
    ``""`` when it can search it: a PD plane, a retarded system, and an output
    :math:`c_1` that does not respond to :math:`b` at first order
    (:math:`c_1^\\mathsf{T}E^{-1}b = 0`)."""
    try:
        _check_searchable(system)
    except ValueError as err:
        return str(err)
    return ""
