"""The workflow configuration: schema defaults, then the checks a schema cannot make.

``workflow/schemas/config.schema.yaml`` (this package's ``config.schema.yaml``) fixes
types, ranges and every default. :func:`validate_config` applies it with
Snakemake's ``validate(..., set_default=True)`` and then :func:`check_config` checks
what the schema cannot express (a stop below its start, names that must exist). Every
mistake becomes one :class:`ConfigError` naming the key path, the value and what is
allowed, before any job starts.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from jsonschema.exceptions import ValidationError, best_match
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from ..geometry.planecurve import check_pd_plane
from ..model.bodies import MODELS
from ..model.modelfile import read_model_file
from ..study.models import FILE_MODEL, ModelSpec, file_sha256
from ..study.sway_outputs import sway_outputs
from ..timedomain.model import DORSI_FIT, PLANTAR_FIT
from ..timedomain.steps import commensurate_step
from .budget import check_budget
from .schema import NAME_PATTERN, SCHEMA_PATH, default, nonlinear_relations

__all__ = [
    "ConfigError",
    "axis_values",
    "check_config",
    "check_model",
    "chunk_combinations",
    "coerce_numbers",
    "scalar_path",
    "study_gain_sets",
    "study_model",
    "validate_config",
]


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key path."""


def _fail(path: str, value: Any, allowed: str) -> None:
    raise ConfigError(f"config key '{path}': got {value!r}; {allowed}")


#: A number as a user writes it. YAML 1.1 (PyYAML) reads ``1e-8`` and ``1E3``
#: (no dot) as strings; to a user they are numbers.
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def coerce_numbers(value: Any) -> Any:
    """``value`` with every string in exponent notation turned into a float.

    No string the schema accepts looks like a number (names start with a letter),
    so nothing else changes. Dicts and lists are updated in place.
    """
    if isinstance(value, dict):
        for key, item in value.items():
            value[key] = coerce_numbers(item)
        return value
    if isinstance(value, list):
        value[:] = [coerce_numbers(item) for item in value]
        return value
    if isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
        return float(value)
    return value


# ------------------------------------------------------------------ schema
def validate_config(config: dict[str, Any], schema: str | Path = SCHEMA_PATH) -> None:
    """Apply the schema (types, ranges, defaults) to ``config`` in place, then
    :func:`check_config`; raise :class:`ConfigError` naming the first bad key.

    Numbers in exponent notation that YAML read as strings (``1e-8``) are taken as
    numbers (:func:`coerce_numbers`). The schema is applied by
    :func:`snakemake.utils.validate` with ``set_default=True``, so every key the
    user leaves out gets its documented default.
    """
    coerce_numbers(config)
    try:
        validate(config, str(Path(schema).resolve()), set_default=True)
    except WorkflowError as err:
        # snakemake raises its WorkflowError while handling jsonschema's error
        cause = err.__context__
        if not isinstance(cause, ValidationError):  # pragma: no cover - defensive
            raise ConfigError(f"config: {err}") from None
        raise ConfigError(_describe(best_match([cause]))) from None
    check_config(config)


