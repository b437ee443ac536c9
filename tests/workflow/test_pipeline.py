"""The workflow itself: lint, dry runs, and a tiny real run checked for content."""

from __future__ import annotations

import csv

import h5py
import numpy as np
import pytest
import shapely
import xarray as xr

from delaystab.geometry.regions import exoskeleton_region
from delaystab.store import open_boundary, open_margin_map, open_outline

from .conftest import ROOT, TINY, copy_workflow, planned_rules, snakemake

pytestmark = pytest.mark.workflow

FIGURES = (
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "fig6",
    "fig7",
    "tau_e_max",
    "sway4",
    "sway5",
    "recovery",
    "design",
    "design_margin",
    "sway_stats",
)


def test_lint_finds_nothing():
    out = snakemake(ROOT, "--lint", check=False)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Congratulations" in out.stdout + out.stderr


def test_dry_run_of_the_default_config_plans_every_output(tmp_path):
    wd = copy_workflow(tmp_path / "repo")
    out = snakemake(wd, "-n", "--quiet", "rules")
    planned = planned_rules(out.stdout + out.stderr)
    # 15 x 15 delays in chunks of 75 for 4 gain sets: 3 chunks each; 8 charts
    # (fig2, fig3b, 3 + 3 panels); tau_e* for 4 gain sets; 12 figures; a sway job
    # per Fig. 4/5 and one recovery job per Fig. 5 panel (2 x 15 x 15 points); the
    # design aggregate (the design itself runs inside the area-map jobs)
    assert planned == {
        "area_map_chunk": 12,
        "aggregate_areas": 1,
        "chart": 8,
        "tau_e_max": 4,
        "table_tau_e_max": 1,
        "table_1": 1,
        "table_convergence": 1,
        "figure_2": 1,
        "figure_3": 1,
        "figure_4": 1,
        "figure_5": 1,
        "figure_6": 1,
        "figure_7": 1,
        "figure_tau_e_max": 1,
        "sway": 2,
        "recovery_chunk": 3,
        "aggregate_recovery": 1,
        "figure_sway4": 1,
        "figure_sway5": 1,
        "figure_recovery": 1,
        "aggregate_design": 1,
        "figure_design": 1,
        "figure_design_margin": 1,
        "sway_stats": 1,
        "figure_sway_stats": 1,
        "all": 1,
    }
    assert not (wd / "results").exists()


def test_dry_run_with_the_nonlinear_model_off_plans_no_nonlinear_job(tmp_path):
    wd = copy_workflow(tmp_path / "repo")
    off = tmp_path / "off.yaml"
    off.write_text("nonlinear:\n  enabled: false\n")
    out = snakemake(wd, "-n", "--quiet", "rules", "--configfile", str(off))
    planned = planned_rules(out.stdout + out.stderr)
    assert planned["area_map_chunk"] == 12
    nonlinear = {
        "sway",
        "recovery_chunk",
        "aggregate_recovery",
        "figure_sway4",
        "figure_sway5",
        "figure_recovery",
    }
    assert not nonlinear & set(planned)


def test_tiny_run_produces_the_areas_contract(tiny_run):
    with xr.open_dataset(tiny_run / "results" / "areas.nc") as ds:
        assert ds.area.dims == ("gains", "tau_b", "tau_e")
        assert list(ds.gains.values) == ["P0", "P2"]
        for name in (
            "area",
            "area_grid",
            "log10_area",
            "health",
            "tau_b",
            "tau_e",
            "Kpb",
            "Kdb",
            "gains",
            "flagged_points",
            "unverified_points",
        ):
            assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
        assert ds.Kpb.dims == ("gains",)
        for key in (
            "delaystab_version",
            "git_commit",
            "galerkin_modes",
            "config_sha256",
            "history",
        ):
            assert key in ds.attrs
        area = ds.area.values
        grid = ds.area_grid.values
        # exact areas equal the package's, computed afresh here
        for g, (kp, kd) in enumerate(zip(ds.Kpb.values, ds.Kdb.values, strict=True)):
            for i, tb in enumerate(ds.tau_b.values):
                for j, te in enumerate(ds.tau_e.values):
                    ref = exoskeleton_region(kp, kd, tb, te).area
                    assert area[g, i, j] == pytest.approx(ref, rel=1e-9, abs=1e-9)
        nonzero = area > 0
        assert nonzero.sum() >= 3
        np.testing.assert_allclose(grid[nonzero], area[nonzero], rtol=0.02)
        assert np.all(np.isnan(ds.log10_area.values[~nonzero]))
        assert np.all(ds.health.values == 0)  # every spurious root was cleared
        # P2 at tau_b = 0.2, tau_e = 0.1 cannot be stabilized (paper: up to 0.071 s)
        assert float(ds.area.sel(gains="P2", tau_b=0.2, tau_e=0.1)) == 0.0


