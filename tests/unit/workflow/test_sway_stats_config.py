"""The sway_stats section: documented defaults equal the schema's, and the plan
turns it into the spec and targets of the sway-statistics job."""

import copy
from pathlib import Path

import pytest
import yaml

from delaystab.workflow.config import ConfigError, validate_config
from delaystab.workflow.plan import SWAY_STATS_FIGURES, Plan
from delaystab.workflow.schema import schema_defaults

ROOT = Path(__file__).resolve().parents[3]


def _config() -> dict:
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def test_config_yaml_documents_the_schema_defaults_of_sway_stats():
    assert _config()["sway_stats"] == schema_defaults()["sway_stats"]


def test_default_panels_are_the_fig4_and_fig5_charts():
    cfg = _config()
    validate_config(cfg)
    plan = Plan(cfg)
    spec = plan.sway_stats_spec()
    assert [p[0] for p in spec.panels] == [
        "fig4a", "fig4b", "fig4c", "fig5a", "fig5b", "fig5c"
    ]  # fmt: skip
    assert spec.panels[4][1:] == ("P2", (3.5, 1.6), 0.2, 0.071)
    assert spec.resolution == 101 and spec.band == (0.15, 5.0)
    assert spec.output == "theta" and spec.noise_tau == 0.0
    assert spec.design_rounds == cfg["design"]["rounds"]
    targets = plan.targets()
    assert {"results/sway_stats.nc", "results/tables/sway.csv"} <= set(targets)
    assert {f.name for f in plan.figures()} >= set(SWAY_STATS_FIGURES)


def test_listed_panels_and_the_off_switch():
    cfg = _config()
    cfg["sway_stats"] = {
        "panels": [{"gains": "P3", "tau_b": 0.15, "tau_e": 0.08}],
        "output": "cop",
        "noise": {"tau": 0.1},
    }
    validate_config(cfg)
    spec = Plan(cfg).sway_stats_spec()
    assert spec.panels == (("sway_a", "P3", (3.5, 0.4), 0.15, 0.08),)
    assert spec.output == "cop" and spec.noise_tau == 0.1
    off = copy.deepcopy(_config())
    off["sway_stats"] = {"enabled": False}
    validate_config(off)
    plan = Plan(off)
    assert not {"results/sway_stats.nc", "results/tables/sway.csv"} & set(
        plan.targets()
    )
    assert not {f.name for f in plan.figures()} & set(SWAY_STATS_FIGURES)


def test_band_upside_down_names_the_key():
    cfg = _config()
    cfg["sway_stats"] = {"band": [5.0, 0.15]}
    with pytest.raises(ConfigError, match=r"sway_stats\.band"):
        validate_config(cfg)
