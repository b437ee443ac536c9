"""Exact stable sets, areas, grid areas and the largest tolerable exoskeleton delay.

The independent references are the core's eigenvalues (Galerkin + Newton polish,
:func:`delaystab.stability.rightmost`), the argument-principle root count, fine grid
areas of Galerkin margin maps, and the paper's printed τ_e* ≈ 0.071 s.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
import shapely
import xarray as xr
from shapely.geometry import box

from delaystab import cli
from delaystab.boundary import pendulum_scale, reflex_scale
from delaystab.models import assisted_model, pendulum_pda, reflex_model
from delaystab.paper import REFLEX_POINTS, TAU_B_RANGE, TAU_E_RANGE
from delaystab.regions import (
    count_unstable,
    exoskeleton_model,
    exoskeleton_region,
    grid_area,
    stable_region,
    tau_e_max,
)
from delaystab.stability import rightmost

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


def test_area_call_is_fast():
    exoskeleton_region(*P0, 0.2, 0.1)  # warm-up (imports, caches)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        exoskeleton_region(*P2, 0.2, 0.067)
        best = min(best, time.perf_counter() - t0)
    assert best < 0.5


# ---------------------------------------------------------------- accuracy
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
    with pytest.raises(ValueError, match="tau_range"):
        tau_e_max(*P0, 0.2, tau_range=(0.0, 1.0))


# ---------------------------------------------------------------- grid area
def test_grid_area_is_sub_cell_accurate():
    x = np.linspace(-2, 2, 201)
    y = np.linspace(-2, 2, 161)
    X, Y = np.meshgrid(x, y, indexing="ij")
    r = np.hypot(X, Y)
    disk = grid_area(x, y, r - 1.0)
    assert disk == pytest.approx(np.pi, rel=2e-4)
    # counting cells would be off by O(h) ~ 1e-2
    annulus = grid_area(x, y, np.abs(r - 1.2) - 0.5)
    assert annulus == pytest.approx(np.pi * (1.7**2 - 0.7**2), rel=2e-4)


def test_grid_area_edges_levels_and_nan():
    x = np.linspace(0, 3, 121)
    y = np.linspace(0, 1, 41)
    X, Y = np.meshgrid(x, y, indexing="ij")
    # half disk cut by the grid's lower edge
    half = grid_area(x, y, (X - 1) ** 2 + Y**2 - 0.25)
    assert half == pytest.approx(np.pi * 0.25 / 2, rel=3e-3)
    assert grid_area(x, y, X) == pytest.approx(0.0)  # x < 0 nowhere
    assert grid_area(x, y, X, level=1.5) == pytest.approx(1.5)
    assert grid_area(x, y, -np.ones_like(X)) == pytest.approx(3.0)
    assert grid_area(x, y, np.ones_like(X)) == 0.0
    m = X - 1.5
    m[X > 2.5] = np.nan  # NaN counts as not stable
    assert grid_area(x, y, m) == pytest.approx(1.5)
    with pytest.raises(ValueError, match="shape"):
        grid_area(x, y, X.T)
    with pytest.raises(ValueError, match="increasing"):
        grid_area(x[::-1], y, X)


# --------------------------------------------------------------------- CLI
def test_cli_area_json(capsys):
    rc = cli.main(
        [*"area --tau-b 0.2 --tau-e 0.1 --kpb 2.13 --kdb 0.69 --json".split()]
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"area", "error_estimate", "window"}
    assert out["window"] == "first-quadrant"
    assert out["area"] == pytest.approx(exoskeleton_region(*P0, 0.2, 0.1).area)


def test_cli_area_empty_and_plane(capsys):
    args = ["area", "--tau-b", "0.2", "--tau-e", "0.1", "--kpb", "3.5", "--kdb", "1.6"]
    assert cli.main([*args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["area"] == 0.0 and out["empty"] is True
    assert cli.main(args) == 0
    assert "area 0" in capsys.readouterr().out
    assert cli.main([*args, "--window", "plane", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["area"] > 0


def test_cli_tau_e_max_json(capsys):
    rc = cli.main(
        "tau-e-max --tau-b 0.2 --kpb 2.13 --kdb 0.69 --json --scan-points 20".split()
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tau_e_max"] is None
    assert out["intervals"] == [[0.0, 1.0]]


def test_cli_boundary_writes_dataset(tmp_path, capsys):
    path = tmp_path / "b.nc"
    rc = cli.main(
        [
            *"boundary --tau-b 0.2 --kpb 2.13 --kdb 0.69 --tau-e 0.1 --out".split(),
            str(path),
        ]
    )
    assert rc == 0 and path.exists()
    assert "wrote" in capsys.readouterr().out
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert int(ds.branch_size.sum()) == ds.sizes["point"]
        assert int(ds.ring_size.sum()) == ds.sizes["vertex"]
        assert ds.Kpe.attrs["units"] == "N m rad-1"
        assert float(ds.line_Kpe) == pytest.approx(60 * 9.81 - 313.6 * 2.13)
        assert ds.attrs["area"] == pytest.approx(exoskeleton_region(*P0, 0.2, 0.1).area)
        ring = np.column_stack([ds.region_Kpe.values, ds.region_Kde.values])
        assert shapely.Polygon(ring).area == pytest.approx(ds.attrs["area"], rel=1e-5)


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        ("area --tau-b 0.2 --tau-e -1 --kpb 2 --kdb 1", "--tau-e"),
        ("area --tau-b 0.2 --tau-e 0.1 --kpb x --kdb 1", "--kpb"),
        ("area --tau-b 0.2 --tau-e 0.1 --kpb 2 --kdb 1 --window quadrant", "--window"),
        ("area --tau-b 0.2 --tau-e 0.1 --kpb 2 --kdb 1 --rtol 2", "--rtol"),
        ("tau-e-max --tau-b 0.2 --kpb 2", "--kdb"),
        (
            "tau-e-max --tau-b 0.2 --kpb 2 --kdb 1 --tau-min 0.5 --tau-max 0.1",
            "--tau-min",
        ),
        ("boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1", "--out"),
    ],
)
def test_cli_bad_arguments_exit_2_naming_the_option(argv, option, capsys):
    with pytest.raises(SystemExit) as exc:
        rc = cli.main(argv.split())
        raise SystemExit(rc)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert option in err


@pytest.mark.parametrize(
    ("gains", "tau_b"), [((3.5, 1.6), 0.2), ((3.5, 0.4), 0.2), ((2.13, 0.69), 0.256)]
)
def test_witness_shortcut_gives_the_same_answers_as_building_the_region(gains, tau_b):
    from delaystab.models import BodyConstants
    from delaystab.regions import _quadrant_nonempty

    c = BodyConstants()
    witness = None
    for tau_e in (0.02, 0.05, 0.07, 0.0719, 0.1, 0.3, 0.5, 0.8):
        with_w, point = _quadrant_nonempty(*gains, tau_b, tau_e, c, 1e-6, witness)
        without, _ = _quadrant_nonempty(*gains, tau_b, tau_e, c, 1e-6, None)
        assert with_w == without, tau_e
        if point is not None:
            assert point[0] >= 0 and point[1] >= 0
            witness = point
