"""The figures, drawn from files: labels with units, colorbars, panels, boundaries."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from delaystab.figures import MAKERS, draw_figure, studies
from delaystab.figures import charts as fcharts
from delaystab.model.models import BodyConstants
from delaystab.store.atomic import write_csv, write_netcdf
from delaystab.store.registry import label
from delaystab.study.aggregate import aggregate
from delaystab.study.charts import exoskeleton_panel, pendulum_chart, reflex_chart
from delaystab.study.health import HealthTolerances
from delaystab.study.tables import CONVERGENCE_HEADER
from delaystab.study.tau_e_max import TAU_E_MAX_HEADER

from ..conftest import SMALL_GAINS

C = BodyConstants()
CBAR = label("spectral_abscissa")


@pytest.fixture(scope="module")
def chart_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("charts")
    files = {
        "fig2": pendulum_chart(54.0, 0.2, (0, 3600, 0, 700), resolution=9, modes=14),
        "fig3b": reflex_chart(
            0.2, (0, 4, 0, 2), {"P0": [2.13, 0.69]}, resolution=9, modes=14, constants=C
        ),
        "fig4a": exoskeleton_panel(
            "fig4a", "P0", (2.13, 0.69), 0.2, 0.1, resolution=9, modes=14, constants=C
        ),
        "fig5b": exoskeleton_panel(
            "fig5b", "P2", (3.5, 1.6), 0.2, 0.1, resolution=9, modes=14, constants=C
        ),
    }
    paths = {}
    for name, ds in files.items():
        paths[name] = root / f"{name}.nc"
        write_netcdf(ds, paths[name])
    return paths


def _colorbar_labels(fig: Figure) -> list[str]:
    return [ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>"]


def test_fig2_chart_with_labels_colorbar_and_boundary(chart_files):
    fig = fcharts.fig2([chart_files["fig2"]])
    ax = fig.axes[0]
    assert ax.get_xlabel() == "$K_{pb}$ (N·m/rad)"
    assert ax.get_ylabel() == "$K_{db}$ (N·m·s/rad)"
    assert _colorbar_labels(fig) == [CBAR]
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert "closed-form stability boundary" in labels
    (boundary,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("closed")]
    assert np.isfinite(boundary.get_xdata()).sum() > 50
    assert "N = 14" in fig._suptitle.get_text()


def test_fig3_marks_its_points_and_shows_the_modes_used(chart_files, tmp_path):
    conv = tmp_path / "conv.csv"
    write_csv(conv, CONVERGENCE_HEADER, [[n, 10.0 ** (-n)] for n in range(2, 21)])
    fig = fcharts.fig3([chart_files["fig3b"]], str(conv), {"P0": [2.13, 0.69]})
    a, b = fig.axes[:2]
    assert a.get_yscale() == "log" and a.get_xlabel() == "Galerkin modes N"
    assert a.get_ylabel() == r"$|\Delta(\lambda_N)|$ (1/s²)"
    assert any(t.get_text() == "N = 14 (used)" for t in a.texts)
    assert b.get_xlabel() == r"$\bar K_{pb}$ (1/rad)"
    assert [t.get_text() for t in b.texts] == ["P0"]


def test_panels_one_per_chart_and_an_empty_one_says_so(chart_files):
    fig = fcharts.panels([chart_files["fig4a"], chart_files["fig5b"]], "Fig. X")
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(axes) == 2 and _colorbar_labels(fig) == [CBAR, CBAR]
    assert axes[0].get_title().startswith("(a) P0:")
    assert axes[1].get_title().startswith("(b) P2:")
    assert [t.get_text() for t in axes[1].texts] == ["no stable region"]
    assert fig._suptitle.get_text() == "Fig. X"


def test_fig6_reads_regions_from_the_chunk_files(small_results):
    chunks = sorted((small_results / "area_map" / "P0").glob("*.h5"))
    fig = studies.fig6([str(c) for c in chunks], "P0", [0.15, 0.2], [0.06, 0.1])
    axes = fig.axes
    assert len(axes) == 4
    for ax in axes:
        assert ax.get_xlabel() == "$K_{pe}$ (N·m/rad)"
        assert ax.patches, "the stable region is shaded"
        assert "area" in ax.get_title()
    assert fig._suptitle.get_text().endswith(", P0")
    # the shaded patch covers the stable set: its extent is the outline's
    xmax = axes[3].get_xlim()[1]
    outline = axes[3].patches[0].get_path().vertices
    assert xmax == pytest.approx(1.08 * outline[:, 0].max())


def test_fig7_and_tau_e_max_from_their_tables(small_results, tmp_path):
    files = {
        g: sorted((small_results / "area_map" / g).glob("*.h5")) for g in SMALL_GAINS
    }
    ds = aggregate(
        files,
        SMALL_GAINS,
        np.array([0.15, 0.2]),
        np.array([0.06, 0.1]),
        tolerances=HealthTolerances(1e-6, 1e-6, 0.0, 0.02),
        resolution=11,
        modes=14,
    )
    write_netcdf(ds, tmp_path / "areas.nc")
    fig = studies.fig7(str(tmp_path / "areas.nc"))
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert [ax.get_xlabel() for ax in axes] == [label("tau_b")] * 2
    assert _colorbar_labels(fig) == [label("log10_area")] * 2
    assert axes[0].get_legend() is not None  # the largest area is marked
    table = tmp_path / "te.csv"
    write_csv(
        table,
        TAU_E_MAX_HEADER,
        [
            ["P2", 3.5, 1.6, 0.15, "0.08", 0, "0-0.08", 0],
            ["P2", 3.5, 1.6, 0.2, "0.07186", 0, "0-0.07186", 1],
            ["P0", 2.13, 0.69, 0.2, "", 1, "0-1", 1],
        ],
    )
    fig = studies.tau_e_max(str(table))
    ax = fig.axes[0]
    assert ax.get_ylabel() == label("tau_e_max")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["P2", "P0"]
    # the one answer decided by probes is drawn hollow, and the title says so
    hollow = [ln for ln in ax.get_lines() if ln.get_markerfacecolor() == "white"]
    assert len(hollow) == 1 and list(hollow[0].get_xdata()) == [0.15]
    assert "not proven" in ax.get_title()


def test_draw_figure_saves_every_format_and_refuses_unknown_names(
    chart_files, tmp_path
):
    outs = [str(tmp_path / "f.png"), str(tmp_path / "f.pdf")]
    draw_figure("fig2", outs, 60, charts=[chart_files["fig2"]])
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "f.pdf").read_bytes()[:4] == b"%PDF"
    with pytest.raises(ValueError, match="unknown figure 'fig9'"):
        draw_figure("fig9", outs, 60)
    assert set(MAKERS) >= {"fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "tau_e_max"}
