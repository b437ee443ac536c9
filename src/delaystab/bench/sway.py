"""The speed of a sway map: one panel's (K_pe, K_de) grid on one core."""

from __future__ import annotations

import time

import numpy as np

from ..model.models import BodyConstants, assisted_model
from ..spectrum.rightmost import rightmost
from ..stochastic.measures import sway_measures
from ..stochastic.sway import POLES, stationary_sway
from ..stochastic.transfer import ScalarTransfer

__all__ = ["benchmark_sway_map"]


def benchmark_sway_map(
    window: tuple[float, float, float, float],
    resolution: int = 101,
    *,
    pair=(2.13, 0.69),
    tau_b: float = 0.2,
    tau_e: float = 0.1,
    repeat: int = 3,
) -> dict[str, float | int | str]:
    """Seconds for a ``resolution`` × ``resolution`` sway map of the assisted model.

    The grid covers ``window`` = (K_pe min, max, K_de min, max) (the command
    passes the window of the panel's chart: the padded bounding box of the
    first-quadrant stable set). Reported: the best of ``repeat`` runs of the
    whole map (:func:`~delaystab.stochastic.sway.stationary_sway`: rightmost roots,
    the stability count and the quadrature) and of the quadrature alone
    (:func:`~delaystab.stochastic.measures.sway_measures` on the stable points),
    wall and CPU time; run it with one BLAS thread for one core.
    """
    c = BodyConstants()
    x0, x1, y0, y1 = (float(w) for w in window)
    X, Y = np.meshgrid(
        np.linspace(x0, x1, resolution), np.linspace(y0, y1, resolution), indexing="ij"
    )
    dde = assisted_model(pair[0], pair[1], tau_b, X, Y, tau_e, c)
    b = 1.0 / c.inertia
    stationary_sway(dde[:2, :2], noise_gain=b)  # compile and warm up
    walls, cpus = [], []
    for _ in range(repeat):
        w, p = time.perf_counter(), time.process_time()
        res = stationary_sway(dde, noise_gain=b)
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - p)
    ok = np.flatnonzero(res.status.ravel() == 0)
    roots = rightmost(dde, k=POLES).roots.reshape(-1, POLES)
    tf = ScalarTransfer(dde.ravel()[ok], roots[ok], b)
    qwall, qcpu = [], []
    for _ in range(repeat):
        w, p = time.perf_counter(), time.process_time()
        sway_measures(tf)
        qwall.append(time.perf_counter() - w)
        qcpu.append(time.process_time() - p)
    rel = res.measures.errors["rms"] / res.measures.values["rms"]
    return {
        "panel": f"Kpb_bar, Kdb_bar = {pair[0]:g}, {pair[1]:g}; "
        f"tau_b = {tau_b:g} s, tau_e = {tau_e:g} s",
        "grid": f"{resolution} x {resolution}",
        "window_Kpe": f"[{x0:.4g}, {x1:.4g}] N m/rad",
        "window_Kde": f"[{y0:.4g}, {y1:.4g}] N m s/rad",
        "stable_points": int(ok.size),
        "map_wall_s": round(min(walls), 3),
        "map_cpu_s": round(min(cpus), 3),
        "quadrature_wall_s": round(min(qwall), 3),
        "quadrature_cpu_s": round(min(qcpu), 3),
        "max_rms_relative_error_estimate": float(np.nanmax(rel)),
    }
