"""The documented readers of per-combination results."""

from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest
import shapely

from delaystab.geometry.outline import region_outline
from delaystab.geometry.regions import exoskeleton_region
from delaystab.store.chunks import read_chunk
from delaystab.store.integrity import (
    DamagedFileError,
    StaleResultError,
    content_sha256,
    file_sha256,
    problem,
    quarantine,
)
from delaystab.store.readers import (
    find_combination,
    locate,
    open_boundary,
    open_margin_map,
    open_outline,
)

from ..conftest import write_small_chunks


def test_find_combination_and_locate(small_results):
    path, i = find_combination(small_results, "P0", 0.2, 0.1)
    assert path.name == "chunk_0001.h5" and i == 0
    path, i = find_combination(small_results, "P2", 0.15, 0.1)
    assert path.name == "chunk_0000.h5" and i == 1
    files = sorted((small_results / "area_map" / "P0").glob("*.h5"))
    assert locate(files, 0.2 + 1e-10, 0.1) == (files[1], 0)
    with pytest.raises(KeyError, match=r"tau_b=0\.3"):
        find_combination(small_results, "P0", 0.3, 0.1)
    with pytest.raises(KeyError, match="'P7' is not in the current results"):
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


@pytest.fixture
def results_copy(small_results, tmp_path):
    root = tmp_path / "results"
    shutil.copytree(small_results, root)
    return root


def test_leftovers_of_an_earlier_configuration_are_never_returned(results_copy):
    """A gain set the aggregate did not index, or a chunk it did not index, is an
    error, even though its files are in the folder."""
    leftover = results_copy / "area_map" / "P9"
    shutil.copytree(results_copy / "area_map" / "P0", leftover)
    with pytest.raises(StaleResultError, match="'P9' is not in the current results"):
        open_margin_map(results_copy, "P9", 0.2, 0.1)
    # a chunk of P0 left from a larger earlier study (other delays)
    extra = results_copy / "area_map" / "P0" / "chunk_0007.h5"
    write_small_chunks(results_copy / "old", "P0", [[(0.25, 0.1)]])
    shutil.copy(results_copy / "old" / "area_map" / "P0" / "chunk_0000.h5", extra)
    with pytest.raises(KeyError, match=r"tau_b=0\.25"):
        open_margin_map(results_copy, "P0", 0.25, 0.1)


def test_a_chunk_changed_after_the_aggregate_is_stale(results_copy):
    """The old map used to be returned after the gains changed under it."""
    path = results_copy / "area_map" / "P0" / "chunk_0001.h5"
    with h5py.File(path, "a") as f:
        f["spectral_abscissa"][0, 0, 0] = 42.0
    with pytest.raises(StaleResultError, match=r"is not the file .*areas\.nc was made"):
        open_margin_map(results_copy, "P0", 0.2, 0.1)
    path.unlink()
    with pytest.raises(KeyError, match=r"tau_e=0\.1"):
        open_margin_map(results_copy, "P0", 0.2, 0.1)


def test_the_index_fingerprints_content_not_write_time(results_copy):
    """A chunk rewritten with the same numbers (another run, a SLURM job) keeps the
    index valid: the SLURM and the local run used to write different areas.nc."""
    path = results_copy / "area_map" / "P0" / "chunk_0001.h5"
    before_file, before = file_sha256(path), content_sha256(path)
    with h5py.File(path, "a") as f:
        f.attrs["history"] = "2031-01-01T00:00:00+00:00 delaystab: area map P0 chunk 1"
    assert file_sha256(path) != before_file
    assert content_sha256(path) == before
    assert open_margin_map(results_copy, "P0", 0.2, 0.1).shape == (11, 11)
    for change in ("attribute", "data"):
        with h5py.File(path, "a") as f:
            if change == "attribute":
                f.attrs["gains"] = "P9"
            else:
                f.attrs["gains"] = "P0"
                f["spectral_abscissa"][0, 0, 0] += 1e-15
        assert content_sha256(path) != before, change


def test_without_areas_nc_the_reader_says_what_to_run(results_copy):
    (results_copy / "areas.nc").unlink()
    with pytest.raises(FileNotFoundError, match=r"snakemake -j2 results/areas\.nc"):
        open_margin_map(results_copy, "P0", 0.2, 0.1)


@pytest.mark.parametrize("damage", ["truncate", "garbage", "unfinished"])
def test_a_damaged_file_is_named_with_how_to_rebuild_it(results_copy, damage):
    path = results_copy / "area_map" / "P0" / "chunk_0001.h5"
    _damage(path, damage)
    with pytest.raises(DamagedFileError) as err:
        read_chunk(path)
    assert (
        str(path) in str(err.value) and "rerun" in str(err.value)
    ) or "again" in str(err.value)
    areas = results_copy / "areas.nc"
    _damage(areas, damage if damage != "unfinished" else "truncate")
    with pytest.raises(DamagedFileError, match=r"areas\.nc: damaged"):
        open_margin_map(results_copy, "P0", 0.2, 0.1)


def _damage(path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif how == "garbage":
        path.write_bytes(b"not an HDF5 file" * 100)
    else:
        with h5py.File(path, "a") as f:
            del f.attrs["complete"]


def test_quarantine_sets_damaged_files_aside(results_copy):
    good = results_copy / "area_map" / "P2" / "chunk_0000.h5"
    bad = results_copy / "area_map" / "P2" / "chunk_0001.h5"
    _damage(bad, "truncate")
    moved = quarantine([good, bad, results_copy / "missing.h5"])
    assert [p.name for p, _ in moved] == ["chunk_0001.h5.damaged"]
    assert "HDF5 cannot read it" in moved[0][1]
    assert good.exists() and not bad.exists()
    assert problem(good) is None


def test_a_changed_value_is_refused_by_the_readers(results_copy):
    """Changed bytes in the stored margin map: the Fletcher-32 sum catches them
    when the reader checks the file against its index."""
    from ...tools.damage import flip_data_byte

    path, _ = find_combination(results_copy, "P0", 0.2, 0.1)
    open_margin_map(results_copy, "P0", 0.2, 0.1)
    flip_data_byte(path, "spectral_abscissa", at=11)
    with pytest.raises(DamagedFileError, match="damaged chunk file"):
        open_margin_map(results_copy, "P0", 0.2, 0.1)
