"""The largest tolerable exoskeleton delay τ_e* and every stabilizable interval.

The set of exoskeleton delays for which a stabilizing first-quadrant gain pair
exists need not be one interval: it is scanned, and every change is bisected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import box

from ..model.models import BodyConstants
from .arrangement import count_unstable
from .regions import exoskeleton_model, exoskeleton_region

__all__ = ["TAU_SCAN_MIN", "TauEMaxResult", "tau_e_max"]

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
    """

    tau_e_max: float | None
    intervals: list[tuple[float, float]]
    tol: float
    tau_range: tuple[float, float]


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
    r = exoskeleton_region(
        Kpb_bar, Kdb_bar, tau_b, tau_e, window="plane", constants=constants, rtol=rtol
    )
    if r.empty:
        return False, None
    x0, x1, y0, y1 = r.frame
    if x1 <= 0 or y1 <= 0:
        return False, None
    part = r.polygons.intersection(box(0.0, 0.0, x1 + 1.0, y1 + 1.0))
    if not part.area > 1e-13 * (x1 - x0) * (y1 - y0):
        return False, None
    inner = part.point_on_surface()
    return True, (float(inner.x), float(inner.y))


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
        first_end, [(float(a), float(b)) for a, b in intervals], float(tol), (lo, hi)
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
