"""The nonlinear model: eqs. 17-22 as specified, options, bad inputs."""

import numpy as np
import pytest

from delaystab.model.models import BodyConstants, assisted_model
from delaystab.timedomain.kernel import RightHandSide
from delaystab.timedomain.model import Gains, NonlinearModel, velocity_factors

J, MGL = 60.0, 60.0 * 9.81 * 1.0


def tp(th):  # eq. 20a, transcribed
    return -1100.60 * th**2 + 28.25 * th + 404.72


def td(th):  # eq. 20b
    return -191.30 * th**2 - 107.97 * th + 91.12


def test_the_bracket_at_upright_is_the_torque_scale_of_eq_23():
    m = NonlinearModel(0.2)
    assert m.bracket(np.array(0.0), np.array(0.0)) == pytest.approx(313.60, abs=1e-12)
    assert m.constants.torque_scale == 313.60


def test_acceleration_is_eq_19_with_the_fits_and_eq_22(rng):
    th, om = rng.uniform(-0.14, 0.14, 50), rng.uniform(-1, 1, 50)
    u, te = rng.uniform(-1, 1, 50), rng.uniform(-40, 40, 50)
    muscle = u * (tp(th) * (1 + 0.095 * om) - td(th) * (1 - 0.095 * om))
    expected = (MGL * th - muscle - te) / J
    got = NonlinearModel(0.2, 0.1).acceleration(th, om, u, te)
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-13)
    sin = NonlinearModel(0.2, gravity="sin").acceleration(th, om, u, te)
    np.testing.assert_allclose(sin - got, MGL * (np.sin(th) - th) / J, atol=1e-13)


def test_eq_21_as_printed_and_its_mirror_image():
    w = np.array([-20.0, -5.7 - 1e-9, -5.7, 0.0, 3.0, 16.0, 16.0 + 1e-9, 30.0])
    p, d = velocity_factors(w, "ashby")
    np.testing.assert_allclose(
        p, [1.5, 1.5, 1 - 0.095 * 5.7, 1, 1.285, 2.52, 0, 0], atol=1e-12
    )
    # the two discontinuities the docs describe: 2.52 -> 0 at 16, 0.4585 -> 1.5
    assert p[5] == pytest.approx(2.52) and p[6] == 0
    assert p[2] == pytest.approx(0.4585) and p[1] == 1.5
    np.testing.assert_array_equal(d, velocity_factors(-w, "ashby")[0])
    # eq. 22 agrees with eq. 21 between the jumps
    mid = w[2:6]
    np.testing.assert_allclose(velocity_factors(mid, "linear")[0], p[2:6])
    np.testing.assert_allclose(velocity_factors(mid, "linear")[1], 1 - 0.095 * mid)


def test_the_linearization_of_the_nonlinear_model_is_eq_27():
    """Finite-difference derivatives at upright match the coefficients of
    eq. 27 as the spectral code builds it (delaystab.model.assisted_model)."""
    m = NonlinearModel(0.2, 0.1)
    kpb, kdb, kpe, kde = 2.13, 0.69, 300.0, 100.0
    dde = assisted_model(kpb, kdb, 0.2, kpe, kde, 0.1)
    eps = 1e-7

    def acc(th=0.0, om=0.0, thb=0.0, omb=0.0, the=0.0, ome=0.0):
        u = m.activation(np.array(kpb * thb + kdb * omb))
        te = m.exo_torque(np.array(kpe * the + kde * ome), np.inf)
        return float(m.acceleration(np.array(th), np.array(om), u, te))

    def d(**kw):
        (key,) = kw
        return (acc(**{key: eps}) - acc(**{key: -eps})) / (2 * eps)

    assert d(th=1) == pytest.approx(float(dde.c0), rel=1e-8)
    assert d(om=1) == pytest.approx(float(dde.c1), abs=1e-8)
    assert -d(thb=1) == pytest.approx(float(dde.P[0]), rel=1e-8)
    assert -d(omb=1) == pytest.approx(float(dde.D[0]), rel=1e-8)
    assert -d(the=1) == pytest.approx(float(dde.P[1]), rel=1e-8)
    assert -d(ome=1) == pytest.approx(float(dde.D[1]), rel=1e-8)


