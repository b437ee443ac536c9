"""The nonlinear section of the configuration: documented defaults and checks."""

import copy
from pathlib import Path

import pytest
import yaml

from delaystab.workflow.config import ConfigError, validate_config
from delaystab.workflow.plan import Plan
from delaystab.workflow.schema import default

ROOT = Path(__file__).resolve().parents[3]


def _config(**nonlinear):
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg = copy.deepcopy(cfg)
    for key, value in nonlinear.items():
        *path, last = key.split("__")
        node = cfg["nonlinear"]
        for p in path:
            node = node[p]
        node[last] = value
    return cfg


def test_config_yaml_documents_the_schema_defaults_of_the_nonlinear_section():
    assert _config()["nonlinear"] == default("nonlinear")


def test_the_default_config_plans_the_nonlinear_jobs():
    cfg = _config()
    validate_config(cfg)
    plan = Plan(cfg)
    assert plan.sway_figures == ["fig4", "fig5"]
    assert [p[0] for p in plan.sway_spec("fig5").panels] == ["fig5a", "fig5b", "fig5c"]
    assert plan.basin_panels == {"P1": "fig5a", "P2": "fig5b", "P3": "fig5c"}
    assert plan.basin_points == 450 and plan.basin_chunks == 1
    spec = plan.recovery_chunk_spec("P2", 0)
    assert (spec.tau_e, spec.start, spec.stop) == (0.071, 0, 450)
    assert spec.torque_limits == (float("inf"), 20.0)
    assert "results/recovery.nc" in plan.targets()


def test_disabled_plans_nothing_nonlinear():
    cfg = _config(enabled=False)
    validate_config(cfg)
    plan = Plan(cfg)
    assert plan.sway_figures == [] and plan.basin_panels == {}
    names = {f.name for f in plan.figures()}
    assert not names & {"sway4", "sway5", "recovery"}
    # (sway_stats.nc, tables/sway.csv and their figure are the linear model's)
    linear = {"results/sway_stats.nc", "results/tables/sway.csv"}
    assert not any(
        "recovery" in t or ("sway" in t and "sway_stats" not in t and t not in linear)
        for t in plan.targets()
    )


@pytest.mark.parametrize(
    ("edit", "key"),
    [
        ({"window": 40}, "nonlinear.window"),
        ({"sway__t_end": 1.0}, "nonlinear.sway.t_end"),
        ({"basin__tol": 0.05}, "nonlinear.basin.tol"),
        ({"basin__reference_lean": 0.2}, "nonlinear.basin.reference_lean"),
        ({"decision_margin": 0.2}, "nonlinear.decision_margin"),
        ({"sway__torque_limit": -1}, "nonlinear.sway.torque_limit"),
        (
            {"basin__torque_limits": [None, float("nan")]},
            "nonlinear.basin.torque_limits[1]",
        ),
        ({"basin__torque_limits": [20, 20]}, "nonlinear.basin.torque_limits"),
        ({"sway__dt_out": 0.0033333}, "nonlinear.max_step"),
        ({"velocity_model": "hill"}, "nonlinear.velocity_model"),
        ({"enabled": "maybe"}, "nonlinear.enabled"),
        ({"basin__resolution": 1}, "nonlinear.basin.resolution"),
        ({"max_step": 0.2}, "nonlinear.max_step"),
    ],
)
def test_bad_nonlinear_values_name_their_key(edit, key):
    with pytest.raises(ConfigError) as err:
        validate_config(_config(**edit))
    assert f"config key '{key}'" in str(err.value)


def test_the_model_needs_the_torque_scale_of_eqs_20_and_one_panel_per_gain_set():
    cfg = _config()
    cfg["constants"]["torque_scale"] = 300.0
    with pytest.raises(ConfigError, match=r"constants\.torque_scale"):
        validate_config(cfg)
    cfg["nonlinear"]["enabled"] = False
    validate_config(cfg)  # fine without the nonlinear model
    cfg = _config()
    cfg["charts"]["fig5"] = [
        {"gains": "P1", "tau_b": 0.2, "tau_e": 0.1},
        {"gains": "P1", "tau_b": 0.2, "tau_e": 0.08},
    ]
    with pytest.raises(ConfigError, match=r"charts\.fig5\[1\]\.gains"):
        validate_config(cfg)
