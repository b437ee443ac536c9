"""The posturography measures against closed forms and independent quadrature.

No delay: :math:`J\\ddot\\theta + c\\dot\\theta + k\\theta = n` has
:math:`\\sigma_\\theta^2 = \\sigma^2/(2ck)` and :math:`\\sigma_{\\dot\\theta}^2 =
\\sigma^2/(2cJ)`. With delays: the band measures against a dense trapezoid
cumulative sum and QUADPACK moments of :math:`|H|^2` on the complex
characteristic function (tests/unit/stochastic/reference.py).
"""

import math

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import BodyConstants, assisted_model, reflex_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.stochastic.measures import (
    BAND_MEASURES,
    FULL_MEASURES,
    band_limited,
    check_band,
    sway_measures,
)
from delaystab.stochastic.transfer import ScalarTransfer, output_polynomial

from .reference import integral_reference, quantile_reference

J = 60.0
B = 1 / J


def _oscillator(c, k):
    """J θ'' + c θ' + k θ = n as a LinearDDE: a tiny delay with zero gains."""
    return LinearDDE(-k / J, -c / J, (1e-3,), P=0.0, D=0.0)


def _poles(c, k):
    r = np.roots([J, c, k])
    return r[r.imag >= 0][:1].reshape(1, 1) if np.any(r.imag > 0) else r[:1][None]


@pytest.mark.parametrize(("c", "k", "s2"), [(40.0, 500.0, 2.0), (5.0, 120.0, 0.3),
                                            (300.0, 2000.0, 1.0)])  # fmt: skip
def test_no_delay_closed_forms(c, k, s2):
    dde = _oscillator(c, k).reshape(1)
    m = sway_measures(ScalarTransfer(dde, _poles(c, k), B), intensity=s2)
    var, vvar = s2 / (2 * c * k), s2 / (2 * c * J)
    assert m.values["rms"][0] ** 2 == pytest.approx(var, rel=1e-9)
    assert m.values["velocity_rms"][0] ** 2 == pytest.approx(vvar, rel=1e-9)
    assert m.values["mean_distance"][0] == pytest.approx(
        math.sqrt(2 / math.pi * var), rel=1e-9
    )
    assert m.values["mean_frequency"][0] == pytest.approx(
        math.sqrt(vvar / var) / (4 * math.sqrt(2)), rel=1e-9
    )
    assert m.errors["rms"][0] < 1e-6 * m.values["rms"][0]
    assert m.band_limited == ()


CASES = {
    "P0 unassisted": reflex_model(2.13, 0.69, 0.2),
    "P0 assisted": assisted_model(2.13, 0.69, 0.2, 120.0, 25.0, 0.1),
    "near boundary": reflex_model(2.13, 0.44, 0.2),
}


def _measures(dde, band=(0.15, 5.0), **kw):
    flat = dde.reshape(1)
    tf = ScalarTransfer(flat, rightmost(flat, k=3).roots, B, **kw)
    return sway_measures(tf, band=band), tf


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("band", [(0.15, 5.0), (0.05, 2.0)])
def test_band_measures_against_independent_references(name, band):
    dde = CASES[name]
    m, tf = _measures(dde, band)
    peaks = (abs(tf.poles[0, 0].imag),)
    w = (2 * math.pi * band[0], 2 * math.pi * band[1])
    mom = [integral_reference(dde, B, p, lo=w[0], hi=w[1], peaks=peaks)
           for p in range(3)]  # fmt: skip
    m0, m1, m2 = (mom[p] / (2 * math.pi) ** p for p in range(3))
    assert m.values["centroidal_frequency"][0] == pytest.approx(
        math.sqrt(m2 / m0), rel=1e-8
    )
    assert m.values["frequency_dispersion"][0] == pytest.approx(
        math.sqrt(1 - m1**2 / (m0 * m2)), rel=1e-7
    )
    for name_q, q in (("f50", 0.5), ("f95", 0.95)):
        ref = quantile_reference(dde, B, band, q)
        # the trapezoid reference is good to ~1e-8 Hz on 400001 points
        assert m.values[name_q][0] == pytest.approx(ref, abs=1e-7)
        assert band[0] <= m.values[name_q][0] <= band[1]
    assert np.all(np.isfinite([m.errors[k][0] for k in BAND_MEASURES]))


