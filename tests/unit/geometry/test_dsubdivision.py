"""D-subdivision curves: closed form, frequency bound, sampling, units."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.axes import (
    GainAxes,
    exoskeleton_scale,
    pendulum_scale,
    reflex_scale,
)
from delaystab.geometry.dsubdivision import (
    branch_points,
    dsubdivision,
    line_position,
    omega_bound,
    remainder,
)
from delaystab.model.models import (
    BodyConstants,
    PendulumParameters,
    assisted_model,
    pendulum_pda,
    reflex_model,
)
from delaystab.spectrum.characteristic import characteristic

# (equation, free term) for the three gain planes of the paper
CASES = {
    "fig2-pendulum": (pendulum_pda(0.0, 0.0, 54.0, 0.2), 0),
    "fig3b-reflex": (reflex_model(0.0, 0.0, 0.2), 0),
    "fig4-exoskeleton": (assisted_model(2.13, 0.69, 0.2, 0.0, 0.0, 0.1), 1),
    "fig5b-exoskeleton": (assisted_model(3.5, 1.6, 0.2, 0.0, 0.0, 0.071), 1),
}


@pytest.mark.parametrize("name", CASES)
def test_branch_points_are_roots_on_the_axis(name):
    dde, term = CASES[name]
    w = np.linspace(0.05, 80.0, 400)
    x, y = branch_points(dde, term, w)
    val = characteristic(dde.with_term(term, x, y), 1j * w)
    size = w**2 + np.abs(x) + w * np.abs(y) + 1.0
    assert np.max(np.abs(val) / size) < 1e-12


@pytest.mark.parametrize("name", CASES)
def test_line_is_a_root_at_zero_and_branch_starts_on_it(name):
    dde, term = CASES[name]
    lx = line_position(dde, term)
    for y in (-50.0, 0.0, 3.0, 700.0):
        assert abs(characteristic(dde.with_term(term, lx, y), 0j)) < 1e-12 * (
            1 + abs(y)
        )
    x0, y0 = branch_points(dde, term, np.array([0.0]))
    x1, y1 = branch_points(dde, term, np.array([1e-6]))
    assert x0[0] == pytest.approx(lx, abs=1e-12)
    assert x1[0] == pytest.approx(x0[0], rel=1e-9, abs=1e-9)
    assert y1[0] == pytest.approx(y0[0], rel=1e-9, abs=1e-9)


def test_exoskeleton_closed_form_matches_the_hint():
    """K_pe + i w K_de = J G e^{i w tau_e}, G = w^2 + E - (T/J)(...)e^{-i w tau_b}."""
    c = BodyConstants()
    kp, kd, tb, te = 2.13, 0.69, 0.2, 0.1
    dde = assisted_model(kp, kd, tb, 0.0, 0.0, te)
    w = np.linspace(0.0, 40.0, 101)[1:]
    G = (
        w**2
        + c.E
        - c.torque_scale / c.inertia * (kp + 1j * w * kd) * np.exp(-1j * w * tb)
    )
    ref = c.inertia * G * np.exp(1j * w * te)
    x, y = branch_points(dde, 1, w)
    u, v = exoskeleton_scale(c).to_user(x, y)
    np.testing.assert_allclose(u, ref.real, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(v, ref.imag / w, rtol=1e-12, atol=1e-9)
    # omega = 0: the vertical line K_pe = J G(0) = mgl - T Kpb_bar
    lx = exoskeleton_scale(c).to_user(line_position(dde, 1), 0.0)[0]
    assert lx == pytest.approx(60 * 9.81 - 313.6 * kp)


def test_remainder_drops_only_the_free_gains():
    dde = assisted_model(2.13, 0.69, 0.2, 500.0, 80.0, 0.1)
    lam = np.array([0.3 + 2j, -1 + 7j])
    full = characteristic(dde, lam)
    R = remainder(dde, 1, lam)
    np.testing.assert_allclose(R - (500 + 80 * lam) / 60 * np.exp(-lam * 0.1), full)


@pytest.mark.parametrize("name", CASES)
def test_omega_bound_keeps_later_frequencies_outside(name):
    dde, term = CASES[name]
    window = (-3000.0, 4000.0, -200.0, 900.0)
    wb = omega_bound(dde, term, window)
    w = np.linspace(wb, 20 * wb, 20000)
    x, y = branch_points(dde, term, w)
    inside = (x >= window[0]) & (x <= window[1]) & (y >= window[2]) & (y <= window[3])
    assert not inside.any()
    # and the bound is not absurdly loose: the curve is inside at some lower w
    w = np.linspace(1e-3, wb, 20000)
    x, y = branch_points(dde, term, w)
    inside = (x >= window[0]) & (x <= window[1]) & (y >= window[2]) & (y <= window[3])
    assert inside.any()


def test_omega_bound_rejects_unstable_neutral_chain():
    with pytest.raises(ValueError, match="sum"):
        omega_bound(pendulum_pda(0, 0, 60.0, 0.2), 0, (0, 1, 0, 1))


@pytest.mark.parametrize("name", CASES)
def test_dsubdivision_chord_tolerance_and_coverage(name):
    dde, term = CASES[name]
    axes = exoskeleton_scale() if term == 1 else GainAxes()
    window = (0.0, 1500.0, 0.0, 800.0) if term == 1 else (-30.0, 80.0, -5.0, 15.0)
    tol = 1e-4
    c = dsubdivision(dde, term, window, axes=axes, chord_tol=tol)
    wx, wy = window[1] - window[0], window[3] - window[2]
    assert c.omega_max == pytest.approx(
        omega_bound(dde, term, axes.window_to_model(window))
    )
    for pts, w in zip(c.branches, c.omegas, strict=True):
        assert np.all(np.diff(w) > 0)
        mid = 0.5 * (w[1:] + w[:-1])
        u, v = axes.to_user(*branch_points(dde, term, mid))
        du = (u - 0.5 * (pts[1:, 0] + pts[:-1, 0])) / wx
        dv = (v - 0.5 * (pts[1:, 1] + pts[:-1, 1])) / wy
        inside = (pts[1:, 0] > window[0]) & (pts[1:, 0] < window[1])
        assert np.all(np.hypot(du, dv)[inside] <= tol * 1.0001)
    # every densely sampled curve point inside the window lies in some branch's
    # omega range
    w = np.linspace(0.0, c.omega_max, 50_000)
    u, v = axes.to_user(*branch_points(dde, term, w))
    ins = (u > window[0]) & (u < window[1]) & (v > window[2]) & (v < window[3])
    covered = np.zeros_like(ins)
    for ww in c.omegas:
        covered |= (w >= ww[0]) & (w <= ww[-1])
    assert np.all(covered[ins])
    assert ins.any()


def test_refined_halves_every_segment():
    dde, term = CASES["fig4-exoskeleton"]
    c = dsubdivision(dde, term, (0, 1500, 0, 800), axes=exoskeleton_scale())
    r = c.refined(dde)
    for a, b in zip(c.omegas, r.omegas, strict=True):
        assert len(b) == 2 * len(a) - 1
        np.testing.assert_array_equal(b[0::2], a)
    for a, b in zip(c.branches, r.branches, strict=True):
        np.testing.assert_allclose(b[0::2], a, rtol=1e-12, atol=1e-9)


def test_no_window_gives_the_first_turn():
    dde, term = CASES["fig3b-reflex"]
    c = dsubdivision(dde, term, axes=reflex_scale())
    assert len(c.branches) == 1
    assert c.omega_max == pytest.approx(2 * np.pi / 0.2)
    assert c.omegas[0][0] == 0.0
    # first point is on the line K̄pb = J E / T
    assert c.branches[0][0, 0] == c.line_x
    assert c.line_x == pytest.approx(60 * 9.81 / 313.6)
    with pytest.raises(ValueError, match="window"):
        c.line_segment()


def test_units():
    c = BodyConstants()
    ex = exoskeleton_scale(c)
    assert ex.scale == (60.0, 60.0)
    rf = reflex_scale(c)
    assert rf.scale[0] == pytest.approx(60.0 / 313.6)
    pe = pendulum_scale(PendulumParameters())
    assert pe.to_user(0.9, 10.0) == pytest.approx((54.0, 600.0))
    ax = GainAxes((2.0, -3.0), (1.0, 0.5))
    u, v = ax.to_user(4.0, 2.5)
    assert (float(u), float(v)) == (6.0, -6.0)
    assert tuple(map(float, ax.to_model(u, v))) == (4.0, 2.5)
    assert ax.window_to_model((0, 2, -6, 3)) == (1.0, 2.0, -0.5, 2.5)
    with pytest.raises(ValueError):
        GainAxes((0.0, 1.0))


def test_argument_errors():
    dde, _ = CASES["fig4-exoskeleton"]
    with pytest.raises(ValueError, match="term"):
        branch_points(dde, 2, [1.0])
    with pytest.raises(TypeError, match="term"):
        branch_points(dde, 1.0, [1.0])
    with pytest.raises(ValueError, match="omega"):
        branch_points(dde, 1, [-1.0])
    batch = assisted_model([2.13, 2.0], 0.69, 0.2, 0.0, 0.0, 0.1)
    with pytest.raises(ValueError, match="one equation"):
        branch_points(batch, 1, [1.0])
    with pytest.raises(ValueError, match="window"):
        dsubdivision(dde, 1, (1, 0, 0, 1))
    with pytest.raises(ValueError, match="chord_tol"):
        dsubdivision(dde, 1, (0, 1, 0, 1), chord_tol=0.0)
