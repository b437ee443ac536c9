"""Delay and gain margins against fine scans of the stability (independent paths:
the argument-principle count on the exact Δ along the delay scans, the rightmost
root of the Galerkin engine along the gain scans and in every bisection)."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.design.margins import margins
from delaystab.model.models import assisted_model
from delaystab.model.paper import TAU_B_RANGE, TAU_E_RANGE
from delaystab.spectrum.rightmost import rightmost
from delaystab.spectrum.rootcount import count_roots_right_of

TAU_MAX, GAIN_MAX = 1.0, 50.0


def _stable(kpb, kdb, tb, te, kpe, kde) -> np.ndarray:
    """Stability along a batch (one parameter varied), from the rightmost root."""
    dde = assisted_model(kpb, kdb, tb, kpe, kde, te)
    return np.asarray(rightmost(dde).stable)


def _stable_by_count(kpb, kdb, tb, te, kpe, kde) -> bool:
    """Stability of one point from the argument principle on the exact Δ (no root
    right of 0); the rightmost root where the count cannot decide (a root on the
    axis). One delay per call, so no Galerkin operator is built per scanned delay
    (what made the delay scans slow)."""
    dde = assisted_model(kpb, kdb, tb, kpe, kde, te)
    n = int(count_roots_right_of(dde))
    return n == 0 if n >= 0 else bool(_stable(kpb, kdb, tb, te, kpe, kde))


def _change(pred, lo: float, hi: float) -> float:
    """Bisect a stability change of ``pred`` in [lo, hi] to 1e-12."""
    plo = pred(lo)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if pred(mid) == plo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _scan_interval(pred_batch, pred_one, values, current):
    """The stability interval around ``current`` on a fine scan, ends bisected."""
    s = pred_batch(values)
    assert pred_one(current)
    below = np.flatnonzero((values < current) & ~s)
    above = np.flatnonzero((values > current) & ~s)
    lo = hi = None
    if below.size:
        k = below.max()
        lo = _change(pred_one, values[k], values[k + 1])
    if above.size:
        k = above.min()
        hi = _change(pred_one, values[k - 1], values[k])
    return lo, hi


def _check(expected, got, atol):
    if expected is None:
        assert got is None
    else:
        assert got is not None and abs(got - expected) <= atol, (expected, got)


def _check_point(kpb, kdb, tb, te, kpe, kde, n=4001):
    """Margins against scans of ``n`` delays (and 5001 gain factors), every
    stability change found bisected to 1e-12."""
    m = margins(kpb, kdb, tb, te, kpe, kde, tau_max=TAU_MAX, gain_max=GAIN_MAX)
    taus = np.linspace(1e-3, TAU_MAX, n)
    exp = _scan_interval(
        lambda t: np.array([_stable_by_count(kpb, kdb, tb, x, kpe, kde) for x in t]),
        lambda x: bool(_stable(kpb, kdb, tb, x, kpe, kde)),
        taus,
        te,
    )
    _check(exp[0], m.tau_e.lower, 1e-6)
    _check(exp[1], m.tau_e.upper, 1e-6)
    exp = _scan_interval(
        lambda t: np.array([_stable_by_count(kpb, kdb, x, te, kpe, kde) for x in t]),
        lambda x: bool(_stable(kpb, kdb, x, te, kpe, kde)),
        taus,
        tb,
    )
    _check(exp[0], m.tau_b.lower, 1e-6)
    _check(exp[1], m.tau_b.upper, 1e-6)
    ks = np.linspace(0.0, GAIN_MAX, 5001)
    exp = _scan_interval(
        lambda k: _stable(kpb, kdb, tb, te, k * kpe, k * kde),
        lambda k: bool(_stable(kpb, kdb, tb, te, k * kpe, k * kde)),
        ks,
        1.0,
    )
    _check(exp[0], m.gain.lower, 1e-6)
    _check(exp[1], m.gain.upper, 1e-6)
    return m


def test_margins_of_the_issue_example_against_scans():
    m = _check_point(2.13, 0.69, 0.2, 0.05, 500.0, 300.0, n=600)
    assert m.tau_e.lower is None and m.tau_e.upper == pytest.approx(0.15138, abs=1e-5)
    assert m.gain.lower is None and 6.3 < m.gain.upper < 6.4


def test_an_unstable_wearer_has_a_lower_gain_margin():
    m = _check_point(1.8, 1.0, 0.2, 0.1, 300.0, 150.0, n=600)
    assert m.gain.lower is not None and 0 < m.gain.lower < 1


@pytest.mark.slow
def test_margins_at_random_stable_points_against_scans():
    rng = np.random.default_rng(20231101)
    done = 0
    while done < 6:
        kpb, kdb = rng.uniform(1.5, 3.6), rng.uniform(0.3, 1.7)
        tb, te = rng.uniform(*TAU_B_RANGE), rng.uniform(*TAU_E_RANGE)
        kpe = rng.uniform(0.0, 0.4 * 60 / te**2)
        kde = rng.uniform(0.0, 1.2 * 60 / te)
        if not _stable(kpb, kdb, tb, te, kpe, kde):
            continue
        _check_point(kpb, kdb, tb, te, kpe, kde)
        done += 1


def test_ends_of_the_margins_are_on_the_boundary():
    """At τ_e⁺ a pair is on the imaginary axis: the count right of -1e-6 is 2."""
    m = margins(2.13, 0.69, 0.2, 0.05, 500.0, 300.0, tau_max=1.0, gain_max=50.0)
    dde = assisted_model(2.13, 0.69, 0.2, 500.0, 300.0, m.tau_e.upper)
    assert abs(float(rightmost(dde).spectral_abscissa)) < 1e-9
    assert count_roots_right_of(dde.shifted(-1e-6)) == 2


def test_unstable_point_is_an_error_naming_it():
    with pytest.raises(ValueError, match=r"\(50000, 300\).*not stable"):
        margins(2.13, 0.69, 0.2, 0.05, 5e4, 300.0, tau_max=1.0, gain_max=50.0)
    with pytest.raises(ValueError, match="tau_e"):
        margins(2.13, 0.69, 0.2, 1.5, 5.0, 3.0, tau_max=1.0, gain_max=50.0)
