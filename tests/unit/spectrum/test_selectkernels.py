"""The kernel selection and lazy polish against their numpy forms, element by element.

The kernels of :mod:`delaystab.spectrum.selectkernels` must give exactly what the
numpy forms of :mod:`delaystab.spectrum.reference` give: same candidates in the
same order, same polished roots, residuals and flags, including the points that
the cluster rules decide (handed back to the numpy form) and candidates that are
NaN.
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model.models import assisted_model
from delaystab.model.paper import TAU_B_RANGE, TAU_E_RANGE
from delaystab.spectrum import reduced, reference
from delaystab.spectrum.reduced import (
    galerkin_candidates,
    polish_candidates,
    reduced_operator,
    select_candidates,
)
from delaystab.spectrum.rightmost import rightmost
from delaystab.spectrum.roots import top_upper
from delaystab.spectrum.selectkernels import merge_top, polish_select, upper_top

from ..conftest import neutral_three_delay_batch


def _assert_identical(a, b) -> None:
    for x, y in zip(a, b, strict=True):
        assert x.shape == y.shape
        np.testing.assert_array_equal(x, y)  # NaN equals NaN here


def _batches(seed: int, n: int):
    """Seeded batches over the paper's delays, gains in and around the quadrant."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        m = int(rng.integers(1, 200))
        tb, te = rng.uniform(*TAU_B_RANGE), rng.uniform(*TAU_E_RANGE)
        kpb, kdb = rng.uniform(1.0, 4.0), rng.uniform(0.2, 1.8)
        kpe = rng.uniform(-200.0, 0.6 * 60 / te**2, m)
        kde = rng.uniform(-300.0, np.pi / 2 * 60 / te, m)
        yield assisted_model(kpb, kdb, tb, kpe, kde, te).ravel()


@pytest.mark.parametrize("ncand", [1, 4, 8])
def test_candidates_equal_the_numpy_selection(ncand):
    for dde in _batches(5, 25):
        red = reduced_operator(dde.delays, 14)
        ev = np.linalg.eigvals(red.assemble(dde))
        a = select_candidates(ev, red, ncand)
        b = reference.select_candidates(ev, red, ncand)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(b, reference.galerkin_candidates(dde, red, ncand))


def test_selection_rules_on_ties_nan_and_infinities():
    rng = np.random.default_rng(3)
    vals = np.array([1.0, 1.0, -2.0, 0.5, np.nan, np.inf, -np.inf, 0.0])
    ev = rng.choice(vals, (400, 9)) + 1j * rng.choice(
        [-1.0, 0.0, 2.0, np.nan], (400, 9)
    )
    for k in (1, 3, 12):
        np.testing.assert_array_equal(upper_top(ev, k), top_upper(ev, k))
        fixed = top_upper(ev[0], k)
        np.testing.assert_array_equal(
            merge_top(top_upper(ev, k), fixed, k),
            reference.merged(top_upper(ev, k), fixed, k),
        )


@pytest.mark.parametrize("ncand", [4, 8])
def test_polish_equals_the_numpy_form_on_random_batches(ncand):
    n = 0
    for dde in _batches(20261218, 40):
        red = reduced_operator(dde.delays, 14)
        gal = galerkin_candidates(dde, red, ncand)
        _assert_identical(
            polish_candidates(dde, gal, 1, 1e-2),
            reference.polish_candidates(dde, gal, 1, 1e-2),
        )
        n += dde.size
    assert n > 3000


def test_polish_with_missing_and_spurious_candidates():
    """NaN candidates are skipped, far-off starts are not valid (flagged)."""
    rng = np.random.default_rng(8)
    dde = assisted_model(2.13, 0.69, 0.2, rng.uniform(0, 1500, 300), 80.0, 0.1).ravel()
    gal = galerkin_candidates(dde, reduced_operator(dde.delays, 14), 4)
    gal = gal.copy()
    gal[:40, 0] = np.nan
    gal[40:80, 0] += 5.0 + 3.0j  # spurious first candidate
    gal[80:100] = np.nan  # none at all
    a = polish_candidates(dde, gal, 1, 1e-2)
    _assert_identical(a, reference.polish_candidates(dde, gal, 1, 1e-2))
    assert a[3][40:100].all()  # flagged
    assert np.isinf(a[1][80:100]).all()


def test_cluster_points_are_decided_by_the_numpy_rules(monkeypatch):
    """P1's triple cluster (the design issue's trap): the kernel marks it, the
    numpy form resolves it, and the result is the reference's rightmost member."""
    kpe, kde = 42.16224, -159.29653
    dde = assisted_model(
        1.8, 1.0, 0.2, np.array([kpe, 300.0]), np.array([kde, 50]), 0.1
    )
    gal = galerkin_candidates(dde, reduced_operator(dde.delays, 14), 4)
    *_, cluster = polish_select(
        gal, *reduced.kernel_arrays(dde), 1e-2, 1e-13, 60, reduced.FLOOR_ULPS
    )
    assert cluster.tolist() == [True, False]
    calls = []
    numpy_form = reduced.polish_lazy

    def spy(part, g, k, rtol):
        calls.append(part.size)
        return numpy_form(part, g, k, rtol)

    monkeypatch.setattr(reduced, "polish_lazy", spy)
    a = polish_candidates(dde, gal, 1, 1e-2)
    assert calls == [1]  # only the cluster point goes through the numpy form
    _assert_identical(a, reference.polish_candidates(dde, gal, 1, 1e-2))
    ref = rightmost(dde[:1], method="eig")  # the rightmost member
    assert abs(a[2][0] - ref.root[0]) < 1e-7 and not a[3][0]


def test_neutral_equations_with_three_delays():
    dde = neutral_three_delay_batch(150)
    red = reduced_operator(dde.delays, 10)
    gal = select_candidates(np.linalg.eigvals(red.assemble(dde)), red, 4)
    np.testing.assert_array_equal(gal, reference.galerkin_candidates(dde, red, 4))
    _assert_identical(
        polish_candidates(dde, gal, 1, 1e-2),
        reference.polish_candidates(dde, gal, 1, 1e-2),
    )
