"""``tau-e-max`` on a chosen model: --model, --param, --model-file.

Reference: the scalar path of the same command (the paper's eq. 27 on its own
characteristic function); tau_e* does not depend on the later-interval scan, so
both run with ``--scan-points 2``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from delaystab import cli

ROOT = Path(__file__).resolve().parents[3]
KEYS = {"tau_e_max", "intervals", "tol", "tau_range", "certified", "witness"}
FAST = ("--scan-points", "2")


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


def _close(a, b, tol):
    assert (a is None) == (b is None)
    if a is not None:
        assert a == pytest.approx(b, abs=tol)


@pytest.mark.slow
def test_paper_model_agrees_with_the_scalar_path(capsys):
    args = ("--tau-b", "0.2", "--kpb", "3.5", "--kdb", "0.4", *FAST)
    scalar = run(capsys, "tau-e-max", *args)
    vector = run(capsys, "tau-e-max", "--model", "paper", *args)
    assert set(scalar) == KEYS and set(vector) == KEYS | {"model"}
    assert vector["model"]["model"] == "paper"
    assert scalar["tau_e_max"] is not None
    _close(vector["tau_e_max"], scalar["tau_e_max"], scalar["tol"])
    assert vector["certified"] and scalar["certified"]


def test_model_file_agrees_with_the_scalar_p0(capsys):
    path = str(ROOT / "config" / "models" / "eq27.yaml")
    scalar = run(capsys, "tau-e-max", "--tau-b", "0.2", "--kpb", "2.13", "--kdb",
                 "0.69", *FAST)  # fmt: skip
    vector = run(capsys, "tau-e-max", "--model-file", path, *FAST)
    assert vector["model"] == {"model": "model file", "model_file": path}
    _close(vector["tau_e_max"], scalar["tau_e_max"], scalar["tol"])
    assert len(vector["intervals"]) == len(scalar["intervals"])
    assert vector["certified"]


def test_text_output_names_the_delay(capsys):
    path = str(ROOT / "config" / "models" / "eq27.yaml")
    assert cli.main(["tau-e-max", "--model-file", path, *FAST]) == 0
    out = capsys.readouterr().out
    assert "stabilizable" in out


def test_refusals_name_the_option(capsys):
    err = fail(capsys, "tau-e-max", "--model-file", str(ROOT / "tests" / "data" /
               "no-plane.yaml"))  # fmt: skip
    assert "plane" in err
    assert "--kpb" in fail(capsys, "tau-e-max", "--model", "double-pendulum",
                           "--kpb", "2")  # fmt: skip
    assert "--tau-b" in fail(capsys, "tau-e-max", "--model-file",
                             str(ROOT / "config" / "models" / "eq27.yaml"),
                             "--tau-b", "0.2")  # fmt: skip
    assert "--param" in fail(capsys, "tau-e-max", "--tau-b", "0.2", "--kpb", "2",
                             "--kdb", "1", "--param", "tau_a=0.1")  # fmt: skip
    assert "--kdb" in fail(capsys, "tau-e-max", "--tau-b", "0.2", "--kpb", "2")
