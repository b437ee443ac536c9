"""The largest tolerable exoskeleton delay τ_e* and its stabilizable intervals.

References: the paper's printed τ_e* ≈ 0.071 s for P2, the core's eigenvalues
on both sides of every reported τ_e*, and the scanning reference
(:func:`tau_e_max_scan`: scan, then bisect with full region constructions) for
the witness walk.
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.arrangement import count_unstable
from delaystab.geometry.regions import exoskeleton_model, exoskeleton_region
from delaystab.geometry.tau_e_max import _quadrant_nonempty, tau_e_max, tau_e_max_scan
from delaystab.model.models import BodyConstants, assisted_model
from delaystab.model.paper import REFLEX_POINTS, TAU_B_RANGE, TAU_E_RANGE
from delaystab.spectrum.rightmost import rightmost

P0, P1, P2, P3 = (REFLEX_POINTS[k] for k in ("P0", "P1", "P2", "P3"))


def test_tau_e_max_of_p2_matches_the_paper():
    r = tau_e_max(*P2, 0.2, scan_points=100)
    assert 0.0705 <= r.tau_e_max <= 0.0725  # paper: "approximately 0.071 s"
    assert r.intervals[0] == (0.0, r.tau_e_max)
    # the stable region comes back at much larger exoskeleton delays
    assert len(r.intervals) >= 2 and r.intervals[1][0] > 0.3
    # independent check with the core's eigenvalues on both sides of tau_e*
    t = r.tau_e_max
    before = exoskeleton_region(*P2, 0.2, t - 3e-4)
    assert not before.empty
    p = before.polygons.representative_point()
    assert bool(rightmost(assisted_model(*P2, 0.2, p.x, p.y, t - 3e-4)).stable)
    after = exoskeleton_region(*P2, 0.2, t + 3e-4, window="plane")
    _, x1, y0, y1 = after.bbox
    assert x1 < 0  # the stable pocket has left the quadrant through K_pe = 0
    u = np.linspace(0.0, 200.0, 41)
    v = np.linspace(max(y0, 0.0), max(y1, 1.0), 41)
    U, V = np.meshgrid(u, v, indexing="ij")
    assert not rightmost(assisted_model(*P2, 0.2, U, V, t + 3e-4)).stable.any()


def test_tau_e_max_is_null_for_p0():
    r = tau_e_max(*P0, 0.2, scan_points=40)
    assert r.tau_e_max is None
    assert r.intervals == [(0.0, 1.0)]


def test_area_is_non_increasing_in_tau_e():
    """The paper's finding over its delay ranges, for P0-P3 (coarse grid)."""
    tau_bs = np.linspace(*TAU_B_RANGE, 4)
    tau_es = np.linspace(*TAU_E_RANGE, 6)
    for gains in (P0, P1, P2, P3):
        for tb in tau_bs:
            areas = [
                exoskeleton_region(*gains, tb, te, rtol=1e-4).area for te in tau_es
            ]
            assert np.all(np.diff(areas) <= 0), (gains, tb, areas)


@pytest.mark.parametrize(
    ("gains", "tau_b"), [((3.5, 1.6), 0.2), ((3.5, 0.4), 0.2), ((2.13, 0.69), 0.256)]
)
def test_witness_shortcut_gives_the_same_answers_as_building_the_region(gains, tau_b):
    c = BodyConstants()
    witness = None
    for tau_e in (0.02, 0.05, 0.07, 0.0719, 0.1, 0.3, 0.5, 0.8):
        with_w, point = _quadrant_nonempty(*gains, tau_b, tau_e, c, 1e-6, witness)
        without, _ = _quadrant_nonempty(*gains, tau_b, tau_e, c, 1e-6, None)
        assert with_w == without, tau_e
        if point is not None:
            assert point[0] >= 0 and point[1] >= 0
            witness = point


def test_argument_errors():
    with pytest.raises(ValueError, match="tau_range"):
        tau_e_max(*P0, 0.2, tau_range=(0.0, 1.0), scan_points=10)
    with pytest.raises(ValueError, match="tol"):
        tau_e_max(*P0, 0.2, tol=0.0, scan_points=10)
    with pytest.raises(ValueError, match="scan_points"):
        tau_e_max(*P0, 0.2, scan_points=1)


