"""Convergence and speed of the collocation spectrum of the built-in models.

* :func:`convergence_rows`: the error of the rightmost collocation eigenvalue
  against N, measured against the root polished by Newton on
  :math:`\\det\\Delta` (which does not depend on N), with the observed rate;
* :func:`bench_model`: rightmost roots per second of a built-in model over a grid
  of exoskeleton gains (one core).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from ..model.bodies import build_model
from ..model.system import DelaySystem
from .system import polish, rightmost_system, system_eigenvalues

__all__ = ["bench_model", "convergence_rows"]


def convergence_rows(
    system: DelaySystem, nodes: Sequence[int] = tuple(range(2, 33, 2))
) -> list[dict[str, float]]:
    """Error of the rightmost collocation eigenvalue for each N of ``nodes``.

    The reference :math:`\\lambda^*` is the rightmost root found at the largest
    N, polished by Newton on :math:`\\det\\Delta` (a root of the exact
    characteristic function, whatever N). Each row holds N, the matrix size
    n(N + 1), the error :math:`|\\lambda_N - \\lambda^*|` of the collocation
    eigenvalue nearest :math:`\\lambda^*`, and the rate in decimal digits per
    node, :math:`-\\Delta\\log_{10} e / \\Delta N` against the previous row (for a
    spectral method the error falls geometrically, so this rate, not an
    algebraic order, is the measure).
    """
    if system.shape != ():
        raise ValueError("system: one system (batch shape ()), not a batch")
    nodes = sorted(int(n) for n in nodes)
    ref = rightmost_system(system, nodes[-1]).root
    root, _, conv = polish(system, ref)
    if not conv:
        raise ValueError("the reference root did not converge under Newton")
    rows = []
    prev = None
    for N in nodes:
        ev = system_eigenvalues(system, N)
        err = float(np.min(np.abs(ev - root)))
        rate = float("nan")
        if prev is not None and err > 0 and prev[1] > 0:
            rate = -(np.log10(err) - np.log10(prev[1])) / (N - prev[0])
        rows.append(
            {
                "nodes": N,
                "size": system.n * (N + 1),
                "error": err,
                "rate": rate,
                "root_real": float(root.real),
                "root_imag": float(root.imag),
            }
        )
        prev = (N, err)
    return rows


def bench_model(
    name: str,
    params: dict | None = None,
    *,
    points: int = 2500,
    nodes: int = 16,
    tau_e: float = 0.1,
    repeat: int = 3,
) -> dict[str, float]:
    """Rightmost roots per second for model ``name`` over a square grid of
    exoskeleton gains (K_pe in 0..1000 N m/rad, K_de in 0..300 N m s/rad);
    the best of ``repeat`` runs of :func:`rightmost_system` on the whole batch, in
    wall-clock and in CPU time of this process (the latter is what one core gives
    on a machine shared with other jobs; run with one BLAS thread)."""
    side = max(math.isqrt(int(points)), 1)
    kpe, kde = np.meshgrid(np.linspace(0, 1000, side), np.linspace(0, 300, side))
    system = build_model(name, params, tau_e=tau_e, gains=(0.0, 0.0))
    batch = system.with_gains(kpe, kde)
    best, cpu = np.inf, np.inf
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        rightmost_system(batch, nodes)
        best = min(best, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return {
        "model": name,
        "states": system.n,
        "nodes": nodes,
        "points": batch.size,
        "seconds": best,
        "points_per_second": batch.size / best,
        "cpu_seconds": cpu,
        "points_per_cpu_second": batch.size / cpu,
    }
