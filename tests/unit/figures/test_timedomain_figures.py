"""The figures of the nonlinear model, drawn from files: labels, colorbar, legend."""

import math

import numpy as np
import pytest
import xarray as xr

from delaystab.figures import MAKERS
from delaystab.store.registry import attrs


def _sway_file(path):
    t = np.arange(0, 3.01, 0.5)
    th = 0.05 * np.exp(-t)[None, None, :] * np.ones((2, 2, 1))
    th[1, 0, 4:] = np.nan  # the unassisted case of panel b falls
    dims = ("panel", "case", "time")
    flags = {"flag_meanings": "recovers bounded falls undecided"}
    ds = xr.Dataset(
        {
            "theta": (dims, th, attrs("theta")),
            "theta_linear": (dims, th * 1.01, attrs("theta_linear")),
            "outcome": (("panel", "case"), [[0, 0], [2, 0]], attrs("outcome", **flags)),
            "outcome_linear": (
                ("panel", "case"),
                [[0, 0], [2, 0]],
                attrs("outcome_linear", **flags),
            ),
            "fall_time": (
                ("panel", "case"),
                [[np.nan, np.nan], [1.8, np.nan]],
                attrs("fall_time"),
            ),
            "Kpe": (("panel", "case"), [[0, 300.0], [0, 200.0]], attrs("Kpe")),
            "Kde": (("panel", "case"), [[0, 100.0], [0, 50.0]], attrs("Kde")),
        },
        coords={
            "time": ("time", t, attrs("time")),
            "case": ("case", ["unassisted", "assisted"]),
            "panel": ("panel", ["fig5a", "fig5b"]),
            "gains": ("panel", ["P1", "P3"]),
            "tau_b": ("panel", [0.2, 0.2]),
            "tau_e": ("panel", [0.1, 0.1]),
        },
        attrs={"theta_fall": 0.14},
    )
    ds.to_netcdf(path, engine="h5netcdf")
    return str(path)


def _recovery_files(tmp_path):
    n = 4
    dims = ("gains", "torque_limit", "Kpe", "Kde")
    basin = np.full((1, 2, n, n), 0.14)
    basin[0, 1, 0, 0] = np.nan
    status = np.zeros((1, 2, n, n), np.int8)
    status[0, 1, 0, 0] = 1
    cycle = np.full((1, 2, n, n), np.nan)
    cycle[0, 1, 1, 1] = 0.01
    ds = xr.Dataset(
        {
            "basin": (dims, basin, attrs("basin")),
            "basin_status": (dims, status, attrs("basin_status")),
            "cycle_amplitude": (dims, cycle, attrs("cycle_amplitude")),
        },
        coords={
            "gains": ("gains", ["P1"]),
            "torque_limit": ("torque_limit", [math.inf, 20.0]),
            "Kpe_grid": (("gains", "Kpe"), np.linspace(0, 900, n)[None]),
            "Kde_grid": (("gains", "Kde"), np.linspace(0, 600, n)[None]),
            "tau_e": ("gains", [0.1]),
        },
        attrs={"theta_fall": 0.14, "horizon": 30.0},
    )
    rec = tmp_path / "recovery.nc"
    ds.to_netcdf(rec, engine="h5netcdf")
    chart = xr.Dataset(
        {
            "boundary_x": ("boundary_point", [0.0, 500.0, 800.0]),
            "boundary_y": ("boundary_point", [0.0, 300.0, 0.0]),
        },
        attrs={"gains": "P1"},
    )
    chart.to_netcdf(tmp_path / "fig5a.nc", engine="h5netcdf")
    return str(rec), [str(tmp_path / "fig5a.nc")]


def test_the_sway_figure(tmp_path):
    fig = MAKERS["sway5"](sway=_sway_file(tmp_path / "s.nc"), suptitle="Sway")
    axes = fig.axes
    assert len(axes) == 2
    for ax in axes:
        assert ax.get_xlabel() == "time $t$ (s)"
        assert ax.get_ylabel() == r"lean $\theta$ (rad)"
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert len(labels) == 4 and any("linear eq. 27" in x for x in labels)
    labels = [t.get_text() for t in axes[1].get_legend().get_texts()]
    assert "unassisted: nonlinear, falls" in labels
    assert axes[1].get_title().startswith("(b) P3")


def test_the_recovery_figure(tmp_path):
    rec, charts = _recovery_files(tmp_path)
    fig = MAKERS["recovery"](recovery=rec, charts=charts)
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) == 2
    assert "no torque limit" in panels[0].get_title()
    assert "torque limit 20 N·m" in panels[1].get_title()
    for ax in panels:
        assert "N·m/rad" in ax.get_xlabel() and "N·m·s/rad" in ax.get_ylabel()
    (cb,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert "recovery basin" in cb.get_ylabel() and "(rad)" in cb.get_ylabel()
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "linear stability boundary (eq. 27)" in texts


def test_a_recovery_figure_needs_the_chart_of_each_panel(tmp_path):
    rec, charts = _recovery_files(tmp_path)
    with xr.open_dataset(charts[0]) as f:
        other = f.load()
    other.attrs["gains"] = "P9"
    other.to_netcdf(tmp_path / "other.nc", engine="h5netcdf")
    with pytest.raises(KeyError, match="P1"):
        MAKERS["recovery"](recovery=rec, charts=[str(tmp_path / "other.nc")])
