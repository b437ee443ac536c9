"""The largest tolerable plane delay τ_p* of a vector system (``plane_tau_max``).

References: the scalar witness walk (:func:`tau_e_max`, on the scalar
characteristic function and its own crossing sampler) for the paper's model in
both vector forms and as a model file; the scalar τ_e* as the activation lag
τ_a → 0; and, at the activation lag τ_a = 0.04 s and for the two-segment body,
dense grids of the first-quadrant gain plane on both sides of the end found
(rightmost roots by :func:`~delaystab.spectrum.planemap.margin_map`, the stable
ones confirmed by the argument principle on det Δ).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from delaystab.geometry.crossings import PlaneCrossingSampler
from delaystab.geometry.regions import exoskeleton_model, stable_region
from delaystab.geometry.tau_e_max import plane_tau_max, tau_e_max
from delaystab.model.bodies import build_model
from delaystab.model.modelfile import read_model_file
from delaystab.model.paper import REFLEX_POINTS
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.planemap import margin_map
from delaystab.spectrum.system import count_roots_right_of

ROOT = Path(__file__).resolve().parents[3]
TOL = 1e-5
SCAN = 100


def _same(r, ref, tol=TOL):
    """The two results agree: τ* and every interval end within ``tol``."""
    if ref.tau_e_max is None:
        assert r.tau_e_max is None
    else:
        assert r.tau_e_max == pytest.approx(ref.tau_e_max, abs=tol)
    assert len(r.intervals) == len(ref.intervals), (r.intervals, ref.intervals)
    for (a, b), (c, d) in zip(r.intervals, ref.intervals, strict=True):
        assert a == pytest.approx(c, abs=tol)
        assert b == pytest.approx(d, abs=tol)


def _paper(name, tau_b=0.2):
    kpb, kdb = REFLEX_POINTS[name]
    return build_model("paper", {"Kpb": kpb, "Kdb": kdb, "tau_b": tau_b}, tau_e=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["P0", "P1", "P2", "P3"])
def test_paper_model_in_both_vector_forms_equals_the_scalar_walk(name):
    kpb, kdb = REFLEX_POINTS[name]
    ref = tau_e_max(kpb, kdb, 0.2, scan_points=SCAN, tol=TOL)
    dde, term, _ = exoskeleton_model(kpb, kdb, 0.2, 0.1)
    for system in (_paper(name), DelaySystem.from_linear_dde(dde, plane_term=term)):
        r = plane_tau_max(system, scan_points=SCAN, tol=TOL)
        _same(r, ref)
        assert r.certified == ref.certified


def test_model_file_of_eq27_equals_the_scalar_p0():
    system = read_model_file(ROOT / "config" / "models" / "eq27.yaml").system
    r = plane_tau_max(system, scan_points=SCAN, tol=TOL)
    _same(r, tau_e_max(*REFLEX_POINTS["P0"], 0.2, scan_points=SCAN, tol=TOL))
    assert r.certified


@pytest.mark.slow
def test_activation_lag_to_zero_approaches_the_papers_tau_e_max():
    # tau_a = 1e-3 s: smaller lags make the boundary sampling of the vector plane
    # exceed its work limit (the lag's pole at -1/tau_a sets its frequency bound);
    # tau_e* does not depend on the later-interval scan (scan_points = 2)
    kpb, kdb = REFLEX_POINTS["P3"]  # a finite tau_e* (0.207 s)
    ref = tau_e_max(kpb, kdb, 0.2, scan_points=2, tol=TOL)
    system = build_model(
        "activation", {"Kpb": kpb, "Kdb": kdb, "tau_a": 1e-3}, tau_e=0.1
    )
    r = plane_tau_max(system, scan_points=2, tol=TOL)
    assert ref.tau_e_max is not None and r.certified
    # O(tau_a) from the paper's, and the lag costs delay tolerance
    assert ref.tau_e_max - 1e-3 < r.tau_e_max < ref.tau_e_max


def _grid_reference(system, end, delta=2e-3, side=120):
    """Stable first-quadrant grid points just below ``end`` and none just above.

    The window: the bounding box of the exact first-quadrant set at
    ``end - delta``, doubled from the origin (the set moves continuously with the
    delay, so just above ``end`` it would still be near there), and a wide box
    [0, 1000] x [0, 1000] of gains around it; ``side`` x ``side`` points each.
    """
    below = system.with_plane_tau(end - delta)
    region = stable_region(below, None, window="first-quadrant")
    assert not region.empty
    _, x1, _, y1 = region.bbox
    windows = [(2.0 * x1, 2.0 * y1), (1000.0, 1000.0)]
    g1 = np.linspace(0.0, windows[0][0], side)
    g2 = np.linspace(0.0, windows[0][1], side)
    m = margin_map(below, g1, g2)
    alpha = m.result.spectral_abscissa
    stable = (alpha < 0) & m.certified
    assert stable.any(), "no stable grid point just below the end"
    G1, G2 = np.meshgrid(g1, g2, indexing="ij")
    counts = count_roots_right_of(below.with_gains(G1[stable], G2[stable]), 0.0)
    assert np.all(counts == 0)
    above = system.with_plane_tau(end + delta)
    for X, Y in windows:
        g1 = np.linspace(0.0, X, side)
        g2 = np.linspace(0.0, Y, side)
        alpha = margin_map(above, g1, g2).result.spectral_abscissa
        assert not np.any(alpha < 0), "a stable grid point just above the end"


@pytest.mark.slow
def test_activation_lag_end_checked_on_dense_grids():
    kpb, kdb = REFLEX_POINTS["P3"]
    system = build_model(
        "activation", {"Kpb": kpb, "Kdb": kdb, "tau_a": 0.04}, tau_e=0.1
    )
    r = plane_tau_max(system, scan_points=SCAN, tol=TOL)
    assert r.certified
    assert r.tau_e_max is not None
    # the lag costs delay tolerance against the scalar 0.207 s
    assert r.tau_e_max < tau_e_max(kpb, kdb, 0.2, scan_points=SCAN).tau_e_max
    _grid_reference(system, r.tau_e_max)


@pytest.mark.slow
def test_double_pendulum_rescued_by_the_ankle_plane_checked_on_dense_grids():
    # default segments and reflex matrices; at tau_b = 0.14 s the reflexes alone
    # do not hold the body (roots right of the axis by the argument principle)
    system = build_model("double-pendulum", {"tau_b": 0.14}, tau_e=0.1)
    assert int(count_roots_right_of(system.with_gains(0.0, 0.0), 0.0)) > 0
    r = plane_tau_max(system, scan_points=SCAN, tol=TOL)
    assert r.certified
    assert r.tau_e_max is not None and 0.0 < r.tau_e_max < 1.0
    assert r.intervals[0][0] == 0.0
    _grid_reference(system, r.tau_e_max)
    # the witness is stable at the end's side below it
    w = r.witness
    below = system.with_plane_tau(r.tau_e_max - 1e-4).with_gains(*w)
    assert int(count_roots_right_of(below, 0.0)) == 0


def test_plane_crossings_of_eq27_equal_the_scalar_ones():
    """The crossing delays on det Δ of the vector form are the scalar's."""
    from delaystab.geometry.crossings import CrossingSampler

    kpb, kdb = REFLEX_POINTS["P2"]
    dde, term, axes = exoskeleton_model(kpb, kdb, 0.2, 0.1)
    system = _paper("P2")
    u = np.array([30.0, 120.0, 400.0])
    v = np.array([20.0, 60.0, 150.0])
    P, D = axes.to_model(u, v)
    ref = CrossingSampler(dde, term, 1.0).crossings(P, D)
    got = PlaneCrossingSampler(system, 1.0).crossings(u, v)
    np.testing.assert_array_equal(got.point, ref.point)
    np.testing.assert_allclose(got.delay, ref.delay, rtol=1e-9)
    np.testing.assert_array_equal(got.direction, ref.direction)


