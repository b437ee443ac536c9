"""The documented readers of per-combination results."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import shapely

from delaystab.geometry.outline import region_outline
from delaystab.geometry.regions import exoskeleton_region
from delaystab.store.readers import (
    find_combination,
    locate,
    open_boundary,
    open_margin_map,
    open_outline,
)


def test_find_combination_and_locate(small_results):
    path, i = find_combination(small_results, "P0", 0.2, 0.1)
    assert path.name == "chunk_0001.h5" and i == 0
    path, i = find_combination(small_results, "P2", 0.15, 0.1)
    assert path.name == "chunk_0000.h5" and i == 1
    files = sorted((small_results / "area_map" / "P0").glob("*.h5"))
    assert locate(files, 0.2 + 1e-10, 0.1) == (files[1], 0)
    with pytest.raises(KeyError, match=r"tau_b=0\.3"):
        find_combination(small_results, "P0", 0.3, 0.1)
    with pytest.raises(FileNotFoundError, match="'P7'"):
        find_combination(small_results, "P7", 0.2, 0.1)


def test_margin_map_boundary_and_outline_match_the_exact_region(small_results):
    region = exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    da = open_margin_map(small_results, "P0", 0.2, 0.1)
    assert da.dims == ("Kpe", "Kde") and da.shape == (11, 11)
    assert da.attrs["area"] == region.area
    assert da.attrs["gains"] == "P0" and da.attrs["tau_e"] == 0.1
    # the map's window is the region's box padded by 4 % (clipped at 0)
    assert float(da.Kpe[-1]) == pytest.approx(region.bbox[1] * 1.04)
    outline = open_outline(small_results, "P0", 0.2, 0.1)
    np.testing.assert_allclose(
        np.abs(shapely.Polygon(outline[:-1]).area), region.polygons.area, rtol=1e-12
    )
    assert len(outline) == len(region_outline(region))
    curve = open_boundary(small_results, "P0", 0.2, 0.1)
    assert curve.shape[1] == 2 and np.isnan(curve).any()


def test_a_file_of_the_old_layout_says_how_to_rebuild_it(small_results, tmp_path):
    import shutil

    old = tmp_path / "results"
    shutil.copytree(small_results, old)
    path = old / "area_map" / "P0" / "chunk_0001.h5"
    with h5py.File(path, "a") as f:
        del f["outline"]
    with pytest.raises(KeyError, match="delete it and rerun"):
        open_outline(old, "P0", 0.2, 0.1)
