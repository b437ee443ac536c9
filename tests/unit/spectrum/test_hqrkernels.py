"""The Hessenberg QR eigenvalues of the reduced matrices against LAPACK's.

:meth:`ReducedOperator.eigenvalues` solves a Hessenberg matrix similar to each
:math:`T` with the compiled QR iteration of :mod:`delaystab.spectrum.hqrkernels`;
the reference is :func:`numpy.linalg.eigvals` of :math:`T` itself (LAPACK's
``dgeev``). Both are backward stable, so each eigenvalue must agree to a small
multiple of the rounding of :math:`\\|T\\|`, as a set (the orders differ).
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import assisted_model
from delaystab.model.paper import TAU_B_RANGE, TAU_E_RANGE
from delaystab.spectrum import reduced
from delaystab.spectrum.hqrkernels import hqr
from delaystab.spectrum.reduced import reduced_operator

from ..conftest import neutral_three_delay_batch


def _assert_same_sets(ev: np.ndarray, T: np.ndarray) -> None:
    """Backward stability and agreement with LAPACK, per matrix.

    Each computed λ makes :math:`T - \\lambda I` singular to rounding (its
    smallest singular value at most 1e-13 ‖T‖); the sum of the eigenvalues is the
    trace; and a one-to-one matching pairs them with LAPACK's (``dgeev``) within what a
    backward-stable solver guarantees, 50 κ ε ‖T‖ (κ the eigenvalue's condition
    number, from its left and right eigenvectors), at least 1e-12 ‖T‖.
    """
    from scipy.linalg import eig
    from scipy.optimize import linear_sum_assignment

    eps = np.finfo(float).eps
    for a, t in zip(ev, T, strict=True):
        scale = np.max(np.abs(t))
        n = t.shape[0]
        for lam in a:
            smin = np.linalg.svd(t - lam * np.eye(n), compute_uv=False)[-1]
            assert smin <= 1e-13 * scale, (lam, smin)
        assert abs(np.sum(a) - np.trace(t)) <= 1e-12 * n * scale
        w, vl, vr = eig(t, left=True, right=True)
        kappa = 1.0 / np.abs(np.sum(vl.conj() * vr, axis=0))  # unit vectors
        d = np.abs(a[:, None] - w[None, :])
        rows, cols = linear_sum_assignment(d)
        tol = np.maximum(50 * kappa[cols] * eps * scale, 1e-12 * scale)
        assert np.all(d[rows, cols] <= tol), (a, w, kappa)


def _check(dde: LinearDDE, modes: int) -> None:
    red = reduced_operator(dde.delays, modes)
    flat = dde.ravel()
    T = red.assemble(flat)
    ev = red.eigenvalues(flat)
    assert ev.shape == (flat.size, modes + 1) and np.all(np.isfinite(ev))
    _assert_same_sets(ev, T)


@pytest.mark.parametrize("modes", [6, 14, 20])
def test_assisted_models_over_the_paper_ranges(modes):
    rng = np.random.default_rng(modes)
    for _ in range(12):
        tb, te = rng.uniform(*TAU_B_RANGE), rng.uniform(*TAU_E_RANGE)
        kpb, kdb = rng.uniform(1.0, 4.0), rng.uniform(0.2, 1.8)
        kpe = rng.uniform(-500.0, 3000.0, 150)
        kde = rng.uniform(-300.0, 600.0, 150)
        _check(assisted_model(kpb, kdb, tb, kpe, kde, te), modes)


def test_neutral_equations_with_three_delays_and_the_p1_cluster():
    _check(neutral_three_delay_batch(200), 10)
    # the triple real root of P1 (design issue): a cluster of Galerkin eigenvalues
    _check(assisted_model(1.8, 1.0, 0.2, 42.16224, -159.29653, 0.1).reshape(1), 14)


def test_the_similarity_the_operator_holds():
    """Q_h is orthogonal, maps b̃ to β e₁ and B̃ to the upper Hessenberg H_B."""
    red = reduced_operator((0.2, 0.1), 14)
    Q, n = red.hQ, red.Bt.shape[0]
    np.testing.assert_allclose(Q.T @ Q, np.eye(n), atol=1e-14)
    np.testing.assert_allclose(Q.T @ red.bt, red.hbeta * np.eye(n)[0], atol=1e-12)
    np.testing.assert_allclose(Q.T @ red.Bt @ Q, red.hB, atol=1e-11)
    assert np.all(np.tril(red.hB, -2) == 0.0)


def test_hqr_on_matrices_with_known_eigenvalues():
    """Companion-like Hessenberg matrices of known roots: real, complex pairs,
    a double root, zero blocks that split the matrix."""
    for roots in (
        [3.0, -1.0, 0.5, 2.0],
        [1 + 2j, 1 - 2j, -0.5, 4.0, -3 + 0.1j, -3 - 0.1j],
        [2.0, 2.0, -1.0],
    ):
        c = np.poly(roots).real
        n = len(roots)
        A = np.zeros((n, n))
        A[0] = -c[1:]
        A[1:, :-1] += np.eye(n - 1)
        wr, wi = np.empty(n), np.empty(n)
        assert hqr(A.copy(), wr, wi)
        got = np.sort_complex(wr + 1j * wi)
        want = np.sort_complex(np.array(roots, complex))
        tol = 1e-7 if len(set(roots)) < n else 1e-12  # a double root: √ε
        np.testing.assert_allclose(got, want, atol=tol * 10)
    A = np.diag([1.0, 2.0, 3.0])  # already split
    wr, wi = np.empty(3), np.empty(3)
    assert hqr(A.copy(), wr, wi)
    assert sorted(wr) == [1.0, 2.0, 3.0] and not wi.any()


def test_a_matrix_the_iteration_gives_up_on_goes_to_lapack(monkeypatch):
    dde = assisted_model(2.13, 0.69, 0.2, np.array([100.0, 500.0, 900.0]), 80.0, 0.1)
    red = reduced_operator(dde.delays, 14)
    real = reduced.hessenberg_eigenvalues

    def give_up_on_the_second(first, beta, HB):
        ev = real(first, beta, HB)
        ev[1] = np.nan
        return ev

    monkeypatch.setattr(reduced, "hessenberg_eigenvalues", give_up_on_the_second)
    ev = red.eigenvalues(dde)
    np.testing.assert_array_equal(ev[1], np.linalg.eigvals(red.assemble(dde[1:2]))[0])
    _assert_same_sets(ev, red.assemble(dde))
