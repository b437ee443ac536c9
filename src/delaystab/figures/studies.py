"""Figures 6, 7 and τ_e*: the delay study, from the area-map chunks and tables."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MplPath

from ..store.chunks import read_chunk
from ..store.readers import locate, read_polyline
from ..store.registry import label
from .common import gain_set_name, read_csv

__all__ = ["fig6", "fig7", "tau_e_max"]

_LETTERS = "abcdefghijklmnopqrstuvwxyz"


def _rings_path(outline: np.ndarray) -> MplPath:
    """A closed path of every NaN-separated ring (non-zero winding: holes stay)."""
    verts, codes = [], []
    breaks = np.flatnonzero(np.isnan(outline[:, 0]))
    start = 0
    for stop in (*breaks, len(outline)):
        ring = outline[start:stop]
        start = stop + 1
        if len(ring) < 3:
            continue
        verts += [*ring, ring[0]]
        codes += [MplPath.MOVETO, *[MplPath.LINETO] * (len(ring) - 1)]
        codes.append(MplPath.CLOSEPOLY)
    return MplPath(np.asarray(verts), codes)


def fig6(
    chunks: Sequence[str], gains: str, tau_b: Sequence[float], tau_e: Sequence[float]
) -> Figure:
    """Fig. 6: the stable region at the corners of the (τ_b, τ_e) study.

    The outline, boundary curves and area of each of the ``len(tau_b) ×
    len(tau_e)`` combinations are read from the area-map chunk files ``chunks``.
    """
    fig, axes = plt.subplots(
        len(tau_b),
        len(tau_e),
        figsize=(5 * len(tau_e), 4 * len(tau_b)),
        squeeze=False,
        layout="constrained",
    )
    for row, tb in enumerate(tau_b):
        for col, te in enumerate(tau_e):
            ax = axes[row, col]
            path, i = locate(chunks, tb, te, where=f"gains={gains!r}")
            area = float(read_chunk(path, fields=("area",))["area"][i])
            outline = read_polyline(path, i, "outline")
            if len(outline):
                ax.add_patch(
                    PathPatch(_rings_path(outline), color="C0", alpha=0.25, lw=0)
                )
                ax.plot(outline[:, 0], outline[:, 1], color="C0", lw=1.2)
                curves = read_polyline(path, i, "boundary")
                ax.plot(curves[:, 0], curves[:, 1], color="k", lw=0.6, alpha=0.5)
                ax.set_xlim(0, 1.08 * np.nanmax(outline[:, 0]))
                ax.set_ylim(0, 1.08 * np.nanmax(outline[:, 1]))
            else:
                ax.text(
                    0.5, 0.5, "no stable region", transform=ax.transAxes, ha="center"
                )
            letter = _LETTERS[(len(tau_e) * row + col) % 26]
            ax.set_title(
                rf"({letter}) $\tau_b$ = {tb:g} s, "
                rf"$\tau_e$ = {te:g} s; area {area:.3g} N²·m²·s/rad²",
                fontsize=9,
            )
            ax.set_xlabel(label("Kpe"))
            ax.set_ylabel(label("Kde"))
    fig.suptitle(f"Fig. 6: stable region (shaded) and D-subdivision curves, {gains}")
    return fig


def _step(axis: np.ndarray) -> float:
    return float(np.min(np.diff(axis))) if axis.size > 1 else 0.01


def fig7(areas: str) -> Figure:
    """Fig. 7: log10 of the stable area over (τ_b, τ_e), one panel per gain set."""
    with xr.open_dataset(areas, engine="h5netcdf") as ds:
        ds = ds.load()
    names = list(ds.gains.values)
    ncol = min(2, len(names))
    nrow = int(np.ceil(len(names) / ncol))
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(5.4 * ncol, 4.3 * nrow),
        squeeze=False,
        layout="constrained",
    )
    tb, te = ds.tau_b.values, ds.tau_e.values
    for k, name in enumerate(names):
        ax = axes.flat[k]
        z = ds.log10_area.sel(gains=name).values  # (tau_b, tau_e)
        if np.all(np.isnan(z)):
            ax.text(0.5, 0.5, "no stable region", transform=ax.transAxes, ha="center")
        else:
            mesh = ax.pcolormesh(tb, te, z.T, cmap="viridis", shading="nearest")
            i, j = np.unravel_index(np.nanargmax(z), z.shape)
            ax.plot(
                tb[i],
                te[j],
                "o",
                mfc="none",
                mec="k",
                ms=12,
                mew=2,
                label=f"largest: {10 ** z[i, j]:.3g}",
            )
            ax.legend(loc="upper right", fontsize=8)
            cb = fig.colorbar(mesh, ax=ax)
            cb.set_label(label("log10_area"))
        kp, kd = float(ds.Kpb[k]), float(ds.Kdb[k])
        ax.set_title(
            rf"({_LETTERS[k % 26]}) {gain_set_name(name, kp, kd)}", fontsize=10
        )
        ax.set_xlabel(label("tau_b"))
        ax.set_ylabel(label("tau_e"))
        ax.set_xlim(tb[0] - 0.5 * _step(tb), tb[-1] + 0.5 * _step(tb))
        ax.set_ylim(te[0] - 0.5 * _step(te), te[-1] + 0.5 * _step(te))
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    fig.suptitle(
        "Fig. 7: area of the stable (K_pe, K_de) region, first quadrant; "
        "blank: no stable region"
    )
    return fig


def tau_e_max(table: str) -> Figure:
    """τ_e* against τ_b, one curve per gain set; ▲ where it is unbounded; hollow
    markers where the answer was decided by probes, not proven (``certified`` 0)."""
    by: dict[str, list[dict[str, str]]] = {}
    for r in read_csv(table):
        by.setdefault(r["gains"], []).append(r)
    series = []
    for name, rs in by.items():
        tb = np.array([float(r["tau_b_s"]) for r in rs])
        ts = np.array(
            [float(r["tau_e_max_s"]) if r["tau_e_max_s"] else np.nan for r in rs]
        )
        unb = np.array([r["unbounded"] == "1" for r in rs])
        # tables written before the column existed count as certified
        probed = np.array([r.get("certified", "1") == "0" for r in rs])
        series.append((name, tb, ts, unb, probed))
    finite = [float(np.nanmax(s[2])) for s in series if np.isfinite(s[2]).any()]
    top = max(finite) if finite else 0.5
    band = 0.06 * top  # one row of markers per gain set above the curves
    fig, ax = plt.subplots(figsize=(6.5, 4.8), layout="constrained")
    for k, (name, tb, ts, unb, probed) in enumerate(series):
        ax.plot(tb, ts, "o-", color=f"C{k}", label=name)
        if probed.any():
            ax.plot(tb[probed], ts[probed], "o", mfc="white", mec=f"C{k}", ms=7)
        if unb.any():
            ax.plot(
                tb[unb],
                np.full(unb.sum(), top + band * (k + 1)),
                "^",
                color=f"C{k}",
                ms=6,
            )
    ax.axhline(top + 0.5 * band, color="0.6", lw=0.8)
    ax.set_ylim(0, top + band * (len(series) + 1))
    ax.set_xlabel(label("tau_b"))
    ax.set_ylabel(label("tau_e_max"))
    ax.set_title(
        r"$\tau_e^*$: first-quadrant stable set non-empty for all "
        r"$\tau_e \leq \tau_e^*$"
        "\n"
        r"(▲ above the line: stabilizable for every $\tau_e$ in (0, 1] s;"
        "\nhollow: decided by probes, not proven)",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(title="reflex gains", loc="center right")
    return fig