def test_the_linear_flag_is_eq_27_exactly(rng):
    """With linear=True the right-hand side is c0 θ − Σ (P θ_k + D ω_k) of the
    LinearDDE of eq. 27, at any state (not only near upright)."""
    kpb, kdb, kpe, kde = 1.8, 1.0, 350.0, 120.0
    dde = assisted_model(kpb, kdb, 0.2, kpe, kde, 0.1)
    m = NonlinearModel(0.2, 0.1, linear=True)
    th, om, thb, omb, the, ome = rng.uniform(-3, 3, (6, 40))
    u = m.activation(kpb * thb + kdb * omb)
    te = m.exo_torque(kpe * the + kde * ome, np.inf)
    got = m.acceleration(th, om, u, te)
    P, D = dde.P, dde.D
    ref = (
        dde.c0 * th + dde.c1 * om - (P[0] * thb + D[0] * omb + P[1] * the + D[1] * ome)
    )
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)
    assert np.all(np.abs(u) > 0) and np.max(np.abs(u)) > 1  # not clipped


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"velocity_model": "ashby"},
        {"gravity": "sin"},
        {"linear": True},
    ],
)
def test_the_in_place_kernel_equals_the_readable_acceleration(rng, kw):
    m = NonlinearModel(0.2, 0.1, **kw)
    f = RightHandSide(m, 64)
    th, om = rng.uniform(-0.3, 0.3, 64), rng.uniform(-20, 20, 64)
    u, te = rng.uniform(-1, 1, 64), rng.uniform(-50, 50, 64)
    out = np.empty(64)
    f(th, om, u, te / J, out)
    np.testing.assert_allclose(
        out, m.acceleration(th, om, u, te), rtol=1e-13, atol=1e-12
    )


def test_clip_and_saturation():
    m = NonlinearModel(0.2, 0.1)
    np.testing.assert_array_equal(
        m.activation(np.array([-3.0, 0.5, 2.0])), [-1, 0.5, 1]
    )
    np.testing.assert_array_equal(
        m.exo_torque(np.array([-50.0, 10.0, 50.0]), np.array([40.0, 40.0, 40.0])),
        [-40, 10, 40],
    )


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"tau_b": 0.0}, "tau_b"),
        ({"tau_b": np.nan}, "tau_b"),
        ({"tau_b": 0.2, "tau_e": -0.1}, "tau_e"),
        ({"tau_b": 0.2, "velocity_model": "hill"}, "velocity_model"),
        ({"tau_b": 0.2, "gravity": "cos"}, "gravity"),
        ({"tau_b": 0.2, "linear": True, "gravity": "sin"}, "linear"),
        (
            {"tau_b": 0.2, "constants": BodyConstants(torque_scale=300.0)},
            "torque_scale",
        ),
    ],
)
def test_bad_models_are_rejected(kw, match):
    with pytest.raises(ValueError, match=match):
        NonlinearModel(**kw)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((np.nan, 0.69), "Kpb_bar"),
        ((2.13, 0.69, np.inf), "Kpe"),
        ((2.13, 0.69, 0, 0, 0.0), "torque_limit"),
        ((2.13, 0.69, 0, 0, -5.0), "torque_limit"),
        ((2.13, 0.69, 0, 0, np.nan), "torque_limit"),
    ],
)
def test_bad_gains_are_rejected(args, match):
    with pytest.raises(ValueError, match=match):
        Gains(*args)


def test_gains_broadcast_and_index():
    g = Gains(2.13, 0.69, np.arange(3.0)[:, None], np.arange(4.0)[None, :], 40.0)
    assert g.shape == (3, 4) and g.size == 12
    assert g.ravel().shape == (12,)
    assert g[1, 2].Kpe == 1.0 and g[1, 2].Kde == 2.0
    assert g.broadcast_to((2, 3, 4)).shape == (2, 3, 4)
