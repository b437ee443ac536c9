"""The design section of the config: documented defaults equal the schema's, and
the plan turns it into the specs of the jobs that use it."""

from pathlib import Path

import yaml

from delaystab.workflow.config import validate_config
from delaystab.workflow.plan import DESIGN_FIGURES, Plan
from delaystab.workflow.schema import schema_defaults

ROOT = Path(__file__).resolve().parents[3]


def _config() -> dict:
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def test_config_yaml_documents_the_schema_defaults_of_design():
    assert _config()["design"] == schema_defaults()["design"]
    assert set(schema_defaults()["design"]) == {
        "enabled",
        "grid",
        "starts",
        "rounds",
        "tau_max",
        "gain_max",
    }


def test_plan_with_and_without_design():
    cfg = _config()
    validate_config(cfg)
    plan = Plan(cfg)
    spec = plan.chunk_spec("P0", 0)
    assert spec.design.enabled and spec.design.rounds == cfg["design"]["rounds"]
    assert "results/design.nc" in plan.targets()
    assert {f.name for f in plan.figures()} >= set(DESIGN_FIGURES)
    cfg["design"]["enabled"] = False
    off = Plan(cfg)
    assert not off.chunk_spec("P0", 0).design.enabled
    assert off.chunk_spec("P0", 0).design.rounds == 0  # other keys do not rerun
    assert "results/design.nc" not in off.targets()
    assert not {f.name for f in off.figures()} & set(DESIGN_FIGURES)
