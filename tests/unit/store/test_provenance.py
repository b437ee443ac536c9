"""Provenance attributes: version, commit, config hash, history."""

from __future__ import annotations

import json
import re

from delaystab._version import __version__
from delaystab.store.provenance import config_hash, git_commit, provenance_attrs


def test_provenance_attributes():
    a = provenance_attrs(modes=14, config={"b": 1, "a": [1, 2]}, what="test", x=3)
    assert a["delaystab_version"] == __version__
    assert a["galerkin_modes"] == 14
    assert a["git_commit"] == git_commit()
    assert json.loads(a["config_json"]) == {"a": [1, 2], "b": 1}
    assert a["config_sha256"] == config_hash({"a": [1, 2], "b": 1})
    assert a["x"] == 3
    assert re.match(
        r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00 delaystab .*: test$", a["history"]
    )


def test_config_hash_ignores_key_order_but_not_values():
    assert config_hash({"a": 1, "b": 2}) == config_hash({"b": 2, "a": 1})
    assert config_hash({"a": 1}) != config_hash({"a": 2})
    assert len(config_hash({})) == 64


def test_without_modes_or_config_those_keys_are_absent():
    a = provenance_attrs(what="x")
    assert "galerkin_modes" not in a and "config_sha256" not in a
    assert git_commit() == "unknown" or re.fullmatch(
        r"[0-9a-f]{40}(-dirty)?", a["git_commit"]
    )
