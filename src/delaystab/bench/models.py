"""The speed of the vector-model spectrum: rightmost roots per second of a built-in
model, by the reference collocation and by the certified margin map."""

from __future__ import annotations

import math
import time

import numpy as np

from ..model.bodies import build_model
from ..spectrum.planemap import margin_map
from ..spectrum.system import rightmost_system

__all__ = ["bench_model"]


def _cpu_best(func, repeat: int) -> tuple[float, float, object]:
    """Best wall-clock and best CPU seconds of ``repeat`` calls, and the result."""
    best, cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = func()
        best = min(best, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return best, cpu, out


def bench_model(
    name: str,
    params: dict | None = None,
    *,
    points: int = 2500,
    nodes: int = 16,
    tau_e: float = 0.1,
    repeat: int = 3,
    chart_side: int = 101,
) -> dict[str, float]:
    """Rightmost roots per second for model ``name`` over a square grid of
    exoskeleton gains (K_pe in 0..1000 N m/rad, K_de in 0..300 N m s/rad).

    The best of ``repeat`` runs, in wall-clock and in CPU time of this process
    (the latter is what one core gives on a machine shared with other jobs; run
    with one BLAS thread), of

    * the reference :func:`rightmost_system` on the whole batch (keys without
      prefix);
    * the certified tracking :func:`~delaystab.spectrum.planemap.margin_map` on
      the same grid (``fast_*``; its first row and every point without a
      certificate go through the reference, so its rate grows with the grid);
    * ``margin_map`` on a ``chart_side`` × ``chart_side`` chart (``chart_*``).

    ``*_certified``: the fraction of points with a certificate.
    """
    side = max(math.isqrt(int(points)), 1)
    k1, k2 = np.linspace(0, 1000, side), np.linspace(0, 300, side)
    kpe, kde = np.meshgrid(k1, k2)
    system = build_model(name, params, tau_e=tau_e, gains=(0.0, 0.0))
    batch = system.with_gains(kpe, kde)
    best, cpu, _ = _cpu_best(lambda: rightmost_system(batch, nodes), repeat)
    f_wall, f_cpu, fast = _cpu_best(lambda: margin_map(system, k1, k2, nodes), repeat)
    c1 = np.linspace(0, 1000, chart_side)
    c2 = np.linspace(0, 300, chart_side)
    c_wall, c_cpu, chart = _cpu_best(lambda: margin_map(system, c1, c2, nodes), repeat)
    return {
        "model": name,
        "states": system.n,
        "nodes": nodes,
        "points": batch.size,
        "seconds": best,
        "points_per_second": batch.size / best,
        "cpu_seconds": cpu,
        "points_per_cpu_second": batch.size / cpu,
        "fast_seconds": f_wall,
        "fast_cpu_seconds": f_cpu,
        "fast_points_per_second": batch.size / f_wall,
        "fast_points_per_cpu_second": batch.size / f_cpu,
        "fast_certified": float(fast.certified.mean()),
        "chart_points": chart_side**2,
        "chart_seconds": c_wall,
        "chart_cpu_seconds": c_cpu,
        "chart_certified": float(chart.certified.mean()),
    }
