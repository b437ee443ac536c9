"""Spectrum of the vector system: collocation + Newton on det Δ + root count."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from delaystab.model import LinearDDE, assisted_model, pendulum_pda
from delaystab.model.bodies import MODELS, build_model, segments_from_body
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.rightmost import rightmost
from delaystab.spectrum.rootcount import count_roots_right_of as scalar_count
from delaystab.spectrum.system import (
    _lagrange,
    chebyshev,
    count_roots_right_of,
    polish,
    rightmost_system,
    system_eigenvalues,
    verify_system,
)
from delaystab.spectrum.systemcheck import convergence_rows

GAINS = (150.0, 40.0)


def mp_det(system: DelaySystem, lam, mpmath):
    """det Δ(λ) in 40-digit arithmetic from the system's arrays (one system)."""
    n = system.n
    M = mpmath.matrix(n, n)
    for i in range(n):
        for j in range(n):
            v = lam * mpmath.mpf(system.E[i, j]) - mpmath.mpf(system.A0[i, j])
            for tau, A in zip(system.delays, system.A, strict=True):
                v -= mpmath.mpf(A[i, j]) * mpmath.exp(-lam * mpmath.mpf(tau))
            for sig, B in zip(system.neutral, system.B, strict=True):
                v -= lam * mpmath.mpf(B[i, j]) * mpmath.exp(-lam * mpmath.mpf(sig))
            if system.plane is not None:
                K = system.plane_matrix()
                v += mpmath.mpf(K[i, j]) * mpmath.exp(
                    -lam * mpmath.mpf(system.plane.tau)
                )
            M[i, j] = v
    return mpmath.det(M)


def mp_root(system: DelaySystem, start: complex) -> complex:
    """Newton (secant) on det Δ in 40 digits (mpmath, in the test extras)."""
    mpmath = pytest.importorskip("mpmath")
    with mpmath.workdps(40):
        root = mpmath.findroot(lambda z: mp_det(system, z, mpmath), mpmath.mpc(start))
        return complex(root)


def test_chebyshev_differentiates_and_interpolates_polynomials_exactly():
    theta, w, D = chebyshev(12, 0.3)
    assert theta[0] == 0 and theta[-1] == pytest.approx(-0.3)
    p = lambda t: 3 * t**7 - t**3 + 2 * t - 1  # noqa: E731
    dp = lambda t: 21 * t**6 - 3 * t**2 + 2  # noqa: E731
    np.testing.assert_allclose(D @ p(theta), dp(theta), atol=1e-11)
    t = np.array([-0.2, -0.1234, -0.3, 0.0, -0.05])
    np.testing.assert_allclose(_lagrange(theta, w, t) @ p(theta), p(t), atol=1e-13)


def eq27_batch():
    kpb = np.array([2.13, 1.8, 3.5, 3.5])
    kdb = np.array([0.69, 1.0, 1.6, 0.4])
    return assisted_model(kpb, kdb, 0.2, np.array([0.0, 100, 300, 50]), 30.0, 0.1)


def test_scalar_paper_model_in_both_representations_agrees_to_1e10():
    dde = eq27_batch()
    for term in (None, 1):
        sys = DelaySystem.from_linear_dde(dde, plane_term=term)
        r = rightmost_system(sys)
        ref = rightmost(dde)
        assert not r.flagged.any()
        np.testing.assert_allclose(r.root, ref.root, rtol=0, atol=1e-10)
        np.testing.assert_array_equal(r.stable, ref.stable)


def test_neutral_pendulum_essential_bound_and_counts_agree_with_scalar():
    dde = pendulum_pda(np.array([1764.0, 2940.0, 3528.0]), 300.0, 54.0, 0.2)
    sys = DelaySystem.from_linear_dde(dde)
    r = rightmost_system(sys)
    np.testing.assert_allclose(r.essential, np.log(0.9) / 0.2, rtol=1e-14)
    for sigma in (0.0, -0.3, -0.5):
        np.testing.assert_array_equal(
            count_roots_right_of(sys, sigma), scalar_count(dde, sigma)
        )


@pytest.mark.parametrize("sigma", [0.0, -1.0, -2.5, 1.0])
def test_count_agrees_with_the_scalar_count(sigma):
    dde = eq27_batch()
    sys = DelaySystem.from_linear_dde(dde, plane_term=1)
    np.testing.assert_array_equal(
        count_roots_right_of(sys, sigma), scalar_count(dde, sigma)
    )


BUILT_IN = [
    ("paper", {}),
    ("paper", {"J_exo": 3.0, "tau_d": 0.02}),
    ("activation", {}),
    ("activation", {"tau_a": 0.1, "Kpb": 3.5, "Kdb": 1.6}),
    ("double-pendulum", {}),
    ("double-pendulum", {"tau_b": 0.05, "K_P": [[900, 0], [0, 300]]}),
]


@pytest.mark.parametrize(("name", "params"), BUILT_IN)
def test_rightmost_root_of_every_built_in_model_against_mpmath(name, params):
    sys = build_model(name, params, tau_e=0.1, gains=GAINS)
    r = rightmost_system(sys)
    assert not bool(r.flagged)
    root = complex(r.root)
    ref = mp_root(sys, root)
    assert abs(root - ref) < 1e-10 * (1 + abs(ref))
    # nothing right of it; the root itself (and its conjugate) just left of it
    a = root.real
    assert count_roots_right_of(sys, a + 1e-6 * (1 + abs(a))) == 0
    below = count_roots_right_of(sys, a - 1e-6 * (1 + abs(a)))
    assert below == (1 if abs(root.imag) < 1e-9 else 2)
    check = verify_system(sys, r)
    assert bool(check.verified)


