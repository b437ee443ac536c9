"""What every figure shares: saving, loading chart data, drawing one chart.

Charts are shaded by the real part of the rightmost root (darker = larger stability
margin), unstable points left white, and the closed-form boundary drawn in black.
Labels and units come from the metadata registry.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from ..store.atomic import atomic_path
from ..store.registry import label

__all__ = [
    "CMAP",
    "draw_chart",
    "gain_set_name",
    "load_charts",
    "panel_title",
    "read_csv",
    "save",
]

CMAP = "Blues_r"


def gain_set_name(name: str, Kpb_bar: float, Kdb_bar: float) -> str:
    """A gain set as figures name it: ``P0 = (2.13, 0.69)``, or the name alone for
    a set without a (K̄pb, K̄db) pair (NaN: matrices, a model file)."""
    if np.isfinite(Kpb_bar) and np.isfinite(Kdb_bar):
        return f"{name} = ({Kpb_bar:g}, {Kdb_bar:g})"
    return name


def save(fig, outputs: Sequence[str], dpi: int) -> None:
    """Write ``fig`` to every output (format from the suffix) atomically; close it.

    Every figure is laid out by matplotlib's constrained layout, which keeps its
    labels inside the figure; ``bbox_inches="tight"`` would draw it twice per
    file (about 40 % of a figure job) to find the same bounding box. The layout
    is computed once, by the first file: the others keep its positions (they are
    in figure units, the same for every format), since the layout costs about as
    much as drawing.
    """
    for n, out in enumerate(outputs):
        fmt = Path(out).suffix.lstrip(".")
        if n == 1 and fig.get_layout_engine() is not None:
            fig.set_layout_engine("none")
        with atomic_path(out) as tmp:
            fig.savefig(
                tmp,
                format=fmt,
                dpi=dpi,
                metadata={"CreationDate": None} if fmt == "pdf" else None,
            )
    plt.close(fig)


def load_charts(paths: Sequence[str]) -> list[xr.Dataset]:
    """Chart datasets, loaded into memory (the files are closed again)."""
    out = []
    for p in paths:
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            out.append(ds.load())
    return out


def read_csv(path) -> list[dict[str, str]]:
    """A CSV table as a list of rows (dicts by header)."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def draw_chart(ax, ds: xr.Dataset, *, title: str = "", colorbar: bool = True):
    """Shade one chart dataset by its spectral abscissa and draw the boundary."""
    xname, yname = ds.spectral_abscissa.dims
    x, y = ds[xname].values, ds[yname].values
    alpha = ds.spectral_abscissa.values
    masked = np.ma.masked_where(~(alpha < 0), alpha)
    vmin = float(np.nanmin(alpha[alpha < 0])) if np.any(alpha < 0) else -1.0
    mesh = ax.pcolormesh(
        x,
        y,
        masked.T,
        cmap=CMAP,
        vmin=vmin,
        vmax=0.0,
        shading="nearest",
        rasterized=True,
    )
    ax.plot(
        ds.dsubdivision_x.values,
        ds.dsubdivision_y.values,
        color="0.55",
        lw=0.7,
        ls="--",
        label="D-subdivision curves",
    )
    ax.plot(
        ds.boundary_x.values,
        ds.boundary_y.values,
        color="k",
        lw=1.3,
        label="closed-form stability boundary",
    )
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel(label(xname))
    ax.set_ylabel(label(yname))
    if title:
        ax.set_title(title, fontsize=10)
    if colorbar:
        cb = ax.figure.colorbar(mesh, ax=ax, shrink=0.9)
        cb.set_label(label("spectral_abscissa"))
    if np.all(alpha >= 0):
        ax.text(
            0.5,
            0.5,
            "no stable region",
            transform=ax.transAxes,
            ha="center",
            va="center",
            color="0.4",
        )
    return mesh


def panel_title(ds: xr.Dataset) -> str:
    """``P0: τ_b = 0.2 s, τ_e = 0.1 s`` from a panel's attributes."""
    a = ds.attrs
    return (
        rf"{a.get('gains', '')}: $\tau_b$ = {a['tau_b']:g} s, "
        rf"$\tau_e$ = {a['tau_e']:g} s"
    )
