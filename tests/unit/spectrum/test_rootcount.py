"""The argument-principle count of roots right of a vertical line."""

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import assisted_model, pendulum_pda, reflex_model
from delaystab.spectrum.characteristic import (
    newton_polish,
)
from delaystab.spectrum.reference import count_roots_per_point
from delaystab.spectrum.reference import (
    count_roots_right_of as count_roots_right_of_numpy,
)
from delaystab.spectrum.rootcount import count_roots_right_of


@pytest.mark.parametrize(
    ("c0", "c1", "expected"),
    [(6.0, -1.0, 1), (-6.0, -1.0, 0), (-6.0, 1.0, 2), (6.0, 1.0, 1)],
)
def test_root_count_of_polynomial_cases(c0, c1, expected):
    dde = LinearDDE(c0, c1, (0.3,))
    assert count_roots_right_of(dde, 0.0) == expected


def test_root_count_on_shifted_lines_brackets_each_root():
    # roots -3 and 2
    dde = LinearDDE(6.0, -1.0, (0.3,))
    for sigma, n in [(-3.5, 2), (-2.9, 1), (1.9, 1), (2.1, 0)]:
        assert count_roots_right_of(dde, sigma) == n, sigma


def test_root_count_is_undetermined_for_a_root_on_the_line_or_neutral_chains():
    assert count_roots_right_of(LinearDDE(-4.0, 0.0, (0.3,)), 0.0) == -1  # roots +-2i
    neutral = pendulum_pda(1764.0, 600.0, 60.0, 0.2)  # |A| = 1: chains on the axis
    assert count_roots_right_of(neutral, 0.0) == -1


def test_root_count_agrees_with_dense_newton_on_delay_equations():
    # Count the distinct roots with Re > 0 found by Newton from a dense start grid.
    dde = reflex_model(3.5, 1.6, 0.2)  # P2: unstable
    re, im = np.meshgrid(np.linspace(-1, 15, 40), np.linspace(0, 120, 160))
    res = newton_polish(dde, (re + 1j * im).ravel())
    roots = res.root[res.converged]
    roots = roots[roots.real > 0]
    distinct = {(round(z.real, 8), round(abs(z.imag), 8)) for z in roots}
    n_pairs = sum(2 if im > 0 else 1 for _, im in distinct)
    assert n_pairs >= 2
    assert count_roots_right_of(dde, 0.0) == n_pairs


def test_vectorized_root_count_equals_the_per_point_count(rng, monkeypatch):
    from delaystab.spectrum import reference

    kpe = rng.uniform(0, 3000, 150)
    kde = rng.uniform(0, 500, 150)
    batches = [
        assisted_model(
            rng.uniform(1, 4, 150), rng.uniform(0.2, 1.8, 150), 0.2, kpe, kde, 0.08
        ),
        pendulum_pda(rng.uniform(1000, 4000, 60), rng.uniform(0, 900, 60), 54.0, 0.2),
        LinearDDE([5.0, 4.0], 0.0, (0.2,), P=[[5.0], [3.0]]),  # root at 0: -1
        pendulum_pda(3528.0, 600.0, 70.0, 0.2),  # |A| > 1: -1
    ]
    for dde in batches:
        for sigma in (0.0, -1.5, 1.0):
            expected = count_roots_per_point(dde, sigma)
            np.testing.assert_array_equal(count_roots_right_of(dde, sigma), expected)
            np.testing.assert_array_equal(
                count_roots_right_of_numpy(dde, sigma), expected
            )
    # blocks of a few samples (numpy path) give the same counts
    monkeypatch.setattr(reference, "COUNT_BLOCK", 1000)
    dde = batches[0]
    np.testing.assert_array_equal(
        count_roots_right_of_numpy(dde, 0.0), count_roots_per_point(dde, 0.0)
    )
    assert count_roots_right_of(dde[:0], 0.0).shape == (0,)


def test_kernel_and_numpy_counts_agree_on_a_large_random_batch(rng):
    """The kernel walks the same samples with the same rules as the numpy blocks:
    the same count everywhere, over the paper's gain ranges, both delays short and
    long, on lines left and right of the roots (many refinements, some -1)."""
    n = 4000
    kpe, kde = rng.uniform(0, 4000, n), rng.uniform(-200, 900, n)
    for tau_b, tau_e in ((0.2, 0.02), (0.05, 0.3)):
        dde = assisted_model(
            rng.uniform(0, 4, n), rng.uniform(0, 2, n), tau_b, kpe, kde, tau_e
        )
        for sigma in (0.0, -2.0, 0.7):
            sh = dde.shifted(np.full(n, sigma))
            a = count_roots_right_of(sh)
            b = count_roots_right_of_numpy(sh)
            np.testing.assert_array_equal(a, b)
            assert np.unique(a).size > 1 or sigma > 0