def test_vector_system_with_mass_matrix_and_neutral_term_has_invariant_roots():
    # left-multiplying the equation by T changes E and every matrix, not the roots
    rng = np.random.default_rng(4)
    n = 3
    plane = GainPlane(0.05, [0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0])
    A0 = np.array([[0, 1, 0], [4.0, -0.1, 1], [0, 0, -5.0]])
    A = np.array([[[0, 0, 0], [-6.0, -1.5, 0], [1.0, 0, 0]]])
    B = np.array([[[0, 0, 0], [0, -0.3, 0], [0, 0, 0]]])
    one = DelaySystem(
        A0, (0.12,), A, neutral=(0.08,), B=B, plane=plane, gains=(2.0, 0.5)
    )
    T = np.eye(n) + 0.3 * rng.normal(size=(n, n))
    other = DelaySystem(
        T @ A0,
        (0.12,),
        T @ A,
        E=T,
        neutral=(0.08,),
        B=T @ B,
        plane=GainPlane(0.05, T @ plane.b, plane.c1, plane.c2),
        gains=(2.0, 0.5),
    )
    r1, r2 = rightmost_system(one, 24), rightmost_system(other, 24)
    assert abs(complex(r1.root) - complex(r2.root)) < 1e-9
    assert abs(complex(r1.root) - mp_root(one, complex(r1.root))) < 1e-10
    assert float(r1.essential) == pytest.approx(np.log(0.3) / 0.08, rel=1e-12)
    assert float(r2.essential) == pytest.approx(float(r1.essential), rel=1e-12)


def test_activation_lag_to_zero_is_the_paper_model():
    paper = complex(rightmost_system(build_model("paper", tau_e=0.1, gains=GAINS)).root)
    errs = []
    for ta in (1e-2, 1e-3, 1e-4):
        sys = build_model("activation", {"tau_a": ta}, tau_e=0.1, gains=GAINS)
        errs.append(abs(complex(rightmost_system(sys).root) - paper))
    # first order in tau_a
    assert errs[1] < errs[0] / 5 and errs[2] < errs[1] / 5
    assert errs[2] < 1e-2


def test_double_pendulum_light_hat_tends_to_the_legs_alone():
    # no hip gains and a HAT of vanishing mass: the legs are a single pendulum
    seg = segments_from_body(60.0, 1.75)
    J1 = seg["I1"] + seg["m1"] * seg["c1"] ** 2
    legs = LinearDDE(9.81 * seg["m1"] * seg["c1"] / J1, 0, (0.1,), P=[700 / J1],
                     D=[200 / J1])  # fmt: skip
    want = complex(rightmost(legs).root)
    params = {"K_P": [[700, 0], [0, 0]], "K_D": [[200, 0], [0, 0]], "tau_b": 0.1}
    errs = []
    for m2 in (1e-1, 1e-2, 1e-3):
        sys = build_model("double-pendulum", {**params, "m2": m2, "c2": 0.3, "I2": 1})
        root, _, conv = polish(sys, np.array(want))
        assert conv
        errs.append(abs(complex(root) - want))
    assert errs[1] < errs[0] / 5 and errs[2] < errs[1] / 5 and errs[2] < 2e-3


def test_batch_equals_one_system_at_a_time():
    sys = build_model("activation", tau_e=0.1).with_gains(
        np.array([0.0, 200, 500]), np.array([10.0, 50, 0])
    )
    r = rightmost_system(sys)
    for i in range(3):
        one = build_model("activation", tau_e=0.1, gains=(sys.g1[i], sys.g2[i]))
        assert complex(rightmost_system(one).root) == pytest.approx(
            complex(r.root[i]), abs=1e-12
        )


def test_ode_without_delay_is_the_matrix_spectrum():
    A0 = np.array([[0.0, 1.0], [-4.0, -0.4]])
    ev = system_eigenvalues(DelaySystem(A0))
    np.testing.assert_allclose(
        np.sort_complex(ev), np.sort_complex(np.linalg.eigvals(A0))
    )


@pytest.mark.parametrize("name", list(MODELS))
def test_convergence_is_geometric_to_rounding(name):
    sys = build_model(name, tau_e=0.1, gains=GAINS)
    rows = convergence_rows(sys, range(2, 17, 2))
    errs = [r["error"] for r in rows]
    assert errs[0] > 1e-4  # N = 2 is coarse
    assert min(errs) < 1e-10
    first = next(i for i, e in enumerate(errs) if e < 1e-10)
    assert all(e0 > e1 for e0, e1 in itertools.pairwise(errs[: first + 1]))


def test_chunked_batch_equals_one_block():
    sys = build_model("paper", tau_e=0.1).with_gains(
        np.linspace(0, 800, 5)[:, None], np.linspace(0, 200, 3)
    )
    whole = rightmost_system(sys)
    parts = rightmost_system(sys, chunk=4)
    assert parts.root.shape == (5, 3)
    np.testing.assert_allclose(parts.root, whole.root, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(parts.flagged, whole.flagged)


def test_count_refuses_a_contour_beyond_its_work_limit():
    # just right of the essential spectrum the root bound explodes: -1, not hours
    dde = pendulum_pda(1764.0, 300.0, 54.0, 0.2)
    sys = DelaySystem.from_linear_dde(dde)
    line = float(sys.essential_abscissa()) + 1e-7
    assert count_roots_right_of(sys, line) == -1
    # a line well right of it is counted, and agrees with the scalar count
    assert count_roots_right_of(sys, -0.3) == scalar_count(dde, -0.3)
