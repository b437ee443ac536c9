"""``rightmost`` on a chosen model: --model, --param, --model-file."""

from __future__ import annotations

import json

import numpy as np
import pytest

from delaystab import cli
from delaystab.model import assisted_model
from delaystab.spectrum.rightmost import rightmost

from ..model.test_modelfile import EXAMPLE

KEYS = {"real", "imag", "residual", "modes", "stable", "flagged", "verified",
        "verdict", "unstable_roots"}  # fmt: skip


def run(capsys, *argv: str) -> dict:
    assert cli.main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def fail(capsys, *argv: str) -> str:
    try:
        code = cli.main(list(argv))
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    return err


def test_paper_model_agrees_with_the_scalar_path(capsys):
    args = ("--tau-b", "0.2", "--kpb", "3.5", "--kdb", "1.6", "--tau-e", "0.06",
            "--kpe", "300", "--kde", "60")  # fmt: skip
    scalar = run(capsys, "rightmost", *args)
    vector = run(capsys, "rightmost", "--model", "paper", *args)
    assert set(vector) == set(scalar) == KEYS
    ref = rightmost(assisted_model(3.5, 1.6, 0.2, 300.0, 60.0, 0.06)).root
    assert vector["real"] == pytest.approx(ref.real, abs=1e-10)
    assert abs(vector["imag"]) == pytest.approx(abs(ref.imag), abs=1e-10)
    assert vector["verdict"] == scalar["verdict"]


def test_paper_defaults_are_p0_at_tau_b_02(capsys):
    out = run(capsys, "rightmost", "--model", "paper")
    ref = rightmost(assisted_model(2.13, 0.69, 0.2)).root
    assert out["real"] == pytest.approx(ref.real, abs=1e-10)


def test_activation_lag_is_a_param_and_slows_the_loop(capsys):
    fast = run(capsys, "rightmost", "--model", "activation", "--param", "tau_a=0")
    slow = run(capsys, "rightmost", "--model", "activation", "--param", "tau_a=0.05")
    paper = run(capsys, "rightmost", "--model", "paper")
    assert fast["real"] == pytest.approx(paper["real"], abs=1e-10)
    assert slow["real"] != pytest.approx(paper["real"], abs=1e-3)


def test_double_pendulum_with_matrix_params(capsys):
    from delaystab.model.bodies import build_model
    from delaystab.spectrum.system import polish

    kp, kd = "[[834.4, 154.3], [160.0, 137.8]]", "[[200, 30], [30, 20]]"
    out = run(capsys, "rightmost", "--model", "double-pendulum", "--tau-b", "0.1",
              "--param", f"K_P={kp}", "--param", f"K_D={kd}")  # fmt: skip
    sys = build_model(
        "double-pendulum", {"tau_b": 0.1, "K_P": json.loads(kp), "K_D": json.loads(kd)}
    )
    lam = complex(out["real"], out["imag"])
    root, _, conv = polish(sys, np.array(lam))
    assert conv and abs(complex(root) - lam) < 1e-9
    assert out["verified"]


def test_model_file_and_plane_delay_override(tmp_path, capsys):
    path = tmp_path / "eq27.yaml"
    path.write_text(EXAMPLE)
    out = run(capsys, "rightmost", "--model-file", str(path), "--tau-e", "0.05",
              "--kpe", "200", "--kde", "50")  # fmt: skip
    ref = rightmost(assisted_model(2.13, 0.69, 0.2, 200.0, 50.0, 0.05)).root
    # the file's coefficients are rounded to 6 digits
    assert out["real"] == pytest.approx(ref.real, abs=1e-4)
    assert abs(out["imag"]) == pytest.approx(abs(ref.imag), abs=1e-4)


