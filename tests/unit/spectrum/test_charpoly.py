"""The characteristic polynomial of the reduced matrix, against its eigenvalues."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from delaystab.model.models import assisted_model, pendulum_pda
from delaystab.spectrum.charpoly import (
    charpoly,
    count_galerkin_right,
    faddeev_leverrier,
    poly_basis,
)
from delaystab.spectrum.polykernels import horner


def _exact(Bt, bt):
    """Faddeev–LeVerrier in exact rational arithmetic: the slow, sure reference."""
    n = Bt.shape[0]
    B = [[Fraction(float(x)) for x in row] for row in Bt]
    b = [Fraction(float(x)) for x in bt]
    C = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    a, cols = [Fraction(1)], []
    for k in range(1, n + 1):
        cols.append([sum(C[i][m] * b[m] for m in range(n)) for i in range(n)])
        BC = [
            [sum(B[i][m] * C[m][j] for m in range(n)) for j in range(n)]
            for i in range(n)
        ]
        a.append(-sum(BC[i][i] for i in range(n)) / k)
        C = [[BC[i][j] + (a[-1] if i == j else 0) for j in range(n)] for i in range(n)]
    q = np.array([float(x) for x in a[::-1]])
    S = np.zeros((n, n))
    for k, col in enumerate(cols):
        S[:, n - 1 - k] = [float(x) for x in col]
    return q, S


@pytest.mark.parametrize("delays", [(0.2, 0.1), (0.075, 0.055), (0.256, 0.124)])
def test_extended_precision_recursion_matches_exact_arithmetic(delays):
    basis = poly_basis(delays, 14)
    q, S = faddeev_leverrier(basis.reduced.Bt, basis.reduced.bt)
    qe, Se = _exact(basis.reduced.Bt, basis.reduced.bt)
    np.testing.assert_allclose(q, qe, rtol=1e-13, atol=0)
    np.testing.assert_allclose(S, Se, rtol=1e-12, atol=1e-12 * np.abs(Se).max())


@pytest.mark.parametrize(
    "dde",
    [
        assisted_model(2.13, 0.69, 0.2, np.linspace(0, 1500, 40), 150.0, 0.1),
        assisted_model(3.5, 1.6, 0.075, 5000.0, np.linspace(0, 1500, 40), 0.055),
        pendulum_pda(np.linspace(1000, 3500, 40), 600.0, 54.0, 0.2),
    ],
    ids=["P0", "P2-small-delay", "neutral-pendulum"],
)
def test_its_roots_are_the_eigenvalues_of_T(dde):
    basis = poly_basis(dde.delays, 14)
    pc = charpoly(dde, basis)
    assert pc.shape == (dde.size, 16) and np.all(pc[:, -1] == 1.0)
    ev = np.linalg.eigvals(basis.reduced.assemble(dde))
    for c, e in zip(pc, ev, strict=True):
        for z in e:  # a small backward error at every eigenvalue of T
            p, _ = horner(c, z)
            size = np.sum(np.abs(c) * np.abs(z) ** np.arange(c.size))
            assert abs(p) <= 1e-10 * size


@pytest.mark.parametrize("seed", range(3))
def test_count_right_of_a_line_equals_the_eigenvalues_of_T(seed):
    # random gains in the paper's ranges, lines at random offsets from the
    # eigenvalues' real parts (not within rounding of one): the count is exact
    rng = np.random.default_rng(seed)
    kpe, kde = rng.uniform(0, 3000, 150), rng.uniform(0, 1500, 150)
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1)
    ev = np.linalg.eigvals(poly_basis(dde.delays, 14).reduced.assemble(dde))
    re = np.sort(ev.real, axis=-1)
    pick = rng.integers(0, re.shape[1] - 1, re.shape[0])
    rows = np.arange(re.shape[0])
    gap = re[rows, pick + 1] - re[rows, pick]
    ok = gap > 1e-3 * (1 + np.abs(re[rows, pick]))
    sigma = re[rows, pick] + rng.uniform(0.1, 0.9, re.shape[0]) * gap
    got = count_galerkin_right(dde, 14, sigma)
    want = np.sum(ev.real > sigma[:, None], axis=-1)
    assert ok.sum() > 50  # conjugate pairs share a real part: no line between
    np.testing.assert_array_equal(got[ok], want[ok])
    assert np.all(count_galerkin_right(dde, 14, np.inf) == -1)
