"""Rightmost roots: the paper's values, an independent root finder, the loop."""

import numpy as np
import pytest

from delaystab.model.models import assisted_model, pendulum_pda, reflex_model
from delaystab.model.paper import REFLEX_POINTS
from delaystab.spectrum.characteristic import newton_polish
from delaystab.spectrum.convergence import galerkin_error
from delaystab.spectrum.rightmost import (
    RightmostResult,
    galerkin_eigenvalues,
    rightmost,
    rightmost_loop,
)
from delaystab.spectrum.rootcount import count_roots_right_of


def test_p0_is_stable_with_the_printed_rightmost_root():
    r = rightmost(reflex_model(*REFLEX_POINTS["P0"], 0.2))
    assert r.stable
    assert r.root.real == pytest.approx(-2.1765, abs=1e-4)
    assert abs(r.root.imag) == pytest.approx(1.4059, abs=1e-4)
    assert not r.flagged


@pytest.mark.parametrize("name", ["P1", "P2", "P3"])
def test_p1_p2_p3_are_unstable_unassisted(name):
    dde = reflex_model(*REFLEX_POINTS[name], 0.2)
    r = rightmost(dde)
    assert not r.stable
    assert count_roots_right_of(dde, 0.0) > 0  # independent of Galerkin


def test_fig3a_convergence_reaches_1e_8_from_ten_modes():
    err = galerkin_error(reflex_model(2.13, 0.69, 0.2), range(2, 21))
    assert np.all(err[8:] < 1e-8)  # N = 10..20
    assert err[0] > 1e-2  # N = 2 is visibly off: the study is not trivially flat


def _independent_rightmost(dde):
    """Rightmost root by Newton from a dense grid of starts, confirmed by counting."""
    re, im = np.meshgrid(np.linspace(-12, 12, 49), np.linspace(0, 160, 321))
    res = newton_polish(dde, (re + 1j * im).ravel())
    roots = res.root[res.converged]
    best = roots[np.argmax(roots.real)]
    # nothing to the right of it, and it (or its pair) just to the left of it
    assert count_roots_right_of(dde, best.real + 1e-7) == 0
    assert count_roots_right_of(dde, best.real - 1e-7) in (1, 2)
    return complex(best.real, abs(best.imag))


ASSISTED_POINTS = [  # (name, tau_b, tau_e, Kpe, Kde): stable and unstable
    ("P0", 0.2, 0.1, 0.0, 0.0),
    ("P0", 0.2, 0.1, 500.0, 100.0),
    ("P0", 0.2, 0.067, 1500.0, 250.0),
    ("P0", 0.2, 0.05, 5000.0, 900.0),
    ("P1", 0.2, 0.1, 300.0, 150.0),
    ("P1", 0.2, 0.1, 0.0, 0.0),
    ("P2", 0.2, 0.071, 700.0, 200.0),
    ("P2", 0.2, 0.1, 700.0, 200.0),
    ("P3", 0.2, 0.1, 400.0, 200.0),
    ("P3", 0.075, 0.124, 100.0, 50.0),
    ("P0", 0.256, 0.055, 3000.0, 600.0),
    ("P2", 0.15, 0.06, 20000.0, 100.0),
]


@pytest.mark.parametrize(("name", "tau_b", "tau_e", "kpe", "kde"), ASSISTED_POINTS)
def test_polished_rightmost_matches_an_independent_root_finder(
    name, tau_b, tau_e, kpe, kde
):
    dde = assisted_model(*REFLEX_POINTS[name], tau_b, kpe, kde, tau_e)
    r = rightmost(dde, 14)
    ref = _independent_rightmost(dde)
    assert abs(complex(r.root) - ref) < 1e-10
    assert r.residual < 1e-9


def test_the_chosen_points_cover_stable_and_unstable_cases():
    stable = [
        bool(rightmost(assisted_model(*REFLEX_POINTS[n], tb, p, d, te)).stable)
        for n, tb, te, p, d in ASSISTED_POINTS
    ]
    assert 3 <= sum(stable) <= len(stable) - 3


