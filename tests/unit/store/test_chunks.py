"""The chunk-file layout: what is written is read back, with registry metadata."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from delaystab.store.chunks import (
    ARRAYS,
    CHUNK_FORMAT,
    DESIGN,
    SCALARS,
    read_chunk,
    write_chunk,
)
from delaystab.store.registry import VARIABLES


def _fields(n: int, m: int = 4) -> dict:
    rng = np.random.default_rng(1)
    f = {name: rng.normal(size=n) for name in SCALARS}
    f["empty"] = np.array([True, False][:n] * n)[:n]
    f["flagged_points"] = np.arange(n)
    f.update({name: rng.normal(size=(n, m)) for name in ARRAYS})
    f["spectral_abscissa"] = rng.normal(size=(n, m, m))
    f["frequency"] = rng.normal(size=(n, m, m))
    return f


def test_round_trip_with_metadata(tmp_path):
    fields = _fields(2)
    lines = {
        "boundary": [np.array([[0.0, 1.0], [np.nan, np.nan]]), np.zeros((0, 2))],
        "outline": [np.ones((3, 2)), np.zeros((0, 2))],
    }
    path = tmp_path / "chunk_0000.h5"
    write_chunk(path, fields, lines, {"gains": "P0", "chunk": 0})
    back = read_chunk(path)
    for name in (*SCALARS, *ARRAYS):
        np.testing.assert_array_equal(back[name], fields[name])
    for group in lines:
        assert len(back[group]) == 2
        np.testing.assert_array_equal(back[group][0], lines[group][0])
    assert back["attrs"]["gains"] == "P0"
    assert back["attrs"]["chunk_format"] == CHUNK_FORMAT
    with h5py.File(path) as f:
        for name in (*SCALARS, *ARRAYS):
            assert dict(f[name].attrs) == VARIABLES[name].attrs


def test_a_missing_field_fails_and_leaves_no_file(tmp_path):
    fields = _fields(1)
    del fields["area"]
    path = tmp_path / "chunk_0000.h5"
    with pytest.raises(KeyError):
        write_chunk(path, fields, {"boundary": [], "outline": []}, {})
    assert not list(tmp_path.iterdir())


def _design_fields(n=2, with_design=False):
    f = {name: np.arange(n, dtype=float) for name in SCALARS}
    f.update({name: np.ones((n, 3)) for name in ARRAYS})
    f["spectral_abscissa"] = np.ones((n, 3, 3))
    if with_design:
        f.update({name: np.full(n, 0.5) for name in DESIGN})
        f["kind"] = np.array(["triple real root", "real root + complex pair"])
    return f


def test_design_fields_are_added_and_read_back(tmp_path):
    lines = {"boundary": [np.zeros((2, 2))] * 2, "outline": [np.zeros((2, 2))] * 2}
    old, new = tmp_path / "old.h5", tmp_path / "new.h5"
    write_chunk(old, _design_fields(), lines, {"gains": "P0"})
    write_chunk(new, _design_fields(with_design=True), lines, {"gains": "P0"})
    with h5py.File(old) as a, h5py.File(new) as b:
        assert set(b) - set(a) == set(DESIGN)
        for name in a:
            if isinstance(a[name], h5py.Dataset):
                assert a[name][()].tobytes() == b[name][()].tobytes(), name
        assert b["alpha_opt"].attrs["units"] == "s-1"
    back = read_chunk(new)
    assert list(back["kind"]) == ["triple real root", "real root + complex pair"]
    assert "kind" not in read_chunk(old)


def test_reading_some_fields_reads_only_those(tmp_path):
    lines = {"boundary": [np.zeros((2, 2))] * 2, "outline": [np.zeros((2, 2))] * 2}
    path = tmp_path / "c.h5"
    write_chunk(path, _design_fields(with_design=True), lines, {"gains": "P0"})
    whole = read_chunk(path)
    some = read_chunk(path, fields=("tau_e", "kind", "outline"))
    assert set(some) == {"tau_e", "kind", "outline", "attrs"}
    np.testing.assert_array_equal(some["tau_e"], whole["tau_e"])
    assert list(some["kind"]) == list(whole["kind"])
    assert len(some["outline"]) == 2
    assert some["attrs"] == whole["attrs"]
    with pytest.raises(ValueError, match=r"no such chunk field.*bogus"):
        read_chunk(path, fields=("area", "bogus"))


def test_the_layout_is_the_typed_records_and_every_field_is_registered():
    """One definition: the file's datasets are the fields of the records, in the
    order of the files written so far, each with the registry's metadata."""
    from dataclasses import fields

    from delaystab.store.chunks import DESIGN_NUMERIC, ChunkRecord, DesignRecord
    from delaystab.store.registry import VARIABLES
    from delaystab.study.areamap import ComboResult

    assert SCALARS == (
        "tau_b",
        "tau_e",
        "area",
        "area_error",
        "area_grid",
        "empty",
        "max_residual",
        "mode_disagreement",
        "flagged_points",
        "unverified_points",
    )
    assert ARRAYS == ("Kpe", "Kde", "spectral_abscissa", "frequency")
    assert DESIGN == (
        "Kpe_opt",
        "Kde_opt",
        "alpha_opt",
        "kind",
        "verified",
        "verified_margin",
        "equations_residual",
        "tau_e_lower",
        "tau_e_upper",
        "tau_b_lower",
        "tau_b_upper",
        "gain_lower",
        "gain_upper",
    )
    assert set(DESIGN) - set(DESIGN_NUMERIC) == {"kind"}
    assert {f.name for f in fields(ChunkRecord)} == {*SCALARS, *ARRAYS}
    assert {f.name for f in fields(DesignRecord)} == set(DESIGN)
    for name in (*SCALARS, *ARRAYS, *DESIGN):
        assert VARIABLES[name].long_name and VARIABLES[name].units
    assert issubclass(ComboResult, ChunkRecord)
