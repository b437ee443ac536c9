"""The recovery basin: the largest lean a gain point recovers from.

For every gain point of a batch at once:

1. **scan**: simulate the leans :math:`\\theta_{tol}` (the bisection tolerance,
   standing in for "arbitrarily small"), :math:`k\\,\\theta_{fall}/n`
   (:math:`k = 1..n`) and the reference lean, and classify each
   (:func:`~delaystab.timedomain.recovery.classify`);
2. the basin is bracketed by the last recovering scan lean below the *first*
   non-recovering one;
3. **refinement** of every bracket at once: each round simulates ``refine``
   equally spaced leans inside every bracket in one batch (``refine = 1`` is
   bisection) and keeps the part between the last recovering and the first
   non-recovering one, until every bracket is narrower than the tolerance; the
   basin is the largest lean verified to recover.

Status: ``decided`` when the scan is monotone (recovers up to a lean, then never
again) and every outcome used was decided; ``non-monotone`` when a scan lean
above the first failure recovers again (the recovering leans are not an interval
from 0: the basin as "largest recovering lean" is then not found by bisection and
is reported NaN, with the end of the first recovering interval in
``basin_lower``); ``undecided`` when an outcome that decides the bracket was
undecided. A non-monotone stretch narrower than the scan step can be missed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .model import Gains, NonlinearModel
from .recovery import (
    BOUNDED,
    RECOVERS,
    UNDECIDED,
    Criteria,
    LimitCycle,
    classify,
    limit_cycle,
)
from .simulate import simulate

__all__ = [
    "BASIN_STATUS",
    "CYCLE_SAMPLE",
    "BasinResult",
    "bracket",
    "recovery_basin",
    "refine_brackets",
    "scan_leans",
]

#: Basin status names; a status code is the index.
BASIN_STATUS = ("decided", "non-monotone", "undecided")
DECIDED, NONMONOTONE, UNDECIDED_STATUS = range(3)

#: Sampling step of the tail used to find limit cycles, s.
CYCLE_SAMPLE = 0.01


@dataclass(frozen=True, eq=False)
class BasinResult:
    """Recovery basins of a batch of gain points (shape ``shape``).

    Attributes
    ----------
    basin : ndarray
        Largest recovering lean, rad, to ``tol`` (0: even :math:`\\theta_{tol}`
        does not recover; :math:`\\theta_{fall}`: every lean recovers); NaN unless
        ``status`` is decided.
    basin_lower : ndarray
        End of the first recovering interval (the bisected first failure), rad:
        the largest lean verified to recover below the first one that does not.
    basin_upper : ndarray
        That first non-recovering lean (``basin_upper - basin_lower <= tol``;
        ``inf`` where every scan lean recovers).
    status : ndarray of int8
        Index into :data:`BASIN_STATUS`.
    leans : ndarray
        The scan leans, rad.
    outcomes : ndarray of int8
        ``shape + (len(leans),)``: outcome codes of the scan.
    cycle : LimitCycle
        The settled oscillation of the smallest scan lean that stays bounded.
    step : float
        Integration step used, s.
    """

    basin: np.ndarray
    basin_lower: np.ndarray
    basin_upper: np.ndarray
    status: np.ndarray
    leans: np.ndarray
    outcomes: np.ndarray
    cycle: LimitCycle
    step: float

    def outcome_at(self, lean: float) -> np.ndarray:
        """The scan outcome at ``lean`` (one of :attr:`leans`)."""
        k = np.flatnonzero(np.isclose(self.leans, lean, rtol=0, atol=1e-12))
        if not k.size:
            raise KeyError(f"lean {lean!r} is not a scan lean {self.leans.tolist()}")
        return self.outcomes[..., k[0]]


def scan_leans(
    theta_fall: float, points: int, tol: float, extra: tuple[float, ...] = ()
) -> np.ndarray:
    """:math:`\\theta_{tol}`, :math:`k\\theta_{fall}/n` for k = 1..n, and ``extra``."""
    if isinstance(points, bool) or int(points) != points or points < 1:
        raise ValueError(f"scan points must be >= 1, got {points!r}")
    if not 0 < tol < theta_fall / points:
        raise ValueError(
            f"tol must be in (0, theta_fall / points) = (0, {theta_fall / points:g}),"
            f" got {tol!r}"
        )
    for x in extra:
        if not 0 < x <= theta_fall:
            raise ValueError(f"extra lean {x!r} must be in (0, theta_fall]")
    grid = theta_fall * np.arange(1, points + 1) / points
    return np.unique(np.concatenate([[tol], grid, np.asarray(extra, float)]))


def _run(model, gains: Gains, leans, criteria: Criteria, max_step: float, tail: bool):
    sim = simulate(
        model,
        gains,
        leans,
        t_end=criteria.horizon,
        max_step=max_step,
        theta_fall=criteria.stop_angle,
        window=criteria.window,
        tail=(min(criteria.horizon / 3, 10.0), CYCLE_SAMPLE) if tail else None,
    )
    return sim, classify(sim, leans, criteria)


def recovery_basin(
    model: NonlinearModel,
    gains: Gains,
    criteria: Criteria,
    *,
    scan_points: int,
    tol: float,
    refine: int,
    max_step: float,
    extra_leans: tuple[float, ...] = (),
) -> BasinResult:
    """Recovery basin of every gain point of ``gains`` (see the module doc).

    Parameters
    ----------
    model : NonlinearModel
    gains : Gains
        Gain points (any shape).
    criteria : Criteria
        Fall angle, horizon, window, margin.
    scan_points : int
        n: scan leans :math:`k\\theta_{fall}/n`.
    tol : float
        Width of the final bracket, rad (also the smallest scan lean).
    refine : int
        Leans tried inside every bracket per round (1: bisection; k shrinks the
        bracket k + 1 times per round, in fewer, larger batches).
    max_step : float
        Largest integration step, s.
    extra_leans : tuple of float
        More scan leans (e.g. a reference lean whose outcome is reported).
    """
    shape = gains.shape
    flat = gains.ravel()
    leans = scan_leans(criteria.theta_fall, scan_points, tol, extra_leans)
    k = leans.size
    grid = flat[:, None].broadcast_to((flat.size, k))
    sim, out = _run(model, grid, leans[None, :], criteria, max_step, True)

    def oracle(points: np.ndarray, trial: np.ndarray) -> np.ndarray:
        return _run(model, flat[points, None], trial, criteria, max_step, False)[1]

    lo, hi, status = bracket(out, leans)
    lo, hi, status = refine_brackets(lo, hi, status, oracle, tol=tol, refine=refine)
    cycle = _first_cycle(sim, out)
    return BasinResult(
        basin=np.where(status == DECIDED, lo, np.nan).reshape(shape),
        basin_lower=lo.reshape(shape),
        basin_upper=hi.reshape(shape),
        status=status.reshape(shape),
        leans=leans,
        outcomes=out.reshape((*shape, k)),
        cycle=LimitCycle(*(getattr(cycle, f).reshape(shape) for f in _CYCLE)),
        step=sim.step,
    )


#: ``oracle(points, leans)``: outcome codes of the gain points ``points`` (m,) at
#: the leans (m, j); what :func:`refine_brackets` asks.
Oracle = Callable[[np.ndarray, np.ndarray], np.ndarray]


def bracket(out: np.ndarray, leans: np.ndarray):
    """Brackets of the basins from scan outcomes ``out`` (n, k) at ``leans`` (k,).

    Returns ``lo`` (the last recovering scan lean below the first that does not;
    0 if the first fails; the top lean if none fails), ``hi`` (the first that
    does not recover; ``inf`` if none) and the status codes.
    """
    n = out.shape[0]
    return _narrow(
        np.zeros(n), np.full(n, np.inf), np.broadcast_to(leans, out.shape), out
    )


def refine_brackets(lo, hi, status, oracle: Oracle, *, tol: float, refine: int):
    """Narrow every finite bracket [lo, hi] to at most ``tol`` (in place copies).

    Each round asks ``oracle`` for ``refine`` equally spaced leans inside every
    bracket still wider than ``tol`` (one batch) and keeps the part between the
    last recovering and the first non-recovering one (:func:`_narrow`). A bracket
    whose deciding outcome is undecided stops; a non-monotone one is narrowed on.
    """
    lo, hi, status = lo.copy(), hi.copy(), status.copy()
    active = np.isfinite(hi) & (status != UNDECIDED_STATUS)
    frac = np.arange(1, refine + 1) / (refine + 1)
    while np.any(active & (hi - lo > tol)):
        sel = np.flatnonzero(active & (hi - lo > tol))
        trial = lo[sel, None] + (hi - lo)[sel, None] * frac[None, :]
        res = oracle(sel, trial)
        lo[sel], hi[sel], st = _narrow(lo[sel], hi[sel], trial, res)
        status[sel] = np.maximum(status[sel], st)
        active[sel] = st != UNDECIDED_STATUS
    return lo, hi, status


_CYCLE = ("amplitude", "period", "mean")


def _narrow(lo, hi, trial, res):
    """New brackets from the outcomes ``res`` at the ``trial`` leans inside them.

    The new bracket ends at the first trial lean that does not recover; a trial
    lean above it that recovers makes the point non-monotone, an undecided
    outcome at it undecided.
    """
    k = trial.shape[1]
    rec = res == RECOVERS
    first = np.where(rec.all(axis=1), k, np.argmin(rec, axis=1))
    rows = np.arange(trial.shape[0])
    at = np.where(first < k, res[rows, np.minimum(first, k - 1)], RECOVERS)
    status = np.full(rows.size, DECIDED, dtype=np.int8)
    status[np.any(rec & (np.arange(k)[None, :] > first[:, None]), axis=1)] = NONMONOTONE
    status[at == UNDECIDED] = UNDECIDED_STATUS
    new_lo = np.where(first > 0, trial[rows, np.maximum(first - 1, 0)], lo)
    new_hi = np.where(first < k, trial[rows, np.minimum(first, k - 1)], hi)
    return new_lo, new_hi, status


def _first_cycle(sim, out: np.ndarray) -> LimitCycle:
    """The settled cycle of the smallest bounded scan lean of each point."""
    cyc = limit_cycle(sim.tail_time, sim.tail_theta)
    found = (out == BOUNDED) & np.isfinite(cyc.amplitude)
    pick = np.argmax(found, axis=1)
    rows = np.arange(out.shape[0])
    has = found[rows, pick]

    def take(a):
        return np.where(has, a[rows, pick], np.nan)

    return LimitCycle(*(take(getattr(cyc, f)) for f in _CYCLE))
