"""Polylines and boxes of a stable region, for maps, files and figures."""

from __future__ import annotations

import numpy as np
from shapely.geometry.polygon import orient

from .regions import StableRegion

__all__ = ["boundary_polyline", "padded_window", "region_outline"]


def padded_window(
    bbox, frac: float = 0.04, nonnegative: bool = True
) -> tuple[float, float, float, float]:
    """A box ``frac`` larger than ``bbox`` on each side, clipped to gains >= 0."""
    x0, x1, y0, y1 = bbox
    px, py = frac * (x1 - x0), frac * (y1 - y0)
    x0, x1, y0, y1 = x0 - px, x1 + px, y0 - py, y1 + py
    if nonnegative:
        x0, y0 = max(x0, 0.0), max(y0, 0.0)
    return x0, x1, y0, y1


def boundary_polyline(region: StableRegion) -> np.ndarray:
    """Every boundary branch of a region and its ω = 0 line, (m, 2), NaN-separated.

    In the region's user units; the line spans the region's frame.
    """
    curves = region.curves
    parts = []
    for xy in curves.branches:
        parts += [np.asarray(xy, float), np.full((1, 2), np.nan)]
    x0, x1, y0, y1 = region.frame
    if x0 <= curves.line_x <= x1:
        parts += [
            np.array([[curves.line_x, y0], [curves.line_x, y1]]),
            np.full((1, 2), np.nan),
        ]
    return np.concatenate(parts) if parts else np.zeros((0, 2))


def region_outline(region: StableRegion, *, oriented: bool = False) -> np.ndarray:
    """Outline of the stable set (every polygon ring), (m, 2), NaN-separated.

    With ``oriented``, outer rings run anticlockwise and holes clockwise, so that a
    non-zero winding fill of the rings fills exactly the stable set.
    """
    if region.empty:
        return np.zeros((0, 2))
    parts = []
    for poly in getattr(region.polygons, "geoms", [region.polygons]):
        if oriented:
            poly = orient(poly, 1.0)
        for ring in (poly.exterior, *poly.interiors):
            parts += [np.asarray(ring.coords, float), np.full((1, 2), np.nan)]
    return np.concatenate(parts)
