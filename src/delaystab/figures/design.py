"""The design figures: the optimum over (τ_b, τ_e), and its τ_e margin."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.cm import ScalarMappable
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from ..store.registry import label
from .common import gain_set_name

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


def _norm(ds, var) -> Normalize:
    """One colour scale for ``var`` over every gain set (its stable combinations):
    the panels of a quantity share a colorbar and can be compared."""
    z = np.where(ds.alpha_opt.values < 0, ds[var].values, np.nan)
    if np.all(np.isnan(z)):
        return Normalize(0.0, 1.0)
    return Normalize(float(np.nanmin(z)), float(np.nanmax(z)))


def _panel(ax, ds, name, var, cmap, norm, title):
    """One (τ_b, τ_e) map of ``var`` for gain set ``name``; unverified optima
    marked X, combinations without a stable optimum hatched. Returns the mesh
    (``None`` where nothing is stable)."""
    tb, te = ds.tau_b.values, ds.tau_e.values
    z = ds[var].sel(gains=name).values
    stable = ds.alpha_opt.sel(gains=name).values < 0
    shown = np.where(stable, z, np.nan)
    mesh = None
    if np.all(np.isnan(shown)):
        ax.text(0.5, 0.5, "no stabilizing gains", transform=ax.transAxes, ha="center")
    else:
        mesh = ax.pcolormesh(tb, te, shown.T, cmap=cmap, norm=norm, shading="nearest")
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
    ax.set_xlim(*_edges(tb))
    ax.set_ylim(*_edges(te))
    ax.set_title(title, fontsize=9)
    return mesh


def _legend(fig, axes: np.ndarray) -> None:
    """One legend for the figure (below the panels) of the markers and hatches
    the panels use, instead of one over the data of every panel."""
    seen: dict[str, object] = {}
    for ax in axes.flat:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(text, handle)
    if seen:
        fig.legend(
            list(seen.values()),
            list(seen),
            loc="outside lower center",
            ncols=len(seen),
            fontsize=9,
        )


def _outer_labels(axes: np.ndarray) -> None:
    """Axis labels and tick labels on the outer panels only (the panels share
    their τ_b and τ_e axes); a panel above a hidden one keeps its τ_b axis."""
    rows, cols = axes.shape
    for r in range(rows):
        for c in range(cols):
            ax = axes[r, c]
            below = axes[r + 1, c] if r + 1 < rows else None
            if below is None or not below.get_visible():
                ax.set_xlabel(label("tau_b"))
                ax.xaxis.set_tick_params(labelbottom=True)
            if c == 0:
                ax.set_ylabel(label("tau_e"))


def _colorbar(fig, meshes, axes, var, cmap, norm) -> None:
    """The shared colorbar of a quantity, beside the panels ``axes``."""
    mappable = next((m for m in meshes if m is not None), None)
    if mappable is None:  # nothing stable anywhere: the scale of no data
        mappable = ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(mappable, ax=axes, shrink=0.9, aspect=40)
    cb.set_label(label(var))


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
        sharex=True,
        sharey=True,
        layout="constrained",
    )
    # α* on one scale for every gain set (comparable); the gains, which differ
    # by orders of magnitude between gain sets, on a scale per panel
    columns = (
        ("alpha_opt", "viridis", True),
        ("Kpe_opt", "magma", False),
        ("Kde_opt", "cividis", False),
    )
    for col, (var, cmap, shared) in enumerate(columns):
        norm = _norm(ds, var) if shared else None
        meshes = []
        for k, name in enumerate(names):
            kp, kd = float(ds.Kpb[k]), float(ds.Kdb[k])
            letter = _LETTERS[(3 * k + col) % 26]
            what = label(var).split(" (")[0]
            title = f"({letter}) {gain_set_name(name, kp, kd)}: {what}"
            ax = axes[k, col]
            meshes.append(_panel(ax, ds, name, var, cmap, norm, title))
            if not shared and meshes[-1] is not None:
                fig.colorbar(meshes[-1], ax=ax).set_label(label(var))
        if shared:
            _colorbar(fig, meshes, axes[:, col], var, cmap, norm)
    _outer_labels(axes)
    _legend(fig, axes)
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
        sharex=True,
        sharey=True,
        layout="constrained",
    )
    var, cmap = "tau_e_extra", "plasma"
    norm = _norm(ds, var)
    meshes = []
    for k, name in enumerate(names):
        kp, kd = float(ds.Kpb[k]), float(ds.Kdb[k])
        title = f"({_LETTERS[k % 26]}) {gain_set_name(name, kp, kd)}"
        meshes.append(_panel(axes.flat[k], ds, name, var, cmap, norm, title))
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    _outer_labels(axes)
    _legend(fig, axes)
    _colorbar(fig, meshes, axes, var, cmap, norm)
    fig.suptitle(
        r"Delay margin of the fastest-decay gains: $\tau_e^+ - \tau_e$ "
        f"(searched up to {float(ds.attrs.get('tau_max', 1.0)):g} s)\n"
        "//: no stabilizing gains; dots: stable over the whole searched range"
    )
    return fig
