"""The quadrature against Euler–Maruyama simulations of the delay equation.

σ_θ and σ_θ̇ within three batch-means standard errors on delayed cases (P0 at
τ_b = 0.2 s unassisted, an assisted point, one close to the stability boundary)
and on the no-delay oscillator's closed form; the PSD against Welch periodograms
of the simulated traces; the batch-means standard error itself on white samples.
"""

import math

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import BodyConstants, assisted_model, reflex_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.stochastic.measures import psd
from delaystab.stochastic.simulate import (
    MAX_DURATION,
    batch_means,
    rms_estimate,
    simulate_sway,
    step_dividing,
    welch_psd,
)
from delaystab.stochastic.sway import stationary_sway
from delaystab.stochastic.transfer import ScalarTransfer, output_polynomial

J = 60.0
B = 1 / J

CASES = {
    "P0 unassisted": (reflex_model(2.13, 0.69, 0.2), 600.0),
    "P0 assisted": (assisted_model(2.13, 0.69, 0.2, 120.0, 25.0, 0.1), 600.0),
    # Re λ = -0.115 1/s: correlation time ~9 s, a longer run
    "near boundary": (reflex_model(2.13, 0.47, 0.2), 1800.0),
}


def _within_three_se(est, value):
    assert abs(est.value - value) <= 3 * est.stderr, (est, value)
    assert est.stderr < 0.05 * value  # the check has power


@pytest.mark.parametrize("name", CASES)
def test_simulated_sway_agrees_with_the_quadrature(name):
    dde, duration = CASES[name]
    q = stationary_sway(dde, noise_gain=B, intensity=2.0)
    assert q.status == 0
    s = simulate_sway(dde, noise_gain=B, intensity=2.0, duration=duration, seed=7)
    _within_three_se(rms_estimate(s.theta), float(q.measures.values["rms"]))
    _within_three_se(rms_estimate(s.rate), float(q.measures.values["velocity_rms"]))
    md = batch_means(np.abs(s.theta))
    _within_three_se(md, float(q.measures.values["mean_distance"]))


def test_near_boundary_case_is_near_the_boundary():
    dde, _ = CASES["near boundary"]
    assert -0.2 < float(rightmost(dde).spectral_abscissa) < 0


def test_simulation_reproduces_the_no_delay_closed_form():
    c, k, s2 = 40.0, 500.0, 2.0
    dde = LinearDDE(-k / J, -c / J, (1e-3,), P=0.0, D=0.0)
    s = simulate_sway(dde, noise_gain=B, intensity=s2, duration=600.0, seed=3)
    _within_three_se(rms_estimate(s.theta), math.sqrt(s2 / (2 * c * k)))
    _within_three_se(rms_estimate(s.rate), math.sqrt(s2 / (2 * c * J)))


def test_coloured_noise_simulation_agrees_with_the_quadrature():
    dde, _ = CASES["P0 unassisted"]
    q = stationary_sway(dde, noise_gain=B, noise_tau=0.2)
    s = simulate_sway(dde, noise_gain=B, noise_tau=0.2, duration=600.0, seed=5)
    _within_three_se(rms_estimate(s.theta), float(q.measures.values["rms"]))
    _within_three_se(rms_estimate(s.rate), float(q.measures.values["velocity_rms"]))


def test_cop_under_coloured_noise_agrees_with_the_quadrature():
    # y = l theta - (J/(m g)) theta'': with coloured noise theta'' is the recorded
    # right-hand side (no white impulse)
    c = BodyConstants()
    out = output_polynomial("cop", c)
    dde, _ = CASES["P0 unassisted"]
    q = stationary_sway(dde, noise_gain=B, noise_tau=0.1, output=out)
    assert "rms" not in q.measures.band_limited
    s = simulate_sway(dde, noise_gain=B, noise_tau=0.1, duration=600.0, seed=9)
    y = out[0] * s.theta + out[2] * s.acceleration
    _within_three_se(rms_estimate(y), float(q.measures.values["rms"]))


@pytest.mark.parametrize("name", ["P0 unassisted", "P0 assisted"])
def test_psd_matches_welch_periodograms_of_the_traces(name):
    dde, _ = CASES[name]
    s = simulate_sway(dde, noise_gain=B, duration=900.0, replicates=8, seed=11)
    f, pxx = welch_psd(s.theta, s.dt, segment=20.0)
    flat = dde.reshape(1)
    tf = ScalarTransfer(flat, rightmost(flat, k=3).roots, B)
    g = psd(tf, f[None, :])[0]
    for lo, hi in ((0.1, 0.3), (0.3, 0.6), (0.6, 1.0), (1.0, 2.0), (2.0, 4.0)):
        sel = (f >= lo) & (f < hi)
        per_rep = pxx[sel].mean(axis=0)  # one band value per replicate
        se = per_rep.std(ddof=1) / math.sqrt(per_rep.size)
        assert abs(per_rep.mean() - g[sel].mean()) <= 3 * se + 0.02 * g[sel].mean()
        assert se < 0.1 * g[sel].mean()


def test_batch_means_standard_error_on_independent_samples():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((20_000, 4))
    est = batch_means(x, batches=20)
    assert est.stderr == pytest.approx(1 / math.sqrt(x.size), rel=0.3)
    assert abs(est.value) < 4 * est.stderr


def test_step_divides_every_delay():
    h = step_dividing((0.2, 0.124), 1e-3)
    assert h <= 1e-3
    for t in (0.2, 0.124):
        assert abs(t / h - round(t / h)) < 1e-9
    assert step_dividing((0.2,), 1e-3) == pytest.approx(1e-3)


def test_incommensurate_delays_are_refused():
    with pytest.raises(ValueError, match="divides the delays"):
        step_dividing((0.2, 0.2 * math.sqrt(2) / 7), 1e-3)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"duration": 0.0}, "duration"),
        ({"duration": MAX_DURATION + 1}, "duration"),
        ({"replicates": 0}, "replicates"),
        ({"intensity": 0.0}, "noise intensity"),
        ({"noise_tau": -1.0}, "noise_tau"),
    ],
)
def test_bad_simulation_options_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        simulate_sway(reflex_model(2.13, 0.69, 0.2), noise_gain=B, **kw)


def test_a_batch_is_refused():
    with pytest.raises(ValueError, match="one equation"):
        simulate_sway(reflex_model([2.13, 2.0], 0.69, 0.2), noise_gain=B)
