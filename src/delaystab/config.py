"""The workflow configuration: checks a schema cannot express, and derived values.

The YAML in ``config/config.yaml`` is the user's documentation; the JSON schema in
``workflow/schemas/config.schema.yaml`` fixes types. :func:`check_config` runs before
any job and turns every mistake into one :class:`ConfigError` naming the key path,
the value, and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["ConfigError", "axis_values", "check_config", "chunk_combinations"]

#: Largest number of values on one delay axis or gain-map axis.
MAX_AXIS = 10_000

_TOP = {
    "galerkin",
    "constants",
    "reflex_gains",
    "area_map",
    "charts",
    "figures",
    "tau_e_max",
    "health",
}


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key path."""


def _fail(path: str, value: Any, allowed: str) -> None:
    raise ConfigError(f"config key '{path}': got {value!r}; {allowed}")


def _number(
    path: str, value: Any, *, positive: bool = False, nonnegative: bool = False
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(path, value, "expected a number")
    if not math.isfinite(value):
        _fail(path, value, "expected a finite number")
    if positive and value <= 0:
        _fail(path, value, "expected a number > 0")
    if nonnegative and value < 0:
        _fail(path, value, "expected a number >= 0")
    return float(value)


def _integer(path: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        _fail(path, value, f"expected an integer in {lo}..{hi}")
    if not lo <= value <= hi:
        _fail(path, value, f"expected an integer in {lo}..{hi}")
    return int(value)


def _keys(
    path: str, value: Any, allowed: set[str], required: set[str] = frozenset()
) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        _fail(path, value, "expected a mapping")
    for key in value:
        if key not in allowed:
            _fail(
                f"{path}.{key}" if path else str(key),
                value[key],
                f"unknown key; allowed keys here: {', '.join(sorted(allowed))}",
            )
    for key in required:
        if key not in value:
            _fail(f"{path}.{key}" if path else key, None, "this key is required")
    return value


def axis_values(path: str, spec: Any, *, positive: bool = True) -> np.ndarray:
    """Values of an axis given as ``{start, stop, num}`` (inclusive) or a list.

    Raises :class:`ConfigError` naming ``path`` for anything else.
    """
    if isinstance(spec, Mapping):
        _keys(path, spec, {"start", "stop", "num"}, {"start", "stop", "num"})
        start = _number(f"{path}.start", spec["start"], positive=positive)
        stop = _number(f"{path}.stop", spec["stop"], positive=positive)
        num = _integer(f"{path}.num", spec["num"], 1, MAX_AXIS)
        if stop < start:
            _fail(f"{path}.stop", spec["stop"], f"must be >= start ({start!r})")
        if num == 1 and stop != start:
            _fail(f"{path}.num", num, "must be >= 2 when stop differs from start")
        return np.linspace(start, stop, num)
    if isinstance(spec, Sequence) and not isinstance(spec, str):
        if len(spec) == 0:
            _fail(path, spec, "expected a non-empty list of values")
        if len(spec) > MAX_AXIS:
            _fail(path, f"<{len(spec)} values>", f"at most {MAX_AXIS} values")
        vals = [
            _number(f"{path}[{i}]", v, positive=positive) for i, v in enumerate(spec)
        ]
        if len(set(vals)) != len(vals):
            _fail(path, spec, "values must be distinct")
        return np.asarray(sorted(vals))
    _fail(path, spec, "expected {start, stop, num} or a list of numbers")
    raise AssertionError  # unreachable


def _pair(path: str, value: Any, expected: str) -> tuple[float, float]:
    if isinstance(value, str) or not isinstance(value, Sequence) or len(value) != 2:
        _fail(path, value, expected)
    return (_number(f"{path}[0]", value[0]), _number(f"{path}[1]", value[1]))


def _gain_pair(path: str, value: Any) -> tuple[float, float]:
    return _pair(path, value, "expected two finite numbers [Kpb_bar, Kdb_bar]")


def _window(path: str, value: Any) -> tuple[float, float]:
    lo, hi = _pair(path, value, "expected [min, max]")
    if hi <= lo:
        _fail(path, value, "expected min < max")
    return lo, hi


def _gains_name(path: str, value: Any, gains: Mapping[str, Any]) -> str:
    if not isinstance(value, str) or value not in gains:
        _fail(
            path,
            value,
            f"expected the name of a gain set in reflex_gains ({', '.join(gains)})",
        )
    return value


def check_config(config: Mapping[str, Any]) -> None:
    """Validate the merged workflow configuration; raise :class:`ConfigError`.

    Checks everything a user can get wrong by hand: unknown keys, non-numeric, NaN
    or infinite values, non-positive delays, ``stop < start``, axes with fewer than
    one or more than :data:`MAX_AXIS` values, empty lists, gain pairs that are not
    two finite numbers, gain-set names that are not defined, and Galerkin orders
    that are not integers ≥ 2.
    """
    _keys("", config, _TOP, {"galerkin", "constants", "reflex_gains", "area_map"})
    g = _keys("galerkin", config["galerkin"], {"modes"}, {"modes"})
    _integer("galerkin.modes", g["modes"], 2, 64)
    c = _keys(
        "constants",
        config["constants"],
        {"mass", "length", "inertia", "gravity", "torque_scale"},
    )
    for key, val in c.items():
        _number(f"constants.{key}", val, positive=True)
    gains = config["reflex_gains"]
    if not isinstance(gains, Mapping) or not gains:
        _fail("reflex_gains", gains, "expected a non-empty mapping name: [Kpb, Kdb]")
    for name, pair in gains.items():
        if not isinstance(name, str) or not name.replace("_", "").isalnum():
            _fail(
                f"reflex_gains.{name}",
                pair,
                "gain-set names must be letters, digits and underscores",
            )
        _gain_pair(f"reflex_gains.{name}", pair)
    a = _keys(
        "area_map",
        config["area_map"],
        {
            "gains",
            "tau_b",
            "tau_e",
            "resolution",
            "chunk_size",
            "window",
            "health_modes_offset",
        },
        {"gains", "tau_b", "tau_e"},
    )
    names = a["gains"]
    if isinstance(names, str) or not isinstance(names, Sequence) or not names:
        _fail("area_map.gains", names, "expected a non-empty list of gain-set names")
    for i, name in enumerate(names):
        _gains_name(f"area_map.gains[{i}]", name, gains)
    if len(set(names)) != len(names):
        _fail("area_map.gains", names, "names must be distinct")
    axis_values("area_map.tau_b", a["tau_b"])
    axis_values("area_map.tau_e", a["tau_e"])
    if "resolution" in a:
        _integer("area_map.resolution", a["resolution"], 5, 2001)
    if "chunk_size" in a:
        _integer("area_map.chunk_size", a["chunk_size"], 1, 100_000)
    if "window" in a and a["window"] not in ("first-quadrant", "plane"):
        _fail("area_map.window", a["window"], "expected 'first-quadrant' or 'plane'")
    if "health_modes_offset" in a:
        _integer("area_map.health_modes_offset", a["health_modes_offset"], 1, 32)
    _check_charts(config.get("charts", {}), gains)
    if "tau_e_max" in config:
        t = _keys("tau_e_max", config["tau_e_max"], {"gains", "tau_b", "scan_points"})
        if "scan_points" in t:
            _integer("tau_e_max.scan_points", t["scan_points"], 10, 100_000)
        for i, name in enumerate(t.get("gains", [])):
            _gains_name(f"tau_e_max.gains[{i}]", name, gains)
        if "tau_b" in t:
            axis_values("tau_e_max.tau_b", t["tau_b"])
    if "health" in config:
        h = _keys(
            "health",
            config["health"],
            {
                "max_residual",
                "max_mode_disagreement",
                "max_unverified_fraction",
                "max_area_disagreement",
            },
        )
        for key, val in h.items():
            _number(f"health.{key}", val, nonnegative=True)
    if "figures" in config:
        f = _keys("figures", config["figures"], {"formats", "dpi"})
        for i, fmt in enumerate(f.get("formats", ["png"])):
            if fmt not in ("png", "pdf", "svg"):
                _fail(f"figures.formats[{i}]", fmt, "expected png, pdf or svg")
        if "dpi" in f:
            _integer("figures.dpi", f["dpi"], 50, 1200)


def _check_charts(charts: Any, gains: Mapping[str, Any]) -> None:
    _keys("charts", charts, {"resolution", "fig2", "fig3b", "fig4", "fig5"})
    if "resolution" in charts:
        _integer("charts.resolution", charts["resolution"], 5, 2001)
    if "fig2" in charts:
        f = _keys("charts.fig2", charts["fig2"], {"Kab", "tau", "Kpb", "Kdb"})
        if "Kab" in f:
            _number("charts.fig2.Kab", f["Kab"])
        if "tau" in f:
            _number("charts.fig2.tau", f["tau"], positive=True)
        for key in ("Kpb", "Kdb"):
            if key in f:
                _window(f"charts.fig2.{key}", f[key])
    if "fig3b" in charts:
        f = _keys("charts.fig3b", charts["fig3b"], {"tau_b", "Kpb", "Kdb", "points"})
        if "tau_b" in f:
            _number("charts.fig3b.tau_b", f["tau_b"], positive=True)
        for key in ("Kpb", "Kdb"):
            if key in f:
                _window(f"charts.fig3b.{key}", f[key])
        for i, name in enumerate(f.get("points", [])):
            _gains_name(f"charts.fig3b.points[{i}]", name, gains)
    for fig in ("fig4", "fig5"):
        if fig in charts:
            panels = charts[fig]
            if isinstance(panels, str) or not isinstance(panels, Sequence):
                _fail(f"charts.{fig}", panels, "expected a list of panels")
            for i, p in enumerate(panels):
                path = f"charts.{fig}[{i}]"
                _keys(path, p, {"gains", "tau_b", "tau_e"}, {"gains", "tau_b", "tau_e"})
                _gains_name(f"{path}.gains", p["gains"], gains)
                _number(f"{path}.tau_b", p["tau_b"], positive=True)
                _number(f"{path}.tau_e", p["tau_e"], positive=True)


def chunk_combinations(
    tau_b: np.ndarray, tau_e: np.ndarray, chunk_size: int
) -> list[list[tuple[int, int]]]:
    """Split the (τ_b, τ_e) index grid into chunks, row-major, deterministically.

    Returns a list of chunks, each a list of ``(i_b, i_e)`` index pairs.
    """
    pairs = [(i, j) for i in range(len(tau_b)) for j in range(len(tau_e))]
    return [pairs[k : k + chunk_size] for k in range(0, len(pairs), chunk_size)]
