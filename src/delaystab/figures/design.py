"""The design figures: the optimum over (τ_b, τ_e), and its τ_e margin."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure

from ..store.registry import label

__all__ = ["design", "design_margin"]

_LETTERS = "abcdefghijklmnopqrstuvwxyz"


def _load(path: str) -> xr.Dataset:
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def _step(axis: np.ndarray) -> float:
    return float(np.min(np.diff(axis))) if axis.size > 1 else 0.01


def _edges(axis: np.ndarray) -> tuple[float, float]:
    step = _step(axis)
    return float(axis[0] - 0.5 * step), float(axis[-1] + 0.5 * step)


def _cells(tb, te, mask, dx, dy, **style) -> PolyCollection:
    """The (τ_b, τ_e) cells where ``mask`` holds, as one hatched collection (one
    artist per panel draws far faster than a patch per cell)."""
    i, j = np.nonzero(mask)
    x0, y0 = tb[i] - dx / 2, te[j] - dy / 2
    verts = np.stack(
        [
            np.column_stack([x0, y0]),
            np.column_stack([x0 + dx, y0]),
            np.column_stack([x0 + dx, y0 + dy]),
            np.column_stack([x0, y0 + dy]),
        ],
        axis=1,
    )
    return PolyCollection(verts, facecolor="none", linewidth=0, **style)


def _panel(ax, fig, ds, name, var, cmap, title):
    """One (τ_b, τ_e) map of ``var`` for gain set ``name``; unverified optima
    marked X, combinations without a stable optimum hatched."""
    tb, te = ds.tau_b.values, ds.tau_e.values
    z = ds[var].sel(gains=name).values
    stable = ds.alpha_opt.sel(gains=name).values < 0
    shown = np.where(stable, z, np.nan)
    if np.all(np.isnan(shown)):
        ax.text(0.5, 0.5, "no stabilizing gains", transform=ax.transAxes, ha="center")
    else:
        mesh = ax.pcolormesh(tb, te, shown.T, cmap=cmap, shading="nearest")
        cb = fig.colorbar(mesh, ax=ax)
        cb.set_label(label(var))
    dx, dy = _step(tb), _step(te)
    ax.add_collection(_cells(tb, te, ~stable, dx, dy, edgecolor="0.45", hatch="//"))
    beyond = stable & np.isnan(z)  # a margin without end in the searched range
    if beyond.any():
        ax.add_collection(
            _cells(
                tb,
                te,
                beyond,
                dx,
                dy,
                edgecolor="C0",
                hatch="..",
                label="stable over the whole searched range",
            )
        )
    bad = stable & (ds.verified.sel(gains=name).values == 0)
    i, j = np.nonzero(bad)
    if i.size:
        ax.plot(
            tb[i],
            te[j],
            "X",
            mfc="w",
            mec="k",
            ms=6,
            mew=0.8,
            ls="none",
            label="not verified at α* + 1e-6",
        )
    if i.size or beyond.any():
        ax.legend(loc="upper right", fontsize=7)
    ax.set_xlim(*_edges(tb))
    ax.set_ylim(*_edges(te))
    ax.set_xlabel(label("tau_b"))
    ax.set_ylabel(label("tau_e"))
    ax.set_title(title, fontsize=9)


def design(design: str) -> Figure:
    """α* and the optimal gains (K_pe*, K_de*) over (τ_b, τ_e), a row per gain set.

    The design counterpart of Fig. 7: for every combination the first-quadrant
    gains of smallest spectral abscissa. Hatched: no stabilizing gains;
    X: the argument principle could not certify α* + 1e-6.
    """
    ds = _load(design)
    names = list(ds.gains.values)
    fig, axes = plt.subplots(
        len(names),
        3,
        figsize=(15, 3.9 * len(names)),
        squeeze=False,
        layout="constrained",
    )
    for k, name in enumerate(names):
        kp, kd = float(ds.Kpb[k]), float(ds.Kdb[k])
        for col, (var, cmap) in enumerate(
            (("alpha_opt", "viridis"), ("Kpe_opt", "magma"), ("Kde_opt", "cividis"))
        ):
            letter = _LETTERS[(3 * k + col) % 26]
            title = f"({letter}) {name} = ({kp:g}, {kd:g}): {label(var).split(' (')[0]}"
            _panel(axes[k, col], fig, ds, name, var, cmap, title)
    fig.suptitle(
        "Fastest-decay exoskeleton gains (first quadrant): smallest spectral "
        "abscissa α* and the gains that reach it; hatched: no stabilizing gains"
    )
    return fig


def design_margin(design: str) -> Figure:
    """The extra exoskeleton delay the optimal gains tolerate, τ_e⁺ − τ_e."""
    ds = _load(design)
    names = list(ds.gains.values)
    ncol = min(2, len(names))
    nrow = int(np.ceil(len(names) / ncol))
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(5.6 * ncol, 4.3 * nrow),
        squeeze=False,
        layout="constrained",
    )
    for k, name in enumerate(names):
        kp, kd = float(ds.Kpb[k]), float(ds.Kdb[k])
        title = f"({_LETTERS[k % 26]}) {name} = ({kp:g}, {kd:g})"
        _panel(axes.flat[k], fig, ds, name, "tau_e_extra", "plasma", title)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    fig.suptitle(
        r"Delay margin of the fastest-decay gains: $\tau_e^+ - \tau_e$ "
        f"(searched up to {float(ds.attrs.get('tau_max', 1.0)):g} s)\n"
        "//: no stabilizing gains; dots: stable over the whole searched range"
    )
    return fig
