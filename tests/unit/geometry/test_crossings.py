"""Crossing delays and directions of one delay term.

References: the characteristic function itself (a root on the axis at every
reported delay), and the argument-principle root count on both sides of every
crossing and inside and outside every reported stable gap.
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.arrangement import count_unstable
from delaystab.geometry.crossings import (
    CrossingSampler,
    crossing_delays,
    next_crossing,
)
from delaystab.geometry.regions import exoskeleton_model
from delaystab.model.models import assisted_model
from delaystab.spectrum.characteristic import characteristic, newton_polish


def _wearer(kpb, kdb, tb):
    base = assisted_model(kpb, kdb, tb, 0.0, 0.0, 2.0 * tb + 1.0, None)
    _, _, axes = exoskeleton_model(kpb, kdb, tb, 2.0 * tb + 1.0, None)
    return base, axes


def _random_wearers(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (
            1.5 + 2.5 * rng.random(),
            0.3 + 1.5 * rng.random(),
            0.08 + 0.18 * rng.random(),
        )


def test_every_crossing_puts_a_root_on_the_axis():
    base, axes = _wearer(3.5, 1.6, 0.2)
    u = np.array([50.0, 400.0, 900.0, 1500.0])
    v = np.array([20.0, 100.0, 300.0, 50.0])
    x, y = axes.to_model(u, v)
    sampler = CrossingSampler(base, 1, 1.0)
    cr = sampler.crossings(x, y)
    assert cr.delay.size >= 4
    for j, tau in zip(cr.point, cr.delay, strict=True):
        dde, term, _ = exoskeleton_model(3.5, 1.6, 0.2, float(tau), None)
        eq = dde.with_term(term, x[j], y[j])
        w = np.linspace(0.01, 60.0, 60001)
        k = int(np.argmin(np.abs(characteristic(eq, 1j * w))))
        root = newton_polish(eq, np.array([1j * w[k]])).root[0]
        assert abs(root.real) < 1e-10 and abs(root.imag - w[k]) < 1e-2, (j, tau)


def test_directions_agree_with_root_counts_on_both_sides():
    tested = 0
    for kpb, kdb, tb in _random_wearers(10, 11):
        base, axes = _wearer(kpb, kdb, tb)
        rng = np.random.default_rng(int(1e3 * tb))
        u, v = 1500.0 * rng.random(4), 400.0 * rng.random(4)
        x, y = axes.to_model(u, v)
        cr = CrossingSampler(base, 1, 1.0).crossings(x, y)
        for j, tau, s in zip(cr.point, cr.delay, cr.direction, strict=True):
            if not 0.002 < tau < 0.99:
                continue
            before = count_unstable(
                *exoskeleton_model(kpb, kdb, tb, tau - 1e-6, None), u[j], v[j]
            )
            after = count_unstable(
                *exoskeleton_model(kpb, kdb, tb, tau + 1e-6, None), u[j], v[j]
            )
            assert after - before == 2 * s, (kpb, kdb, tb, u[j], v[j], tau)
            tested += 1
    assert tested > 40


def test_a_dip_between_samples_is_found():
    """A point whose h(ω) dips below 0 over a band narrower than the sample step
    that a batch with large gains sets: both crossings are still found."""
    base, axes = _wearer(3.5, 1.6, 0.256)
    x, y = axes.to_model(np.array([703.6124420664903]), np.array([3.3133562306536786]))
    alone = CrossingSampler(base, 1, 1.0).crossings(x, y).delay
    big = CrossingSampler(base, 1, 1.0)
    big.crossings(np.array([1.2e7 / 30.0]), np.array([3.6e4 / 30.0]))  # grows the grid
    together = big.crossings(x, y).delay
    assert alone.size == 2 and np.allclose(alone, together, rtol=0, atol=1e-12)


def test_stable_gaps_agree_with_root_counts():
    """Inside every reported gap the point is stable; between gaps it is not."""
    for kpb, kdb, tb in _random_wearers(6, 5):
        base, axes = _wearer(kpb, kdb, tb)
        sampler = CrossingSampler(base, 1, 1.0)
        # stable points: the centre of the first-quadrant stable set at a few delays
        from delaystab.geometry.regions import coarse_region

        for t0 in (0.02, 0.05):
            part = coarse_region(*exoskeleton_model(kpb, kdb, tb, t0, None))
            if part.is_empty:
                continue
            p = part.representative_point()
            u, v = np.array([p.x]), np.array([p.y])
            if count_unstable(*exoskeleton_model(kpb, kdb, tb, t0, None), u, v)[0] != 0:
                continue
            x, y = axes.to_model(u, v)
            gaps = sampler.stable_intervals(x, y, t0)[0]
            assert any(a < t0 < b for a, b in gaps)
            edges = sorted({e for g in gaps for e in g} | {1.0})
            probes = np.concatenate(
                [
                    [0.5 * (a + b) for a, b in gaps],
                    [e + 2e-4 for e in edges if e < 0.99],
                ]
            )
            for t in probes:
                inside = any(a < t < b for a, b in gaps)
                c = count_unstable(
                    *exoskeleton_model(kpb, kdb, tb, float(t), None), u, v
                )[0]
                assert (c == 0) == inside, (kpb, kdb, tb, t, gaps, c)


def test_no_gaps_from_a_delay_at_a_crossing_or_an_impossible_count():
    base, axes = _wearer(3.5, 1.6, 0.256)
    x, y = axes.to_model(np.array([703.6124420664903]), np.array([3.3133562306536786]))
    sampler = CrossingSampler(base, 1, 1.0)
    cr = sampler.crossings(x, y)
    d, s = cr.delay, cr.direction
    assert list(s) == [-1, 1]  # stable only between its two crossings
    # a delay at a crossing (within rounding) does not anchor a count
    assert sampler.stable_intervals(x, y, float(d[0]) * (1 + 1e-12)) == [[]]
    # "stable" before the stabilising crossing would make the count -2 after it
    assert sampler.stable_intervals(x, y, 0.5 * float(d[0])) == [[]]
    # stable between them: exactly that gap
    (gap,) = sampler.stable_intervals(x, y, float(d.mean()))[0]
    assert gap == (float(d[0]), float(d[1]))


def test_crossing_delays_and_next_crossing():
    base, axes = _wearer(2.13, 0.69, 0.2)
    x, y = axes.to_model(np.array([100.0, 300.0]), np.array([50.0, 10.0]))
    lists = crossing_delays(base, 1, x, y, 1.0)
    assert len(lists) == 2 and all(np.all(np.diff(d) > 0) for d in lists)
    below, above = next_crossing(lists[0], 0.5)
    assert (below is None or below < 0.5) and (above is None or above > 0.5)
    with pytest.raises(ValueError, match="one equation"):
        CrossingSampler(base.reshape(1), 1, 1.0)
