"""Exact stable sets and their areas.

The independent references are the core's eigenvalues (Galerkin + Newton polish,
:func:`delaystab.spectrum.rightmost`), the argument-principle root count and fine grid
areas of Galerkin margin maps.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from delaystab.geometry.arrangement import count_unstable
from delaystab.geometry.axes import pendulum_scale, reflex_scale
from delaystab.geometry.grid_area import grid_area
from delaystab.geometry.regions import (
    exoskeleton_model,
    exoskeleton_region,
    stable_region,
)
from delaystab.model.models import assisted_model, pendulum_pda, reflex_model
from delaystab.model.paper import REFLEX_POINTS
from delaystab.spectrum.rightmost import rightmost

P0, P1, P2, P3 = (REFLEX_POINTS[k] for k in ("P0", "P1", "P2", "P3"))


# ------------------------------------------------------------------ settings
def _fig2():
    """Fig. 2: PDA pendulum, K_ab = 54, tau = 0.2 s, plane of (K_pb, K_db)."""
    region = stable_region(
        pendulum_pda(0.0, 0.0, 54.0, 0.2), 0, axes=pendulum_scale(), window="plane"
    )
    return region, lambda u, v: pendulum_pda(u, v, 54.0, 0.2)


def _fig3b():
    """Fig. 3(b): reflex model, tau_b = 0.2 s, plane of the activation gains."""
    region = stable_region(
        reflex_model(0.0, 0.0, 0.2), 0, axes=reflex_scale(), window="plane"
    )
    return region, lambda u, v: reflex_model(u, v, 0.2)


def _exo(gains, tau_b, tau_e):
    region = exoskeleton_region(*gains, tau_b, tau_e)
    return region, lambda u, v: assisted_model(*gains, tau_b, u, v, tau_e)


SETTINGS = {
    "fig2": _fig2,
    "fig3b": _fig3b,
    "fig4a-P0-0.1": lambda: _exo(P0, 0.2, 0.1),
    "fig4b-P0-0.067": lambda: _exo(P0, 0.2, 0.067),
    "fig4c-P0-0.05": lambda: _exo(P0, 0.2, 0.05),
    "fig5a-P1-0.1": lambda: _exo(P1, 0.2, 0.1),
    "fig5b-P2-0.071": lambda: _exo(P2, 0.2, 0.071),
    "fig5c-P3-0.1": lambda: _exo(P3, 0.2, 0.1),
    # Fig. 6: P0 at the extreme reflex and exoskeleton delays of the study
    "fig6-0.075-0.055": lambda: _exo(P0, 0.075, 0.055),
    "fig6-0.075-0.124": lambda: _exo(P0, 0.075, 0.124),
    "fig6-0.256-0.055": lambda: _exo(P0, 0.256, 0.055),
    "fig6-0.256-0.124": lambda: _exo(P0, 0.256, 0.124),
}


def _unit(region):
    """Affine maps user <-> unit box of the stable set's bounding box."""
    x0, x1, y0, y1 = region.bbox
    sx, sy = x1 - x0, y1 - y0
    to_unit = [1 / sx, 0, 0, 1 / sy, -x0 / sx, -y0 / sy]
    return sx, sy, to_unit


def _boundary_probes(region, n=60, delta=0.01):
    """Points 1 % (of the stable set's extent) inside and outside its boundary.

    Only probes whose offset point is clearly on its side (at least delta/2 from
    the boundary, and inside the window) are kept, which drops corners.
    """
    sx, sy, to_unit = _unit(region)
    poly = shapely.affinity.affine_transform(region.polygons, to_unit)
    edge = shapely.affinity.affine_transform(region.boundary, to_unit)
    assert not edge.is_empty
    lines = list(shapely.get_parts(shapely.line_merge(edge)))
    total = sum(ln.length for ln in lines)
    inside, outside = [], []
    for ln in lines:
        k = max(2, round(n * ln.length / total))
        for s in (np.arange(k) + 0.5) / k * ln.length:
            a = ln.interpolate(max(s - 1e-4, 0.0))
            b = ln.interpolate(min(s + 1e-4, ln.length))
            p = ln.interpolate(s)
            t = np.array([b.x - a.x, b.y - a.y])
            if not np.any(t):
                continue
            nrm = np.array([-t[1], t[0]]) / np.hypot(*t)
            for sign in (1.0, -1.0):
                q = np.array([p.x, p.y]) + sign * delta * nrm
                pt = shapely.Point(q)
                d = poly.boundary.distance(pt)
                if d < 0.5 * delta:
                    continue
                qu = (region.bbox[0] + q[0] * sx, region.bbox[2] + q[1] * sy)
                if poly.contains(pt):
                    inside.append(qu)
                elif region.window == "plane" or min(qu) >= 0:
                    outside.append(qu)
    return np.array(inside), np.array(outside)


