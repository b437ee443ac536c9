"""Damage of any kind is detected: changed data bytes, garbage metadata, scalars.

Every test damages a file the project's writers wrote, at the bytes HDF5 reports
for one dataset (``dset.id.get_offset()``), and checks that :func:`problem` names
it, the readers refuse it and a dry-run quarantine leaves it where it is.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import xarray as xr

from delaystab.store.atomic import write_netcdf
from delaystab.store.chunks import read_chunk, write_chunk
from delaystab.store.integrity import (
    VALUE_DIGEST,
    DamagedFileError,
    problem,
    quarantine,
)
from delaystab.store.netcdf import Fields, write_fields
from delaystab.store.provenance import provenance_attrs

from ...tools.damage import flip_data_byte, garble_header


def _chunk(path, n: int = 3) -> dict:
    rng = np.random.default_rng(7)
    fields = {
        "tau_b": np.linspace(0.1, 0.2, n),
        "tau_e": np.full(n, 0.1),
        "area": rng.uniform(1e6, 1e7, n),
        "area_error": np.zeros(n),
        "area_grid": rng.uniform(1e6, 1e7, n),
        "empty": np.zeros(n, bool),
        "max_residual": np.zeros(n),
        "mode_disagreement": np.zeros(n),
        "flagged_points": np.zeros(n, int),
        "unverified_points": np.zeros(n, int),
        "Kpe": np.tile(np.linspace(0, 1, 4), (n, 1)),
        "Kde": np.tile(np.linspace(0, 1, 5), (n, 1)),
        "spectral_abscissa": rng.normal(size=(n, 4, 5)),
        "frequency": rng.normal(size=(n, 4, 5)),
        "kind": np.array(["simple"] * n),
    }
    lines = [np.zeros((0, 2))] + [rng.normal(size=(4, 2))] * (n - 1)
    write_chunk(path, fields, {"boundary": lines, "outline": lines}, {"gains": "P0"})
    return fields


def test_every_chunk_dataset_carries_a_checksum(tmp_path):
    path = tmp_path / "chunk_0000.h5"
    _chunk(path)
    with h5py.File(path, "r") as f:
        names: list[str] = []
        f.visit(names.append)
        datasets = [f[n] for n in names if isinstance(f[n], h5py.Dataset)]
        assert len(datasets) == 15 + 2 * 3
        for d in datasets:
            assert d.fletcher32 or VALUE_DIGEST in d.attrs, d.name
        assert not f["kind"].fletcher32 and VALUE_DIGEST in f["kind"].attrs


def test_the_values_are_unchanged_by_the_checksums(tmp_path):
    path = tmp_path / "chunk_0000.h5"
    fields = _chunk(path)
    back = read_chunk(path)
    for name, value in fields.items():
        if name == "kind":
            assert list(back[name]) == list(value)
        else:
            assert np.array_equal(back[name], value), name


@pytest.mark.parametrize("name", ["area", "spectral_abscissa", "boundary/001"])
def test_a_changed_byte_of_a_chunk_dataset_is_damage(tmp_path, name):
    """The issue's case: the ``area`` values of a chunk changed on disk went into
    the aggregate unnoticed (the check opened the file, it read no values)."""
    path = tmp_path / "chunk_0000.h5"
    _chunk(path)
    assert problem(path) is None
    flip_data_byte(path, name, at=3)
    why = problem(path)
    assert why is not None and f"the data of {name!r} cannot be read" in why, why
    with pytest.raises(DamagedFileError, match="damaged chunk file"):
        read_chunk(path)


def test_a_changed_string_dataset_is_damage(tmp_path):
    path = tmp_path / "chunk_0000.h5"
    _chunk(path)
    with h5py.File(path, "r+") as f:  # rewritten in place: the digest stays
        f["kind"][0] = "double"
    assert "does not match its stored digest" in problem(path)


def test_garbage_in_the_metadata_is_damage_whatever_the_exception(tmp_path):
    """The issue's case: garbage written into the header of a result raised
    RuntimeError (incorrect metadata checksum) from the check, which caught
    OSError only, and stopped every snakemake command."""
    path = tmp_path / "fig4.nc"
    ds = xr.Dataset(
        {"theta": (("time",), np.linspace(0, 1, 50))},
        coords={"time": np.arange(50.0)},
        attrs=provenance_attrs(what="test"),
    )
    write_netcdf(ds, path)
    assert problem(path) is None
    garble_header(path, "theta")
    why = problem(path)
    assert why is not None and "RuntimeError" in why and "checksum" in why, why


def test_netcdf_writers_checksum_every_variable(tmp_path):
    ds = xr.Dataset(
        {
            "a": (("x",), np.arange(5.0)),
            "s": ((), 3.5),
            "names": (("x",), np.array(list("abcde"))),
        },
        coords={"x": np.arange(5)},
        attrs=provenance_attrs(what="test"),
    )
    path = tmp_path / "a.nc"
    write_netcdf(ds, path)
    with h5py.File(path, "r") as f:
        assert f["a"].fletcher32 and f["x"].fletcher32
        assert VALUE_DIGEST in f["s"].attrs and VALUE_DIGEST in f["names"].attrs
    assert problem(path) is None
    with xr.open_dataset(path, engine="h5netcdf") as back:
        assert float(back.s) == 3.5 and list(back.names.values) == list("abcde")
    flip_data_byte(path, "a")
    assert problem(path) is not None
    with (
        xr.open_dataset(path, engine="h5netcdf") as back,
        pytest.raises(OSError, match="filter returned failure"),
    ):
        back.a.values  # noqa: B018 - xarray reads it here and raises
    fields = Fields(
        {"v": (("x",), np.arange(4.0), {}), "c": ((), np.float64(2.0), {})},
        {"x": ("x", np.arange(4), {})},
        provenance_attrs(what="test"),
    )
    path = tmp_path / "b.nc"
    write_fields(fields, path)
    assert problem(path) is None
    with h5py.File(path, "r+") as f:
        f["c"][()] = 3.0
    assert "does not match its stored digest" in problem(path)


def test_a_dry_run_quarantine_renames_nothing(tmp_path):
    good, bad = tmp_path / "chunk_0000.h5", tmp_path / "chunk_0001.h5"
    _chunk(good)
    _chunk(bad)
    flip_data_byte(bad, "area")
    before = bad.read_bytes()
    (target, why), *rest = quarantine([good, bad], dry_run=True)
    assert not rest and target == tmp_path / "chunk_0001.h5.damaged" and why
    assert bad.read_bytes() == before and not target.exists()
    assert quarantine([good, bad]) == [(target, why)]
    assert target.exists() and not bad.exists() and good.exists()
