"""The compiled polynomial kernels: root counts are exact integers, or -1."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from delaystab.spectrum.polykernels import (
    count_in_disk,
    count_right,
    horner,
    newton_root,
    poly_roots,
)

WORK = np.empty(256)


def _random_poly(rng, n):
    """A real polynomial of degree n with roots spread over three decades."""
    roots = []
    while len(roots) < n:
        scale = rng.choice([0.3, 3.0, 30.0, 300.0])
        if n - len(roots) >= 2 and rng.random() < 0.6:
            z = rng.normal() * scale + 1j * abs(rng.normal()) * scale
            roots += [z, np.conj(z)]
        else:
            roots.append(rng.normal() * scale)
    roots = np.array(roots)
    return np.real(P.polyfromroots(roots)), roots


@pytest.mark.parametrize("seed", range(5))
def test_counts_right_of_a_line_and_in_a_disk_are_exact(seed):
    rng = np.random.default_rng(seed)
    undetermined = 0
    for _ in range(400):
        n = int(rng.integers(2, 17))
        c, roots = _random_poly(rng, n)
        sigma = float(rng.normal() * 5)
        if np.min(np.abs(roots.real - sigma)) < 1e-6 * (1 + abs(sigma)):
            continue
        got = count_right(c, sigma, WORK)
        if got < 0:
            undetermined += 1
        else:
            assert got == int(np.sum(roots.real > sigma)), (roots, sigma)
        r = float(np.exp(rng.normal() * 2))
        if np.min(np.abs(np.abs(roots) - r)) < 1e-6 * r:
            continue
        got = count_in_disk(c, r, WORK)
        if got < 0:
            undetermined += 1
        else:
            assert got == int(np.sum(np.abs(roots) < r)), (roots, r)
    assert undetermined <= 8  # rounding-level ties only


def test_a_root_on_the_line_is_undetermined_not_miscounted():
    c = np.real(P.polyfromroots([-1.0, 2.0, 1j, -1j]))
    assert count_right(c, 0.0, WORK) == -1  # ±i on the line
    assert count_right(c, 0.5, WORK) == 1
    assert count_right(c, -0.5, WORK) == 3
    assert count_in_disk(c, 1.5, WORK) == 3


def test_newton_converges_to_the_nearest_root_and_says_so():
    c = np.real(P.polyfromroots([-2.0, -1 + 3j, -1 - 3j, -50.0]))
    z, ok = newton_root(c, complex(-1.1, 2.9), 60)
    assert ok and abs(z - (-1 + 3j)) < 1e-12
    p, dp = horner(c, z)
    assert abs(p) < 1e-9 * np.sum(np.abs(c) * abs(z) ** np.arange(c.size))
    assert abs(dp - P.polyval(z, P.polyder(c))) < 1e-6 * abs(dp)


@pytest.mark.parametrize("seed", range(3))
def test_all_roots_of_a_polynomial_match_numpy(seed):
    """The reseed of the tracking engine: every root of p, across three decades
    of moduli, to the accuracy the conditioning allows."""
    rng = np.random.default_rng(seed)
    for _ in range(200):
        n = int(rng.integers(2, 17))
        c, _ = _random_poly(rng, n)
        got = np.sort_complex(poly_roots(c))
        ref = np.sort_complex(np.roots(c[::-1]))
        assert got.shape == (n,)
        # each root within a relative backward-error margin of numpy's
        d = np.abs(got[:, None] - ref[None, :]).min(axis=1)
        assert np.all(d <= 1e-6 * (1 + np.abs(got))), (c, got, ref)
