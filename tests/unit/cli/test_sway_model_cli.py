"""``sway-stats`` on a chosen model: --model, --param, --model-file, --output."""

from __future__ import annotations

import json

import pytest

from delaystab import cli
from delaystab.stochastic.measures import MEASURES

from ..model.test_modelfile import EXAMPLE

P0 = ("--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69")
EXO = ("--tau-e", "0.1", "--kpe", "0.5", "--kde", "0.1")


def run(capsys, *argv: str) -> dict:
    assert cli.main(["sway-stats", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def fail(capsys, *argv: str) -> tuple[int, str]:
    try:
        code = cli.main(["sway-stats", *argv])
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return code, err


@pytest.mark.parametrize("output", ["theta", "com", "cop"])
def test_paper_model_agrees_with_the_scalar_path(capsys, output):
    args = (*P0, *EXO, "--output", output, "--noise-tau", "0.1")
    scalar = run(capsys, *args)
    vector = run(capsys, "--model", "paper", *args)
    assert set(vector) == set(scalar)
    assert vector["units"] == scalar["units"]
    assert vector["band_limited"] == scalar["band_limited"]
    # the two engines place different third poles, so the nodes differ: the
    # values agree within the two quadrature error estimates
    for name in MEASURES:
        tol = scalar["error_estimate"][name] + vector["error_estimate"][name]
        assert abs(vector[name] - scalar[name]) <= tol + 1e-12 * abs(scalar[name])


def test_model_file_uses_its_noise_and_output(tmp_path, capsys):
    path = tmp_path / "eq27.yaml"
    path.write_text(EXAMPLE)
    scalar = run(capsys, *P0)
    vector = run(capsys, "--model-file", str(path))
    # the file's coefficients are rounded to 6 digits
    for name in ("rms", "velocity_rms", "f50", "f95"):
        assert vector[name] == pytest.approx(scalar[name], rel=1e-4)
    # y = 2 theta doubles the RMS and keeps the frequencies
    doubled = tmp_path / "twice.yaml"
    doubled.write_text(EXAMPLE.replace("output:  {c: [1, 0]}", "output:  {c: [2, 0]}"))
    twice = run(capsys, "--model-file", str(doubled))
    assert twice["rms"] == pytest.approx(2 * vector["rms"], rel=1e-12)
    assert twice["f50"] == pytest.approx(vector["f50"], rel=1e-9)


def test_double_pendulum_theta_and_com(capsys):
    from delaystab.model.bodies import build_model
    from delaystab.stochastic.sway import stationary_sway_system
    from delaystab.stochastic.transfer import model_channels

    system = build_model("double-pendulum")
    for output, unit in (("theta", "rad"), ("com", "m")):
        got = run(capsys, "--model", "double-pendulum", "--output", output)
        assert got["units"]["rms"] == unit
        ch = model_channels("double-pendulum", None, output)
        ref = stationary_sway_system(system, ch.noise_b, ch.output_c)
        assert got["rms"] == pytest.approx(float(ref.measures.values["rms"]), rel=1e-9)


def test_refusals_name_the_option(tmp_path, capsys):
    code, err = fail(capsys, "--model", "double-pendulum", "--output", "cop")
    assert code == 2 and "--output cop" in err
    code, err = fail(
        capsys, "--model", "paper", "--output", "cop", "--noise-tau", "0.1",
        "--simulate", "60",
    )  # fmt: skip
    assert code == 2 and "--simulate" in err
    code, err = fail(capsys, "--model", "double-pendulum", "--kpb", "1")
    assert code == 2 and "--kpb" in err
    path = tmp_path / "eq27.yaml"
    path.write_text(EXAMPLE)
    code, err = fail(capsys, "--model-file", str(path), "--output", "com")
    assert code == 2 and "--output com" in err
    code, err = fail(capsys, "--param", "tau_a=0.1", *P0)
    assert code == 2 and "--param" in err
    neutral = tmp_path / "neutral.yaml"
    neutral.write_text(
        EXAMPLE.replace("neutral: []", "neutral: [{tau: 0.1, B: [[0, 0], [0, 0.3]]}]")
    )
    code, err = fail(capsys, "--model-file", str(neutral))
    assert code == 2 and "neutral" in err and "--model-file" in err


def test_unstable_model_is_refused(capsys):
    code, err = fail(capsys, "--model", "paper", "--param", "Kpb=0.5")
    assert code == 1 and "unstable" in err


def test_simulation_of_a_model_matches_the_scalar_simulation(capsys):
    # the same seed drives the same Euler-Maruyama steps on both paths
    args = (*P0, "--simulate", "60", "--replicates", "2")
    scalar = run(capsys, *args)["simulated"]
    vector = run(capsys, "--model", "paper", *args)["simulated"]
    for name in ("rms", "velocity_rms", "mean_distance", "mean_velocity"):
        assert vector[name]["value"] == pytest.approx(scalar[name]["value"], rel=1e-9)
