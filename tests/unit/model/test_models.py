import numpy as np
import pytest

from delaystab.model.models import (
    BodyConstants,
    assisted_model,
    pendulum_pda,
    reflex_model,
)


def test_reflex_model_coefficients_follow_eq23():
    c = BodyConstants()
    dde = reflex_model(2.13, 0.69, 0.2)
    assert c.E == pytest.approx(9.81)
    assert dde.delays == (0.2,)
    assert dde.c0 == pytest.approx(9.81)
    assert dde.P[..., 0] == pytest.approx(313.60 * 2.13 / 60)
    assert dde.D[..., 0] == pytest.approx(313.60 * 0.69 / 60)


def test_assisted_model_coefficients_follow_eq27():
    dde = assisted_model(2.13, 0.69, 0.2, [100.0, 200.0], 30.0, 0.1)
    assert dde.shape == (2,)
    assert dde.delays == (0.2, 0.1)
    np.testing.assert_allclose(dde.P[:, 1], [100 / 60, 200 / 60])
    np.testing.assert_allclose(dde.D[:, 1], 0.5)


def test_assisted_model_degenerate_delays():
    merged = assisted_model(2.0, 0.5, 0.2, 60.0, 6.0, 0.2)
    assert merged.delays == (0.2,)
    assert merged.P[..., 0] == pytest.approx(313.6 * 2 / 60 + 1.0)
    instant = assisted_model(2.0, 0.5, 0.2, 60.0, 6.0, 0.0)
    assert instant.c0 == pytest.approx(9.81 - 1.0)
    assert instant.c1 == pytest.approx(-0.1)


def test_pendulum_defaults_reproduce_notes():
    dde = pendulum_pda(1764.0, 600.0, 54.0, 0.2)
    assert dde.c0 == pytest.approx(2.2)
    assert dde.c1 == pytest.approx(-4 / 60)
    assert dde.A[..., 0] == pytest.approx(0.9)


@pytest.mark.parametrize("bad", [{"tau_b": -0.1}, {"tau_b": 0.0}, {"tau_e": -1.0}])
def test_bad_delays_are_rejected(bad):
    kw = {"tau_b": 0.2, "tau_e": 0.1} | bad
    with pytest.raises(ValueError, match="tau_"):
        assisted_model(2.0, 0.5, kw["tau_b"], 1.0, 1.0, kw["tau_e"])


def test_bad_constants_name_the_field():
    with pytest.raises(ValueError, match="inertia"):
        BodyConstants(inertia=0.0)
