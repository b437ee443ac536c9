"""The sway-stats and bench-sway commands, run as a user would run them."""

import json
import math
import subprocess
import sys

import pytest

from delaystab.model.models import reflex_model

from ..stochastic.reference import integral_reference

P0 = ("--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69")
KEYS = {
    "rms",
    "velocity_rms",
    "mean_distance",
    "mean_velocity",
    "mean_frequency",
    "f50",
    "f95",
    "centroidal_frequency",
    "frequency_dispersion",
    "band",
    "units",
    "error_estimate",
}


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "delaystab", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


def _json(*args: str) -> dict:
    out = run("sway-stats", *P0, *args, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_sway_stats_json_at_p0():
    data = _json()
    assert set(data) >= KEYS
    assert data["units"]["rms"] == "rad" and data["units"]["f50"] == "Hz"
    assert data["band"] == [0.15, 5.0]
    assert data["band_limited"] == []
    # against QUADPACK on the complex characteristic function (sigma^2 = 1)
    ref = integral_reference(reflex_model(2.13, 0.69, 0.2), 1 / 60, 0)
    assert data["rms"] == pytest.approx(math.sqrt(ref / math.pi), rel=1e-9)
    assert data["mean_distance"] == pytest.approx(
        math.sqrt(2 / math.pi) * data["rms"], rel=1e-12
    )
    assert 0.15 <= data["f50"] < data["f95"] <= 5.0
    assert all(0 <= e < 1e-5 for e in data["error_estimate"].values())


def test_noise_intensity_scales_the_rms_by_sigma():
    one, four = _json(), _json("--noise-intensity", "4")
    assert four["rms"] == pytest.approx(2 * one["rms"], rel=1e-12)
    assert four["f50"] == pytest.approx(one["f50"], rel=1e-9)


def test_com_output_in_metres_and_cop_band_limited():
    theta = _json()
    com = _json("--output", "com")
    assert com["units"]["rms"] == "m"
    assert com["rms"] == pytest.approx(1.0 * theta["rms"], rel=1e-12)  # l = 1 m
    cop = _json("--output", "cop")
    assert "rms" in cop["band_limited"] and "note" in cop
    coloured = _json("--output", "cop", "--noise-tau", "0.1")
    assert "rms" not in coloured["band_limited"]
    assert "velocity_rms" in coloured["band_limited"]


def test_unstable_model_is_refused():
    out = run("sway-stats", "--tau-b", "0.2", "--kpb", "1.8", "--kdb", "1.0")
    assert out.returncode == 1
    assert out.stdout == ""
    assert "unstable" in out.stderr and "no stationary sway" in out.stderr


def test_assisted_model_is_accepted():
    out = run("sway-stats", "--tau-b", "0.2", "--kpb", "1.8", "--kdb", "1.0",
              "--tau-e", "0.1", "--kpe", "300", "--kde", "150", "--json")  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["spectral_abscissa"] < 0


def test_simulate_agrees_within_three_standard_errors():
    data = _json("--simulate", "600")
    sim = data["simulated"]
    for key in ("rms", "velocity_rms", "mean_distance", "mean_velocity"):
        est = sim[key]
        assert abs(est["value"] - data[key]) <= 3 * est["stderr"], key
        assert est["stderr"] < 0.05 * data[key]


def test_text_output_names_the_measures():
    out = run("sway-stats", *P0)
    assert out.returncode == 0, out.stderr
    for key in ("rms", "f95", "frequency_dispersion", "band: 0.15-5 Hz"):
        assert key in out.stdout


def test_bench_sway_runs():
    out = run("bench-sway", "--grid", "7", "--repeat", "1", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["stable_points"] > 0 and data["map_wall_s"] > 0


@pytest.mark.parametrize("command", ["sway-stats", "bench-sway"])
def test_help(command):
    out = run(command, "--help")
    assert out.returncode == 0 and "usage" in out.stdout


def test_help_shows_the_schema_defaults():
    from delaystab.workflow.schema import default

    out = run("sway-stats", "--help")
    band = default("sway_stats.band")
    assert f"default {band[0]:g} {band[1]:g}" in " ".join(out.stdout.split())
