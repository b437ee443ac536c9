"""D-subdivision of the gain plane of a vector system (PD planes)."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.axes import exoskeleton_scale
from delaystab.geometry.dsubdivision import (
    branch_points,
    dsubdivision,
    line_position,
    omega_bound,
)
from delaystab.model import assisted_model
from delaystab.model.bodies import build_model
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.system import relative_residual

J = 60.0
W = np.linspace(0.0, 40.0, 801)


def test_paper_system_curve_is_the_scalar_curve_times_j():
    dde = assisted_model(2.13, 0.69, 0.2, 0.0, 0.0, 0.1)
    sys = build_model("paper", tau_e=0.1)
    xs, ys = branch_points(dde, 1, W)
    xv, yv = branch_points(sys, None, W)
    np.testing.assert_allclose(xv, J * xs, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(yv, J * ys, rtol=1e-12, atol=1e-9)
    assert line_position(sys, None) == pytest.approx(J * line_position(dde, 1), 1e-12)
    curves_s = dsubdivision(dde, 1, (0, 1000, 0, 300), axes=exoskeleton_scale())
    curves_v = dsubdivision(sys, None, (0, 1000, 0, 300))
    assert curves_v.line_x == pytest.approx(curves_s.line_x, rel=1e-12)
    assert curves_v.term is None and curves_v.tau == 0.1
    # every vector-path point lies on the scalar curve at its own frequency
    for b, w in zip(curves_v.branches, curves_v.omegas, strict=True):
        x, y = branch_points(dde, 1, w)
        np.testing.assert_allclose(b, np.column_stack([J * x, J * y]), atol=1e-8)


@pytest.mark.parametrize(
    ("name", "params"),
    [("double-pendulum", {}), ("activation", {}), ("paper", {"tau_d": 0.02})],
)
def test_boundary_points_are_roots_on_the_imaginary_axis(name, params):
    sys = build_model(name, params, tau_e=0.1)
    w = W[1:]
    g1, g2 = branch_points(sys, None, w)
    on = sys.with_gains(g1, g2)
    assert np.max(relative_residual(on, 1j * w)) < 1e-11
    # the line: a root at 0 for any g2
    x0 = line_position(sys, None)
    line = sys.with_gains(x0, np.array([-50.0, 0.0, 80.0]))
    assert np.max(relative_residual(line, np.zeros(3, complex))) < 1e-12


def test_branch_starts_at_its_limit_on_the_line():
    sys = build_model("double-pendulum", tau_e=0.1)
    x, y = branch_points(sys, None, np.array([0.0, 1e-6]))
    assert x[0] == pytest.approx(line_position(sys, None), rel=1e-12)
    assert x[1] == pytest.approx(x[0], rel=1e-8, abs=1e-6)
    assert y[1] == pytest.approx(y[0], rel=1e-5, abs=1e-4)


@pytest.mark.parametrize(
    ("name", "params"),
    [("paper", {}), ("double-pendulum", {}), ("activation", {}),
     ("paper", {"tau_d": 0.02})],
)  # fmt: skip
def test_beyond_the_bound_the_curve_stays_outside_the_window(name, params):
    window = (-500.0, 2000.0, -100.0, 400.0)
    sys = build_model(name, params, tau_e=0.1)
    om = omega_bound(sys, None, window)
    assert np.isfinite(om) and om > 0
    w = np.linspace(om, 20 * om, 200_001)
    x, y = branch_points(sys, None, w)
    inside = (x >= window[0]) & (x <= window[1]) & (y >= window[2]) & (y <= window[3])
    assert not inside.any()


def test_a_plane_that_is_not_pd_is_refused():
    A0 = np.array([[0.0, 1.0], [9.81, 0.0]])
    plane = GainPlane(0.1, [0, 1.0], [1.0, 0], [1.0, 1.0])
    sys = DelaySystem(A0, (0.2,), [[[0, 0], [-11.0, -3.6]]], plane=plane)
    with pytest.raises(ValueError, match="plane: not a PD plane"):
        branch_points(sys, None, W)


def test_neutral_system_needs_an_explicit_frequency_range():
    A0 = np.array([[0.0, 1.0], [2.0, 0.0]])
    plane = GainPlane(0.1, [0, 1.0], [1.0, 0], [0, 1.0])
    sys = DelaySystem(A0, (0.2,), [[[0, 0], [-30.0, -5.0]]], neutral=(0.2,),
                      B=[[[0, 0], [0, -0.5]]], plane=plane)  # fmt: skip
    with pytest.raises(ValueError, match="give omega_max"):
        dsubdivision(sys, None, (0, 10, 0, 10))
    curves = dsubdivision(sys, None, (0, 10, 0, 10), omega_max=50.0)
    assert curves.omega_max == 50.0


def exo_axes():
    from delaystab.geometry.axes import GainAxes

    base = exoskeleton_scale()
    return GainAxes((1.0, 1.0), names=base.names, units=base.units)


def test_paper_system_region_has_the_scalar_area():
    from delaystab.geometry.regions import exoskeleton_region, stable_region

    scalar = exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    sys = build_model("paper", tau_e=0.1)
    vector = stable_region(sys, None, window="first-quadrant", axes=exo_axes())
    assert vector.area == pytest.approx(scalar.area, rel=1e-9)
    assert vector.unstable_roots == scalar.unstable_roots


def test_double_pendulum_region_agrees_with_rightmost_roots_off_its_boundary():
    import shapely

    from delaystab.geometry.regions import stable_region
    from delaystab.spectrum.system import rightmost_system

    sys = build_model("double-pendulum", tau_e=0.1)
    r = stable_region(sys, None, window="first-quadrant", axes=exo_axes(), rtol=1e-4)
    assert r.area > 0
    x0, x1, y0, y1 = r.bbox
    X, Y = np.meshgrid(np.linspace(x0, x1, 30), np.linspace(y0, y1, 30), indexing="ij")
    alpha = rightmost_system(sys.with_gains(X, Y)).spectral_abscissa
    pts = shapely.points(X.ravel(), Y.ravel())
    inside = shapely.contains(r.polygons, pts)
    far = shapely.distance(r.polygons.boundary, pts) > 1e-3 * (x1 - x0)
    np.testing.assert_array_equal(inside[far], (alpha.ravel() < 0)[far])
    assert far.sum() > 800
