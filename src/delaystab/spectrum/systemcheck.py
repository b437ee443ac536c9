"""Convergence of the collocation spectrum of the built-in models.

:func:`convergence_rows`: the error of the rightmost collocation eigenvalue
against N, measured against the root polished by Newton on
:math:`\\det\\Delta` (which does not depend on N), with the observed rate. (Its
speed is measured outside the numerics: :mod:`delaystab.bench.models`.)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..model.system import DelaySystem
from .system import polish, rightmost_system, system_eigenvalues

__all__ = ["convergence_rows"]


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
