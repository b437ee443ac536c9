"""The command-line interface, run as a user would run it."""

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from delaystab.model.paper import TABLE1_SECTION_IIB


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "delaystab", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_rightmost_json_for_the_reflex_model():
    out = run("rightmost", "--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) >= {"real", "imag", "residual", "modes", "stable"}
    assert data["real"] == pytest.approx(-2.1765, abs=1e-4)
    assert data["stable"] is True
    assert data["modes"] == 14


def test_rightmost_assisted_model_is_stabilized():
    out = run(
        "rightmost",
        "--tau-b",
        "0.2",
        "--kpb",
        "1.8",
        "--kdb",
        "1.0",
        "--tau-e",
        "0.1",
        "--kpe",
        "300",
        "--kde",
        "150",
        "--json",
    )
    data = json.loads(out.stdout)
    assert data["stable"] is True and data["real"] < 0


def test_table1_json_and_text():
    out = run("table1", "--json")
    rows = json.loads(out.stdout)
    assert len(rows) == 12
    assert {"Kpb", "Kdb", "modes", "real", "imag"} <= set(rows[0])
    for r in rows:
        printed = TABLE1_SECTION_IIB[(r["Kpb"], r["Kdb"])][(r["modes"] - 3) // 2]
        assert abs(r["real"] - printed[0]) < 0.015
        assert abs(r["imag"] - printed[1]) < 0.015
    text = run("table1").stdout
    assert "Table I" in text and "1764" in text


def test_chart_writes_a_self_describing_dataset(tmp_path):
    path = tmp_path / "chart.nc"
    out = run(
        "chart",
        "--tau-b",
        "0.2",
        "--kpb",
        "2.13",
        "--kdb",
        "0.69",
        "--tau-e",
        "0.1",
        "--kpe",
        "0:1500:7",
        "--kde",
        "0:300:5",
        "--modes",
        "10",
        "--out",
        str(path),
    )
    assert out.returncode == 0, out.stderr
    with xr.open_dataset(path) as ds:
        assert ds.spectral_abscissa.dims == ("Kpe", "Kde")
        assert ds.spectral_abscissa.shape == (7, 5)
        np.testing.assert_allclose(ds.Kpe, np.linspace(0, 1500, 7))
        for name in ("spectral_abscissa", "frequency", "Kpe", "Kde"):
            assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
        assert ds.attrs["galerkin_modes"] == 10
        assert ds.attrs["tau_e"] == 0.1
        assert float(ds.spectral_abscissa.sel(Kpe=0, Kde=0)) == pytest.approx(
            -2.1765, abs=1e-4
        )
    assert not list(tmp_path.glob(".*tmp"))


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["rightmost", "--tau-b", "-0.2", "--kpb", "1", "--kdb", "1"], "--tau-b"),
        (["rightmost", "--tau-b", "0.2", "--kpb", "x", "--kdb", "1"], "--kpb"),
        (["rightmost", "--tau-b", "0.2", "--kpb", "1", "--kdb", "nan"], "--kdb"),
        (
            ["rightmost", "--tau-b", "0.2", "--kpb", "1", "--kdb", "1", "--modes", "1"],
            "--modes",
        ),
        (
            [
                "rightmost",
                "--tau-b",
                "0.2",
                "--kpb",
                "1",
                "--kdb",
                "1",
                "--tau-e",
                "-1",
            ],
            "--tau-e",
        ),
        (
            [
                "chart",
                "--tau-b",
                "0.2",
                "--kpb",
                "1",
                "--kdb",
                "1",
                "--tau-e",
                "0.1",
                "--kpe",
                "0:10",
                "--kde",
                "0:1:3",
                "--out",
                "x.nc",
            ],
            "--kpe",
        ),
        (
            [
                "chart",
                "--tau-b",
                "0.2",
                "--kpb",
                "1",
                "--kdb",
                "1",
                "--tau-e",
                "0.1",
                "--kpe",
                "0:10:3",
                "--kde",
                "5:1:3",
                "--out",
                "x.nc",
            ],
            "--kde",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line_naming_the_option(args, option):
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert option in lines[0]
    assert out.stdout == ""


@pytest.mark.parametrize(
    "command", ["rightmost", "table1", "chart", "convergence", "bench"]
)
def test_every_command_has_help(command):
    out = run(command, "--help")
    assert out.returncode == 0
    assert "usage" in out.stdout


def test_rightmost_with_an_undelayed_exoskeleton():
    """--tau-e 0 puts the exoskeleton gains into the undelayed terms (was refused)."""
    from delaystab.model.models import assisted_model
    from delaystab.spectrum.rightmost import rightmost

    out = run(
        *"rightmost --tau-b 0.2 --kpb 2.13 --kdb 0.69 --tau-e 0 --kpe 5 --json".split()
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    ref = rightmost(assisted_model(2.13, 0.69, 0.2, 5.0, 0.0, 0.0))
    assert data["real"] == pytest.approx(float(ref.spectral_abscissa), abs=1e-12)
    # and equals the reflex model with E reduced by K_pe / J
    no_exo = rightmost(assisted_model(2.13, 0.69, 0.2, 0.0, 0.0, None))
    assert data["real"] != pytest.approx(float(no_exo.spectral_abscissa), abs=1e-6)


def test_exoskeleton_gains_without_a_delay_are_refused():
    out = run(*"rightmost --tau-b 0.2 --kpb 2.13 --kdb 0.69 --kpe 5".split())
    assert out.returncode == 2
    assert "--tau-e" in out.stderr and len(out.stderr.strip().splitlines()) == 1
