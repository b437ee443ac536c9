"""Convergence of the Galerkin approximation (the paper's Fig. 3a)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..model.dde import LinearDDE
from .characteristic import characteristic
from .galerkin import galerkin_eigenvalues

__all__ = ["galerkin_error"]


def galerkin_error(dde: LinearDDE, modes: Sequence[int] = range(2, 21)) -> np.ndarray:
    """Residual :math:`|\\Delta(\\lambda_N)|` of the rightmost Galerkin eigenvalue.

    Parameters
    ----------
    dde : LinearDDE
        One equation or a batch.
    modes : sequence of int
        The Galerkin orders N to try.

    Returns
    -------
    ndarray, shape ``(len(modes),) + dde.shape``
        :math:`|\\Delta(\\lambda_N)|` with :math:`\\lambda_N` the eigenvalue of largest
        real part of the order-N Galerkin matrix (no polishing).
    """
    out = []
    for n in modes:
        lam = galerkin_eigenvalues(dde, n)[..., 0]
        out.append(np.abs(characteristic(dde, lam)))
    return np.asarray(out)
