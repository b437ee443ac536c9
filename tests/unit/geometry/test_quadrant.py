"""The quick emptiness certificate of the first-quadrant stable set.

Reference: the region code's own coarse first-quadrant set at the same delays —
the quick check may leave a delay undecided, but never calls a set empty that the
region code finds non-empty; and where it decides, it decides like a root count.
"""

from __future__ import annotations

import numpy as np

from delaystab.geometry.quadrant import QuadrantCheck
from delaystab.geometry.regions import coarse_region, exoskeleton_model
from delaystab.model.models import assisted_model


def _check(kpb, kdb, tb):
    base = assisted_model(kpb, kdb, tb, 0.0, 0.0, 2.0 * tb + 1.0, None)
    _, _, axes = exoskeleton_model(kpb, kdb, tb, 2.0 * tb + 1.0, None)
    return QuadrantCheck(
        base, 1, axes, 1.0, lambda t: exoskeleton_model(kpb, kdb, tb, t, None)
    )


def test_never_empty_where_the_region_code_finds_a_stable_set():
    rng = np.random.default_rng(3)
    certified = 0
    for _ in range(8):
        kpb, kdb = 1.5 + 2.5 * rng.random(), 0.2 + 1.6 * rng.random()
        tb = 0.075 + 0.181 * rng.random()
        check = _check(kpb, kdb, tb)
        for te in np.linspace(0.01, 1.0, 40):
            if check.empty(float(te)):
                certified += 1
                region = coarse_region(*exoskeleton_model(kpb, kdb, tb, te, None))
                assert region.is_empty, (kpb, kdb, tb, te)
    assert certified > 30  # it does decide a good share of the empty delays


def test_anchor_counts_carried_across_delays_match_fresh_counts():
    check = _check(3.5, 0.4, 0.2)
    taus = np.linspace(0.25, 1.0, 16)
    carried = [check.empty(float(t)) for t in taus]
    assert len(check.anchors) < len(taus)  # counts were carried, not redone
    fresh = [_check(3.5, 0.4, 0.2).empty(float(t)) for t in taus]
    assert carried == fresh


def test_a_non_empty_set_is_left_to_the_region_code():
    # P2 at tau_b = 0.2 s is stabilizable at tau_e = 0.05 s
    assert not _check(3.5, 1.6, 0.2).empty(0.05)
