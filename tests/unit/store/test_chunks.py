"""The chunk-file layout: what is written is read back, with registry metadata."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from delaystab.store.chunks import (
    ARRAYS,
    CHUNK_FORMAT,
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