def test_plane_crossing_directions_match_the_root_counts():
    """Across every crossing delay of the activation model the argument-principle
    count on det Δ changes by twice the crossing's direction."""
    system = build_model("activation", {"tau_a": 0.04}, tau_e=0.1)
    cr = PlaneCrossingSampler(system, 1.0).crossings([300.0, 1000.0], [100.0, 300.0])
    assert cr.delay.size >= 2
    eps = 1e-6
    for j, t, s in zip(cr.point, cr.delay, cr.direction, strict=True):
        g = ((300.0, 100.0), (1000.0, 300.0))[j]
        counts = [
            int(count_roots_right_of(system.with_plane_tau(x).with_gains(*g), 0.0))
            for x in (float(t) - eps, float(t) + eps)
        ]
        assert counts[1] - counts[0] == 2 * int(s), (t, counts)


def test_refusals_name_the_problem():
    system = build_model("paper", tau_e=0.1)
    with pytest.raises(ValueError, match="plane"):
        plane_tau_max(build_model("paper"))
    with pytest.raises(ValueError, match="window"):
        plane_tau_max(system, window="plane")
    with pytest.raises(ValueError, match="tau_range"):
        plane_tau_max(system, tau_range=(0.5, 0.1))
    odd = DelaySystem(
        [[0.0, 1.0], [9.81, 0.0]],
        plane=GainPlane(0.1, (0.0, 1.0), (1.0, 0.0), (1.0, 0.0)),
    )
    with pytest.raises(ValueError, match="PD plane"):
        plane_tau_max(odd)
