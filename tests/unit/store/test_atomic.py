"""Crash-safe writing: a file appears complete or not at all."""

from __future__ import annotations

import csv
import os

import numpy as np
import pytest
import xarray as xr

from delaystab.store.atomic import atomic_path, write_csv, write_netcdf


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_a_successful_write_replaces_the_file(tmp_path):
    target = tmp_path / "sub" / "out.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp != target
        tmp.write_text("new")
        assert not target.exists()
    assert target.read_text() == "new"
    assert sorted(p.name for p in target.parent.iterdir()) == ["out.txt"]


def test_leftovers_of_a_killed_writer_are_swept(tmp_path):
    target = tmp_path / "out.txt"
    stale = tmp_path / ".out.txt.abc123.tmp"
    stale.write_text("left by SIGKILL")
    other = tmp_path / ".other.txt.abc.tmp"
    other.write_text("another target's")
    with atomic_path(target) as tmp:
        tmp.write_text("x")
    assert not stale.exists()
    assert other.exists()


def test_write_csv_round_trip(tmp_path):
    path = tmp_path / "t.csv"
    write_csv(path, ["a", "b"], [[1, "x"], [2.5, "y, z"]])
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows == [["a", "b"], ["1", "x"], ["2.5", "y, z"]]


def test_write_netcdf_round_trip(tmp_path):
    ds = xr.Dataset({"v": ("x", np.arange(3.0), {"units": "s"})})
    path = tmp_path / "d.nc"
    write_netcdf(ds, path)
    with xr.open_dataset(path, engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]
