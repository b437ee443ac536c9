"""One source of bounds: an option with a config twin refuses what the config does.

At both ends of every range the command line's parser and the workflow's
validation (the schema through Snakemake, then the semantic checks) must agree:
once ``recovery --theta-fall 10`` was accepted while the config refused
``theta_fall`` above 1.0, and ``simulate --t-end 1e7`` ran where the pipeline
refuses ``t_end`` above 600.
"""

from __future__ import annotations

import pytest
import yaml

from delaystab.cli import build_parser
from delaystab.workflow.config import ConfigError, validate_config

from ...workflow.conftest import ROOT

P0 = ["--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69"]
EXO = ["--tau-b", "0.2", "--kpb", "2", "--kdb", "1", "--tau-e", "0.1"]

#: (command line before the option, option, config key path, values to probe)
CASES = [
    (["simulate", *P0], "--max-step", "nonlinear.max_step", [0.99e-5, 1e-5, 0.05]),
    (["simulate", *P0], "--max-step", "nonlinear.max_step", [0.0500001]),
    (["simulate", *P0], "--t-end", "nonlinear.sway.t_end", [600, 600.001, 0]),
    (["recovery", *P0], "--horizon", "nonlinear.horizon", [600, 600.001, 0]),
    (["recovery", *P0], "--theta-fall", "nonlinear.theta_fall", [1.0, 1.001, 0]),
    (["recovery", *P0], "--scan-points", "nonlinear.basin.scan_points", [0, 1, 100]),
    (["recovery", *P0], "--scan-points", "nonlinear.basin.scan_points", [101]),
    (["recovery", *P0], "--refine", "nonlinear.basin.refine", [0, 1, 64, 65]),
    (["recovery", *P0], "--tol", "nonlinear.basin.tol", [0, 1e-9]),
    (["simulate", *P0], "--margin", "nonlinear.decision_margin", [-1e-9, 0]),
    (["simulate", *P0], "--window", "nonlinear.window", [0, 1e-3]),
    (["simulate", *P0], "--dt-out", "nonlinear.sway.dt_out", [0, 0.005]),
    (
        ["margins", *EXO, "--kpe", "1", "--kde", "1"],
        "--gain-max",
        "design.gain_max",
        [0, 1e-9, 1e6],
    ),
    (
        ["margins", *EXO, "--kpe", "1", "--kde", "1"],
        "--tau-max",
        "design.tau_max",
        [0, 1.0],
    ),
    (["design", *EXO], "--grid", "design.grid", [4, 5, 1001, 1002]),
    (["design", *EXO], "--starts", "design.starts", [0, 1, 20, 21]),
    (["design", *EXO], "--rounds", "design.rounds", [0, 1000, 1001]),
    (["recovery", *P0], "--max-cpu-hours", "limits.max_cpu_hours", [0, 1000]),
    (["recovery", *P0], "--max-job-memory-mb", "limits.max_job_memory_mb", [0, 8000]),
]


def _cli_accepts(argv: list[str]) -> bool:
    try:
        build_parser().parse_args(argv)
    except SystemExit as exc:
        assert exc.code == 2
        return False
    return True


def _config_accepts(key: str, value) -> bool:
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    node = config
    *path, last = key.split(".")
    for part in path:
        node = node.setdefault(part, {})
    node[last] = value
    try:
        validate_config(config)
    except ConfigError as err:
        assert f"config key '{key}'" in str(err), str(err)
        return False
    return True


@pytest.mark.parametrize(
    ("head", "option", "key", "values"),
    CASES,
    ids=[f"{c[1]}-{'-'.join(map(str, c[3]))}" for c in CASES],
)
def test_the_option_and_its_config_twin_refuse_the_same_values(
    head, option, key, values, capsys
):
    for value in values:
        text = repr(value) if isinstance(value, float) else str(value)
        cli = _cli_accepts([*head, option, text])
        assert cli == _config_accepts(key, value), (option, value, cli)
    capsys.readouterr()


def test_delays_of_the_command_line_are_the_config_delays(capsys):
    for value, ok in ((0.00099, False), (0.001, True), (2.0, True), (2.0001, False)):
        cli = _cli_accepts(
            ["rightmost", "--tau-b", repr(value), "--kpb", "1", "--kdb", "1"]
        )
        assert cli == ok == _config_accepts("charts.fig3b.tau_b", value), value
    for value, ok in ((100.0, True), (100.001, False), (-100.001, False)):
        argv = ["rightmost", "--tau-b", "0.2", "--kpb", repr(value), "--kdb", "1"]
        assert _cli_accepts(argv) == ok, value
    assert not _cli_accepts(["simulate", *P0, "--t-end", "nan"])
    assert not _cli_accepts(["simulate", *P0, "--t-end", "inf"])
    capsys.readouterr()
