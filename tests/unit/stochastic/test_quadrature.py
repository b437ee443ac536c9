"""The Gauss–Kronrod rule and the spectral integrals against independent references.

The rule's constants against numpy's Gauss–Legendre nodes and exact polynomial
integrals; the integrals of :math:`|H|^2` and :math:`\\omega^2|H|^2` of delayed
models (one just inside the stability boundary) against QUADPACK's adaptive
quadrature on the complex characteristic function; the reported error estimate
bounds the actual error.
"""

import math

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import assisted_model, reflex_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.stochastic.quadrature import (
    GAUSS7_WEIGHTS,
    KRONROD15_NODES,
    KRONROD15_WEIGHTS,
    LADDER,
    breakpoints,
    panel_integrals,
    tail_integrals,
    tail_start,
)
from delaystab.stochastic.transfer import ScalarTransfer

from .reference import h2_complex, integral_reference

B = 1 / 60


def test_gauss_nodes_and_weights_are_numpys_gauss_legendre():
    x, w = np.polynomial.legendre.leggauss(7)
    assert np.allclose(KRONROD15_NODES[1::2], x, atol=1e-15)
    assert np.allclose(GAUSS7_WEIGHTS[1::2], w, atol=1e-15)
    assert np.all(GAUSS7_WEIGHTS[0::2] == 0)


@pytest.mark.parametrize("degree", range(0, 23))
def test_kronrod_rule_is_exact_to_degree_22(degree):
    exact = (1 - (-1) ** (degree + 1)) / (degree + 1)
    assert KRONROD15_WEIGHTS @ KRONROD15_NODES**degree == pytest.approx(
        exact, abs=1e-14
    )
    if degree <= 13:
        assert GAUSS7_WEIGHTS @ KRONROD15_NODES**degree == pytest.approx(
            exact, abs=1e-14
        )


def test_kronrod_rule_is_not_exact_at_degree_24():
    # the rule can fail: degree 24 is beyond its exactness
    assert abs(KRONROD15_WEIGHTS @ KRONROD15_NODES**24 - 2 / 25) > 1e-10


CASES = {
    "P0 unassisted": reflex_model(2.13, 0.69, 0.2),
    "P0 assisted": assisted_model(2.13, 0.69, 0.2, 120.0, 25.0, 0.1),
    "near boundary": reflex_model(2.13, 0.44, 0.2),
    # Re λ = -0.0017 1/s at 12.7 rad/s: a peak 1e-4 of its frequency wide
    "at the boundary": assisted_model(2.13, 0.69, 0.2, 210.56, 758.88, 0.1),
}


def _transfer(dde):
    flat = dde.reshape(1)
    return ScalarTransfer(flat, rightmost(flat, k=3).roots, B)


def _integrals(tf):
    w_hi = 2 * math.pi * 5
    omega_c = tail_start(tf.poles, w_hi)
    cuts = np.unique(np.concatenate([LADDER, [2 * math.pi * 0.15, w_hi]]))
    bp = breakpoints(tf.poles, cuts, omega_c)
    p = panel_integrals(tf, bp)
    tail, tail_err = tail_integrals(tf, omega_c)
    return p.kronrod.sum(axis=1) + tail, p.error.sum(axis=1) + tail_err


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize(
    "power",
    [0, pytest.param(2, marks=pytest.mark.slow)],  # slow: QUADPACK's tail
)
def test_integrals_match_adaptive_quadrature_within_the_estimate(name, power):
    dde = CASES[name]
    tf = _transfer(dde)
    value, err = _integrals(tf)
    root = tf.poles[0, 0]
    ref = integral_reference(dde, B, power, peaks=(abs(root.imag),))
    actual = abs(value[0, power] - ref)
    assert actual <= err[0, power] + 1e-10 * ref
    # and the estimate is small: the integral is accurate
    assert err[0, power] < 1e-5 * ref