def test_errors_name_the_option(tmp_path, capsys):
    path = tmp_path / "eq27.yaml"
    path.write_text(EXAMPLE)
    assert "--tau-b" in fail(capsys, "rightmost", "--model-file", str(path),
                             "--tau-b", "0.2")  # fmt: skip
    assert "--kpe/--kde need --tau-e" in fail(
        capsys, "rightmost", "--model", "paper", "--kpe", "5"
    )
    assert "given twice" in fail(
        capsys, "rightmost", "--model", "paper", "--tau-b", "0.2", "--param",
        "tau_b=0.1",
    )  # fmt: skip
    bad = tmp_path / "bad.yaml"
    bad.write_text("A0: [[0, 1], [1, 0]]\ndelays: [{tau: 0, A: [[0, 0], [1, 1]]}]\n")
    assert "delays[0].tau: got 0; must be > 0" in fail(
        capsys, "rightmost", "--model-file", str(bad)
    )


def test_scalar_path_still_requires_the_reflex_options(capsys):
    err = fail(capsys, "rightmost", "--kpb", "1")
    assert "the following arguments are required: --tau-b, --kdb" in err


def test_convergence_of_a_model_falls_to_rounding(capsys):
    rows = run(capsys, "convergence", "--model", "activation", "--tau-e", "0.1",
               "--kpe", "150", "--kde", "40", "--max-modes", "12")  # fmt: skip
    assert [r["modes"] for r in rows] == [2, 4, 6, 8, 10, 12]
    assert rows[0]["error"] > 1e-3 and rows[-1]["error"] < 1e-10
    assert rows[0]["rate"] is None and rows[1]["rate"] > 1


def test_convergence_without_model_is_todays_fig3a(capsys):
    from delaystab.model import reflex_model
    from delaystab.study.tables import convergence_rows

    rows = run(capsys, "convergence", "--max-modes", "5")
    ref = convergence_rows(reflex_model(2.13, 0.69, 0.2), [2, 3, 4, 5])
    assert [(r["modes"], r["error"]) for r in rows] == [(n, float(e)) for n, e in ref]


def test_bench_models_reports_every_built_in_model(capsys):
    rows = run(capsys, "bench-models", "--points", "4", "--repeat", "1")
    assert sorted(r["model"] for r in rows) == ["activation", "double-pendulum",
                                                "paper"]  # fmt: skip
    assert all(r["points"] == 4 and r["points_per_second"] > 0 for r in rows)


def test_chart_of_the_paper_model_equals_the_scalar_chart(tmp_path, capsys):
    import xarray as xr

    grid = ("--tau-e", "0.1", "--kpe", "0:1000:9", "--kde", "0:300:7")
    scalar, vector = tmp_path / "s.nc", tmp_path / "v.nc"
    run(capsys, "chart", "--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69", *grid,
        "--out", str(scalar))  # fmt: skip
    out = run(capsys, "chart", "--model", "paper", *grid, "--out", str(vector))
    assert out["points"] == 63
    with xr.open_dataset(scalar) as s, xr.open_dataset(vector) as v:
        assert v["spectral_abscissa"].dims == ("Kpe", "Kde")
        np.testing.assert_allclose(
            v["spectral_abscissa"].values, s["spectral_abscissa"].values, atol=1e-10
        )
        assert float(v["relative_residual"].max()) < 1e-12
        assert v["relative_residual"].attrs["units"] == "1"


def test_chart_of_a_model_file_needs_its_plane(tmp_path, capsys):
    path = tmp_path / "noplane.yaml"
    path.write_text("A0: [[0, 1], [9.81, 0]]\n")
    out = str(tmp_path / "c.nc")
    err = fail(capsys, "chart", "--model-file", str(path), "--tau-e", "0.1",
               "--kpe", "0:10:3", "--kde", "0:10:3", "--out", out)  # fmt: skip
    assert "--tau-e: the model file has no plane" in err


def test_area_of_the_paper_model_is_the_scalar_area(capsys):
    from delaystab.geometry.regions import exoskeleton_region

    out = run(capsys, "area", "--model", "paper", "--tau-e", "0.1")
    scalar = run(capsys, "area", "--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69",
                 "--tau-e", "0.1")  # fmt: skip
    assert set(out) == set(scalar)
    ref = exoskeleton_region(2.13, 0.69, 0.2, 0.1).area
    assert out["area"] == pytest.approx(ref, rel=1e-9)


