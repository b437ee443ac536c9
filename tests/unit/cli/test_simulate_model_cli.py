"""``simulate --linear`` on a linear model, run as a user would run it."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[3]
P0 = ["--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69"]
EXO = ["--tau-e", "0.1", "--kpe", "300", "--kde", "100"]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "delaystab", "simulate", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


def _json(*args: str) -> dict:
    out = run(*args, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def _close(a: list, b: list, tol: float) -> None:
    x = np.array([np.nan if v is None else v for v in a], float)
    y = np.array([np.nan if v is None else v for v in b], float)
    np.testing.assert_array_equal(np.isnan(x), np.isnan(y))
    np.testing.assert_allclose(x, y, rtol=0, atol=tol)


@pytest.mark.parametrize(
    "model",
    [
        ["--model", "paper", *P0, *EXO],
        [
            "--model-file",
            str(ROOT / "config/models/eq27.yaml"),
            "--kpe",
            "300",
            "--kde",
            "100",
        ],
    ],
)
def test_eq27_as_a_model_is_the_scalar_run(model):
    scalar = _json(*P0, *EXO, "--linear")
    vec = _json(*model, "--linear")
    # the scalar keys, plus the model's; "model" keeps its meaning (linear)
    assert set(scalar) < set(vec) and vec["model"] == "linear"
    assert vec["outcome"] == scalar["outcome"] == "recovers"
    assert vec["step_s"] == scalar["step_s"]
    # rounding apart for the built-in model; the file's coefficients have 6 digits
    tol = 1e-12 if model[0] == "--model" else 1e-9
    for key in ("time", "theta", "omega", "T_e"):
        _close(vec[key], scalar[key], tol)
    if model[0] == "--model":
        _close(vec["u"], scalar["u"], tol)
    else:  # a file names no reflex command
        assert set(vec["u"]) == {None}
    assert vec["linear_spectral_abscissa"] < 0 and vec["linearly_stable"] is True


def test_the_double_pendulum_recovers_and_falls_with_its_verdict(tmp_path):
    ok = _json("--model", "double-pendulum", "--linear", "--t-end", "10", "--out",
               str(tmp_path / "dp.nc"))  # fmt: skip
    assert ok["outcome"] == "recovers" and ok["linearly_stable"] is True
    assert ok["held_state"] == [0.05, 0.05, 0.0, 0.0]
    assert ok["linear_spectral_abscissa"] == pytest.approx(-1.6909, abs=1e-4)
    assert set(ok["u"]) == {None}  # no scalar activation
    model = ok["linear_model"]
    assert model["model"] == "double-pendulum" and model["plane"] is None
    assert model["parameters"]["tau_b"] == 0.1 and model["parameters"]["m1"] is None
    with xr.open_dataset(tmp_path / "dp.nc") as ds:
        np.testing.assert_allclose(ds.theta.values, ok["theta"])
        for name in ("theta", "theta_dot", "activation", "exo_torque", "time"):
            assert {"long_name", "units"} <= set(ds[name].attrs), name
        assert ds.attrs["model"] == "double-pendulum"
        assert ds.attrs["outcome"] == "recovers"
        np.testing.assert_array_equal(ds.attrs["held_state"], [0.05, 0.05, 0, 0])
    # tau_b = 0.14 s: rightmost root 0.997 +- 4.23j; the lean grows and falls
    bad = _json("--model", "double-pendulum", "--tau-b", "0.14", "--linear",
                "--output", "com-lean")  # fmt: skip
    assert bad["outcome"] == "falls" and bad["linearly_stable"] is False
    assert bad["linear_spectral_abscissa"] == pytest.approx(0.9966, abs=1e-4)
    assert bad["output"] == "com-lean" and bad["theta"][-1] is None


def test_a_held_state_and_a_push():
    act = ["--model", "activation", "--param", "tau_a=0.04", "--linear"]
    held = _json(*act, "--x0", "[0.05, 0, 33.3984]")
    lean = _json(*act, "--theta0", "0.05")
    # the lean holds the muscle torque where the held command puts it: S Kpb theta0
    assert lean["held_state"] == pytest.approx([0.05, 0.0, 313.6 * 2.13 * 0.05])
    _close(held["theta"], lean["theta"], 1e-12)
    assert lean["linearly_stable"] is True and lean["outcome"] == "recovers"
    # a push: the model is linear, so twice the push peaks twice as far; at
    # 0.1 rad/s it peaks below the fall angle, at 0.2 rad/s beyond it
    small = _json(*act, "--theta0", "0", "--omega0", "0.1")
    assert small["theta"][0] == 0 and small["omega"][0] == 0.1
    assert small["outcome"] == "recovers" and 0.14 / 2 < small["peak_rad"] < 0.14
    big = _json(*act, "--theta0", "0", "--omega0", "0.2")
    assert big["outcome"] == "falls" and big["linearly_stable"] is True
    head = [v for v in big["theta"] if v is not None]
    _close(head, [2 * v for v in small["theta"][: len(head)]], 1e-12)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--model", "activation"], "--model: needs --linear"),
        (
            ["--model", "paper", "--linear", "--torque-limit", "5", "--tau-e", "0.1"],
            "drop --torque-limit",
        ),
        (["--model", "double-pendulum", "--linear", "--kdb", "1"], "--kdb"),
        (["--model", "paper", "--linear", "--x0", "[0.1, 0, 0]"], "--x0: got 3"),
        (
            ["--model", "paper", "--linear", "--x0", "[0.1, 0]", "--theta0", "0.1"],
            "drop --theta0",
        ),
        (["--model", "paper", "--linear", "--x0", "[0.1, nan]"], "--x0"),
        ([*P0, "--linear", "--x0", "[0.1, 0]"], "--x0: needs --model"),
        ([*P0, "--linear", "--output", "com-lean"], "--output: needs --model"),
        ([*P0, "--param", "tau_a=0.1"], "--param: needs --model"),
        (
            [
                "--model-file",
                str(ROOT / "config/models/eq27.yaml"),
                "--linear",
                "--omega0",
                "0.1",
            ],
            "--omega0",
        ),
        (
            [
                "--model-file",
                str(ROOT / "config/models/eq27.yaml"),
                "--linear",
                "--output",
                "com-lean",
            ],
            "--output com-lean",
        ),
        (
            [
                "--model",
                "paper",
                "--linear",
                "--t-end",
                "600",
                "--max-step",
                "1e-5",
                "--max-cpu-hours",
                "0.01",
            ],
            "limits.max_cpu_hours",
        ),
    ],
)
def test_refusals_name_the_option(args, message):
    out = run(*args)
    assert out.returncode == 2 and out.stdout == ""
    assert message in out.stderr, out.stderr


def test_a_neutral_model_file_is_refused(tmp_path):
    f = tmp_path / "neutral.yaml"
    f.write_text(
        "A0: [[0, 1], [9.81, 0]]\n"
        "delays: [{tau: 0.2, A: [[0, 0], [-11.1328, -3.6064]]}]\n"
        "neutral: [{tau: 0.2, B: [[0, 0], [0, -0.3]]}]\n"
    )
    out = run("--model-file", str(f), "--linear")
    assert out.returncode == 2 and "neutral" in out.stderr
