"""The design and margins commands, run as a user would run them."""

import json
import math
import subprocess
import sys

import pytest

from delaystab.design.margins import margins
from delaystab.model.models import assisted_model
from delaystab.spectrum.rightmost import rightmost


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "delaystab", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


WEARER = ("--tau-b", "0.2", "--kpb", "1.8", "--kdb", "1.0", "--tau-e", "0.1")


def test_design_json_has_exactly_the_issue_keys():
    out = run("design", *WEARER, "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"Kpe", "Kde", "spectral_abscissa", "kind", "verified"}
    assert data["Kpe"] >= 0 and data["Kde"] >= 0 and data["verified"] is True
    # the gains really give that abscissa (the reference Galerkin path)
    dde = assisted_model(1.8, 1.0, 0.2, data["Kpe"], data["Kde"], 0.1)
    alpha = float(rightmost(dde, method="eig").spectral_abscissa)
    assert data["spectral_abscissa"] >= alpha - 1e-12
    assert data["spectral_abscissa"] == pytest.approx(alpha, abs=1e-8)


def test_design_plane_text_never_states_an_unverified_verdict_as_fact():
    out = run("design", *WEARER, "--window", "plane")
    assert out.returncode == 0, out.stderr
    head, tail = out.stdout.strip().splitlines()
    assert "triple real root" in head
    # a triple root: the count cannot decide at alpha + 1e-6, and says so
    assert tail.startswith("NOT verified") and "cannot decide" in tail


def test_margins_json_matches_the_library():
    args = ("--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69", "--tau-e", "0.05")
    out = run("margins", *args, "--kpe", "500", "--kde", "300", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"tau_e", "tau_b", "gain"}
    for v in data.values():
        assert set(v) == {"lower", "upper"}
    m = margins(2.13, 0.69, 0.2, 0.05, 500, 300, tau_max=1.0, gain_max=50.0)
    assert data == m.as_dict()
    assert data["tau_e"]["lower"] is None  # stable down to 0: null


def test_margins_of_an_unstable_point_is_an_error_naming_it():
    args = ("--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69", "--tau-e", "0.05")
    out = run("margins", *args, "--kpe", "50000", "--kde", "300")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "(50000, 300)" in lines[0] and "not stable" in lines[0]


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (("design", *WEARER, "--window", "disc"), "--window"),
        (("design", *WEARER, "--grid", "3"), "--grid"),
        (
            ("design", "--tau-b", "-1", "--kpb", "1", "--kdb", "1", "--tau-e", "0.1"),
            "--tau-b",
        ),
        (("margins", *WEARER, "--kpe", "1"), "--kde"),
        (("margins", *WEARER, "--kpe", "1", "--kde", "x"), "--kde"),
        (
            ("margins", *WEARER, "--kpe", "1", "--kde", "1", "--gain-max", "0"),
            "--gain-max",
        ),
    ],
)
def test_bad_options_exit_2_naming_the_option(args, option):
    out = run(*args)
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1 and option in out.stderr


def test_bench_design_reports_seconds_per_call():
    out = run("bench-design", "--repeat", "1", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in (
        "design_first-quadrant_seconds",
        "design_plane_seconds",
        "margins_seconds",
    ):
        assert data[key] > 0
    assert data["design_first-quadrant_verified"] is True


def test_design_model_file_of_eq27_gives_the_scalar_optimum():
    # config/models/eq27.yaml is eq. 27 at P0, tau_b = 0.2 s, plane tau = 0.1 s
    from delaystab.design.optimum import optimal_gains

    out = run("design", "--model-file", "config/models/eq27.yaml", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"Kpe", "Kde", "spectral_abscissa", "kind", "verified",
                         "model"}  # fmt: skip
    assert data["model"]["model"] == "model file"
    ref = optimal_gains(2.13, 0.69, 0.2, 0.1, modes=14, grid=41, rounds=12, starts=3)
    assert data["kind"] == ref.kind and data["verified"] == ref.verified
    for key, want in (("Kpe", ref.Kpe), ("Kde", ref.Kde),
                      ("spectral_abscissa", ref.spectral_abscissa)):  # fmt: skip
        assert data[key] == pytest.approx(want, rel=1e-8, abs=1e-8)


def test_margins_of_a_model_match_the_library():
    from delaystab.design.margins import margins_system
    from delaystab.model.bodies import build_model

    args = ("--model", "activation", "--param", "tau_a=0.04", "--tau-b", "0.2",
            "--kpb", "2.13", "--kdb", "0.69", "--tau-e", "0.1")  # fmt: skip
    out = run("margins", *args, "--kpe", "300", "--kde", "200", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"tau_e", "tau_b", "gain", "model"}
    params = {"tau_a": 0.04, "tau_b": 0.2, "Kpb": 2.13, "Kdb": 0.69}
    system = build_model("activation", params, tau_e=0.1)
    m = margins_system(system, 300.0, 200.0, tau_max=1.0, gain_max=50.0)
    assert {k: data[k] for k in ("tau_e", "tau_b", "gain")} == m.as_dict()


def test_margins_say_why_tau_b_is_not_defined(tmp_path):
    f = tmp_path / "two.yaml"
    f.write_text(
        "A0: [[0, 1], [9.81, 0]]\n"
        "delays:\n"
        "  - {tau: 0.2, A: [[0, 0], [-11.1328, -3.6064]]}\n"
        "  - {tau: 0.3, A: [[0, 0], [-0.5, 0]]}\n"
        "plane: {tau: 0.05, b: [0, 0.016666666666666666], c1: [1, 0], c2: [0, 1]}\n"
    )
    out = run("margins", "--model-file", str(f), "--kpe", "500", "--kde", "300",
              "--json")  # fmt: skip
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert "2 distinct non-plane delays" in data["tau_b_undefined"]
    assert all(math.isnan(v) for v in data["tau_b"].values())
    text = run("margins", "--model-file", str(f), "--kpe", "500", "--kde", "300")
    assert "tau_b: not defined" in text.stdout
