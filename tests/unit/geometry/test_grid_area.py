"""Grid areas of level sets (marching squares): sub-cell accuracy, edges, NaN."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.grid_area import grid_area


def test_grid_area_is_sub_cell_accurate():
    x = np.linspace(-2, 2, 201)
    y = np.linspace(-2, 2, 161)
    X, Y = np.meshgrid(x, y, indexing="ij")
    r = np.hypot(X, Y)
    disk = grid_area(x, y, r - 1.0)
    assert disk == pytest.approx(np.pi, rel=2e-4)
    # counting cells would be off by O(h) ~ 1e-2
    annulus = grid_area(x, y, np.abs(r - 1.2) - 0.5)
    assert annulus == pytest.approx(np.pi * (1.7**2 - 0.7**2), rel=2e-4)


def test_grid_area_edges_levels_and_nan():
    x = np.linspace(0, 3, 121)
    y = np.linspace(0, 1, 41)
    X, Y = np.meshgrid(x, y, indexing="ij")
    # half disk cut by the grid's lower edge
    half = grid_area(x, y, (X - 1) ** 2 + Y**2 - 0.25)
    assert half == pytest.approx(np.pi * 0.25 / 2, rel=3e-3)
    assert grid_area(x, y, X) == pytest.approx(0.0)  # x < 0 nowhere
    assert grid_area(x, y, X, level=1.5) == pytest.approx(1.5)
    assert grid_area(x, y, -np.ones_like(X)) == pytest.approx(3.0)
    assert grid_area(x, y, np.ones_like(X)) == 0.0
    m = X - 1.5
    m[X > 2.5] = np.nan  # NaN counts as not stable
    assert grid_area(x, y, m) == pytest.approx(1.5)
    with pytest.raises(ValueError, match="shape"):
        grid_area(x, y, X.T)
    with pytest.raises(ValueError, match="increasing"):
        grid_area(x[::-1], y, X)


# --------------------------------------------------------------------- CLI