def test_boundary_of_a_model_file(tmp_path, capsys):
    import xarray as xr

    path = tmp_path / "eq27.yaml"
    path.write_text(EXAMPLE)
    nc = tmp_path / "b.nc"
    out = run(capsys, "boundary", "--model-file", str(path), "--tau-e", "0.1",
              "--out", str(nc))  # fmt: skip
    paper = run(capsys, "area", "--model", "paper", "--tau-e", "0.1")
    assert out["area"] == pytest.approx(paper["area"], rel=1e-4)  # rounded file
    with xr.open_dataset(nc) as ds:
        assert ds.attrs["delay_term"] == -1
        assert ds.attrs["model"] == "model file"


def test_model_options_without_a_model_are_refused(capsys):
    assert "--param: needs --model" in fail(
        capsys, "rightmost", "--tau-b", "0.2", "--kpb", "1", "--kdb", "1",
        "--param", "tau_a=0.1",
    )  # fmt: skip
    assert "need --model" in fail(capsys, "convergence", "--tau-e", "0.1")


def test_area_of_a_model_file_takes_its_plane_delay(capsys, tmp_path):
    # the shipped example: eq. 27 at P0, tau_b = 0.2 s, plane.tau = 0.1 s with the
    # plane input b = 1/J to double precision: the scalar path's area
    from pathlib import Path

    example = Path(__file__).parents[3] / "config" / "models" / "eq27.yaml"
    scalar = run(capsys, "area", "--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69",
                 "--tau-e", "0.1")  # fmt: skip
    vector = run(capsys, "area", "--model-file", str(example))
    assert vector["area"] == pytest.approx(scalar["area"], rel=1e-9)
    again = run(capsys, "area", "--model-file", str(example), "--tau-e", "0.1")
    assert again["area"] == vector["area"]


@pytest.mark.parametrize("command", ["area", "chart"])
def test_the_scalar_path_still_needs_tau_e(capsys, command):
    extra = ("--kpe", "0:10:3", "--kde", "0:10:3", "--out", "x.nc")
    args = ("--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69")
    err = fail(capsys, command, *args, *(extra if command == "chart" else ()))
    assert "required: --tau-e" in err


def test_chart_of_a_model_fast_equals_the_reference_and_is_certified(tmp_path, capsys):
    import xarray as xr

    grid = ("--model", "double-pendulum", "--tau-e", "0.1", "--kpe", "0:1000:12",
            "--kde", "0:300:9")  # fmt: skip
    fast, ref = tmp_path / "f.nc", tmp_path / "r.nc"
    out = run(capsys, "chart", *grid, "--out", str(fast))
    assert out["certified_fraction"] == 1.0
    out = run(capsys, "chart", *grid, "--method", "eig", "--out", str(ref))
    assert out["certified_fraction"] == 0.0
    with xr.open_dataset(fast) as f, xr.open_dataset(ref) as r:
        alpha = r["spectral_abscissa"].values
        assert (alpha < 0).any() and (alpha > 0).any()
        np.testing.assert_allclose(f["spectral_abscissa"].values, alpha, atol=1e-8)
        np.testing.assert_array_equal(f["flagged"].values, r["flagged"].values)
        assert f["certified"].attrs["units"] == "1"
        assert "tracking" in f.attrs["rightmost_method"]


def test_chart_of_a_model_refuses_the_reduced_method(tmp_path, capsys):
    err = fail(capsys, "chart", "--model", "paper", "--tau-e", "0.1", "--kpe",
               "0:10:3", "--kde", "0:10:3", "--method", "reduced", "--out",
               str(tmp_path / "c.nc"))  # fmt: skip
    assert "--method reduced" in err and "fast, eig" in err


def test_bench_models_times_the_fast_path_and_the_chart(capsys):
    rows = run(capsys, "bench-models", "--points", "9", "--repeat", "1",
               "--chart-side", "4")  # fmt: skip
    for r in rows:
        assert r["chart_points"] == 16 and r["chart_cpu_seconds"] > 0
        assert r["fast_points_per_cpu_second"] > 0 and r["fast_certified"] == 1.0
