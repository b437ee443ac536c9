"""Figures 2–5: stability charts of the pendulum, the reflex and assisted models."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from ..store.registry import label
from .common import draw_chart, load_charts, panel_title, read_csv

__all__ = ["fig2", "fig3", "panels"]


def fig2(charts: Sequence[str]) -> Figure:
    """Fig. 2: the Galerkin chart of the PDA pendulum with the closed-form boundary."""
    (ds,) = load_charts(charts)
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
    return fig


def fig3(
    charts: Sequence[str],
    convergence: str,
    points: Mapping[str, Sequence[float]],
) -> Figure:
    """Fig. 3: (a) |Δ(λ_N)| against N, (b) the chart of the unassisted model.

    ``points`` (name: [K̄pb, K̄db]) are marked on panel (b).
    """
    rows = read_csv(convergence)
    (ds,) = load_charts(charts)
    used = int(ds.attrs["galerkin_modes"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3), layout="constrained")
    n = [int(r["modes"]) for r in rows]
    e = [float(r["abs_D_lambda_N"]) for r in rows]
    a.semilogy(n, e, "o-", color="C0")
    a.axvline(used, color="0.5", ls=":", lw=1)
    a.text(used + 0.2, max(e), f"N = {used} (used)", va="top", fontsize=8, color="0.3")
    a.set_xlabel("Galerkin modes N")
    a.set_ylabel(label("abs_D_lambda_N"))
    tau_b = ds.attrs["tau_b"]
    a.set_title(rf"(a) convergence at P0, $\tau_b$ = {tau_b:g} s", fontsize=10)
    a.grid(True, which="both", alpha=0.3)
    draw_chart(b, ds, title=rf"(b) unassisted model, $\tau_b$ = {tau_b:g} s")
    for name, (kp, kd) in points.items():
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
    return fig


def panels(charts: Sequence[str], suptitle: str) -> Figure:
    """Figs. 4 and 5: one chart per panel, side by side."""
    data = load_charts(charts)
    fig, axes = plt.subplots(
        1,
        len(data),
        figsize=(5.0 * len(data), 4.2),
        squeeze=False,
        layout="constrained",
    )
    for ax, ds, letter in zip(
        axes[0], data, "abcdefghijklmnopqrstuvwxyz", strict=False
    ):
        draw_chart(ax, ds, title=f"({letter}) {panel_title(ds)}")
    fig.suptitle(suptitle)
    return fig