# ------------------------------------------------------------- acceptance
@pytest.mark.parametrize("name", SETTINGS)
def test_just_inside_is_stable_and_just_outside_unstable(name):
    region, model = SETTINGS[name]()
    assert not region.empty
    inside, outside = _boundary_probes(region)
    assert len(inside) >= 30 and len(outside) >= 30
    r_in = rightmost(model(inside[:, 0], inside[:, 1]))
    r_out = rightmost(model(outside[:, 0], outside[:, 1]))
    assert not r_in.flagged.any() and not r_out.flagged.any()
    assert np.all(r_in.stable), inside[~r_in.stable]
    assert not np.any(r_out.stable), outside[r_out.stable]


def test_fig2_galerkin_chart_agrees_with_closed_form():
    """The paper's Fig. 2: Galerkin stability chart against the analytic boundary."""
    region, model = _fig2()
    # the region of Insperger et al.: K_pb in ~(132, 3376), K_db in ~(22, 559)
    x0, x1, y0, y1 = region.bbox
    assert x0 == pytest.approx(region.curves.line_x)
    assert 3000 < x1 < 3700 and 0 < y0 < 50 and 500 < y1 < 600
    u = np.linspace(x0 - 0.1 * (x1 - x0), x1 + 0.1 * (x1 - x0), 45)
    v = np.linspace(y0 - 0.1 * (y1 - y0), y1 + 0.1 * (y1 - y0), 45)
    U, V = np.meshgrid(u, v, indexing="ij")
    res = rightmost(model(U, V))
    sx, sy, to_unit = _unit(region)
    poly = shapely.affinity.affine_transform(region.polygons, to_unit)
    pts = shapely.points((U.ravel() - x0) / sx, (V.ravel() - y0) / sy)
    far = shapely.distance(poly.boundary, pts) > 0.01
    inside = shapely.contains(poly, pts)
    gal = res.stable.ravel()
    assert far.sum() > 1500
    np.testing.assert_array_equal(gal[far], inside[far])
    # Table I's gains lie outside (their rightmost roots have Re > 0)
    for kpb in (1764.0, 2940.0, 3528.0):
        assert not region.polygons.contains(shapely.Point(kpb, 600.0))
    # and the Galerkin chart's area agrees with the exact one
    ga = grid_area(u, v, res.spectral_abscissa)
    assert ga == pytest.approx(region.area, rel=5e-3)


def test_fig3b_contains_p0_and_not_p1_p2_p3():
    region, _ = _fig3b()
    assert region.polygons.contains(shapely.Point(*P0))
    for p in (P1, P2, P3):
        assert not region.polygons.contains(shapely.Point(*p))
    # K̄pb >= m g l / T on the stable side of the line
    assert region.bbox[0] == pytest.approx(60 * 9.81 / 313.6)


@pytest.mark.parametrize(
    ("gains", "tau_b", "tau_e", "n", "rel"),
    [
        (P0, 0.2, 0.1, 120, 5e-4),
        (P2, 0.2, 0.067, 120, 5e-4),
        (P1, 0.256, 0.124, 120, 5e-4),
        pytest.param(P0, 0.2, 0.1, 300, 5e-4, marks=pytest.mark.slow),
        pytest.param(P2, 0.2, 0.067, 300, 5e-4, marks=pytest.mark.slow),
        pytest.param(P1, 0.256, 0.124, 300, 5e-4, marks=pytest.mark.slow),
    ],
)
def test_exact_area_matches_fine_grid_area(gains, tau_b, tau_e, n, rel):
    region = exoskeleton_region(*gains, tau_b, tau_e)
    x0, x1, y0, y1 = region.bbox
    u = np.linspace(x0, x1, n)
    v = np.linspace(y0, y1, n)
    U, V = np.meshgrid(u, v, indexing="ij")
    res = rightmost(assisted_model(*gains, tau_b, U, V, tau_e))
    assert not res.flagged.any()
    ga = grid_area(u, v, res.spectral_abscissa)
    assert ga == pytest.approx(region.area, rel=rel)


@pytest.mark.parametrize(
    ("gains", "tau_b", "tau_e", "window"),
    [
        (P0, 0.2, 0.1, "first-quadrant"),
        (P0, 0.2, 0.055, "plane"),
        (P2, 0.2, 0.067, "first-quadrant"),
        (P1, 0.256, 0.124, "plane"),
    ],
)
def test_error_estimate_is_honest_and_below_target(gains, tau_b, tau_e, window):
    r = exoskeleton_region(*gains, tau_b, tau_e, window=window)
    dde, term, axes = exoskeleton_model(*gains, tau_b, tau_e)
    ref = stable_region(
        dde, term, window=window, axes=axes, chord_tol=2e-8, max_refine=0
    )
    assert r.error_estimate <= 1e-6 * r.area
    assert abs(r.area - ref.area) <= max(r.error_estimate, 1e-12 * r.area)
    assert r.relative_error < 1e-5


