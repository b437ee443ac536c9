"""The exact characteristic function and Newton polishing."""

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import assisted_model, pendulum_pda, reflex_model
from delaystab.spectrum.characteristic import (
    characteristic,
    characteristic_derivative,
    newton_polish,
    newton_polish_flat,
)
from delaystab.spectrum.reference import newton_polish_flat as newton_polish_flat_numpy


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


def test_flat_polish_is_the_numpy_iteration_of_the_reference(rng):
    """Same iterates to rounding, same convergence verdicts, same failures: random
    starts near and far from roots (many damped steps, some never converge), a
    start at a critical point (Δ' = 0: the step is not finite) and an equation
    with three delays."""
    n = 6000
    dde = assisted_model(
        rng.uniform(0, 4, n),
        rng.uniform(0, 2, n),
        0.2,
        rng.uniform(0, 3000, n),
        rng.uniform(-100, 800, n),
        0.05,
    )
    lam0 = rng.normal(size=n) * 5 + 1j * np.abs(rng.normal(size=n)) * 30
    for maxiter in (60, 5):
        a = newton_polish_flat_numpy(dde, lam0, maxiter=maxiter)
        b = newton_polish_flat(dde, lam0, maxiter=maxiter)
        np.testing.assert_array_equal(a.converged, b.converged)
        assert a.converged.any() and not a.converged.all()
        both = a.converged
        np.testing.assert_allclose(
            b.root[both], a.root[both], rtol=0, atol=1e-12 * (1 + np.abs(a.root).max())
        )
        np.testing.assert_allclose(b.residual[both], a.residual[both], atol=1e-9)
        assert a.iterations == b.iterations
    # Δ(λ) = -λ² + 1 has Δ'(0) = 0: the first step is not finite, the start fails
    flat = LinearDDE(np.array([1.0, 1.0]), 0.0, (0.1,), P=np.zeros((2, 1)))
    for polish in (newton_polish_flat_numpy, newton_polish_flat):
        r = polish(flat, np.array([0.0, 0.5 + 0j]))
        assert list(r.converged) == [False, True]
        assert r.root[1] == pytest.approx(1.0)
    three = LinearDDE(
        rng.uniform(1, 5, 50),
        0.3,
        (0.05, 0.1, 0.2),
        P=rng.uniform(0, 50, (50, 3)),
        D=rng.uniform(0, 5, (50, 3)),
        A=rng.uniform(0, 0.3, (50, 3)),
    )
    z0 = rng.normal(size=50) + 1j * rng.uniform(0, 10, 50)
    a = newton_polish_flat_numpy(three, z0)
    b = newton_polish_flat(three, z0)
    np.testing.assert_array_equal(a.converged, b.converged)
    np.testing.assert_allclose(b.root[a.converged], a.root[a.converged], atol=1e-10)
