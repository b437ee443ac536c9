"""Figures of the nonlinear model: sway after a lean, recovery-basin maps.

Drawn from the files of the workflow only: ``results/sway/*.nc``,
``results/recovery.nc`` and, for the linear stability boundary, the chart files
of the Fig. 5 panels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..store.registry import label
from .common import load_charts

__all__ = ["recovery", "sway"]

_LETTERS = "abcdefghijklmnopqrstuvwxyz"
#: Outcome names, by code (the files' ``flag_meanings``).
_CASE_COLOR = {"unassisted": "C3", "assisted": "C0"}


def _outcome(ds: xr.Dataset, name: str, p: int, i: int) -> str:
    meanings = ds[name].attrs["flag_meanings"].split()
    return meanings[int(ds[name].values[p, i])]


def _sway_panel(ax, ds: xr.Dataset, p: int, letter: str) -> None:
    t = ds.time.values
    fall = float(ds.attrs["theta_fall"])
    for i, case in enumerate(ds.case.values):
        color = _CASE_COLOR.get(str(case), f"C{i}")
        if case == "assisted":
            what = (
                f"assisted ($K_{{pe}}$ = {float(ds.Kpe[p, i]):.0f} N·m/rad, "
                f"$K_{{de}}$ = {float(ds.Kde[p, i]):.0f} N·m·s/rad)"
            )
        else:
            what = "unassisted"
        ax.plot(
            t,
            ds.theta.values[p, i],
            color=color,
            lw=1.4,
            label=f"{what}: nonlinear, {_outcome(ds, 'outcome', p, i)}",
        )
        lin = ds.theta_linear.values[p, i]
        lin = np.where(np.abs(lin) <= 1.1 * fall, lin, np.nan)
        ax.plot(
            t,
            lin,
            color=color,
            lw=1.0,
            ls="--",
            label=f"{what}: linear eq. 27, {_outcome(ds, 'outcome_linear', p, i)}",
        )
        fell = float(ds.fall_time.values[p, i])
        if np.isfinite(fell):  # where the nonlinear trajectory passes the fall angle
            k = np.flatnonzero(np.isfinite(ds.theta.values[p, i]))[-1]
            side = np.sign(ds.theta.values[p, i][k]) or 1.0
            ax.plot(fell, side * fall, "x", color=color, ms=7, mew=1.6)
    for sign in (1, -1):
        ax.axhline(sign * fall, color="0.5", lw=0.8, ls=":")
    ax.text(
        t[-1],
        fall,
        f"fall angle {fall:g} rad",
        ha="right",
        va="bottom",
        fontsize=7,
        color="0.35",
    )
    ax.axhline(0, color="0.8", lw=0.6)
    ax.set_ylim(-1.25 * fall, 1.25 * fall)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel(label("time"))
    ax.set_ylabel(label("theta"))
    ax.set_title(
        rf"({letter}) {ds.gains.values[p]}: $\tau_b$ = {float(ds.tau_b[p]):g} s, "
        rf"$\tau_e$ = {float(ds.tau_e[p]):g} s",
        fontsize=10,
    )
    ax.legend(
        loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=7, frameon=False
    )


def sway(sway: str, suptitle: str) -> Figure:
    """Sway figures: θ(t) of the nonlinear model beside the linear prediction.

    One panel per panel of the file ``sway`` (a figure's panels' settings):
    unassisted and assisted, nonlinear (solid) and linearized (dashed, eq. 27),
    with the fall angle (×: where a nonlinear trajectory passes it); each curve's
    label gives its outcome.
    """
    with xr.open_dataset(sway, engine="h5netcdf") as f:
        ds = f.load()
    n = ds.sizes["panel"]
    fig, axes = plt.subplots(
        1, n, figsize=(5.4 * n, 4.6), squeeze=False, layout="constrained"
    )
    for p, (ax, letter) in enumerate(zip(axes[0], _LETTERS, strict=False)):
        _sway_panel(ax, ds, p, letter)
    fig.suptitle(suptitle)
    return fig


def _boundary(charts: Sequence[xr.Dataset], gains: str):
    for ds in charts:
        if ds.attrs.get("gains") == gains:
            return ds.boundary_x.values, ds.boundary_y.values
    raise KeyError(f"no chart of gain set {gains!r} among the chart files")


def recovery(recovery: str, charts: Sequence[str]) -> Figure:
    """Recovery-basin maps over (K_pe, K_de): one column per Fig. 5 panel, one row
    per torque limit, drawn over the exact linear stability boundary (from the
    chart files); grey: non-monotone or undecided basins; dots: settled limit
    cycles."""
    with xr.open_dataset(recovery, engine="h5netcdf") as f:
        ds = f.load()
    lines = load_charts(charts)
    fall = float(ds.attrs["theta_fall"])
    ng, nl = ds.sizes["gains"], ds.sizes["torque_limit"]
    fig, axes = plt.subplots(
        nl, ng, figsize=(4.6 * ng, 3.9 * nl), squeeze=False, layout="constrained"
    )
    mesh = None
    grey = ListedColormap(["0.72"])
    for g, gains in enumerate(ds.gains.values):
        x, y = ds.Kpe_grid.values[g], ds.Kde_grid.values[g]
        bx, by = _boundary(lines, str(gains))
        for j, lim in enumerate(ds.torque_limit.values):
            ax = axes[j, g]
            basin = ds.basin.values[g, j]
            mesh = ax.pcolormesh(
                x,
                y,
                basin.T,
                cmap="viridis",
                vmin=0,
                vmax=fall,
                shading="nearest",
                rasterized=True,
            )
            odd = np.where(ds.basin_status.values[g, j] != 0, 1.0, np.nan)
            ax.pcolormesh(x, y, odd.T, cmap=grey, shading="nearest", rasterized=True)
            cyc = np.isfinite(ds.cycle_amplitude.values[g, j])
            X, Y = np.meshgrid(x, y, indexing="ij")
            ax.plot(X[cyc], Y[cyc], "o", color="w", ms=4, mec="k", mew=0.8)
            ax.plot(bx, by, color="k", lw=1.3)
            ax.set_xlim(x[0], x[-1])
            ax.set_ylim(y[0], y[-1])
            ax.set_xlabel(label("Kpe"))
            ax.set_ylabel(label("Kde"))
            limit = (
                "no torque limit" if math.isinf(lim) else f"torque limit {lim:g} N·m"
            )
            ax.set_title(
                f"({_LETTERS[(j * ng + g) % 26]}) {gains}, "
                rf"$\tau_e$ = {float(ds.tau_e[g]):g} s; {limit}",
                fontsize=10,
            )
    cb = fig.colorbar(mesh, ax=axes, shrink=0.85)
    cb.set_label(label("basin"))
    handles = [
        Line2D([], [], color="k", lw=1.3, label="linear stability boundary (eq. 27)"),
        Patch(color="0.72", label="basin non-monotone or undecided"),
        Line2D(
            [],
            [],
            ls="",
            marker="o",
            color="w",
            mec="k",
            ms=4,
            mew=0.8,
            label="settles on a limit cycle",
        ),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=8)
    fig.suptitle(
        f"Recovery basins of the nonlinear model (fall at {fall:g} rad, within "
        f"{float(ds.attrs['horizon']):g} s)"
    )
    return fig
