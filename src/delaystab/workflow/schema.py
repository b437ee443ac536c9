"""The configuration schema: where it is, and the defaults it sets.

Light on purpose (no Snakemake import): the command line takes its defaults from
here, so a default is written once, in the schema.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import Any

import jsonschema
import yaml

__all__ = ["NAME_PATTERN", "SCHEMA_PATH", "default", "load_schema", "schema_defaults"]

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
