"""The configuration schema: where it is, and the defaults it sets.

Light on purpose (no Snakemake import): the command line takes its defaults from
here, so a default is written once, in the schema.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import Any

import jsonschema
import yaml

__all__ = [
    "NAME_PATTERN",
    "SCHEMA_PATH",
    "Range",
    "default",
    "load_schema",
    "nonlinear_relations",
    "schema_defaults",
    "schema_range",
]

#: The schema (``workflow/schemas/config.schema.yaml``; the package links to it).
SCHEMA_PATH = Path(str(files("delaystab.workflow") / "config.schema.yaml"))

#: Gain-set names: the schema's ``$defs.name.pattern`` (ASCII identifiers), which
#: also constrains the job wildcards.
NAME_PATTERN = "[A-Za-z][A-Za-z0-9_]*"


#: libyaml's safe loader where PyYAML was built with it (10× faster on the schema,
#: which every command reads for its defaults), else the pure-Python one.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_schema(path: str | Path = SCHEMA_PATH) -> dict[str, Any]:
    """The configuration schema as a dict."""
    return yaml.load(Path(path).read_text(), Loader=_LOADER)  # a safe loader


def schema_defaults(schema: str | Path = SCHEMA_PATH) -> dict[str, Any]:
    """The configuration that the schema's defaults alone make (no gain sets)."""
    config: dict[str, Any] = {}
    validator = jsonschema.validators.extend(
        jsonschema.Draft202012Validator, {"properties": _set_defaults}
    )(load_schema(schema))
    for _ in validator.iter_errors(config):  # defaults are set while validating
        pass
    return config


def _set_defaults(validator, properties, instance, schema):
    if isinstance(instance, dict):
        for key, sub in properties.items():
            if "default" in sub:
                instance.setdefault(key, sub["default"])
    yield from jsonschema.Draft202012Validator.VALIDATORS["properties"](
        validator, properties, instance, schema
    )


@lru_cache(maxsize=1)
def _packaged_defaults() -> dict[str, Any]:
    return schema_defaults()


def default(key: str) -> Any:
    """The schema default of a dotted key, e.g. ``default("galerkin.modes")``."""
    value: Any = _packaged_defaults()
    for part in key.split("."):
        value = value[part]
    return copy.deepcopy(value)


@lru_cache(maxsize=1)
def _packaged_schema() -> dict[str, Any]:
    return load_schema()


def _resolve(node: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    """``node`` with its ``$ref`` (into ``$defs``) merged in; its own keys win."""
    ref = node.get("$ref")
    if ref is None:
        return node
    if not ref.startswith("#/"):  # pragma: no cover - the schema has local refs only
        raise ValueError(f"schema: unsupported reference {ref!r}")
    target: Any = root
    for part in ref[2:].split("/"):
        target = target[part]
    merged = dict(_resolve(target, root))
    merged.update({k: v for k, v in node.items() if k != "$ref"})
    return merged


@dataclass(frozen=True)
class Range:
    """The numeric range the schema allows at one key.

    ``lo <= x`` (``lo < x`` if ``lo_open``) and ``x <= hi``; an absent bound is
    infinite. ``integer`` for the schema type ``integer``.
    """

    key: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    integer: bool = False

    def contains(self, value: float) -> bool:
        """Whether ``value`` is finite and within the range."""
        if not math.isfinite(value) or value > self.hi:
            return False
        return value > self.lo if self.lo_open else value >= self.lo

    def describe(self, unit: str = "") -> str:
        """The range in words: ``"in (0, 600] s"``, ``"an integer in 1..100"``."""
        tail = f" {unit}" if unit else ""
        if self.integer:
            lo, hi = int(self.lo), self.hi
            if math.isinf(hi):
                return f"an integer >= {lo}"
            return f"an integer in {lo}..{int(hi)}"
        if math.isinf(self.hi):
            op = ">" if self.lo_open else ">="
            return f"{op} {self.lo:g}{tail}"
        left = "(" if self.lo_open else "["
        return f"in {left}{self.lo:g}, {self.hi:g}]{tail}"


def schema_range(key: str) -> Range:
    """The range of the number at a dotted key of the schema.

    ``key`` walks ``properties`` (``"nonlinear.horizon"``), may start at ``$defs``
    (``"$defs.delay"``) and may end in ``items`` (``"$defs.gains.items"``); every
    ``$ref`` on the way is followed. The command line takes the bounds of every
    option that has a config twin from here, so both refuse the same values.
    """
    root = _packaged_schema()
    node: dict[str, Any] = root
    for part in key.split("."):
        node = _resolve(node, root)
        props = node.get("properties", {})
        node = props[part] if part in props else node[part]
    node = _resolve(node, root)
    types = node.get("type")
    types = types if isinstance(types, list) else [types]
    if not {"number", "integer"} & set(types):
        raise KeyError(f"schema key {key!r} is not a number")
    lo, lo_open = -math.inf, False
    if "exclusiveMinimum" in node:
        lo, lo_open = float(node["exclusiveMinimum"]), True
    if "minimum" in node and float(node["minimum"]) >= lo:
        lo, lo_open = float(node["minimum"]), False
    hi = float(node.get("maximum", math.inf))
    return Range(key, lo, hi, lo_open, "integer" in types and "number" not in types)


def nonlinear_relations(
    values: dict[str, float], name=lambda key: key.rsplit(".", 1)[-1]
) -> list[tuple[str, str]]:
    """The relations between ``nonlinear`` keys that ``values`` breaks.

    ``values`` maps dotted keys (``"nonlinear.window"``, ...) to numbers; a
    relation is checked when all its keys are given. Returns (key, what is
    allowed) pairs, the other keys called by ``name(key)`` (the config writes key
    names, the command line its options), so that both refuse the same values:

    * ``window < horizon`` and ``window < sway.t_end`` (the final window lies in
      the simulated time);
    * ``decision_margin < theta_fall``;
    * ``basin.tol < theta_fall / basin.scan_points`` (below the first scan lean).
    """
    v = values
    out: list[tuple[str, str]] = []

    def has(*keys: str) -> bool:
        return all(f"nonlinear.{k}" in v for k in keys)

    def get(key: str) -> float:
        return v[f"nonlinear.{key}"]

    if has("window", "horizon") and not get("window") < get("horizon"):
        h = name("nonlinear.horizon")
        out.append(("nonlinear.window", f"must be < {h} ({get('horizon'):g})"))
    if has("window", "sway.t_end") and not get("window") < get("sway.t_end"):
        w = name("nonlinear.window")
        out.append(("nonlinear.sway.t_end", f"must be > {w} ({get('window'):g})"))
    if has("decision_margin", "theta_fall") and not (
        get("decision_margin") < get("theta_fall")
    ):
        f = name("nonlinear.theta_fall")
        out.append(
            ("nonlinear.decision_margin", f"must be < {f} ({get('theta_fall'):g})")
        )
    if has("basin.tol", "theta_fall", "basin.scan_points"):
        top = get("theta_fall") / get("basin.scan_points")
        if not get("basin.tol") < top:
            f, n = name("nonlinear.theta_fall"), name("nonlinear.basin.scan_points")
            out.append(("nonlinear.basin.tol", f"must be < {f} / {n} ({top:g})"))
    return out