# ------------------------------------------------------------- the witness walk
def _same(walk, ref, wearer, tol=1e-6):
    """The walk's intervals are the reference's to ``tol``, except where the walk
    is wider: there its witness must be stable beyond the reference's end (the
    reference's regions missed a sliver), checked by a root count and the
    eigenvalue path."""
    assert (walk.tau_e_max is None) == (ref.tau_e_max is None)
    assert len(walk.intervals) == len(ref.intervals), (walk.intervals, ref.intervals)
    for i, ((s, e), (s2, e2)) in enumerate(
        zip(walk.intervals, ref.intervals, strict=True)
    ):
        assert abs(s - s2) <= tol, (walk.intervals, ref.intervals)
        if abs(e - e2) <= tol:
            continue
        assert e > e2, (walk.intervals, ref.intervals)
        u, v = walk.witnesses[i][1]
        t = e2 + 0.5 * (e - e2)
        dde, term, axes = exoskeleton_model(*wearer, t)
        assert count_unstable(dde, term, axes, u, v) == 0, (t, u, v)
        r = rightmost(assisted_model(*wearer, u, v, t), method="eig")
        assert bool(r.stable), (t, u, v)


@pytest.mark.parametrize(
    ("gains", "tau_b"),
    [(P2, 0.2), (P3, 0.2), (P0, 0.2), (P1, 0.256), (P2, 0.256), (P3, 0.1138)],
)
def test_walk_agrees_with_the_scanning_reference(gains, tau_b):
    """To 1e-6 s against scanning and bisecting to 1e-7 s (P2 at 0.256 s has a
    later interval whose stable set moves faster than its points stay stable)."""
    walk = tau_e_max(*gains, tau_b, scan_points=100)
    ref = tau_e_max_scan(*gains, tau_b, scan_points=100, tol=1e-7)
    _same(walk, ref, (*gains, tau_b))
    assert not ref.certified


def test_the_witness_is_stable_up_to_tau_e_star():
    r = tau_e_max(*P2, 0.2, scan_points=100)
    assert r.certified
    u, v = r.witness
    assert u >= 0 and v >= 0
    for t in (0.5 * r.tau_e_max, r.tau_e_max - 1e-7):
        dde, term, axes = exoskeleton_model(*P2, 0.2, t)
        assert count_unstable(dde, term, axes, u, v) == 0
        assert bool(rightmost(assisted_model(*P2, 0.2, u, v, t)).stable)
    # and the set is empty just beyond: no first-quadrant point is stable
    assert exoskeleton_region(*P2, 0.2, r.tau_e_max + 1e-6).empty


def test_tau_e_star_does_not_depend_on_the_scan():
    """The walk reaches τ_e* without the scan (which only looks for later
    intervals): two scan points give the same τ_e* as a hundred."""
    few = tau_e_max(*P2, 0.2, scan_points=2)
    many = tau_e_max(*P2, 0.2, scan_points=100)
    assert abs(few.tau_e_max - many.tau_e_max) < 1e-6
    assert few.intervals[0] == (0.0, few.tau_e_max)


@pytest.mark.slow
def test_walk_agrees_with_the_reference_on_random_wearers():
    """50 seeded random (gains, τ_b) in the paper's ranges, to 1e-6 s."""
    rng = np.random.default_rng(20261215)
    for _ in range(50):
        kpb, kdb = 1.5 + 2.5 * rng.random(), 0.2 + 1.6 * rng.random()
        tb = 0.075 + 0.181 * rng.random()
        walk = tau_e_max(kpb, kdb, tb, scan_points=100)
        ref = tau_e_max_scan(kpb, kdb, tb, scan_points=100, tol=1e-7)
        _same(walk, ref, (kpb, kdb, tb))


def test_benchmark_reports_both_paths():
    from delaystab.bench import benchmark_tau_e_max

    out = benchmark_tau_e_max(tau_bs=(0.2,), gains=("P3",), scan_points=30)
    assert out["tau_e_max_calls"] == 1
    assert out["tau_e_max_scan_s_per_call"] > 0 and out["tau_e_max_walk_s_per_call"] > 0
    # the scan bisects to its default tol (1e-5 s); the walk is exact to ~1e-12 s
    assert out["tau_e_max_worst_abs_difference_s"] <= 1e-5