def test_vectorized_equals_the_per_point_loop(rng):
    kpe = rng.uniform(0, 3000, 150)
    kde = rng.uniform(0, 500, 150)
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.08)
    vec = rightmost(dde, 14, polish=False, method="eig").root
    loop = rightmost_loop(dde, 14)
    np.testing.assert_allclose(vec, loop, rtol=0, atol=1e-12)
    # the fast path's eigenvalues come from other (smaller) matrices: equal to
    # rounding, not bitwise
    fast = rightmost(dde, 14, polish=False, method="fast").root
    np.testing.assert_allclose(fast, loop, rtol=1e-10, atol=1e-10)


def test_k_rightmost_roots_are_sorted_and_exact():
    dde = reflex_model(3.5, 1.6, 0.2)
    r = rightmost(dde, 14, k=3)
    assert r.roots.shape == (3,)
    valid = r.roots[np.isfinite(r.roots)]
    assert valid.size >= 2
    assert np.all(np.diff(valid.real) <= 0)
    assert r.roots[0] == pytest.approx(r.root)
    # a complex pair and a real root: exactly three roots right of the second one
    assert valid[1].imag == 0
    assert count_roots_right_of(dde, valid[1].real - 1e-6) == 3
    assert count_roots_right_of(dde, valid[1].real + 1e-6) == 2


def test_eigenvalues_are_sorted_by_real_part():
    ev = galerkin_eigenvalues(reflex_model(2.13, 0.69, [0.1, 0.2, 0.3][1]), 8)
    assert ev.shape == (16,)
    assert np.all(np.diff(ev.real) <= 0)


@pytest.mark.parametrize("kab", [60.0, 66.0, 120.0])
def test_neutral_pendulum_with_unit_acceleration_gain_is_unstable(kab):
    # |K_ab| / J >= 1: the essential spectrum reaches the closed right half plane.
    # Pick gains where the truncated matrix alone would look stable.
    dde = pendulum_pda(700.0, 100.0, kab, 0.2)
    r = rightmost(dde)
    assert r.essential >= 0
    assert not r.stable
    assert r.spectral_abscissa >= 0


def test_neutral_pendulum_below_unit_acceleration_gain_uses_the_roots():
    dde = pendulum_pda(1764.0, 600.0, 54.0, 0.2)
    r = rightmost(dde)
    assert r.essential == pytest.approx(np.log(0.9) / 0.2)
    assert r.spectral_abscissa == pytest.approx(0.689, abs=2e-3)


def test_spurious_galerkin_roots_are_flagged():
    # Small exoskeleton delay, large gains: N = 14 gives right-half-plane
    # eigenvalues that are no characteristic roots (Kandala et al. 2020).
    dde = assisted_model(2.13, 0.69, 0.2, 0.0, 2000.0, 0.01)
    r = rightmost(dde, 14)
    assert r.galerkin[0].real > 0
    assert r.flagged
    assert count_roots_right_of(dde, 0.0) == 0
    assert r.stable


def test_shifted_equation_moves_every_root_by_sigma(rng):
    dde = assisted_model(2.13, 0.69, 0.2, 800.0, 120.0, 0.07)
    roots = rightmost(dde, 14, k=3).roots
    roots = roots[np.isfinite(roots)]
    sigma = -0.37
    sh = dde.shifted(sigma)
    from delaystab.spectrum.characteristic import characteristic

    np.testing.assert_allclose(np.abs(characteristic(sh, roots - sigma)), 0, atol=1e-9)
    # counting the shifted equation in the right half plane = counting right of σ
    for s in (-3.0, -0.5, 0.0):
        assert count_roots_right_of(dde.shifted(s), 0.0) == count_roots_right_of(dde, s)


def test_missed_roots_confirms_flagged_points_and_catches_a_wrong_root():
    from delaystab.spectrum.rightmost import missed_roots

    dde = assisted_model(2.13, 0.69, 0.2, [0.0, 0.0], [2000.0, 2200.0], 0.01)
    r = rightmost(dde, 14)
    assert r.flagged.all()
    np.testing.assert_array_equal(missed_roots(dde, r), 0)
    # pretend the second rightmost root had been reported: one pair is missed
    dde2 = reflex_model(3.5, 1.6, 0.2)
    r2 = rightmost(dde2, 14, k=2)
    fake = RightmostResult(
        r2.galerkin,
        r2.roots,
        r2.residual,
        r2.roots[1],
        np.array(True),
        r2.essential,
        14,
    )
    assert missed_roots(dde2, fake) == 2