def test_near_boundary_peak_is_sharp():
    # the case the node placement is for: |H|^2 falls by > 100 within 1 rad/s
    tf = _transfer(CASES["near boundary"])
    w0 = abs(tf.poles[0, 0].imag)
    assert abs(tf.poles[0, 0].real) < 0.02
    peak = h2_complex(CASES["near boundary"], B, (1, 0, 0), 0.0, w0)
    assert peak > 100 * h2_complex(CASES["near boundary"], B, (1, 0, 0), 0.0, w0 + 1)


def test_without_root_cuts_the_peak_is_missed_and_the_estimate_grows():
    # without the root-based cuts the same rule misses the narrow peak: the error
    # is large, and so is the estimate (far above the 1e-5 of the placed nodes),
    # though it need not bound an error it cannot see
    dde = CASES["near boundary"].reshape(1)
    tf = _transfer(dde)
    nowhere = ScalarTransfer(dde, np.full((1, 1), np.nan + 0j), B)
    omega_c = np.array([200.0])
    bp = breakpoints(nowhere.poles, np.array([0.5, 5.0, 50.0]), omega_c)
    p = panel_integrals(tf, bp, powers=(0,))
    tail, tail_err = tail_integrals(tf, omega_c, powers=(0,))
    value = p.kronrod.sum() + tail[0, 0]
    err = p.error.sum() + tail_err[0, 0]
    ref = integral_reference(dde[0], B, 0, peaks=(abs(tf.poles[0, 0].imag),))
    assert abs(value - ref) > 1e-3 * ref
    assert err > 1e-2 * ref


def test_diverging_tail_is_infinite():
    # the centre of pressure under white noise: |H| -> const, no finite variance
    dde = LinearDDE(-500 / 60, -40 / 60, (1e-3,), P=0.0, D=0.0).reshape(1)
    tf = ScalarTransfer(dde, np.array([[-0.3 + 2.9j]]), B, (1.0, 0.0, -0.1))
    value, err = tail_integrals(tf, np.array([200.0]))
    assert np.all(np.isinf(value)) and np.all(np.isinf(err))


def test_power_is_abs_squared_of_the_transfer_function():
    dde = assisted_model(2.13, 0.69, 0.2, [[0.0, 50.0], [200.0, 10.0]], 30.0, 0.12)
    tf = ScalarTransfer(dde, np.zeros((2, 2, 1)), B, (1.0, 0.3, -0.1), 0.05)
    w = np.linspace(0.0, 80.0, 41)[None, None, :] * np.ones((2, 2, 1))
    assert np.allclose(tf.power(w), np.abs(tf(w)) ** 2, rtol=1e-12, atol=0)
    assert np.allclose(
        tf.power(w),
        h2_complex(dde, B, (1.0, 0.3, -0.1), 0.05, w),
        rtol=1e-12,
        atol=0,
    )


def test_compiled_power_equals_the_numpy_form():
    from delaystab.stochastic.transfer import COMPILED_FROM

    kpe = np.linspace(0.0, 400.0, 50)
    dde = assisted_model(2.13, 0.69, 0.2, kpe, 30.0, 0.12)
    tf = ScalarTransfer(dde, np.zeros((50, 1)), B, (1.0, 0.3, -0.1), 0.05)
    w = np.linspace(0.0, 300.0, COMPILED_FROM // 50 + 1)[None, :] * np.ones((50, 1))
    assert w.size >= COMPILED_FROM
    compiled = tf.power(w)
    small = np.concatenate([tf.subset(np.array([i])).power(w[i : i + 1, :100])
                            for i in range(50)])  # fmt: skip
    assert np.allclose(compiled[:, :100], small, rtol=1e-13, atol=0)
    assert np.allclose(compiled, h2_complex(dde, B, (1.0, 0.3, -0.1), 0.05, w),
                       rtol=1e-11, atol=0)  # fmt: skip
