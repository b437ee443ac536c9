"""The design figures: one colour scale per comparable quantity, labels outside."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr

from delaystab.figures import design as fdesign
from delaystab.store.atomic import write_netcdf
from delaystab.store.registry import attrs, label

DIMS = ("gains", "tau_b", "tau_e")


@pytest.fixture(scope="module")
def design_file(tmp_path_factory):
    """A small design dataset of three gain sets (the margin figure then has a
    hidden fourth panel); P2 has one combination without stabilizing gains."""
    rng = np.random.default_rng(11)
    names, tb, te = ["P0", "P1", "P2"], np.linspace(0.1, 0.2, 4), np.array([0.05, 0.1])
    shape = (len(names), tb.size, te.size)
    alpha = -rng.uniform(0.5, 3.0, shape) * np.array([1.0, 2.0, 0.5])[:, None, None]
    alpha[2, -1, -1] = 0.3  # no stabilizing gains
    extra = rng.uniform(0.01, 0.4, shape)
    extra[1, 0, 0] = np.nan  # stable over the whole searched range
    data = {
        "alpha_opt": alpha,
        "Kpe_opt": rng.uniform(0, 10, shape) * np.array([1, 100, 1000])[:, None, None],
        "Kde_opt": rng.uniform(0, 5, shape),
        "verified": np.where(np.arange(tb.size)[None, :, None] == 0, 0, 1).astype(
            np.int8
        )
        * np.ones(shape, np.int8),
        "tau_e_extra": extra,
    }
    ds = xr.Dataset(
        {k: (DIMS, v, attrs(k)) for k, v in data.items()},
        coords={
            "gains": ("gains", np.array(names, dtype=object), attrs("gains")),
            "tau_b": ("tau_b", tb, attrs("tau_b")),
            "tau_e": ("tau_e", te, attrs("tau_e")),
            "Kpb": ("gains", np.array([2.13, 1.8, 3.5]), attrs("Kpb_bar")),
            "Kdb": ("gains", np.array([0.69, 1.0, 1.6]), attrs("Kdb_bar")),
        },
        attrs={"tau_max": 1.0},
    )
    path = tmp_path_factory.mktemp("design") / "design.nc"
    write_netcdf(ds, path)
    return str(path), data


def _colorbars(fig):
    return [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]


def _panels(fig):
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]


def _stable_range(data, var):
    z = np.where(data["alpha_opt"] < 0, data[var], np.nan)
    return np.nanmin(z), np.nanmax(z)


def test_design_shares_the_alpha_scale_and_labels_the_outer_panels(design_file):
    path, data = design_file
    fig = fdesign.design(path)
    panels = np.array(_panels(fig)).reshape(3, 3)
    bars = [ax.get_ylabel() for ax in _colorbars(fig)]
    # α* on one colorbar for all gain sets; the gains, orders of magnitude apart
    # between gain sets, on one per panel
    assert bars.count(label("alpha_opt")) == 1
    assert bars.count(label("Kpe_opt")) == 3 and bars.count(label("Kde_opt")) == 3
    lo, hi = _stable_range(data, "alpha_opt")
    for ax in panels[:, 0]:
        norm = ax.collections[0].norm
        assert (norm.vmin, norm.vmax) == pytest.approx((lo, hi), rel=1e-12)
    vmax = [ax.collections[0].norm.vmax for ax in panels[:, 1]]
    assert len(set(vmax)) == 3  # per panel
    # the unstable combination is not coloured
    shown = panels[2, 0].collections[0].get_array()
    assert np.ma.count_masked(shown) == 1
    for r in range(3):
        for c in range(3):
            ax = panels[r, c]
            assert ax.get_xlabel() == (label("tau_b") if r == 2 else "")
            assert ax.get_ylabel() == (label("tau_e") if c == 0 else "")
    # the unverified optima: one legend for the figure, none over the panels
    assert all(ax.get_legend() is None for ax in panels.flat)
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "not verified at α* + 1e-6"
    ]
    plt.close(fig)


def test_design_margin_one_scale_and_tau_b_axis_above_the_hidden_panel(design_file):
    path, data = design_file
    fig = fdesign.design_margin(path)
    panels = np.array(_panels(fig)).reshape(2, 2)
    assert not panels[1, 1].get_visible()
    assert [ax.get_ylabel() for ax in _colorbars(fig)] == [label("tau_e_extra")]
    lo, hi = _stable_range(data, "tau_e_extra")
    for ax in panels.flat[:3]:
        norm = ax.collections[0].norm
        assert (norm.vmin, norm.vmax) == pytest.approx((lo, hi), rel=1e-12)
    # the panel above the hidden one keeps its τ_b axis and tick labels
    assert panels[0, 1].get_xlabel() == label("tau_b")
    fig.canvas.draw()
    assert any(t.get_text() for t in panels[0, 1].get_xticklabels())
    assert panels[0, 0].get_xlabel() == ""
    assert panels[1, 0].get_xlabel() == label("tau_b")
    assert panels[0, 1].get_ylabel() == ""
    assert all(ax.get_legend() is None for ax in panels.flat)
    assert {t.get_text() for t in fig.legends[0].get_texts()} == {
        "stable over the whole searched range",
        "not verified at α* + 1e-6",
    }
    plt.close(fig)