def test_tiny_run_produces_the_design_contract(tiny_run):
    """design.nc: CF attributes and provenance; each optimum's abscissa is what
    the reference engine finds at its gains, its tau_e margin is on the boundary."""
    from delaystab.model.models import assisted_model
    from delaystab.spectrum.rightmost import rightmost

    from ..unit.design.reference import cluster_truth

    with xr.open_dataset(tiny_run / "results" / "design.nc") as ds:
        assert ds.alpha_opt.dims == ("gains", "tau_b", "tau_e")
        for name in ds.variables:
            assert {"units", "long_name"} <= set(ds[name].attrs), name
        assert {"git_commit", "config_sha256", "galerkin_modes"} <= set(ds.attrs)
        for g, name in enumerate(ds.gains.values):
            kp, kd = float(ds.Kpb[g]), float(ds.Kdb[g])
            for i, tb in enumerate(ds.tau_b.values):
                for j, te in enumerate(ds.tau_e.values):
                    at = {"gains": g, "tau_b": i, "tau_e": j}
                    kpe, kde = float(ds.Kpe_opt[at]), float(ds.Kde_opt[at])
                    assert kpe >= 0 and kde >= 0
                    dde = assisted_model(kp, kd, tb, kpe, kde, te)
                    ref = float(rightmost(dde, method="eig").spectral_abscissa)
                    got = float(ds.alpha_opt[at])
                    multiple = np.isfinite(float(ds.equations_residual[at]))
                    if multiple and got < ref < got + 1e-3:
                        # a multiple root: the engines see it to ~1e-4 only
                        ref = min(ref, cluster_truth(kp, kd, tb, te, kpe, kde, got))
                    assert got >= ref - 1e-9, name
                    assert str(ds.kind.values[g, i, j])
                    up = float(ds.tau_e_upper[at])
                    if np.isfinite(up):
                        edge = assisted_model(kp, kd, tb, kpe, kde, up)
                        a = float(rightmost(edge).spectral_abscissa)
                        assert abs(a) < 1e-8
    with open(tiny_run / "results" / "tables" / "design.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 8 and {"kind", "alpha_opt_per_s"} <= set(rows[0])


def test_tiny_run_produces_the_sway_stats_contract(tiny_run):
    """sway_stats.nc: every Fig. 4/5 panel mapped, NaN exactly off the verified
    stable points, the RMS at a stable point as QUADPACK's; tables/sway.csv."""
    import math

    from delaystab.model.models import assisted_model

    from ..unit.stochastic.reference import integral_reference

    with xr.open_dataset(tiny_run / "results" / "sway_stats.nc") as ds:
        assert ds.rms.dims == ("panel", "i_Kpe", "i_Kde")
        assert ds.sizes["i_Kpe"] == ds.sizes["i_Kde"] == 11
        assert list(ds.panel.values) == ["fig4a", "fig4b", "fig4c",
                                         "fig5a", "fig5b", "fig5c"]  # fmt: skip
        for name in ds.data_vars:
            assert {"units", "long_name"} <= set(ds[name].attrs), name
        assert {"git_commit", "config_sha256", "galerkin_modes"} <= set(ds.attrs)
        ok = ds.status.values == 0
        assert np.all(np.isfinite(ds.rms.values) == ok)
        assert np.all(np.isfinite(ds.mean_velocity.values) == ok)
        i = 0
        a, b = np.argwhere(ok[i])[0]
        kpe, kde = float(ds.Kpe.values[i, a]), float(ds.Kde.values[i, b])
        dde = assisted_model(
            float(ds.Kpb_bar[i]), float(ds.Kdb_bar[i]), float(ds.tau_b[i]), kpe, kde,
            float(ds.tau_e[i]),
        )  # fmt: skip
        ref = math.sqrt(integral_reference(dde, 1 / 60, 0) / math.pi)
        assert float(ds.rms.values[i, a, b]) == pytest.approx(ref, rel=1e-8)
        assert np.all(np.isfinite(ds.boundary_x.values[:, 0]))
    with open(tiny_run / "results" / "tables" / "sway.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6
    assert {"least_rms", "rms_at_fastest_decay"} <= set(rows[0])


def test_chunk_files_hold_maps_boundaries_and_health(tiny_run):
    files = sorted((tiny_run / "results" / "area_map").glob("*/chunk_*.h5"))
    assert len(files) == 4  # 2 gain sets x ceil(4 / 3) chunks
    for path in files:
        with h5py.File(path, "r") as f:
            n = f["tau_b"].shape[0]
            assert f["spectral_abscissa"].shape == (n, 31, 31)
            assert f["Kpe"].shape == (n, 31)
            for key in (
                "area",
                "area_grid",
                "max_residual",
                "mode_disagreement",
                "flagged_points",
                "frequency",
            ):
                assert f[key].shape[0] == n
            assert len(f["boundary"]) == n
            assert "git_commit" in f.attrs and "history" in f.attrs
            assert f["spectral_abscissa"].attrs["units"] == "s-1"


def test_reader_opens_any_combination(tiny_run):
    da = open_margin_map(tiny_run / "results", "P0", 0.2, 0.1)
    assert da.dims == ("Kpe", "Kde")
    assert da.attrs["units"] == "s-1"
    assert float(da.isel(Kpe=0, Kde=0)) == pytest.approx(-2.1765, abs=1e-3)
    curve = open_boundary(tiny_run / "results", "P0", 0.2, 0.1)
    assert curve.shape[1] == 2 and np.isfinite(curve).any()
    with pytest.raises(KeyError):
        open_margin_map(tiny_run / "results", "P0", 0.2, 0.0999)
    outline = open_outline(tiny_run / "results", "P0", 0.2, 0.1)
    ring = outline[: np.flatnonzero(np.isnan(outline[:, 0]))[0]]
    area = float(da.attrs["area"])
    assert shapely.Polygon(ring).area == pytest.approx(area, rel=1e-3)
    # the 0.1 reader path still works, with a warning
    import delaystab.study

    with pytest.warns(DeprecationWarning, match="delaystab.store"):
        old = delaystab.study.open_margin_map(tiny_run / "results", "P0", 0.2, 0.1)
    xr.testing.assert_identical(old, da)


def _png_size(path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", path
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def test_every_figure_and_table_is_there(tiny_run):
    """Every figure in both formats (readable files at the configured dpi); the
    figures' content is checked in tests/unit/figures."""
    for name in FIGURES:
        png = tiny_run / "results" / "figures" / f"{name}.png"
        width, height = _png_size(png)
        assert 300 <= width <= 2000 and 200 <= height <= 1500, (name, width, height)
        pdf = (tiny_run / "results" / "figures" / f"{name}.pdf").read_bytes()
        assert pdf.startswith(b"%PDF") and b"%%EOF" in pdf[-64:], name
    with open(tiny_run / "results" / "tables" / "areas.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 8
    assert {r["gains"] for r in rows} == {"P0", "P2"}
    with open(tiny_run / "results" / "tables" / "table1.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 12
    with open(tiny_run / "results" / "tables" / "tau_e_max.csv") as fh:
        (row,) = list(csv.DictReader(fh))
    assert 0.0705 <= float(row["tau_e_max_s"]) <= 0.0725


def test_tiny_run_produces_the_recovery_contract(tiny_run):
    res = tiny_run / "results"
    with xr.open_dataset(res / "recovery.nc") as ds:
        assert ds.basin.dims == ("gains", "torque_limit", "Kpe", "Kde")
        assert list(ds.gains.values) == ["P1", "P2", "P3"]
        assert ds.basin.shape == (3, 2, 3, 3)
        assert np.isinf(ds.torque_limit.values[0]) and ds.torque_limit.values[1] == 20
        for name in (*ds.data_vars, *ds.coords):
            assert {"long_name", "units"} <= set(ds[name].attrs), name
        assert ds.outcome_at_lean.attrs["flag_meanings"].split()[0] == "recovers"
        for key in ("git_commit", "config_sha256", "history", "theta_fall"):
            assert key in ds.attrs
        assert ds.attrs["horizon"] == 6.0 and ds.attrs["step_check_changed"] == 0
        # every basin is decided or flagged; a decided one lies in [0, theta_fall]
        status = ds.basin_status.values
        assert set(np.unique(status)) <= {0, 1, 2}
        b = ds.basin.values[status == 0]
        assert np.all((b >= 0) & (b <= 0.14))
        # the window is the Fig. 5 chart's: its axis ends match the chart file
        with xr.open_dataset(res / "charts" / "fig5a.nc") as chart:
            assert ds.Kpe_grid.values[0, -1] == pytest.approx(float(chart.Kpe[-1]))
    with open(res / "tables" / "recovery.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6 and {r["gains"] for r in rows} == {"P1", "P2", "P3"}
    with xr.open_dataset(res / "sway" / "fig5.nc") as sway:
        assert sway.theta.dims == ("panel", "case", "time")
        assert list(sway.panel.values) == ["fig5a", "fig5b", "fig5c"]
        assert list(sway.case.values) == ["unassisted", "assisted"]
        assert np.all(sway.theta.values[:, :, 0] == 0.05)
        # the assisted gains are linearly stable, P1-P3 unassisted are not
        alpha = sway.spectral_abscissa.values
        assert np.all(alpha[:, 1] < 0) and np.all(alpha[:, 0] > 0)


def test_a_config_changing_only_tau_e_runs(tmp_path):
    wd = copy_workflow(tmp_path / "repo")
    mine = wd / "mine.yaml"
    mine.write_text(TINY.read_text() + "\n")
    extra = tmp_path / "tau_e.yaml"
    extra.write_text("area_map:\n  tau_e: [0.07, 0.09, 0.12]\n")
    snakemake(wd, "-j2", "results/areas.nc", "--configfile", str(mine), str(extra))
    with xr.open_dataset(wd / "results" / "areas.nc") as ds:
        np.testing.assert_allclose(ds.tau_e.values, [0.07, 0.09, 0.12])
        assert ds.area.shape == (2, 2, 3)


def test_a_config_adding_a_gain_set_runs(tmp_path):
    wd = copy_workflow(tmp_path / "repo")
    extra = tmp_path / "gains.yaml"
    extra.write_text("reflex_gains:\n  P4: [2.5, 0.9]\narea_map:\n  gains: [P0, P4]\n")
    snakemake(
        wd,
        "-j2",
        "results/areas.nc",
        "results/figures/fig7.png",
        "--configfile",
        str(TINY),
        str(extra),
    )
    with xr.open_dataset(wd / "results" / "areas.nc") as ds:
        assert list(ds.gains.values) == ["P0", "P4"]
        assert float(ds.Kpb.sel(gains="P4")) == 2.5
        assert np.all(ds.area.sel(gains="P4").values > 0)


def test_report_has_every_figure_with_its_caption(tiny_run):
    snakemake(tiny_run, "--report", "results/report.html", "--configfile", str(TINY))
    html = (tiny_run / "results" / "report.html").read_text(errors="replace")
    for needle in (
        "fig7.png",
        "tau_e_max.png",
        "health.csv",
        "closed-form (D-subdivision) boundary",
        "Numerical health",
    ):
        assert needle in html, needle
