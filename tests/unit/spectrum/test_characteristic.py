"""The exact characteristic function and Newton polishing."""

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import assisted_model, pendulum_pda, reflex_model
from delaystab.spectrum.characteristic import (
    characteristic,
    characteristic_derivative,
    newton_polish,
)


def test_characteristic_matches_the_notes_formula(rng):
    lam = rng.normal(size=5) + 1j * rng.normal(size=5) * 5
    dde = assisted_model(2.13, 0.69, 0.2, 300.0, 40.0, 0.08)
    expected = (
        -(lam**2)
        + 9.81
        - 313.6 / 60 * (2.13 + 0.69 * lam) * np.exp(-0.2 * lam)
        - (300.0 + 40.0 * lam) / 60 * np.exp(-0.08 * lam)
    )
    got = np.array([complex(characteristic(dde, z)) for z in lam])
    np.testing.assert_allclose(got, expected, rtol=1e-13)


def test_derivative_against_central_differences(rng):
    dde = pendulum_pda(2940.0, 600.0, 54.0, 0.2)
    lam = 0.3 + 4.0j
    h = 1e-6
    fd = (characteristic(dde, lam + h) - characteristic(dde, lam - h)) / (2 * h)
    assert characteristic_derivative(dde, lam) == pytest.approx(fd, rel=1e-7)


def test_evaluation_axes_after_the_batch_axes():
    dde = reflex_model(np.array([1.0, 2.0]), 0.5, 0.2)
    lam = np.array([[0.1, 1j, -2.0], [0.0, 3 + 1j, 1.0]])
    out = characteristic(dde, lam)
    assert out.shape == (2, 3)
    assert out[1, 1] == pytest.approx(characteristic(dde[1], lam[1, 1]))


def test_newton_finds_exact_roots_of_a_polynomial_case():
    # P = D = 0: Delta = -l^2 + c1 l + c0 with roots (c1 +- sqrt(c1^2 + 4 c0)) / 2
    dde = LinearDDE(6.0, -1.0, (0.3,))
    res = newton_polish(dde, np.array([1.5 + 0.1j, -2.5 - 0.1j]))
    np.testing.assert_allclose(np.sort(res.root.real), [-3.0, 2.0], atol=1e-14)
    assert res.converged.all()
