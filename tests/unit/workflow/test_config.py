"""Config validation: schema defaults first, then the semantic checks.

The end-to-end version (through ``snakemake -n``) is in
tests/workflow/test_reliability.py; here every class of mistake is checked
directly and quickly.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from delaystab.workflow.config import (
    ConfigError,
    axis_values,
    chunk_combinations,
    validate_config,
)
from delaystab.workflow.schema import SCHEMA_PATH, default, load_schema, schema_defaults

from ...workflow.conftest import ROOT

BASE = {
    "reflex_gains": {
        "P0": [2.13, 0.69],
        "P1": [1.8, 1.0],
        "P2": [3.5, 1.6],
        "P3": [3.5, 0.4],
    }
}


def _with(path: str, value):
    """The minimal config with one dotted key set (lists index with [i])."""
    config = copy.deepcopy(BASE)
    node = config
    keys = path.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value
    return config


def test_defaults_fill_a_minimal_config():
    config = copy.deepcopy(BASE)
    validate_config(config)
    assert config["galerkin"]["modes"] == 14
    assert config["area_map"]["chunk_size"] == 75
    assert config["tau_e_max"]["scan_points"] == 100
    assert config["charts"]["fig4"][1] == {"gains": "P0", "tau_b": 0.2, "tau_e": 0.067}


def test_config_yaml_documents_exactly_the_schema_defaults():
    """The commented config/config.yaml and the schema cannot drift apart."""
    documented = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    defaults = schema_defaults()
    assert set(documented) == set(defaults) | {"reflex_gains"}
    for key, value in defaults.items():
        assert documented[key] == value, key


def test_every_schema_key_has_a_description_and_every_leaf_a_default():
    def walk(props, path):
        for key, sub in props.items():
            where = f"{path}.{key}" if path else key
            assert sub.get("description"), where
            if key != "reflex_gains":
                assert "default" in sub, where
            if "properties" in sub:
                walk(sub["properties"], where)

    walk(load_schema(SCHEMA_PATH)["properties"], "")
    assert default("galerkin.modes") == 14


BAD = [
    ("area_map.tau_b", {"start": -0.1, "stop": 0.2, "num": 3}, "area_map.tau_b.start"),
    ("area_map.tau_e", [0.05, 0.0], "area_map.tau_e[1]"),
    ("area_map.tau_e", {"start": 0.1, "stop": 0.05, "num": 3}, "area_map.tau_e.stop"),
    ("area_map.tau_e", {"start": 0.1, "stop": 0.2, "num": 1}, "area_map.tau_e.num"),
    ("area_map.tau_e", [0.05, 0.05], "area_map.tau_e"),
    ("area_map.tau_e", [0.05, float("nan")], "area_map.tau_e[1]"),
    ("area_map.tau_b", [0.1, float("inf")], "area_map.tau_b[1]"),
    ("area_map.gains", ["P0", "P9"], "area_map.gains[1]"),
    ("area_map.gains", ["P0", "P0"], "area_map.gains"),
    ("area_map.resolution", 3, "area_map.resolution"),
    ("galerkin.modes", 65, "galerkin.modes"),
    ("constants.gravity", float("nan"), "constants.gravity"),
    ("health.max_residual", -1.0, "health.max_residual"),
    ("charts.fig2.Kpb", [10, 5], "charts.fig2.Kpb"),
    ("charts.fig3b.points", ["P0", "Q1"], "charts.fig3b.points[1]"),
    (
        "charts.fig4",
        [{"gains": "P9", "tau_b": 0.2, "tau_e": 0.1}],
        "charts.fig4[0].gains",
    ),
    ("charts.fig5", [{"gains": "P1", "tau_b": 0.2}], "charts.fig5[0].tau_e"),
    ("charts.fig4", [], "charts.fig4"),
    ("figures.formats", ["png", "png"], "figures.formats"),
    ("figures.formats", ["jpg"], "figures.formats[0]"),
    ("figures.dpi", 10, "figures.dpi"),
    ("tau_e_max.gains", [], "tau_e_max.gains"),
    ("reflex_gains.Pé", [1.0, 1.0], "reflex_gains.Pé"),
    ("reflex_gains.P4", [1.0], "reflex_gains.P4"),
    ("reflex_gains.P4", [1.0, "x"], "reflex_gains.P4[1]"),
    ("area_map.window", "quadrant", "area_map.window"),
    ("area_mapp", {}, "area_mapp"),
]


@pytest.mark.parametrize(("key", "value", "named"), BAD, ids=[b[2] for b in BAD])
def test_a_bad_value_is_one_error_naming_its_key(key, value, named):
    with pytest.raises(ConfigError) as err:
        validate_config(_with(key, value))
    message = str(err.value)
    assert message.startswith(f"config key '{named}'"), message
    assert "\n" not in message


def test_axis_values_and_chunks():
    np.testing.assert_allclose(
        axis_values("a", {"start": 0.1, "stop": 0.2, "num": 3}), [0.1, 0.15, 0.2]
    )
    np.testing.assert_array_equal(axis_values("a", [0.3, 0.1]), [0.1, 0.3])
    chunks = chunk_combinations(np.zeros(3), np.zeros(2), 4)
    assert chunks == [[(0, 0), (0, 1), (1, 0), (1, 1)], [(2, 0), (2, 1)]]
