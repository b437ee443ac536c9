"""The simulate, recovery and bench-sim commands, run as a user would run them."""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

P0 = ["--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69"]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "delaystab", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_simulate_json_as_the_issue_lists_it(tmp_path):
    out = run(
        "simulate",
        *P0,
        "--tau-e",
        "0.1",
        "--kpe",
        "300",
        "--kde",
        "100",
        "--torque-limit",
        "40",
        "--theta0",
        "0.05",
        "--t-end",
        "10",
        "--dt-out",
        "0.01",
        "--out",
        str(tmp_path / "sway.nc"),
        "--json",
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert {"time", "theta", "omega", "outcome"} <= set(data)
    assert len(data["time"]) == len(data["theta"]) == 1001
    assert data["time"][-1] == pytest.approx(10.0)
    assert data["theta"][0] == 0.05 and data["outcome"] == "recovers"
    with xr.open_dataset(tmp_path / "sway.nc") as ds:
        np.testing.assert_allclose(ds.theta.values, data["theta"])
        for name in ("theta", "theta_dot", "activation", "exo_torque", "time"):
            assert {"long_name", "units"} <= set(ds[name].attrs), name
        assert ds.exo_torque.attrs["units"] == "N m"
        assert ds.attrs["outcome"] == "recovers" and "git_commit" in ds.attrs
        assert ds.attrs["torque_limit"] == 40.0


def test_simulate_outcomes_we_can_reason_about():
    # P3 is unstable unassisted (rightmost root 0.86 +- 2.81j): it falls
    falls = json.loads(
        run(
            "simulate", "--tau-b", "0.2", "--kpb", "3.5", "--kdb", "0.4", "--json"
        ).stdout
    )
    assert falls["outcome"] == "falls" and 0 < falls["fall_time_s"] < 10
    # after the fall the series is null (frozen at the fall angle)
    assert falls["theta"][-1] is None
    # no feedback at all: theta0 cosh(sqrt(g) t) reaches 0.14 rad at 1.103 s
    free = json.loads(
        run("simulate", "--tau-b", "0.2", "--kpb", "0", "--kdb", "0", "--json").stdout
    )
    t = math.acosh((0.14 + 1e-6) / 0.05) / math.sqrt(9.81)
    assert free["fall_time_s"] == pytest.approx(t, abs=1e-4)
    # P1 held at the fall angle: the muscles' 313.6 * 1.8 N m/rad cannot hold
    # gravity's 588.6 N m/rad, so the body accelerates outward at once
    p1 = json.loads(
        run(
            "simulate",
            "--tau-b",
            "0.2",
            "--kpb",
            "1.8",
            "--kdb",
            "1.0",
            "--theta0",
            "0.14",
            "--json",
        ).stdout
    )
    assert p1["outcome"] == "falls" and p1["fall_time_s"] < 0.05
    # too short to judge the last 2 s: refused as the config refuses it (it once
    # exited 0, "undecided ... over the last 0.75 s")
    short = run("simulate", *P0, "--t-end", "1.5", "--json")
    assert short.returncode == 2 and short.stdout == ""
    assert "argument --t-end: got 1.5; must be > --window (2)" in short.stderr


def test_simulate_linear_flag_and_push():
    lin = json.loads(run("simulate", *P0, "--linear", "--json").stdout)
    assert lin["model"] == "linear" and lin["outcome"] == "recovers"
    push = json.loads(
        run("simulate", *P0, "--theta0", "0", "--omega0", "0.2", "--json").stdout
    )
    assert push["theta"][0] == 0 and push["omega"][0] == 0.2
    assert push["outcome"] == "recovers"


def test_recovery_json():
    out = run(
        "recovery",
        "--tau-b",
        "0.2",
        "--kpb",
        "0",
        "--kdb",
        "0",
        "--tau-e",
        "0.1",
        "--kpe",
        "1200",
        "--kde",
        "300",
        "--torque-limit",
        "30",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert {"basin_rad", "outcome_at_fall_angle"} <= set(data)
    # a torque-limited exoskeleton alone holds a lean up to L / (m g l)
    assert data["basin_status"] == "decided"
    assert data["basin_rad"] <= 30 / (60 * 9.81) < data["basin_upper_rad"]
    assert data["outcome_at_fall_angle"] == "falls"
    assert data["linearly_stable"] is True


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["simulate", *P0, "--theta0", "nan"], "--theta0"),
        (["simulate", *P0, "--t-end", "0"], "--t-end"),
        (["simulate", *P0, "--torque-limit", "-1", "--tau-e", "0.1"], "--torque-limit"),
        (["simulate", *P0, "--kpe", "10"], "--tau-e"),
        (
            ["simulate", *P0, "--linear", "--tau-e", "0.1", "--torque-limit", "5"],
            "--torque-limit",
        ),
        (["simulate", *P0, "--velocity-model", "hill"], "--velocity-model"),
        (["simulate", *P0, "--gravity", "cos"], "--gravity"),
        (["simulate", *P0, "--dt-out", "0.0033333"], "--max-step"),
        (["simulate", *P0, "--max-step", "-0.1"], "--max-step"),
        (["recovery", *P0, "--window", "40"], "--window"),
        (["recovery", *P0, "--tol", "0.05"], "tol"),
        (["recovery", *P0, "--scan-points", "0"], "--scan-points"),
        (["bench-sim", "--trajectories", "0"], "--trajectories"),
    ],
)
def test_bad_input_exits_2_with_one_line_naming_the_option(args, option):
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0], out.stderr


def test_simulate_out_without_an_exoskeleton_writes_no_stand_in_delay(tmp_path):
    """``tau_e`` was -1.0 (a stand-in) when there is no exoskeleton."""
    out = run("simulate", *P0, "--t-end", "3", "--out", str(tmp_path / "s.nc"))
    assert out.returncode == 0, out.stderr
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert math.isnan(ds.attrs["tau_e"]) and ds.attrs["exoskeleton"] == 0


def test_no_outcome_is_printed_for_a_run_that_overflowed():
    """A verdict with NaN inside: ``--omega0 1e300`` printed "falls; largest
    |theta| nan rad" with exit 0. The option is bounded now; this is the guard
    behind it, for any run whose summaries are not finite."""
    from delaystab.cli.args import UsageError
    from delaystab.cli.timedomain import _finite_summaries
    from delaystab.timedomain.model import Gains, NonlinearModel
    from delaystab.timedomain.simulate import simulate

    model = NonlinearModel(0.2, None, "linear", "linear", False)
    sim = simulate(
        model, Gains(2.13, 0.69, 0.0, 0.0, math.inf), 0.05, t_end=1, max_step=0.005
    )
    _finite_summaries(sim)  # a finite run passes
    bad = dataclasses.replace(sim, max_abs_theta=np.array(np.nan))
    with pytest.raises(UsageError, match="overflowed"):
        _finite_summaries(sim, bad)


def test_bench_sim_prints_trajectories_per_second():
    out = run("bench-sim", "--trajectories", "50", "--t-end", "2", "--json")
    data = json.loads(out.stdout)
    assert data["trajectories"] == 50 and data["trajectories_per_s"] > 0
    assert data["threads"] == 1
