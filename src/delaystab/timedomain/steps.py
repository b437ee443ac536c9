"""The step grid of the integrator, Hermite interpolation on it, fall crossings.

The integrator takes fixed steps :math:`h` such that every delay (and the output
step) is an integer multiple of :math:`h`: the breaking points of the solution
(:math:`t = i\\tau_b + j\\tau_e`, where the discontinuity of the initial history
propagates) then fall on step boundaries, and a delayed argument at a stage of
the classical Runge–Kutta method is either a grid value or a step midpoint.
Midpoints come from the cubic Hermite interpolant of the stored values and
derivatives (:func:`hermite_mid`), which is exact for cubics, so its error
(:math:`h^4/384 \\cdot \\max|y^{(4)}|`) matches the fourth order of the method.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .model import NonlinearModel

__all__ = [
    "MAX_RATIO",
    "StepGrid",
    "commensurate_step",
    "crossing",
    "delay_grid",
    "hermite_mid",
    "step_grid",
]

#: Tolerance on "an integer multiple": |v/h - round(v/h)| <= this.
MULTIPLE_TOL = 1e-6


def commensurate_step(
    values: Sequence[float], max_step: float, *, max_refine: int = 1000
) -> float:
    """The largest :math:`h \\le` ``max_step`` that divides every one of ``values``.

    Candidates are :math:`h = v_0 / n` for :math:`n = \\lceil v_0/h_{max}\\rceil,
    \\dots`; the first :math:`h` with every :math:`v_i/h` within
    :data:`MULTIPLE_TOL` of an integer is returned.

    Parameters
    ----------
    values : sequence of float
        Positive durations in s (the delays, the output step).
    max_step : float
        Largest step allowed, s.
    max_refine : int
        Give up below ``max_step / max_refine``.

    Raises
    ------
    ValueError
        If no such step of at least ``max_step / max_refine`` exists (the values are
        not commensurate on a usable grid), naming the values.
    """
    vals = np.asarray([float(v) for v in values])
    if vals.size == 0 or not np.all(np.isfinite(vals) & (vals > 0)):
        raise ValueError(f"durations must be positive and finite, got {list(values)}")
    if not (math.isfinite(max_step) and max_step > 0):
        raise ValueError(f"max_step must be positive and finite, got {max_step!r}")
    n0 = max(1, math.ceil(vals[0] / max_step - 1e-9))
    n1 = max(n0 + 1, math.ceil(vals[0] * max_refine / max_step))
    # candidates in blocks: memory stays small however many there are, and the
    # search ends at the first block that holds a common step (usually the first)
    for start in range(n0, n1 + 1, CANDIDATE_BLOCK):
        n = np.arange(start, min(start + CANDIDATE_BLOCK, n1 + 1))
        h = vals[0] / n
        ratio = vals[:, None] / h[None, :]
        ok = np.all(np.abs(ratio - np.round(ratio)) <= MULTIPLE_TOL, axis=0)
        if np.any(ok):
            return float(h[np.argmax(ok)])
    raise ValueError(
        f"no common step in [{max_step / max_refine:.3g}, {max_step:.3g}] s "
        f"divides the delays and output step {[float(v) for v in vals]} s; "
        "give them on a coarser grid (e.g. whole milliseconds)"
    )


#: Candidate steps tested at once by :func:`commensurate_step`.
CANDIDATE_BLOCK = 4096


def hermite_mid(y0, d0, y1, d1, h: float):
    """Cubic Hermite interpolant at the midpoint of a step of length ``h``.

    .. math:: y(t + h/2) \\approx \\frac{y_0 + y_1}{2} + \\frac{h}{8}(y_0' - y_1')
    """
    return 0.5 * (y0 + y1) + (0.125 * h) * (d0 - d1)


@dataclass(frozen=True)
class StepGrid:
    """The two step sizes of a simulation.

    ``coarse`` divides τ_b and the output steps; ``fine = coarse / ratio`` also
    divides τ_e (when some ratio up to :data:`MAX_RATIO` makes it so). The fine
    step is used up to ``switch`` (at least three longest delays, where the
    discontinuity of the initial history still propagates in low derivatives),
    the coarse one after it.
    """

    coarse: float
    ratio: int
    switch: int  # coarse steps of the start-up phase

    @property
    def fine(self) -> float:
        return self.coarse / self.ratio

    def phases(self, n_steps: int):
        """(step, first, last) of each phase, indices on that phase's grid."""
        if self.ratio == 1:
            return [(self.coarse, 0, n_steps)]
        k = min(self.switch, n_steps)
        start = [(self.fine, 0, k * self.ratio)]
        return start + ([(self.coarse, k, n_steps)] if k < n_steps else [])

    def fine_depth(self, model: NonlinearModel) -> int:
        """Fine ring length that still holds the coarse history at the switch
        (the coarse ring's length :math:`\\lceil\\tau_{max}/h\\rceil + 2`, in
        fine steps)."""
        return self.fine_depth_of(max(model.delays))

    def fine_depth_of(self, tau_max: float) -> int:
        """:meth:`fine_depth` for the longest delay ``tau_max`` (s)."""
        coarse = math.ceil(tau_max / self.coarse - MULTIPLE_TOL) + 2
        return self.ratio * (coarse - 1) + 1


