"""Numerical health of an area-map combination: tolerances and their bit mask."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = [
    "HEALTH_MASKS",
    "HEALTH_MEANINGS",
    "HealthTolerances",
    "exceeded",
    "health_flags",
]


@dataclass(frozen=True)
class HealthTolerances:
    """Limits beyond which a combination's numbers are not to be trusted.

    Parameters
    ----------
    max_residual : float
        Largest :math:`|\\Delta(\\lambda)|` at the polished rightmost roots (1/s²).
    max_mode_disagreement : float
        Largest :math:`|\\alpha_N - \\alpha_{N+\\delta}|` at the sampled points (1/s).
    max_unverified_fraction : float
        Largest share of margin-map points whose rightmost Galerkin eigenvalue was
        spurious and whose reported root the argument-principle count could not
        confirm as the rightmost (:func:`delaystab.spectrum.missed_roots`).
    max_area_disagreement : float
        Largest :math:`|A_{grid}/A_{exact} - 1|` for a non-empty stable set.
    """

    max_residual: float
    max_mode_disagreement: float
    max_unverified_fraction: float
    max_area_disagreement: float


def health_flags(
    ds_like: Mapping[str, np.ndarray], tol: HealthTolerances, resolution: int
) -> np.ndarray:
    """Bit mask of exceeded tolerances: 1 residual, 2 modes, 4 unverified, 8 area."""
    flags = np.zeros(np.shape(ds_like["area"]), dtype=np.int8)
    flags |= np.where(ds_like["max_residual"] > tol.max_residual, 1, 0).astype(np.int8)
    flags |= np.where(
        ds_like["mode_disagreement"] > tol.max_mode_disagreement, 2, 0
    ).astype(np.int8)
    frac = ds_like["unverified_points"] / float(resolution**2)
    flags |= np.where(frac > tol.max_unverified_fraction, 4, 0).astype(np.int8)
    area, grid = ds_like["area"], ds_like["area_grid"]
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(area > 0, np.abs(grid / area - 1.0), 0.0)
    flags |= np.where(rel > tol.max_area_disagreement, 8, 0).astype(np.int8)
    return flags


#: The ``flag_meanings`` of the health bit mask, bit 0 first.
HEALTH_MEANINGS = (
    "polish_residual mode_disagreement unverified_points area_disagreement"
)
#: The ``flag_masks`` of the health bit mask.
HEALTH_MASKS = (1, 2, 4, 8)


def exceeded(mask: int) -> list[str]:
    """The names of the tolerances a health mask says were exceeded."""
    names = HEALTH_MEANINGS.split()
    return [n for b, n in zip(HEALTH_MASKS, names, strict=True) if mask & b]