def test_window_is_found_automatically_across_scales():
    big = exoskeleton_region(*P0, 0.2, 0.055)
    small = exoskeleton_region(*P0, 0.2, 0.124)
    assert 5e3 < big.bbox[1] < 2e4  # ~0.6 J / tau_e^2
    assert 200 < small.bbox[1] < 1000
    for r in (big, small):
        x0, x1, y0, y1 = r.frame
        _, bx1, _, by1 = r.bbox
        assert bx1 < x1 and by1 < y1  # not clipped by the frame
        assert x0 == 0.0 and y0 == 0.0


def test_empty_region_reports_zero_and_a_chart_window():
    r = exoskeleton_region(*P2, 0.2, 0.1)
    assert r.empty and r.area == 0.0 and r.error_estimate == 0.0
    assert r.polygons.is_empty
    x0, x1, y0, y1 = r.bbox
    assert x0 == 0 and y0 == 0 and x1 > 100 and y1 > 100
    # the plane has a stable pocket at negative K_pe (NOTES.md: near -500)
    p = exoskeleton_region(*P2, 0.2, 0.1, window="plane")
    assert not p.empty and p.bbox[1] < 0 and p.bbox[0] == pytest.approx(-509.0)


def test_quadrant_is_plane_intersected_with_quadrant():
    for gains, te in ((P0, 0.1), (P1, 0.1), (P2, 0.067), (P3, 0.1)):
        q = exoskeleton_region(*gains, 0.2, te)
        p = exoskeleton_region(*gains, 0.2, te, window="plane")
        cut = p.polygons.intersection(box(0, 0, 1e9, 1e9)).area
        assert q.area == pytest.approx(cut, rel=1e-5)
        assert p.area >= q.area


def test_classifier_is_immune_to_spurious_galerkin_roots():
    """At tau_e = 0.01 s the region spans ~3e5 N m/rad; N = 14 Galerkin misjudges
    parts of it, the argument-principle classification does not."""
    tau_e = 0.01
    r = exoskeleton_region(*P0, 0.2, tau_e)
    assert r.bbox[1] > 1e5
    rng = np.random.default_rng(1)
    x0, x1, y0, y1 = r.bbox
    u = rng.uniform(x0, x1, 200)
    v = rng.uniform(y0, y1, 200)
    inside = shapely.contains_xy(r.polygons, u, v)
    counts = count_unstable(*exoskeleton_model(*P0, 0.2, tau_e), u, v)
    assert np.all(counts >= 0)
    np.testing.assert_array_equal(counts == 0, inside)
    gal = rightmost(assisted_model(*P0, 0.2, u, v, tau_e))
    assert gal.flagged.any()  # why the core's Galerkin is not used to classify


def test_equal_delays_are_continuous():
    a = exoskeleton_region(*P0, 0.2, 0.2 - 1e-7).area
    b = exoskeleton_region(*P0, 0.2, 0.2).area
    c = exoskeleton_region(*P0, 0.2, 0.2 + 1e-7).area
    assert a > b > c
    assert b == pytest.approx(a, rel=1e-5) and b == pytest.approx(c, rel=1e-5)


def test_clip_box():
    full, _ = _fig2()
    clip = (0.0, 2000.0, 100.0, 400.0)
    r = stable_region(
        pendulum_pda(0.0, 0.0, 54.0, 0.2), 0, axes=pendulum_scale(), clip=clip
    )
    ref = full.polygons.intersection(box(0.0, 100.0, 2000.0, 400.0)).area
    assert r.window == "clip"
    assert r.area == pytest.approx(ref, rel=1e-5)
    assert r.frame == clip


def test_generic_scale_argument():
    r = stable_region(reflex_model(0.0, 0.0, 0.2), 0, scale=(60 / 313.6, 60 / 313.6))
    ref, _ = _fig3b()
    assert r.area == pytest.approx(ref.area, rel=1e-9)


def test_argument_errors():
    dde, term, axes = exoskeleton_model(*P0, 0.2, 0.1)
    with pytest.raises(ValueError, match="window"):
        stable_region(dde, term, axes=axes, window="quadrant")
    with pytest.raises(ValueError, match="rtol"):
        stable_region(dde, term, axes=axes, rtol=0.0)
    with pytest.raises(ValueError, match="clip"):
        stable_region(dde, term, axes=axes, clip=(1, 0, 0, 1))
    with pytest.raises(ValueError, match="sum"):
        stable_region(pendulum_pda(0, 0, 60.0, 0.2), 0)
    with pytest.raises(ValueError, match="one equation"):
        stable_region(assisted_model([1, 2], 0.5, 0.2, 0, 0, 0.1), 1)
    with pytest.raises(ValueError, match="tau_e"):
        exoskeleton_region(*P0, 0.2, 0.0)


# ---------------------------------------------------------------- grid area