#: Largest ratio of the coarse to the fine (start-up) step.
MAX_RATIO = 64


def step_grid(model: NonlinearModel, max_step: float, *outputs) -> StepGrid:
    """The steps of a simulation of ``model`` with output steps ``outputs``.

    The coarse step is the largest at most ``max_step`` (and half the shortest
    delay) on which τ_b and every output step fall; the fine step the longest
    coarse / r (r ≤ :data:`MAX_RATIO`) on which τ_e falls too. Raises
    :class:`ValueError` naming the durations if τ_e falls on no such grid.
    """
    return delay_grid((model.tau_b,), model.tau_e, max_step, *outputs)


def delay_grid(
    primary: Sequence[float], secondary: float | None, max_step: float, *outputs
) -> StepGrid:
    """The steps of a simulation with the delays ``primary`` on the coarse grid
    and ``secondary`` (or ``None``) on the fine grid of the start-up phase.

    :func:`step_grid` with ``primary = (τ_b,)``, ``secondary = τ_e``; without
    any delay the coarse step divides the output steps only (``max_step`` itself
    without them).
    """
    outs = [o for o in outputs if o]
    delays = [*primary, *([] if secondary is None else [secondary])]
    if not delays:
        coarse = commensurate_step(outs, max_step) if outs else float(max_step)
        return StepGrid(coarse, 1, 0)
    cap = min(max_step, 0.5 * min(delays))
    coarse = commensurate_step([*primary, *outs], cap)
    ratio = 1
    if secondary is not None:
        ratio = next(
            (r for r in range(1, MAX_RATIO + 1) if _divides(coarse / r, secondary)),
            0,
        )
        if not ratio:
            fine = commensurate_step([*primary, secondary, *outs], cap)
            return StepGrid(fine, 1, 0)  # everything on one fine grid
    switch = math.ceil(3 * max(delays) / coarse - 1e-9)
    return StepGrid(coarse, ratio, switch)


def _divides(h: float, v: float) -> bool:
    q = v / h
    return abs(q - round(q)) <= MULTIPLE_TOL


def crossing(y0, d0, y1, d1, level: float, iterations: int = 40) -> np.ndarray:
    """First s in [0, 1] where the cubic Hermite interpolant of a step (values
    ``y0``, ``y1``, derivatives times the step ``d0``, ``d1``) reaches ``|y| =
    level`` (bisection; |y1| > level). A lean already beyond it gives 0."""
    sign = np.sign(y1)

    def f(s):
        h00, h10 = (1 + 2 * s) * (1 - s) ** 2, s * (1 - s) ** 2
        h01, h11 = s * s * (3 - 2 * s), s * s * (s - 1)
        return sign * (h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1) - level

    lo, hi = np.zeros_like(y1), np.ones_like(y1)
    start = f(lo) >= 0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        above = f(mid) >= 0
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    return np.where(start, 0.0, hi)
