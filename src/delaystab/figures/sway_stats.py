"""The sway maps under noise: one panel per map of ``sway_stats.nc``.

Drawn from the dataset only: the reduction ratio (RMS sway over the unassisted
RMS sway) where the unassisted model is stable, else the RMS sway itself, the
exact boundary of the stable set stored with the map, the gains of least RMS
sway and the design's gains of fastest decay.
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import NullFormatter

from ..store.registry import label

__all__ = ["sway_stats"]


def _panel(ax, ds: xr.Dataset, i: int):
    x, y = ds.Kpe.values[i], ds.Kde.values[i]
    ratio = math.isfinite(float(ds.unassisted_rms.values[i]))
    field = ds.reduction_ratio.values[i] if ratio else ds.rms.values[i]
    ok = field[np.isfinite(field)]
    norm = LogNorm(*np.percentile(ok, [1, 99])) if ok.size and ok.min() > 0 else None
    # a uniform grid: an image (cells centred on the grid points), cheaper to
    # draw than a mesh
    hx, hy = 0.5 * (x[1] - x[0]), 0.5 * (y[1] - y[0])
    mesh = ax.imshow(
        field.T,
        origin="lower",
        extent=(x[0] - hx, x[-1] + hx, y[0] - hy, y[-1] + hy),
        aspect="auto",
        interpolation="nearest",
        cmap="viridis_r",
        norm=norm,
    )
    ax.plot(ds.boundary_x.values[i], ds.boundary_y.values[i], color="k", lw=1.2)
    lx, ly = (float(ds[k].values[i]) for k in ("least_rms_Kpe", "least_rms_Kde"))
    if math.isfinite(lx):
        ax.plot(lx, ly, "o", mfc="none", mec="w", mew=1.6, ms=8, clip_on=False)
    fx, fy = (
        float(ds[k].values[i]) for k in ("fastest_decay_Kpe", "fastest_decay_Kde")
    )
    if math.isfinite(fx):
        ax.plot(fx, fy, "x", color="r", mew=2, ms=8, clip_on=False)
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel(label("Kpe"))
    ax.set_ylabel(label("Kde"))
    ax.set_title(
        f"{ds.panel.values[i]}: {ds.gains.values[i]}, "
        rf"$\tau_b$ = {float(ds.tau_b[i]):g} s, $\tau_e$ = {float(ds.tau_e[i]):g} s",
        fontsize=9,
    )
    cb = ax.figure.colorbar(mesh, ax=ax, shrink=0.9)
    if norm is not None:
        # five plain labels over the log scale (mathtext minor labels cost most
        # of the drawing)
        ticks = np.geomspace(norm.vmin, norm.vmax, 5)
        cb.set_ticks(ticks, labels=[f"{t:.2g}" for t in ticks])
        cb.ax.yaxis.set_minor_formatter(NullFormatter())
    unit = ds.rms.attrs.get("units", "")
    cb.set_label(label("reduction_ratio") if ratio else f"RMS sway ({unit})")
    return mesh


def sway_stats(sway_stats: str, suptitle: str | None = None) -> Figure:
    """The sway-reduction maps of every panel of ``sway_stats.nc``."""
    with xr.open_dataset(sway_stats, engine="h5netcdf") as f:
        ds = f.load()
    n = ds.sizes["panel"]
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(
        rows,
        cols,
        figsize=(4.8 * cols, 4.0 * rows),
        squeeze=False,
        layout="constrained",
    )
    for i in range(n):
        _panel(axes.flat[i], ds, i)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    # the scalar path's file names eq. 27; a model study's names its model
    model = str(ds.attrs.get("model", "assisted"))
    where = "eq. 27" if model.startswith("assisted") else f"model {model}"
    handles = [
        Line2D([], [], color="k", lw=1.2, label=f"exact stability boundary ({where})"),
        Line2D(
            [],
            [],
            ls="",
            marker="o",
            mfc="none",
            mec="0.3",
            mew=1.6,
            label="least RMS sway",
        ),
        Line2D(
            [], [], ls="", marker="x", color="r", mew=2, label="fastest decay (design)"
        ),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=9)
    out = ds.attrs.get("output", "theta")
    fig.suptitle(
        suptitle
        or f"Stationary sway of {out} under white torque noise: RMS sway over the "
        "unassisted RMS sway (white: unstable)",
        fontsize=11,
    )
    return fig
