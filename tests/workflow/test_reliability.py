"""Bad configs, interruption and resume, determinism, incremental reruns."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

from delaystab.workflow.config import ConfigError, validate_config

from ..bad_inputs import BAD_CONFIGS
from ..tools.damage import flip_data_byte, garble_header
from .conftest import SNAKEMAKE, TINY, copy_workflow, planned_rules, snakemake

pytestmark = pytest.mark.workflow


@pytest.mark.parametrize(
    ("what", "overlay", "key"), BAD_CONFIGS, ids=[b[0] for b in BAD_CONFIGS]
)
def test_bad_config_fails_before_any_job_naming_the_key(tmp_path, what, overlay, key):
    wd = copy_workflow(tmp_path / "repo")
    bad = tmp_path / "bad.yaml"
    bad.write_text(overlay)
    out = snakemake(wd, "-n", "--configfile", str(bad), check=False, timeout=120)
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert f"config key '{key}'" in text, text[-2000:]
    assert not (wd / "results").exists()


def _config(*overlays: Path) -> dict:
    """config/config.yaml with overlays merged key by key, as Snakemake does."""
    import yaml
    from snakemake.utils import update_config

    from .conftest import ROOT

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for path in overlays:
        update_config(config, yaml.safe_load(path.read_text()))
    return config


def test_the_default_and_tiny_configs_are_accepted_as_they_are():
    default = _config()
    validate_config(default)
    assert default["area_map"]["gains"] == ["P0", "P1", "P2", "P3"]
    tiny = _config(TINY)
    validate_config(tiny)
    # the tiny overlay's own values survive validation, defaults fill the rest
    assert tiny["area_map"]["gains"] == ["P0", "P2"]
    assert tiny["area_map"]["resolution"] == 31
    assert tiny["tau_e_max"]["tau_b"] == [0.2]
    assert tiny["tau_e_max"]["scan_points"] == 100
    bad = _config(TINY)
    bad["area_map"]["chunk_size"] = 0
    with pytest.raises(ConfigError, match=r"area_map\.chunk_size"):
        validate_config(bad)


def _maps(wd: Path) -> dict[str, np.ndarray]:
    out = {}
    for path in sorted((wd / "results" / "area_map").glob("*/chunk_*.h5")):
        with h5py.File(path, "r") as f:
            for key in ("spectral_abscissa", "area", "area_grid", "frequency"):
                out[f"{path.parent.name}/{path.name}/{key}"] = f[key][()]
    with xr.open_dataset(wd / "results" / "areas.nc", engine="h5netcdf") as ds:
        for key in ("area", "area_grid", "log10_area", "health"):
            out[f"areas/{key}"] = ds[key].values
    return out


def _assert_identical(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory) -> Path:
    wd = copy_workflow(tmp_path_factory.mktemp("serial") / "repo")
    snakemake(wd, "-j1", "results/areas.nc", "--configfile", str(TINY))
    return wd


def test_j1_and_j2_agree_bit_for_bit(serial_run, tiny_run):
    _assert_identical(_maps(serial_run), _maps(tiny_run))


def test_sigkill_midway_then_resume_is_bit_identical(tmp_path, serial_run):
    wd = copy_workflow(tmp_path / "repo")
    cmd = [*SNAKEMAKE, "-j1", "results/areas.nc", "--configfile", str(TINY)]
    proc = subprocess.Popen(
        cmd,
        cwd=wd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    chunks = wd / "results" / "area_map"
    logs = wd / "logs" / "area_map"
    deadline = time.monotonic() + 300
    killed_while_running = False
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            done = list(chunks.glob("*/chunk_*.h5"))
            started = list(logs.glob("*/chunk_*.log"))
            if done and len(started) > len(done):
                os.killpg(proc.pid, signal.SIGKILL)
                killed_while_running = True
                break
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert killed_while_running, "the run ended before it could be killed"
    # whatever is on disk is complete: every chunk file opens
    for path in chunks.glob("*/chunk_*.h5"):
        with h5py.File(path, "r") as f:
            assert "spectral_abscissa" in f
    assert not (wd / "results" / "areas.nc").exists()
    # the documented resume: unlock, then the same command again
    snakemake(wd, "--unlock", "--configfile", str(TINY))
    snakemake(
        wd, "-j1", "results/areas.nc", "--configfile", str(TINY), "--rerun-incomplete"
    )
    assert not list((wd / "results").rglob(".*.tmp"))
    _assert_identical(_maps(wd), _maps(serial_run))


def test_adding_a_gain_set_runs_only_the_new_chunks(tiny_run, tmp_path):
    added = tmp_path / "added.yaml"
    added.write_text(
        TINY.read_text().replace("gains: [P0, P2]", "gains: [P0, P2, P5]")
        + "\nreflex_gains:\n  P5: [2.4, 0.8]\n"
    )
    out = snakemake(tiny_run, "-n", "--configfile", str(added))
    jobs = [
        line.strip()
        for line in (out.stdout + out.stderr).splitlines()
        if "wildcards:" in line and "chunk=" in line
    ]
    assert jobs and all("gains=P5" in j for j in jobs), jobs


def test_health_tolerances_are_enforced_with_a_warning(tiny_run, tmp_path):
    import shutil

    wd = tmp_path / "repo"
    shutil.copytree(tiny_run, wd, symlinks=True)
    strict = tmp_path / "strict.yaml"
    strict.write_text("health:\n  max_area_disagreement: 0.0\n")
    out = snakemake(
        wd, "-j1", "results/areas.nc", "--configfile", str(TINY), str(strict)
    )
    text = out.stdout + out.stderr
    assert "WARNING numerical health: gains=P0 tau_b=0.15 tau_e=0.06" in text
    with xr.open_dataset(wd / "results" / "areas.nc", engine="h5netcdf") as ds:
        nonempty = ds.area.values > 0
        assert np.all(ds.health.values[nonempty] & 8)
        assert np.all(ds.health.values[~nonempty] == 0)
    rows = (wd / "results" / "tables" / "health.csv").read_text().splitlines()
    assert len(rows) == 1 + int(nonempty.sum())
    # only the aggregate reran: the chunk files are untouched
    assert "area_map_chunk" not in text


@pytest.fixture
def tiny_copy(tiny_run, tmp_path) -> Path:
    import shutil

    wd = tmp_path / "repo"
    shutil.copytree(tiny_run, wd, symlinks=True)
    return wd


def test_outputs_are_readable_by_the_group_and_others(tiny_run):
    """With umask 022 every output used to be -rw------- (the temporary's mode)."""
    import stat

    files = [p for p in (tiny_run / "results").rglob("*") if p.is_file()]
    assert len(files) > 30
    for path in files:
        mode = stat.S_IMODE(path.stat().st_mode)
        assert mode == 0o666 & ~0o022, (path, oct(mode))


def test_a_deleted_chunk_is_rebuilt_and_the_aggregate_remade(tiny_copy):
    chunk = tiny_copy / "results" / "area_map" / "P2" / "chunk_0001.h5"
    before = _maps(tiny_copy)
    chunk.unlink()
    out = snakemake(tiny_copy, "-n", "--configfile", str(TINY))
    planned = planned_rules(out.stdout)
    assert planned["area_map_chunk"] == 1 and planned["aggregate_areas"] == 1
    assert "figure_7" in planned
    snakemake(tiny_copy, "-j2", "--configfile", str(TINY))
    _assert_identical(_maps(tiny_copy), before)


@pytest.mark.parametrize("damage", ["truncate", "garbage"])
def test_a_damaged_chunk_is_set_aside_and_rebuilt(tiny_copy, damage):
    chunk = tiny_copy / "results" / "area_map" / "P0" / "chunk_0000.h5"
    before = _maps(tiny_copy)
    data = chunk.read_bytes()
    chunk.write_bytes(data[: len(data) // 3] if damage == "truncate" else b"x" * 999)
    out = snakemake(tiny_copy, "-j2", "--configfile", str(TINY))
    text = out.stdout + out.stderr
    assert "chunk_0000.h5 is damaged" in text and "it will be rebuilt" in text
    assert (chunk.parent / "chunk_0000.h5.damaged").exists()
    _assert_identical(_maps(tiny_copy), before)


def test_a_truncated_areas_file_is_rebuilt_not_used(tiny_copy):
    areas = tiny_copy / "results" / "areas.nc"
    before = _maps(tiny_copy)
    data = areas.read_bytes()
    areas.write_bytes(data[: len(data) // 2])
    out = snakemake(tiny_copy, "-n", "--configfile", str(TINY))
    assert "areas.nc is damaged" in out.stdout + out.stderr
    assert areas.read_bytes() == data[: len(data) // 2]  # a dry run touches nothing
    out = snakemake(tiny_copy, "-j2", "--configfile", str(TINY))
    ran = planned_rules(out.stdout + out.stderr)
    assert ran.get("aggregate_areas") == 1 and "area_map_chunk" not in ran
    _assert_identical(_maps(tiny_copy), before)


def test_a_changed_data_byte_is_reported_by_a_dry_run_then_rebuilt(tiny_copy):
    """Bytes changed inside the stored ``area`` values of a chunk: the
    Fletcher-32 sum catches them; ``-n`` says so and renames nothing, the next run
    sets the file aside and rebuilds it (it was aggregated as it was before)."""
    chunk = tiny_copy / "results" / "area_map" / "P0" / "chunk_0000.h5"
    before = _maps(tiny_copy)
    flip_data_byte(chunk, "area", at=5)
    damaged = chunk.read_bytes()
    out = snakemake(tiny_copy, "-n", "--configfile", str(TINY))
    text = out.stdout + out.stderr
    assert "chunk_0000.h5 is damaged" in text and "a run (not -n) moves it" in text
    assert "'area'" in text
    assert chunk.read_bytes() == damaged
    assert not list(chunk.parent.glob("*.damaged"))
    out = snakemake(tiny_copy, "-j2", "--configfile", str(TINY))
    text = out.stdout + out.stderr
    assert "chunk_0000.h5 is damaged" in text and "it will be rebuilt" in text
    assert (chunk.parent / "chunk_0000.h5.damaged").read_bytes() == damaged
    _assert_identical(_maps(tiny_copy), before)


def test_garbage_in_the_metadata_of_a_result_does_not_stop_snakemake(tiny_copy):
    """It raised RuntimeError (incorrect metadata checksum) through the check,
    which caught OSError only: every snakemake command, even -n, stopped."""
    sway = tiny_copy / "results" / "sway" / "fig4.nc"
    with xr.open_dataset(sway, engine="h5netcdf") as ds:
        theta = ds.theta.values
    garble_header(sway, "theta")
    out = snakemake(tiny_copy, "-n", "--configfile", str(TINY))
    assert "fig4.nc is damaged" in out.stdout + out.stderr
    assert not sway.with_name("fig4.nc.damaged").exists()
    snakemake(tiny_copy, "-j2", "--configfile", str(TINY))
    assert sway.with_name("fig4.nc.damaged").exists()
    with xr.open_dataset(sway, engine="h5netcdf") as ds:
        assert np.array_equal(ds.theta.values, theta, equal_nan=True)


def test_yaml_exponent_numbers_are_numbers(tmp_path):
    wd = copy_workflow(tmp_path / "repo")
    edit = tmp_path / "edit.yaml"
    edit.write_text("health:\n  max_residual: 1e-8\n")
    out = snakemake(wd, "-n", "--configfile", str(TINY), str(edit))
    assert out.returncode == 0
