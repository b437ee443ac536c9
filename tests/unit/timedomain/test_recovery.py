"""Outcome classification and limit cycles, on cases whose answer is known."""

import math

import numpy as np
import pytest

from delaystab.timedomain.model import Gains, NonlinearModel
from delaystab.timedomain.recovery import (
    BOUNDED,
    FALLS,
    RECOVERS,
    UNDECIDED,
    Criteria,
    classify,
    limit_cycle,
)
from delaystab.timedomain.simulate import Simulation, simulate

CRIT = Criteria(theta_fall=0.14, horizon=30.0, window=2.0, margin=1e-6)


def _sim(peak, window_amplitude, max_abs=None):
    peak = np.asarray(peak, float)
    nan = np.full(peak.shape, np.nan)
    return Simulation(
        step=0.005,
        start_step=0.005,
        t_end=30.0,
        time=None,
        theta=None,
        omega=None,
        u=None,
        torque=None,
        max_abs_theta=peak if max_abs is None else np.asarray(max_abs, float),
        peak=peak,
        fall_time=nan,
        window_amplitude=np.asarray(window_amplitude),
        tail_time=None,
        tail_theta=None,
    )


def test_the_definitions_with_their_margins():
    m = CRIT.margin
    peak = [0.05, 0.05, 0.05, 0.14 + 2 * m, 0.14, 0.14 - 2 * m, 0.05, np.nan]
    amp = [0.01, 0.03, 0.025, np.nan, 0.001, 0.001, 0.025 + 2 * m, 0.0]
    out = classify(_sim(peak, amp), 0.05, CRIT)
    assert out.tolist() == [
        RECOVERS,  # amplitude below half the lean
        BOUNDED,  # above it, no fall
        UNDECIDED,  # exactly at half the lean
        FALLS,  # beyond the fall angle by more than the margin
        UNDECIDED,  # at the fall angle
        RECOVERS,  # just inside it
        BOUNDED,
        UNDECIDED,  # not finite
    ]


def test_a_push_is_judged_against_the_lean_it_causes():
    s = _sim(peak=[0.08, 0.08], window_amplitude=[0.03, 0.05], max_abs=[0.08, 0.08])
    assert classify(s, 0.0, CRIT).tolist() == [RECOVERS, BOUNDED]


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"theta_fall": 0.0}, "theta_fall"),
        ({"horizon": np.inf}, "horizon"),
        ({"window": 30.0}, "window"),
        ({"margin": -1e-6}, "margin"),
        ({"margin": 0.2}, "margin"),
    ],
)
def test_bad_criteria(kw, match):
    args = {"theta_fall": 0.14, "horizon": 30.0, "window": 2.0, "margin": 1e-6, **kw}
    with pytest.raises(ValueError, match=match):
        Criteria(**args)


def test_simulated_outcomes_we_can_reason_about():
    """P0 (rightmost root -2.18 +- 1.41j) recovers from every lean; without
    feedback the pendulum falls (theta0 cosh(sqrt(E) t) reaches 0.14 rad by
    1.2 s); a lean held exactly at the fall angle that P0 pulls back recovers."""
    leans = np.array([1e-4, 0.05, 0.14])
    kw = {
        "t_end": CRIT.horizon,
        "max_step": 0.005,
        "theta_fall": CRIT.stop_angle,
        "window": CRIT.window,
    }
    p0 = simulate(NonlinearModel(0.2), Gains(2.13, 0.69), leans, **kw)
    assert classify(p0, leans, CRIT).tolist() == [RECOVERS] * 3
    assert p0.peak[2] < 0.14  # the held lean itself is not a peak
    free = simulate(NonlinearModel(0.2), Gains(0.0, 0.0), leans, **kw)
    assert classify(free, leans, CRIT).tolist() == [FALLS] * 3
    expected = np.arccosh(CRIT.stop_angle / leans) / math.sqrt(9.81)
    np.testing.assert_allclose(free.fall_time, expected, atol=2e-5)


def test_limit_cycle_of_settled_and_other_tails():
    t = np.arange(0, 10, 0.01)
    period, amp, mean = 1.37, 0.02, 0.003
    rows = np.stack(
        [
            mean + amp * np.sin(2 * np.pi * t / period),  # a settled cycle
            amp * np.exp(-0.3 * t) * np.sin(2 * np.pi * t / period),  # decaying
            amp * np.exp(0.2 * t) * np.sin(2 * np.pi * t / period),  # growing
            np.full(t.size, 0.01),  # at rest
            np.where(t < 5, amp * np.sin(2 * np.pi * t / period), np.nan),  # fell
            amp * np.sin(2 * np.pi * t / 4.0),  # too slow for 3 periods in 10 s
        ]
    )
    cyc = limit_cycle(t, rows)
    assert cyc.amplitude[0] == pytest.approx(amp, rel=1e-3)
    assert cyc.period[0] == pytest.approx(period, rel=1e-3)
    assert cyc.mean[0] == pytest.approx(mean, abs=1e-5)
    assert np.all(np.isnan(cyc.amplitude[1:])) and np.all(np.isnan(cyc.period[1:]))


def test_limit_cycle_keeps_the_batch_shape_and_short_tails():
    t = np.arange(0, 3, 0.5)
    cyc = limit_cycle(t[:3], np.zeros((2, 4, 3)))
    assert cyc.amplitude.shape == (2, 4) and np.all(np.isnan(cyc.period))
    assert limit_cycle(t, np.zeros((2, t.size))).amplitude.shape == (2,)