def test_f50_f95_of_a_flat_spectrum_are_the_band_fractions():
    # |H|^2 ~ const where the oscillator is far stiffer than the band: f_q is
    # f_lo + q (f_hi - f_lo) within the spectrum's slope
    dde = _oscillator(3.0e4, 4.0e8).reshape(1)
    m = sway_measures(ScalarTransfer(dde, _poles(3.0e4, 4.0e8), B), band=(0.2, 1.0))
    assert m.values["f50"][0] == pytest.approx(0.6, abs=1e-4)
    assert m.values["f95"][0] == pytest.approx(0.96, abs=1e-4)


def test_cop_under_white_noise_is_band_limited():
    c = BodyConstants()
    dde = CASES["P0 unassisted"]
    m, tf = _measures(dde, output=output_polynomial("cop", c))
    assert tf.decay == 0
    assert set(m.band_limited) == set(FULL_MEASURES)
    # the band-limited rms is the integral over [0, f_hi]
    out = output_polynomial("cop", c)
    peaks = (abs(tf.poles[0, 0].imag),)
    ref = integral_reference(dde, B, 0, output=out, hi=2 * math.pi * 5.0, peaks=peaks)
    assert m.values["rms"][0] == pytest.approx(math.sqrt(ref / math.pi), rel=1e-8)


@pytest.mark.slow  # QUADPACK's reference on the slowly decaying tail
def test_cop_under_coloured_noise_has_a_full_range_rms():
    c = BodyConstants()
    dde = CASES["P0 unassisted"]
    out = output_polynomial("cop", c)
    m, tf = _measures(dde, output=out, noise_tau=0.1)
    assert tf.decay == 1
    assert "rms" not in m.band_limited and "velocity_rms" in m.band_limited
    peaks = (abs(tf.poles[0, 0].imag),)
    ref = math.sqrt(
        integral_reference(dde, B, 0, output=out, noise_tau=0.1, peaks=peaks) / math.pi
    )
    # within the reported error estimate (the tail decays as 1/omega^2 only)
    assert abs(m.values["rms"][0] - ref) <= m.errors["rms"][0]
    assert m.errors["rms"][0] < 1e-5 * ref


def test_com_is_length_times_theta():
    c = BodyConstants(length=0.9)
    dde = CASES["P0 assisted"]
    th, _ = _measures(dde)
    com, _ = _measures(dde, output=output_polynomial("com", c))
    assert com.values["rms"][0] == pytest.approx(0.9 * th.values["rms"][0], rel=1e-12)
    assert com.values["f50"][0] == pytest.approx(th.values["f50"][0], rel=1e-9)


def test_a_batch_gives_the_pointwise_values():
    dde = assisted_model(2.13, 0.69, 0.2, [[0.0, 60.0], [150.0, 20.0]], 30.0, 0.1)
    roots = rightmost(dde, k=3).roots
    batch = sway_measures(ScalarTransfer(dde, roots, B))
    for idx in np.ndindex(2, 2):
        one = sway_measures(ScalarTransfer(dde[idx].reshape(1), roots[idx][None], B))
        for name in ("rms", "velocity_rms", "f50", "f95"):
            assert batch.values[name][idx] == pytest.approx(one.values[name][0],
                                                            rel=1e-12)  # fmt: skip


def test_band_limited_by_decay():
    assert band_limited(2) == ()
    assert band_limited(1) == ("velocity_rms", "mean_velocity", "mean_frequency")
    assert set(band_limited(0)) == set(FULL_MEASURES)


@pytest.mark.parametrize("band", [(5.0, 1.0), (-0.1, 2.0), (0.1, 500.0), ("a", 1)])
def test_bad_band_is_refused_naming_the_range(band):
    with pytest.raises(ValueError, match="band"):
        check_band(band)


def test_bad_intensity_is_refused():
    dde = CASES["P0 unassisted"].reshape(1)
    tf = ScalarTransfer(dde, rightmost(dde, k=3).roots, B)
    with pytest.raises(ValueError, match="noise intensity"):
        sway_measures(tf, intensity=-1.0)


def test_neutral_model_is_refused():
    dde = LinearDDE(-2.0, -0.1, (0.2,), P=1.0, D=0.5, A=0.3)
    with pytest.raises(ValueError, match="retarded"):
        ScalarTransfer(dde, np.zeros(1), B)
