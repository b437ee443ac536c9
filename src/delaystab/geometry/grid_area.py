"""The area of a stable set from values on a grid (the cross-check of the exact one)."""

from __future__ import annotations

import itertools

import contourpy
import numpy as np

__all__ = ["grid_area"]


def grid_area(x, y, margin, level: float = 0.0) -> float:
    """Area of :math:`\\{(x, y): m(x, y) < \\text{level}\\}` from values on a grid.

    The level set is located by linear interpolation along the cell edges
    (marching squares, via contourpy's filled contours), so the area has sub-cell
    accuracy (:math:`O(h^2)` for a smooth boundary) instead of the :math:`O(h)` of
    counting cells. Regions that reach the grid's edges are closed along them.

    Parameters
    ----------
    x, y : 1-D array
        Strictly increasing grid axes.
    margin : 2-D array, shape (len(x), len(y))
        Values on the grid, e.g. the spectral abscissa; NaN counts as not below the
        level.
    level : float
        The threshold.

    Returns
    -------
    float
        The area in units of x times units of y.
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    z = np.asarray(margin, float)
    if x.ndim != 1 or y.ndim != 1 or z.shape != (x.size, y.size):
        raise ValueError(
            f"margin must have shape (len(x), len(y)) = ({x.size}, {y.size}), "
            f"got {z.shape}"
        )
    if x.size < 2 or y.size < 2:
        raise ValueError("need at least 2 grid points per axis")
    if np.any(np.diff(x) <= 0) or np.any(np.diff(y) <= 0):
        raise ValueError("x and y must be strictly increasing")
    z = np.where(np.isnan(z), np.inf, z)
    # finite stand-in for +inf so that interpolation stays well defined
    finite = z[np.isfinite(z)]
    big = (abs(level) + (np.abs(finite).max() if finite.size else 1.0)) * 10 + 1
    z = np.clip(z, -big, big)
    gen = contourpy.contour_generator(
        x, y, z.T, fill_type=contourpy.FillType.OuterOffset
    )
    lower = min(float(z.min()), level) - 1.0
    if float(z.min()) >= level:
        return 0.0
    polys, offsets = gen.filled(lower, level)
    total = 0.0
    # shoelace over every ring: outer rings run anticlockwise, holes clockwise
    for pts, offs in zip(polys, offsets, strict=True):
        for a, b in itertools.pairwise(offs):
            rx, ry = pts[a:b, 0], pts[a:b, 1]
            total += 0.5 * float(
                np.dot(rx, np.roll(ry, -1)) - np.dot(np.roll(rx, -1), ry)
            )
    return abs(total)
