"""The Galerkin matrix against the paper's own equations and printed values."""

import numpy as np
import pytest

from delaystab.model.models import assisted_model, pendulum_pda
from delaystab.model.paper import (
    TABLE1_KAB,
    TABLE1_MODES,
    TABLE1_SECTION_IIB,
    TABLE1_TAU,
)
from delaystab.spectrum.galerkin import assemble, galerkin_operator


def _basis(s, tau, n, derivative=False):
    """Shifted Legendre polynomials on [-tau, 0] by numpy's Legendre class."""
    out = []
    for j in range(n):
        p = np.polynomial.Legendre.basis(j, domain=[-tau, 0.0])
        out.append(p.deriv()(s) if derivative else p(s))
    return np.array(out)


@pytest.mark.parametrize("n", [2, 5, 14])
def test_mass_and_stiffness_match_gauss_quadrature(n):
    tau = 0.37
    x, w = np.polynomial.legendre.leggauss(n + 2)
    s = tau * (x - 1) / 2
    ws = w * tau / 2
    phi = _basis(s, tau, n)
    dphi = _basis(s, tau, n, derivative=True)
    op = galerkin_operator((tau,), n)
    np.testing.assert_allclose(op.M, (phi * ws) @ phi.T, atol=1e-14)
    np.testing.assert_allclose(op.K, (phi * ws) @ dphi.T, atol=1e-12)
    np.testing.assert_allclose(op.phi_tau[0], _basis(np.array(-tau), tau, n))


def _literal_L(dde, n):
    """Eqs. 9-16 transcribed term by term (single delay, one equation)."""
    tau = dde.delays[0]
    x, w = np.polynomial.legendre.leggauss(n + 2)
    s = tau * (x - 1) / 2
    ws = w * tau / 2
    phi = _basis(s, tau, n)
    M = (phi * ws) @ phi.T
    K = (phi * ws) @ _basis(s, tau, n, derivative=True).T
    p0 = _basis(np.array(0.0), tau, n)
    pt = _basis(np.array(-tau), tau, n)
    dpt = _basis(np.array(-tau), tau, n, derivative=True)
    Mi = np.linalg.inv(M)
    c3 = p0 @ Mi @ p0
    # our sign convention: -beta = c0, -alpha = c1, K_pb -> -P, ...
    r1 = float(dde.c0) * p0 - float(dde.P[0]) * pt
    r2 = float(dde.c1) * p0 - float(dde.D[0]) * pt - float(dde.A[0]) * dpt
    X1 = -np.outer(p0, p0) @ Mi @ K / c3
    X2 = np.outer(p0, p0) / c3
    X3 = np.outer(p0, r1) / c3
    X4 = np.outer(p0, r2) / c3 - np.outer(p0, p0) @ Mi @ K / c3
    return np.block([[Mi @ (K + X1), Mi @ X2], [Mi @ X3, Mi @ (K + X4)]])


@pytest.mark.parametrize("n", [3, 7, 14])
def test_assembly_equals_literal_equations_13_to_16(n):
    dde = pendulum_pda(2940.0, 600.0, 54.0, 0.2)
    np.testing.assert_allclose(
        assemble(dde, n), _literal_L(dde, n), rtol=1e-10, atol=1e-8
    )


def test_batch_assembly_equals_one_by_one(rng):
    kpe = rng.uniform(0, 2000, 7)
    kde = rng.uniform(0, 300, 7)
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.07)
    L = assemble(dde, 9)
    for i in range(7):
        np.testing.assert_array_equal(L[i], assemble(dde[i], 9))


def test_shorter_delay_is_sampled_inside_the_domain():
    op = galerkin_operator((0.2, 0.05), 6)
    tau = 0.2
    np.testing.assert_allclose(op.phi_tau[1], _basis(np.array(-0.05), tau, 6))
    np.testing.assert_allclose(
        op.dphi_tau[1], _basis(np.array(-0.05), tau, 6, derivative=True)
    )


def test_table1_all_24_printed_numbers():
    worst = 0.0
    for (kpb, kdb), printed in TABLE1_SECTION_IIB.items():
        dde = pendulum_pda(kpb, kdb, TABLE1_KAB, TABLE1_TAU)
        for n, (re, im) in zip(TABLE1_MODES, printed, strict=True):
            ev = np.linalg.eigvals(assemble(dde, n))
            lam = ev[np.argmax(ev.real)]
            worst = max(worst, abs(lam.real - re), abs(abs(lam.imag) - im))
    assert worst < 0.015, worst


@pytest.mark.parametrize("bad", [1, 0, -3, 2.5, True, "14"])
def test_modes_must_be_an_integer_of_at_least_two(bad):
    with pytest.raises((ValueError, TypeError), match="modes"):
        galerkin_operator((0.2,), bad)
