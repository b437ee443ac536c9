"""The paper's figures, drawn from the workflow's computed data.

Charts are shaded by the real part of the rightmost root (darker = larger stability
margin), unstable points left white, and the closed-form boundary drawn in black.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from .models import BodyConstants
from .provenance import atomic_path

__all__ = ["draw_chart", "draw_figure"]

CMAP = "Blues_r"
LABELS = {
    "Kpb": "$K_{pb}$ (N·m/rad)",
    "Kdb": "$K_{db}$ (N·m·s/rad)",
    "Kpb_bar": r"$\bar K_{pb}$ (1/rad)",
    "Kdb_bar": r"$\bar K_{db}$ (s/rad)",
    "Kpe": "$K_{pe}$ (N·m/rad)",
    "Kde": "$K_{de}$ (N·m·s/rad)",
}
CBAR = r"Re $\lambda_{\mathrm{rightmost}}$ (1/s)"


def _save(fig, outputs: Sequence[str], dpi: int) -> None:
    for out in outputs:
        fmt = Path(out).suffix.lstrip(".")
        with atomic_path(out) as tmp:
            fig.savefig(
                tmp,
                format=fmt,
                dpi=dpi,
                bbox_inches="tight",
                metadata={"CreationDate": None} if fmt == "pdf" else None,
            )
    plt.close(fig)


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
    ax.set_xlabel(LABELS.get(xname, xname))
    ax.set_ylabel(LABELS.get(yname, yname))
    if title:
        ax.set_title(title, fontsize=10)
    if colorbar:
        cb = ax.figure.colorbar(mesh, ax=ax, shrink=0.9)
        cb.set_label(CBAR)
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


def _panel_title(ds: xr.Dataset) -> str:
    a = ds.attrs
    return (
        rf"{a.get('gains', '')}: $\tau_b$ = {a['tau_b']:g} s, "
        rf"$\tau_e$ = {a['tau_e']:g} s"
    )


def _charts(paths: Sequence[str]) -> list[xr.Dataset]:
    out = []
    for p in paths:
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            out.append(ds.load())
    return out


def _fig_panels(paths, outputs, dpi, suptitle):
    charts = _charts(paths)
    fig, axes = plt.subplots(
        1,
        len(charts),
        figsize=(5.0 * len(charts), 4.2),
        squeeze=False,
        layout="constrained",
    )
    for ax, ds, letter in zip(axes[0], charts, "abcdefgh", strict=False):
        draw_chart(ax, ds, title=f"({letter}) {_panel_title(ds)}")
    fig.suptitle(suptitle)
    _save(fig, outputs, dpi)


def _fig2(inputs, outputs, spec):
    (ds,) = _charts(inputs["charts"])
    fig, ax = plt.subplots(figsize=(6, 4.5), layout="constrained")
    draw_chart(
        ax,
        ds,
        title=(
            rf"PDA pendulum, $K_{{ab}}$ = {ds.attrs['Kab']:g} "
            rf"N·m·s²/rad, $\tau$ = {ds.attrs['tau']:g} s"
        ),
    )
    ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(
        f"Fig. 2: Galerkin chart (N = {ds.attrs['galerkin_modes']}) and "
        "closed-form boundary"
    )
    _save(fig, outputs, spec["dpi"])


def _read_csv(path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _fig3(inputs, outputs, spec):
    rows = _read_csv(inputs["convergence"])
    (ds,) = _charts(inputs["charts"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3), layout="constrained")
    n = [int(r["modes"]) for r in rows]
    e = [float(r["abs_D_lambda_N"]) for r in rows]
    a.semilogy(n, e, "o-", color="C0")
    a.axvline(14, color="0.5", ls=":", lw=1)
    a.text(14.2, max(e), "N = 14 (used)", va="top", fontsize=8, color="0.3")
    a.set_xlabel("Galerkin modes N")
    a.set_ylabel(r"$|\Delta(\lambda_N)|$ (1/s²)")
    tau_b = ds.attrs["tau_b"]
    a.set_title(rf"(a) convergence at P0, $\tau_b$ = {tau_b:g} s", fontsize=10)
    a.grid(True, which="both", alpha=0.3)
    draw_chart(b, ds, title=rf"(b) unassisted model, $\tau_b$ = {tau_b:g} s")
    gains = spec["reflex_gains"]
    for name in spec.get("fig3b", {}).get("points", []):
        kp, kd = gains[name]
        b.plot(kp, kd, "o", color="C3", ms=5)
        b.annotate(
            name,
            (kp, kd),
            xytext=(4, 4),
            textcoords="offset points",
            color="C3",
            fontsize=9,
        )
    fig.suptitle("Fig. 3: stability of the unassisted biomechanical model")
    _save(fig, outputs, spec["dpi"])


def _fig6(outputs, spec):
    from .regions import exoskeleton_region
    from .study import boundary_polyline

    c = BodyConstants(**spec["constants"])
    name = spec["fig6_gains"]
    kp, kd = spec["reflex_gains"][name]
    fig, axes = plt.subplots(2, 2, figsize=(10, 8), layout="constrained")
    for row, tb in enumerate(spec["tau_b"]):
        for col, te in enumerate(spec["tau_e"]):
            ax = axes[row, col]
            r = exoskeleton_region(kp, kd, tb, te, constants=c)
            if not r.empty:
                geoms = getattr(r.polygons, "geoms", [r.polygons])
                for g in geoms:
                    xs, ys = g.exterior.xy
                    ax.fill(xs, ys, color="C0", alpha=0.25, lw=0)
                    ax.plot(xs, ys, color="C0", lw=1.2)
                poly = boundary_polyline(r)
                ax.plot(poly[:, 0], poly[:, 1], color="k", lw=0.6, alpha=0.5)
                _x0, x1, _y0, y1 = r.bbox
                ax.set_xlim(0, 1.08 * x1)
                ax.set_ylim(0, 1.08 * y1)
            else:
                ax.text(
                    0.5, 0.5, "no stable region", transform=ax.transAxes, ha="center"
                )
            ax.set_title(
                rf"({'abcd'[2 * row + col]}) $\tau_b$ = {tb:g} s, "
                rf"$\tau_e$ = {te:g} s; area {r.area:.3g} N²·m²·s/rad²",
                fontsize=9,
            )
            ax.set_xlabel(LABELS["Kpe"])
            ax.set_ylabel(LABELS["Kde"])
    fig.suptitle(f"Fig. 6: stable region (shaded) and D-subdivision curves, {name}")
    _save(fig, outputs, spec["dpi"])


def _fig7(inputs, outputs, spec):
    with xr.open_dataset(inputs["areas"], engine="h5netcdf") as ds:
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
            mesh = None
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
            cb.set_label(r"$\log_{10}$ area (N²·m²·s/rad²)")
        kp, kd = float(ds.Kpb[k]), float(ds.Kdb[k])
        ax.set_title(
            rf"({'abcdefghijklmnop'[k % 16]}) {name} = ({kp:g}, {kd:g})", fontsize=10
        )
        ax.set_xlabel(r"reflex delay $\tau_b$ (s)")
        ax.set_ylabel(r"exoskeleton delay $\tau_e$ (s)")
        ax.set_xlim(tb[0] - 0.5 * _step(tb), tb[-1] + 0.5 * _step(tb))
        ax.set_ylim(te[0] - 0.5 * _step(te), te[-1] + 0.5 * _step(te))
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    fig.suptitle(
        "Fig. 7: area of the stable (K_pe, K_de) region, first quadrant; "
        "blank: no stable region"
    )
    _save(fig, outputs, spec["dpi"])


def _step(axis: np.ndarray) -> float:
    return float(np.min(np.diff(axis))) if axis.size > 1 else 0.01


def _fig_tau_e_max(inputs, outputs, spec):
    rows = _read_csv(inputs["table"])
    by: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        by.setdefault(r["gains"], []).append(r)
    series = []
    for name, rs in by.items():
        tb = np.array([float(r["tau_b_s"]) for r in rs])
        ts = np.array(
            [float(r["tau_e_max_s"]) if r["tau_e_max_s"] else np.nan for r in rs]
        )
        series.append((name, tb, ts, np.array([r["unbounded"] == "1" for r in rs])))
    finite = [float(np.nanmax(ts)) for _, _, ts, _ in series if np.isfinite(ts).any()]
    top = max(finite) if finite else 0.5
    band = 0.06 * top  # one row of markers per gain set above the curves
    fig, ax = plt.subplots(figsize=(6.5, 4.8), layout="constrained")
    for k, (name, tb, ts, unb) in enumerate(series):
        ax.plot(tb, ts, "o-", color=f"C{k}", label=name)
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
    ax.set_xlabel(r"reflex delay $\tau_b$ (s)")
    ax.set_ylabel(r"largest tolerable exoskeleton delay $\tau_e^*$ (s)")
    ax.set_title(
        r"$\tau_e^*$: first-quadrant stable set non-empty for all "
        r"$\tau_e \leq \tau_e^*$"
        "\n"
        r"(▲ above the line: stabilizable for every $\tau_e$ in (0, 1] s)",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(title="reflex gains", loc="center right")
    _save(fig, outputs, spec["dpi"])


def draw_figure(
    name: str,
    inputs: Mapping[str, Any],
    outputs: Sequence[str],
    spec: Mapping[str, Any],
) -> None:
    """Draw figure ``name`` (fig2..fig7, tau_e_max) into every output path."""
    dpi = int(spec.get("dpi", 150))
    if name == "fig2":
        _fig2(inputs, outputs, {**spec, "dpi": dpi})
    elif name == "fig3":
        _fig3(inputs, outputs, {**spec, "dpi": dpi})
    elif name == "fig4":
        _fig_panels(
            inputs["charts"], outputs, dpi, "Fig. 4: assisted model, reflex gains P0"
        )
    elif name == "fig5":
        _fig_panels(
            inputs["charts"],
            outputs,
            dpi,
            "Fig. 5: exoskeleton stabilizes unstable reflex gains",
        )
    elif name == "fig6":
        _fig6(outputs, {**spec, "dpi": dpi})
    elif name == "fig7":
        _fig7(inputs, outputs, {**spec, "dpi": dpi})
    elif name == "tau_e_max":
        _fig_tau_e_max(inputs, outputs, {**spec, "dpi": dpi})
    else:
        raise ValueError(f"unknown figure {name!r}")
