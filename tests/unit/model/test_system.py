"""The vector delay system: characteristic matrix, gain plane, validation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from delaystab.model import assisted_model, pendulum_pda
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.characteristic import characteristic

LAMS = np.array([1 + 2j, -0.3 + 5j, 0.5j, 2.0, -4 + 0.1j])


def adjugate(M: np.ndarray) -> np.ndarray:
    """The adjugate by cofactors (slow, obviously right)."""
    n = M.shape[0]
    out = np.empty_like(M)
    for i, j in itertools.product(range(n), range(n)):
        minor = np.delete(np.delete(M, j, axis=0), i, axis=1)
        out[i, j] = (-1) ** (i + j) * np.linalg.det(minor)
    return out


def random_system(n: int, seed: int) -> DelaySystem:
    rng = np.random.default_rng(seed)
    plane = GainPlane(0.07, rng.normal(size=n), rng.normal(size=n), rng.normal(size=n))
    return DelaySystem(
        rng.normal(size=(n, n)),
        (0.1, 0.25),
        rng.normal(size=(2, n, n)),
        E=np.eye(n) + 0.2 * rng.normal(size=(n, n)),
        neutral=(0.15,),
        B=0.3 * rng.normal(size=(1, n, n)),
        plane=plane,
        gains=(rng.normal(size=3), rng.normal(size=3)),
    )


def test_eq27_det_is_minus_the_scalar_characteristic_function():
    dde = assisted_model(
        np.array([2.13, 1.8, 3.5]), 0.69, 0.2, np.array([100.0, 50, 0]), 20.0, 0.1
    )
    lam = LAMS[:, None] * np.ones(3)
    for term in (None, 0, 1):
        sys = DelaySystem.from_linear_dde(dde, plane_term=term)
        np.testing.assert_allclose(
            sys.det(lam.T), -characteristic(dde, lam.T), rtol=1e-13, atol=1e-12
        )


def test_neutral_pendulum_det_and_essential_spectrum():
    dde = pendulum_pda(1764.0, 300.0, 54.0, 0.2)
    sys = DelaySystem.from_linear_dde(dde)
    assert sys.is_neutral
    np.testing.assert_allclose(sys.det(LAMS), -characteristic(dde, LAMS), rtol=1e-13)
    # one neutral delay: ln|A|/tau exactly, A = 54/60
    assert sys.essential_abscissa() == pytest.approx(np.log(0.9) / 0.2, rel=1e-14)


def test_two_neutral_delays_bound_equals_the_scalar_bound():
    from delaystab.model import LinearDDE

    dde = LinearDDE(1.0, -0.1, (0.1, 0.3), P=[1.0, 2.0], D=[0.5, 0.1], A=[0.3, -0.4])
    sys = DelaySystem.from_linear_dde(dde)
    assert sys.neutral == (0.1, 0.3)
    # ||E^-1 B_j|| = |A_j| for this embedding: the same root of sum |A| e^{-c tau}
    c = float(sys.essential_abscissa())
    assert np.sum(np.abs([0.3, -0.4]) * np.exp(-c * np.array([0.1, 0.3]))) == (
        pytest.approx(1.0, abs=1e-12)
    )


def test_paper_plane_functions_are_one_and_lambda():
    dde = assisted_model(2.13, 0.69, 0.2, 100.0, 20.0, 0.1)
    sys = DelaySystem.from_linear_dde(dde, plane_term=1)
    R, q1, q2 = sys.plane_functions(LAMS)
    np.testing.assert_allclose(q1, 1.0, atol=1e-14)
    np.testing.assert_allclose(q2, LAMS, atol=1e-14)
    # R is the eq. 23 part: lambda^2 - E + (T/J)(Kpb + Kdb lambda) e^{-lambda tau_b}
    T = 313.6 / 60
    want = LAMS**2 - 9.81 + T * (2.13 + 0.69 * LAMS) * np.exp(-0.2 * LAMS)
    np.testing.assert_allclose(R, want, rtol=1e-13)


@pytest.mark.parametrize("n", [2, 3])
def test_plane_functions_against_the_explicit_adjugate(n):
    sys = random_system(n, seed=n)
    lam = np.array([0.3 + 1.1j, -2 + 4j, 1.5])
    R, q1, q2 = sys.plane_functions(lam)
    p = sys.plane
    M0 = sys.matrix(lam, plane=False)
    for i in range(3):
        adj = adjugate(M0[i])
        assert q1[i] == pytest.approx(p.c1 @ adj @ p.b, rel=1e-11)
        assert q2[i] == pytest.approx(p.c2 @ adj @ p.b, rel=1e-11)
        lemma = np.linalg.det(M0[i] + np.outer(p.b, p.c1)) - np.linalg.det(M0[i])
        assert q1[i] == pytest.approx(lemma, rel=1e-9)
    full = R + (sys.g1 * q1 + sys.g2 * q2) * np.exp(-lam * p.tau)
    np.testing.assert_allclose(full, sys.det(lam), rtol=1e-11)


def test_batch_det_equals_one_system_at_a_time():
    sys = random_system(3, seed=7)
    lam = np.array([[0.2 + 1j, -1 + 3j], [2j, 0.5], [1 + 1j, -3 + 0j]])
    batch = sys.det(lam)
    for i in range(3):
        one = DelaySystem(
            sys.A0[i],
            sys.delays,
            sys.A[i],
            E=sys.E,
            neutral=sys.neutral,
            B=sys.B[i],
            plane=sys.plane,
            gains=(sys.g1[i], sys.g2[i]),
        )
        for j in range(2):
            assert batch[i, j] == pytest.approx(np.linalg.det(one.matrix(lam[i, j])))


def test_matrix_derivative_against_central_differences():
    sys = random_system(3, seed=3)
    lam = np.array([0.4 + 2j, -1 + 1j, 0.7])
    h = 1e-6
    fd = (sys.matrix(lam + h) - sys.matrix(lam - h)) / (2 * h)
    np.testing.assert_allclose(sys.matrix_derivative(lam), fd, rtol=1e-7, atol=1e-7)


def test_rank_one_plane_from_matrices_and_refused_rank_two():
    b, c1, c2 = np.array([0, 0, 2.0]), np.array([1, 0, 0.5]), np.array([0, 1.0, 0])
    plane = GainPlane.from_matrices(0.1, np.outer(b, c1), np.outer(b, c2))
    np.testing.assert_allclose(np.outer(plane.b, plane.c1), np.outer(b, c1), atol=1e-14)
    np.testing.assert_allclose(np.outer(plane.b, plane.c2), np.outer(b, c2), atol=1e-14)
    with pytest.raises(ValueError, match="plane: not rank one"):
        GainPlane.from_matrices(0.1, np.outer(b, c1), np.outer(c1, c2))


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        ({"A0": [[0, 1]]}, "A0: shape (1, 2); must be square"),
        ({"A0": [[0, np.inf], [1, 0]]}, "A0: must be finite"),
        ({"delays": [-0.2], "A": [np.eye(2)]}, "delays[0].tau: got -0.2; must be > 0"),
        (
            {"delays": [0.2], "A": [np.eye(3)]},
            "delays[0].A: shape (3, 3); must be",
        ),
        ({"delays": [0.2, 0.2], "A": [np.eye(2)] * 2}, "delays: the delays must be"),
        ({"E": [[1, 1], [1, 1]]}, "E: singular"),
        ({"E": np.eye(3)}, "E: shape (3, 3); must be (2, 2)"),
        ({"neutral": [0.1], "B": [np.eye(2)] * 2}, "neutral.B: 2 matrices for 1"),
        ({"gains": (1.0, 0.0)}, "gains: nonzero plane gains given without a plane"),
    ],
)
def test_bad_input_names_the_key(kwargs, named):
    args = {"A0": [[0, 1], [9.81, 0]], **kwargs}
    with pytest.raises(ValueError) as err:
        DelaySystem(**args)
    assert named in str(err.value)


def test_bad_plane_names_the_key():
    with pytest.raises(ValueError, match=r"plane.tau: got -0.1; must be >= 0"):
        GainPlane(-0.1, [0, 1], [1, 0], [0, 1])
    with pytest.raises(ValueError, match=r"plane.c2: shape \(3,\); must be \(2,\)"):
        GainPlane(0.1, [0, 1], [1, 0], [0, 1, 0])
    with pytest.raises(ValueError, match=r"plane.b: shape \(3,\); must be \(2,\)"):
        DelaySystem(np.eye(2), plane=GainPlane(0.1, [0, 1, 0], [1, 0, 0], [0, 1, 0]))


def test_plane_term_with_acceleration_is_refused():
    dde = pendulum_pda(1764.0, 300.0, 54.0, 0.2)
    with pytest.raises(ValueError, match="plane_term"):
        DelaySystem.from_linear_dde(dde, plane_term=0)


def test_newton_step_is_zero_exactly_at_a_root_and_finite_elsewhere():
    # Delta(0) = -A0 is singular for A0 = [[0, 1], [0, 0]]: lambda = 0 is a root
    sys = DelaySystem(np.array([[[0.0, 1.0], [0.0, 0.0]], [[0.0, 1.0], [1.0, 0.0]]]))
    step, res = sys.newton_step(np.array([0.0, 0.0]))
    assert step[0] == 0 and res[0] == 0
    # f(l) = l^2 - 1 for the second: Newton from 0 has no step (f'(0) = 0)
    assert not np.isfinite(step[1]) or step[1] == 0
    step, _ = sys.newton_step(np.array([0.5, 0.5]))
    assert step[1] == pytest.approx(-(0.25 - 1) / (2 * 0.5))
