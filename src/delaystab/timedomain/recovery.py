"""What a trajectory does: recovers, falls, stays bounded; its limit cycle.

Definitions (``docs/nonlinear.md``), for a lean :math:`\\theta_0` simulated over
:math:`[0, T]`:

* **falls**: :math:`|\\theta|` exceeds :math:`\\theta_{fall}` within :math:`T`;
* **recovers**: it does not fall and its sway amplitude
  :math:`A = \\max |\\theta|` over the last ``window`` seconds is below
  :math:`|\\theta_0|/2`;
* **bounded**: neither (no fall, :math:`A \\ge |\\theta_0|/2`);
* **undecided**: a deciding quantity (the peak lean against
  :math:`\\theta_{fall}`, or :math:`A` against :math:`|\\theta_0|/2`) lies within
  ``margin`` of its threshold, or the simulation is not finite.

The peak lean is the largest local maximum of :math:`|\\theta(t)|` for
:math:`t > 0` (:attr:`Simulation.peak
<delaystab.timedomain.simulate.Simulation.peak>`): a lean held at exactly
:math:`\\theta_{fall}` that the body moves back from does not fall, and that
decision does not hinge on the first step.

For a push (:math:`\\theta_0 = 0`, :math:`\\omega_0 \\ne 0`) the reference is the
largest lean the push causes instead of :math:`|\\theta_0|`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .simulate import Simulation

__all__ = [
    "BOUNDED",
    "FALLS",
    "OUTCOMES",
    "RECOVERS",
    "UNDECIDED",
    "Criteria",
    "LimitCycle",
    "classify",
    "limit_cycle",
]

#: Outcome names; an outcome code is the index into this tuple.
OUTCOMES = ("recovers", "bounded", "falls", "undecided")
RECOVERS, BOUNDED, FALLS, UNDECIDED = range(4)


@dataclass(frozen=True)
class Criteria:
    """The recovery definitions' parameters (defaults: the config schema).

    Attributes
    ----------
    theta_fall : float
        Fall angle, rad (0.14: the range of the fits of eqs. 20).
    horizon : float
        Simulated time T, s.
    window : float
        Final window of the sway amplitude, s (< ``horizon``).
    margin : float
        Decision margin, rad: closer than this to a threshold is undecided.
    """

    theta_fall: float
    horizon: float
    window: float
    margin: float

    def __post_init__(self) -> None:
        for name in ("theta_fall", "horizon", "window"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be positive and finite, got {v!r}")
        if not self.window < self.horizon:
            raise ValueError(
                f"window ({self.window:g} s) must be shorter than the horizon "
                f"({self.horizon:g} s)"
            )
        if not (math.isfinite(self.margin) and 0 <= self.margin < self.theta_fall):
            raise ValueError(f"margin must be in [0, theta_fall), got {self.margin!r}")

    @property
    def stop_angle(self) -> float:
        """Where a simulation freezes a trajectory: :math:`\\theta_{fall}` + margin."""
        return self.theta_fall + self.margin


def classify(sim: Simulation, theta0, criteria: Criteria) -> np.ndarray:
    """Outcome codes (:data:`OUTCOMES`) of a batch simulated with
    ``theta_fall=criteria.stop_angle`` and ``window=criteria.window`` over
    ``criteria.horizon``."""
    peak = sim.peak
    th0 = np.broadcast_to(np.abs(np.asarray(theta0, float)), peak.shape)
    ref = np.where(th0 > 0, th0, sim.max_abs_theta)
    amp = sim.window_amplitude
    m, fall = criteria.margin, criteria.theta_fall
    out = np.full(peak.shape, UNDECIDED, dtype=np.int8)
    finite = np.isfinite(peak)
    out[finite & (peak > fall + m)] = FALLS
    stays = finite & (peak < fall - m) & np.isfinite(amp)
    out[stays & (amp < 0.5 * ref - m)] = RECOVERS
    out[stays & (amp > 0.5 * ref + m)] = BOUNDED
    return out


@dataclass(frozen=True, eq=False)
class LimitCycle:
    """A settled oscillation in the tail of a trajectory (NaN: none found).

    Attributes
    ----------
    amplitude : ndarray
        Half the peak-to-peak lean over the tail, rad.
    period : ndarray
        Mean time between upward crossings of the mid level, s.
    mean : ndarray
        Mid level (max + min)/2 of the tail, rad.
    """

    amplitude: np.ndarray
    period: np.ndarray
    mean: np.ndarray


def limit_cycle(
    time: np.ndarray, theta: np.ndarray, *, min_periods: int = 3, rtol: float = 0.01
) -> LimitCycle:
    """The limit cycle of each trajectory's tail, where it has settled on one.

    Settled means: at least ``min_periods`` full periods between upward crossings
    of the mid level, every period within ``rtol`` of their mean, and the
    peak-to-peak lean of the first and second half of the tail within ``rtol`` of
    each other. Elsewhere (decaying, growing, irregular, fallen) NaN.

    Parameters
    ----------
    time : (n,) array
        Tail times, s (uniform).
    theta : (..., n) array
        Tail leans, rad (NaN after a fall).
    """
    th = np.asarray(theta, float)
    shape = th.shape[:-1]
    if th.shape[-1] < 4:
        nan = np.full(shape, np.nan)
        return LimitCycle(nan, nan.copy(), nan.copy())
    th = th.reshape(-1, th.shape[-1])
    ok = np.all(np.isfinite(th), axis=-1)
    th = np.where(ok[:, None], th, 0.0)
    hi, lo = th.max(axis=-1), th.min(axis=-1)
    mid = 0.5 * (hi + lo)
    s = th - mid[:, None]
    up = (s[:, :-1] < 0) & (s[:, 1:] >= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = s[:, :-1] / (s[:, :-1] - s[:, 1:])
    t = np.where(up, time[:-1] + frac * (time[1] - time[0]), np.nan)
    t = np.sort(t, axis=-1)  # crossings first, NaN last
    periods = np.diff(t, axis=-1)
    finite = np.isfinite(periods)
    count = finite.sum(axis=-1)
    mean_p = np.where(finite, periods, 0.0).sum(axis=-1) / np.maximum(count, 1)
    spread = np.where(finite, periods, -np.inf).max(axis=-1) - np.where(
        finite, periods, np.inf
    ).min(axis=-1)
    half = th.shape[-1] // 2
    p2p1 = np.ptp(th[:, :half], axis=-1)
    p2p2 = np.ptp(th[:, half:], axis=-1)
    amp = 0.5 * (hi - lo)
    settled = (
        ok
        & (count >= min_periods)
        & (spread <= rtol * mean_p)
        & (np.abs(p2p1 - p2p2) <= rtol * np.maximum(p2p1, p2p2))
        & (amp > 0)
    )
    nan = np.full(amp.shape, np.nan)
    return LimitCycle(
        amplitude=np.where(settled, amp, nan).reshape(shape),
        period=np.where(settled, mean_p, nan).reshape(shape),
        mean=np.where(settled, mid, nan).reshape(shape),
    )