def _key_path(parts: Sequence[Any]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def _describe(error: ValidationError) -> str:
    """One line naming the key path of a schema error, its value, what is allowed."""
    path = _key_path(error.absolute_path)
    v, arg = error.validator, error.validator_value
    value = error.instance
    if v == "additionalProperties":
        extra = sorted(set(value) - set(error.schema.get("properties", {})))
        key = _key_path([*error.absolute_path, extra[0]]) if extra else path
        allowed = ", ".join(sorted(error.schema.get("properties", {})))
        return (
            f"config key '{key}': unknown key; allowed keys here: {allowed}"
            if allowed
            else f"config key '{key}': unknown key"
        )
    if v == "required":
        missing = [k for k in arg if k not in value]
        return f"config key '{_key_path([*error.absolute_path, missing[0]])}': " + (
            "this key is required"
        )
    if "propertyNames" in error.schema_path:
        return (
            f"config key '{_key_path([*error.absolute_path, value])}': gain-set names "
            "must be an ASCII letter followed by ASCII letters, digits or underscores"
        )
    return f"config key '{path}': got {_short(value)}; {_allowed(v, arg, error)}"


def _allowed(v: str, arg: Any, error: ValidationError) -> str:
    """What a schema keyword allows, in words."""
    kind = "an integer" if error.schema.get("type") == "integer" else "a number"
    if v == "type":
        return (
            f"expected {_TYPES.get(arg, arg)}"
            if isinstance(arg, str)
            else error.message
        )
    if v == "exclusiveMinimum":
        return f"expected {kind} > {arg}"
    if v == "minimum":
        return f"expected {kind} >= {arg}"
    if v == "maximum":
        return f"expected {kind} <= {arg}"
    if v == "enum":
        return "expected one of " + ", ".join(map(str, arg))
    if v == "minItems":
        return f"expected at least {arg} value(s)"
    if v == "maxItems":
        return f"expected at most {arg} values"
    if v == "uniqueItems":
        return "values must be distinct"
    if v == "minProperties":
        return "expected a non-empty mapping"
    if v == "pattern":
        return (
            "gain-set names must be an ASCII letter followed by ASCII letters, "
            "digits or underscores"
        )
    if v == "oneOf":
        return "expected {start, stop, num} or a list of numbers"
    return error.message


_TYPES = {
    "number": "a number",
    "integer": "an integer",
    "object": "a mapping",
    "array": "a list",
    "string": "a string",
}


def _short(value: Any) -> str:
    if isinstance(value, (list, tuple)) and len(value) > 8:
        return f"<{len(value)} values>"
    return repr(value)


# ---------------------------------------------------------------- semantics
def _number(path: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(path, value, "expected a number")
    if not math.isfinite(value):
        _fail(path, value, "expected a finite number")
    return float(value)


def axis_values(path: str, spec: Any) -> np.ndarray:
    """Values of a schema-valid axis: ``{start, stop, num}`` (inclusive) or a list.

    Raises :class:`ConfigError` naming ``path`` for what the schema lets through:
    non-finite values, ``stop < start``, ``num = 1`` with ``stop != start`` and
    repeated values.
    """
    if isinstance(spec, Mapping):
        start = _number(f"{path}.start", spec["start"])
        stop = _number(f"{path}.stop", spec["stop"])
        num = int(spec["num"])
        if stop < start:
            _fail(f"{path}.stop", spec["stop"], f"must be >= start ({start!r})")
        if num == 1 and stop != start:
            _fail(f"{path}.num", num, "must be >= 2 when stop differs from start")
        return np.linspace(start, stop, num)
    vals = [_number(f"{path}[{i}]", v) for i, v in enumerate(spec)]
    if len(set(vals)) != len(vals):
        _fail(path, spec, "values must be distinct")
    return np.asarray(sorted(vals))


def _known(path: str, names: Sequence[str], gains: Mapping[str, Any]) -> None:
    for i, name in enumerate(names):
        _known_one(f"{path}[{i}]", name, gains)


def _known_one(path: str, name: str, gains: Mapping[str, Any]) -> None:
    if name not in gains:
        _fail(
            path,
            name,
            f"expected the name of a gain set in reflex_gains ({', '.join(gains)})",
        )


def _window(path: str, value: Sequence[float]) -> None:
    lo, hi = (_number(f"{path}[{i}]", v) for i, v in enumerate(value))
    if hi <= lo:
        _fail(path, value, "expected [min, max] with min < max")


def check_config(config: Mapping[str, Any]) -> None:
    """What the schema cannot check, on a schema-valid config with its defaults.

    Non-finite numbers (YAML ``.nan``, ``.inf``), axes with ``stop < start`` or
    repeated values, chart windows with ``max <= min``, gain-set names that are
    not defined in ``reflex_gains``, and work beyond the ``limits`` section
    (:mod:`~delaystab.workflow.budget`); raises :class:`ConfigError`.
    """
    for name, value in config["reflex_gains"].items():
        _gain_numbers(f"reflex_gains.{name}", value)
    model = check_model(config)
    if not scalar_path(model):
        check_model_study(config, model)
        return
    gains = config["reflex_gains"]
    _pairs_only(config, model)
    for key, val in config["constants"].items():
        _number(f"constants.{key}", val)
    for key, val in config["health"].items():
        _number(f"health.{key}", val)
    a = config["area_map"]
    _known("area_map.gains", a["gains"], gains)
    axis_values("area_map.tau_b", a["tau_b"])
    axis_values("area_map.tau_e", a["tau_e"])
    t = config["tau_e_max"]
    _known("tau_e_max.gains", t["gains"], gains)
    axis_values("tau_e_max.tau_b", t["tau_b"])
    c = config["charts"]
    for fig in ("fig2", "fig3b"):
        for key in ("Kpb", "Kdb"):
            _window(f"charts.{fig}.{key}", c[fig][key])
    _number("charts.fig2.Kab", c["fig2"]["Kab"])
    _number("charts.fig2.tau", c["fig2"]["tau"])
    _number("charts.fig3b.tau_b", c["fig3b"]["tau_b"])
    _known("charts.fig3b.points", c["fig3b"]["points"], gains)
    for fig in ("fig4", "fig5"):
        for i, p in enumerate(c[fig]):
            _known_one(f"charts.{fig}[{i}].gains", p["gains"], gains)
            _number(f"charts.{fig}[{i}].tau_b", p["tau_b"])
            _number(f"charts.{fig}[{i}].tau_e", p["tau_e"])
    check_nonlinear(config)  # first: the budget needs the simulator's step grid
    check_budget(config, _fail)
    check_sway_stats(config)


def check_sway_stats(config: Mapping[str, Any]) -> None:
    """The ``sway_stats`` section: finite numbers, a band with f_lo < f_hi, and
    gain-set names of its panels that exist."""
    s = config["sway_stats"]
    _number("sway_stats.noise.intensity", s["noise"]["intensity"])
    _number("sway_stats.noise.tau", s["noise"]["tau"])
    _window("sway_stats.band", s["band"])
    for i, p in enumerate(s["panels"] or ()):
        _known_one(f"sway_stats.panels[{i}].gains", p["gains"], config["reflex_gains"])
        _number(f"sway_stats.panels[{i}].tau_b", p["tau_b"])
        _number(f"sway_stats.panels[{i}].tau_e", p["tau_e"])


def check_nonlinear(config: Mapping[str, Any]) -> None:
    """The ``nonlinear`` section: finite numbers, ranges between keys, and (when
    enabled) what the simulator needs: the torque scale of eqs. 20, one gain set
    per Fig. 5 panel (the maps are indexed by it), and a step that divides every
    panel's delays and the sway output step."""
    nl = config["nonlinear"]
    for key in ("max_step", "theta_fall", "horizon", "window", "decision_margin"):
        _number(f"nonlinear.{key}", nl[key])
    sway, basin = nl["sway"], nl["basin"]
    for key in ("theta0", "t_end", "dt_out"):
        _number(f"nonlinear.sway.{key}", sway[key])
    if sway["torque_limit"] is not None:
        _number("nonlinear.sway.torque_limit", sway["torque_limit"])
    for i, lim in enumerate(basin["torque_limits"]):
        if lim is not None:
            _number(f"nonlinear.basin.torque_limits[{i}]", lim)
    for key in ("tol", "reference_lean"):
        _number(f"nonlinear.basin.{key}", basin[key])
    keys = {
        "nonlinear.window": nl["window"],
        "nonlinear.horizon": nl["horizon"],
        "nonlinear.sway.t_end": sway["t_end"],
        "nonlinear.decision_margin": nl["decision_margin"],
        "nonlinear.theta_fall": nl["theta_fall"],
        "nonlinear.basin.tol": basin["tol"],
        "nonlinear.basin.scan_points": basin["scan_points"],
    }
    for key, allowed in nonlinear_relations(keys):
        _fail(key, keys[key], allowed)
    if not basin["reference_lean"] <= nl["theta_fall"]:
        _fail(
            "nonlinear.basin.reference_lean",
            basin["reference_lean"],
            "must be <= theta_fall",
        )
    if nl["enabled"]:
        _check_simulable(config)


def _check_simulable(config: Mapping[str, Any]) -> None:
    upright = PLANTAR_FIT[2] - DORSI_FIT[2]
    scale = config["constants"]["torque_scale"]
    if abs(scale - upright) > 1e-9 * upright:
        _fail(
            "constants.torque_scale",
            scale,
            f"the nonlinear model needs T_theta^P(0) - T_theta^D(0) = {upright:.2f} of "
            "eqs. 20 (or set nonlinear.enabled: false)",
        )
    nl = config["nonlinear"]
    seen: dict[str, int] = {}
    for i, p in enumerate(config["charts"]["fig5"]):
        if p["gains"] in seen:
            _fail(
                f"charts.fig5[{i}].gains",
                p["gains"],
                f"already panel {seen[p['gains']]}: the recovery maps need one Fig. 5 "
                "panel per gain set (or set nonlinear.enabled: false)",
            )
        seen[p["gains"]] = i
    for fig in ("fig4", "fig5"):
        for i, p in enumerate(config["charts"][fig]):
            try:
                commensurate_step(
                    (p["tau_b"], p["tau_e"], nl["sway"]["dt_out"]), nl["max_step"]
                )
            except ValueError as exc:
                _fail("nonlinear.max_step", nl["max_step"], f"charts.{fig}[{i}]: {exc}")


def chunk_combinations(
    tau_b: np.ndarray, tau_e: np.ndarray, chunk_size: int
) -> list[list[tuple[int, int]]]:
    """Split the (τ_b, τ_e) index grid into chunks, row-major, deterministically.

    Returns a list of chunks, each a list of ``(i_b, i_e)`` index pairs.
    """
    pairs = [(i, j) for i in range(len(tau_b)) for j in range(len(tau_e))]
    return [pairs[k : k + chunk_size] for k in range(0, len(pairs), chunk_size)]


# ------------------------------------------------------------------- model
#: Parameters a study sets itself: the delay from its tau_b axes, the gains
#: from reflex_gains.
STUDY_PARAMETERS = ("tau_b", "Kpb", "Kdb", "K_P", "K_D")


def _gain_numbers(path: str, value: Any) -> None:
    """Every number of a gain set (a pair or {K_P, K_D} matrices) is finite."""
    if isinstance(value, Mapping):
        for key, rows in value.items():
            for i, row in enumerate(rows):
                for j, v in enumerate(row):
                    _number(f"{path}.{key}[{i}][{j}]", v)
        return
    for i, v in enumerate(value):
        _number(f"{path}[{i}]", v)


def study_model(config: Mapping[str, Any]) -> ModelSpec:
    """The study's model (the ``model`` section of a validated config)."""
    m = config["model"]
    if m["file"] is not None:
        return ModelSpec(FILE_MODEL, "{}", str(m["file"]), file_sha256(m["file"]))
    return ModelSpec(str(m["name"]), json.dumps(dict(m["parameters"]), sort_keys=True))


def scalar_path(model: ModelSpec) -> bool:
    """Whether the study runs the paper's scalar path: model ``paper`` with every
    parameter 0 (no exoskeleton inertia, no torque lag), i.e. eq. 27."""
    return model.name == "paper" and all(float(v) == 0 for v in model.params.values())


def file_gain_set(model: ModelSpec) -> str:
    """The one gain set of a model file: the file's stem."""
    return Path(model.file).stem


def study_gain_sets(
    config: Mapping[str, Any], model: ModelSpec
) -> dict[str, dict[str, Any]]:
    """Every gain set the study may name, as model parameters: ``{Kpb, Kdb}`` for
    a pair, ``{K_P, K_D}`` for matrices; a model file has one, named after its
    stem, with no parameters (its reflex terms are its own)."""
    if model.name == FILE_MODEL:
        return {file_gain_set(model): {}}
    out: dict[str, dict[str, Any]] = {}
    for name, value in config["reflex_gains"].items():
        if isinstance(value, Mapping):
            out[name] = {"K_P": value["K_P"], "K_D": value["K_D"]}
        else:
            out[name] = {"Kpb": float(value[0]), "Kdb": float(value[1])}
    return out


def check_model(config: Mapping[str, Any]) -> ModelSpec:
    """The ``model`` section: a built-in model with parameters in their ranges
    (:data:`delaystab.model.bodies.MODELS`), or a model file read and checked
    (:func:`delaystab.model.modelfile.read_model_file`) with one non-plane delay
    and a PD plane; raises :class:`ConfigError` naming the key."""
    m = config["model"]
    if m["file"] is not None:
        return _check_model_file(config)
    name = m["name"]
    table = {p.name: p for p in MODELS[name]}
    for key, value in m["parameters"].items():
        path = f"model.parameters.{key}"
        if key in STUDY_PARAMETERS and key in table:
            what = (
                "the tau_b axes (area_map.tau_b, charts.fig4/fig5 tau_b)"
                if key == "tau_b"
                else "reflex_gains"
            )
            _fail(path, value, f"set by the study: it comes from {what}")
        if key not in table:
            allowed = [k for k in table if k not in STUDY_PARAMETERS]
            _fail(
                path,
                value,
                f"not a parameter of model {name!r} (its parameters: "
                f"{', '.join(allowed)}; docs/model.md)",
            )
        p = table[key]
        try:
            p.check(value)
        except ValueError:
            what = "a number" if not p.shape else f"a {p.shape[0]}x{p.shape[1]} matrix"
            _fail(
                path,
                value,
                f"expected {what} in [{p.lo:g}, {p.hi:g}] {p.unit} ({p.doc})",
            )
    return study_model(config)


def _check_model_file(config: Mapping[str, Any]) -> ModelSpec:
    m = config["model"]
    path = m["file"]
    if m["name"] != "paper":
        _fail(
            "model.name",
            m["name"],
            "give model.name or model.file, not both (model.file is set)",
        )
    if m["parameters"]:
        _fail(
            "model.parameters",
            m["parameters"],
            "a model file has no named parameters; write them into the file",
        )
    try:
        system = read_model_file(path).system
    except ValueError as err:
        _fail("model.file", path, str(err))
    if system.plane is None:
        _fail("model.file", path, "the file needs a plane: the study's (Kpe, Kde)")
    if len(system.delays) != 1:
        _fail(
            "model.file",
            path,
            f"the file has {len(system.delays)} non-plane delays; the tau_b axes "
            "replace exactly one (write the others into a file per study)",
        )
    try:
        check_pd_plane(system)
    except ValueError as err:
        _fail("model.file", path, str(err))
    stem = Path(path).stem
    if not re.fullmatch(NAME_PATTERN, stem):
        _fail(
            "model.file",
            path,
            "its stem names the study's gain set: an ASCII letter followed by "
            "ASCII letters, digits or underscores",
        )
    if stem in config["reflex_gains"]:
        _fail(
            "model.file",
            path,
            f"its gain set {stem!r} (the file's stem) is also a key of "
            "reflex_gains; rename the file or the key",
        )
    return study_model(config)


def _form(model: ModelSpec) -> str:
    return "matrices" if model.name == "double-pendulum" else "pair"


def _check_form(
    path: str, name: str, config: Mapping[str, Any], model: ModelSpec
) -> None:
    """Gain set ``name`` (named at ``path``) exists and has the model's form."""
    sets = study_gain_sets(config, model)
    if model.name == FILE_MODEL:
        if name not in sets:
            _fail(
                path,
                name,
                "a model file's reflex terms are its own: its one gain set is "
                f"{file_gain_set(model)!r} (the file's stem)",
            )
        return
    _known_one(path, name, config["reflex_gains"])
    is_pair = "Kpb" in sets[name]
    if _form(model) == "pair" and not is_pair:
        _fail(
            path,
            name,
            f"model {model.name} takes gain sets [Kpb_bar, Kdb_bar]; "
            f"reflex_gains.{name} holds K_P, K_D",
        )
    if _form(model) == "matrices" and is_pair:
        _fail(
            path,
            name,
            f"model {model.name} takes gain sets {{K_P: 2x2, K_D: 2x2}} (N m/rad, "
            f"N m s/rad; joint order ankle, hip); reflex_gains.{name} is a pair",
        )


def _pairs_only(config: Mapping[str, Any], model: ModelSpec) -> None:
    """On the scalar path every gain set a product names is a pair."""
    c = config["charts"]
    named = [
        (f"area_map.gains[{i}]", g) for i, g in enumerate(config["area_map"]["gains"])
    ]
    named += [
        (f"tau_e_max.gains[{i}]", g) for i, g in enumerate(config["tau_e_max"]["gains"])
    ]
    named += [
        (f"charts.fig3b.points[{i}]", g) for i, g in enumerate(c["fig3b"]["points"])
    ]
    for fig in ("fig4", "fig5"):
        named += [
            (f"charts.{fig}[{i}].gains", p["gains"]) for i, p in enumerate(c[fig])
        ]
    for i, p in enumerate(config["sway_stats"]["panels"] or ()):
        named.append((f"sway_stats.panels[{i}].gains", p["gains"]))
    for path, name in named:
        if name in config["reflex_gains"]:
            _check_form(path, name, config, model)


def check_model_study(config: Mapping[str, Any], model: ModelSpec) -> None:
    """A study on another model than the paper's scalar path: the paper's body
    constants, no nonlinear model (the paper's body only), every gain set named
    by the area map, τ_e*, the Fig. 4/5 panels and the sway maps of the model's
    form, the axes, the work limits and a sway output the model defines."""
    label = model.file if model.name == FILE_MODEL else model.name
    for key, val in config["constants"].items():
        _number(f"constants.{key}", val)
        if val != default(f"constants.{key}"):
            _fail(
                f"constants.{key}",
                val,
                f"the constants are the paper's scalar path's; model {label} has "
                "its own body (docs/model.md): leave constants at their defaults",
            )
    if config["nonlinear"]["enabled"]:
        _fail(
            "nonlinear.enabled",
            True,
            "the nonlinear model (eqs. 17-22) is the paper's body only; set "
            f"nonlinear.enabled: false for model {label}",
        )
    for key, val in config["health"].items():
        _number(f"health.{key}", val)
    a = config["area_map"]
    for i, name in enumerate(a["gains"]):
        _check_form(f"area_map.gains[{i}]", name, config, model)
    axis_values("area_map.tau_b", a["tau_b"])
    axis_values("area_map.tau_e", a["tau_e"])
    t = config["tau_e_max"]
    for i, name in enumerate(t["gains"]):
        _check_form(f"tau_e_max.gains[{i}]", name, config, model)
    axis_values("tau_e_max.tau_b", t["tau_b"])
    c = config["charts"]
    for fig in ("fig4", "fig5"):
        for i, p in enumerate(c[fig]):
            _check_form(f"charts.{fig}[{i}].gains", p["gains"], config, model)
            _number(f"charts.{fig}[{i}].tau_b", p["tau_b"])
            _number(f"charts.{fig}[{i}].tau_e", p["tau_e"])
    check_nonlinear(config)
    check_budget(config, _fail)
    check_model_sway_stats(config, model)


def check_model_sway_stats(config: Mapping[str, Any], model: ModelSpec) -> None:
    """The ``sway_stats`` section of a model study: as :func:`check_sway_stats`,
    its panels' gain sets of the model's form, and an output the model defines
    (:func:`~delaystab.study.sway_outputs.sway_outputs`)."""
    s = config["sway_stats"]
    _number("sway_stats.noise.intensity", s["noise"]["intensity"])
    _number("sway_stats.noise.tau", s["noise"]["tau"])
    _window("sway_stats.band", s["band"])
    for i, p in enumerate(s["panels"] or ()):
        _check_form(f"sway_stats.panels[{i}].gains", p["gains"], config, model)
        _number(f"sway_stats.panels[{i}].tau_b", p["tau_b"])
        _number(f"sway_stats.panels[{i}].tau_e", p["tau_e"])
    allowed = sway_outputs(model)
    if s["output"] not in allowed:
        label = model.file if model.name == FILE_MODEL else model.name
        _fail(
            "sway_stats.output",
            s["output"],
            f"model {label} defines the sway outputs {', '.join(allowed)} "
            "(docs/sway.md)",
        )
