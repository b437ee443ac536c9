"""Crash-safe writing: a file appears complete or not at all."""

from __future__ import annotations

import csv
import os
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from delaystab.store import atomic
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


def _dead_pid() -> int:
    proc = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    return int(proc.stdout)


def test_leftovers_of_a_killed_writer_are_swept(tmp_path):
    target = tmp_path / "out.txt"
    stale = tmp_path / f".out.txt.{atomic._HOST}.{_dead_pid()}.abc123.tmp"
    stale.write_text("left by SIGKILL")
    live = tmp_path / f".out.txt.{atomic._HOST}.{os.getpid()}.def456.tmp"
    live.write_text("a writer that is still running")
    other = tmp_path / ".other.txt.abc.tmp"
    other.write_text("another target's")
    old_foreign = tmp_path / ".out.txt.node7.12345.xyz.tmp"
    old_foreign.write_text("another host, long ago")
    past = time.time() - 2 * atomic.FOREIGN_TMP_AGE
    os.utime(old_foreign, (past, past))
    new_foreign = tmp_path / ".out.txt.node7.12346.xyz.tmp"
    new_foreign.write_text("another host, now")
    with atomic_path(target) as tmp:
        tmp.write_text("x")
    assert not stale.exists() and not old_foreign.exists()
    assert live.exists() and other.exists() and new_foreign.exists()


def test_two_writers_of_one_target_do_not_break_each_other(tmp_path):
    """The cleanup used to remove a live writer's temporary file."""
    target = tmp_path / "out.nc"
    ds = xr.Dataset({"v": ("x", np.arange(4.0))})
    with atomic_path(target) as first:
        write_netcdf(ds + 1, target)  # a second writer runs and finishes meanwhile
        assert first.exists()
        ds.to_netcdf(first, engine="h5netcdf")
    with xr.open_dataset(target, engine="h5netcdf") as back:
        np.testing.assert_array_equal(back.v, ds.v)


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_outputs_get_the_mode_the_umask_gives_a_new_file(tmp_path, umask):
    """Temporaries are private (0600); the finished file must not stay so."""
    old = os.umask(umask)
    try:
        expected = 0o666 & ~umask
        write_csv(tmp_path / "t.csv", ["a"], [[1]])
        write_netcdf(xr.Dataset({"v": ("x", [1.0])}), tmp_path / "d.nc")
        with atomic_path(tmp_path / "raw.bin") as tmp:
            tmp.write_bytes(b"x")
        for name in ("t.csv", "d.nc", "raw.bin"):
            mode = stat.S_IMODE((tmp_path / name).stat().st_mode)
            assert mode == expected, (name, oct(mode), oct(expected))
        assert atomic.current_umask() == umask
    finally:
        os.umask(old)


@pytest.mark.parametrize("bad", ["", ".", "sub"])
def test_a_target_that_is_not_a_file_is_refused(tmp_path, bad):
    (tmp_path / "sub").mkdir()
    with (
        pytest.raises((ValueError, IsADirectoryError)),
        atomic_path(tmp_path / bad if bad else ""),
    ):
        pass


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


def test_sigterm_mid_write_leaves_no_temporary(tmp_path):
    """Snakemake stops a job with SIGTERM: the hidden temporary must go with it."""
    code = """
import sys, time
from pathlib import Path
from delaystab.store.atomic import atomic_path, exit_on_sigterm
target = Path(sys.argv[1])
with exit_on_sigterm(), atomic_path(target) as tmp:
    tmp.write_text("partial")
    print("writing", flush=True)
    time.sleep(30)
"""
    target = tmp_path / "out.txt"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(target)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "writing"
    assert len(list(tmp_path.glob(".out.txt.*.tmp"))) == 1
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=20) == 128 + signal.SIGTERM
    proc.stdout.close()
    assert list(tmp_path.iterdir()) == []
