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

from ...bad_inputs import BAD_CONFIGS, GOOD_CONFIGS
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


def _overlaid(overlay: str) -> dict:
    """config/config.yaml with a YAML overlay merged key by key, as Snakemake does."""
    from snakemake.utils import update_config

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(config, yaml.safe_load(overlay))
    return config


@pytest.mark.parametrize(
    ("what", "overlay", "named"), BAD_CONFIGS, ids=[b[0] for b in BAD_CONFIGS]
)
def test_a_bad_value_is_one_error_naming_its_key(what, overlay, named):
    with pytest.raises(ConfigError) as err:
        validate_config(_overlaid(overlay))
    message = str(err.value)
    assert message.startswith(f"config key '{named}'"), message
    assert "\n" not in message


@pytest.mark.parametrize(("what", "overlay"), GOOD_CONFIGS)
def test_numbers_as_a_user_writes_them_are_accepted(what, overlay):
    config = _overlaid(overlay)
    validate_config(config)
    assert config["health"]["max_residual"] == 1e-8


def test_axis_values_and_chunks():
    np.testing.assert_allclose(
        axis_values("a", {"start": 0.1, "stop": 0.2, "num": 3}), [0.1, 0.15, 0.2]
    )
    np.testing.assert_array_equal(axis_values("a", [0.3, 0.1]), [0.1, 0.3])
    chunks = chunk_combinations(np.zeros(3), np.zeros(2), 4)
    assert chunks == [[(0, 0), (0, 1), (1, 0), (1, 1)], [(2, 0), (2, 1)]]
