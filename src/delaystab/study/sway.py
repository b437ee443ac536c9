"""Sway after a lean at the settings of a Fig. 4/5 panel, beside the linear prediction.

Two cases per panel: *unassisted* (the reflex loop alone) and *assisted* (the
exoskeleton at the centroid of the panel's first-quadrant stable set, or the most
damped point of a grid over the chart window where the centroid is outside the
set; :func:`assisted_gains`). Each is simulated with the
nonlinear model (:mod:`delaystab.timedomain`) and with its linearization
(eq. 27, the ``linear`` flag) from the same held lean.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from ..geometry.outline import padded_window
from ..geometry.regions import exoskeleton_region
from ..model.models import BodyConstants, assisted_model
from ..spectrum.rightmost import rightmost
from ..store.provenance import provenance_attrs
from ..store.registry import attrs
from ..timedomain.model import Gains, NonlinearModel
from ..timedomain.recovery import OUTCOMES, Criteria, classify
from ..timedomain.simulate import Simulation, simulate

__all__ = [
    "ASSISTED_RULES",
    "ModelOptions",
    "SwayPanel",
    "SwaySettings",
    "assisted_gains",
    "most_damped_gains",
    "sway_dataset",
    "system_trajectory_dataset",
    "trajectory_dataset",
]

#: Attributes that describe an outcome code variable (CF flags).
OUTCOME_FLAGS = {
    "flag_values": np.arange(len(OUTCOMES), dtype=np.int8),
    "flag_meanings": " ".join(OUTCOMES),
}


@dataclass(frozen=True)
class ModelOptions:
    """The nonlinear model's options (``velocity_model``, ``gravity``)."""

    velocity_model: str
    gravity: str


def most_damped_gains(
    pair: Sequence[float],
    tau_b: float,
    tau_e: float,
    *,
    constants: BodyConstants,
    resolution: int,
    modes: int,
) -> tuple[float, float, float]:
    """(K_pe, K_de, α): the grid point of least spectral abscissa α of eq. 27.

    The grid is ``resolution`` × ``resolution`` over the window of the panel's
    chart (the first-quadrant stable set's bounding box, padded).
    """
    region = exoskeleton_region(pair[0], pair[1], tau_b, tau_e, constants=constants)
    x0, x1, y0, y1 = padded_window(region.bbox)
    X, Y = np.meshgrid(
        np.linspace(x0, x1, resolution), np.linspace(y0, y1, resolution), indexing="ij"
    )
    res = rightmost(
        assisted_model(pair[0], pair[1], tau_b, X, Y, tau_e, constants), modes
    )
    alpha = np.where(res.flagged, np.inf, res.spectral_abscissa)
    i = np.unravel_index(np.argmin(alpha), alpha.shape)
    return float(X[i]), float(Y[i]), float(res.spectral_abscissa[i])


#: How the assisted gains of a sway panel were chosen (``assisted_rule``).
ASSISTED_RULES = ("centroid of the stable set", "most damped grid point")


def assisted_gains(
    pair: Sequence[float],
    tau_b: float,
    tau_e: float,
    *,
    constants: BodyConstants,
    resolution: int,
    modes: int,
) -> tuple[float, float, float, int]:
    """(K_pe, K_de, α, rule): the exoskeleton gains of a panel's assisted case.

    The centroid of the first-quadrant stable set of eq. 27 (a typical
    stabilizing gain point, well inside the set) where it lies inside the set;
    else (an empty or strongly non-convex set) the most damped point of the grid
    of :func:`most_damped_gains`. ``rule`` indexes :data:`ASSISTED_RULES`.
    """
    region = exoskeleton_region(pair[0], pair[1], tau_b, tau_e, constants=constants)
    if not region.empty:
        c = region.polygons.centroid
        if region.polygons.contains(c):
            dde = assisted_model(pair[0], pair[1], tau_b, c.x, c.y, tau_e, constants)
            alpha = float(rightmost(dde, modes).spectral_abscissa)
            return float(c.x), float(c.y), alpha, 0
    kpe, kde, alpha = most_damped_gains(
        pair, tau_b, tau_e, constants=constants, resolution=resolution, modes=modes
    )
    return kpe, kde, alpha, 1


def _run(model, gains, theta0, criteria, *, t_end, dt_out, max_step) -> Simulation:
    return simulate(
        model,
        gains,
        theta0,
        t_end=t_end,
        max_step=max_step,
        dt_out=dt_out,
        theta_fall=criteria.stop_angle,
        window=criteria.window,
    )


@dataclass(frozen=True)
class SwayPanel:
    """A Fig. 4/5 panel: its chart name, gain set and delays."""

    name: str
    gains: str
    pair: tuple[float, float]
    tau_b: float
    tau_e: float


@dataclass(frozen=True)
class SwaySettings:
    """What every panel's sway shares (the ``nonlinear.sway`` keys and model)."""

    constants: BodyConstants
    options: ModelOptions
    theta0: float
    t_end: float
    dt_out: float
    max_step: float
    torque_limit: float
    gain_resolution: int
    modes: int


def _panel(p: SwayPanel, s: SwaySettings, criteria: Criteria) -> dict[str, Any]:
    """One panel's trajectories (unassisted, assisted; nonlinear and linear)."""
    kpe, kde, alpha, rule = assisted_gains(
        p.pair,
        p.tau_b,
        p.tau_e,
        constants=s.constants,
        resolution=s.gain_resolution,
        modes=s.modes,
    )
    reflex = assisted_model(*p.pair, p.tau_b, constants=s.constants)
    alpha0 = float(rightmost(reflex, s.modes).spectral_abscissa)
    kw = {"t_end": s.t_end, "dt_out": s.dt_out, "max_step": s.max_step}
    out: dict[str, list] = {k: [] for k in ("nl", "li")}
    for te, g in (
        (None, Gains(*p.pair)),
        (p.tau_e, Gains(*p.pair, kpe, kde, s.torque_limit)),
    ):
        nl = NonlinearModel(
            p.tau_b,
            te,
            s.options.velocity_model,
            s.options.gravity,
            constants=s.constants,
        )
        lin = NonlinearModel(p.tau_b, te, linear=True, constants=s.constants)
        out["nl"].append(_run(nl, g, s.theta0, criteria, **kw))
        g_lin = Gains(g.Kpb_bar, g.Kdb_bar, g.Kpe, g.Kde)
        out["li"].append(_run(lin, g_lin, s.theta0, criteria, **kw))
    nl, li = out["nl"], out["li"]

    def stack(field, sims):
        return np.stack([getattr(x, field) for x in sims])

    def outcome(sims):
        return np.array([classify(x, s.theta0, criteria) for x in sims], np.int8)

    return {
        "time": nl[0].time,
        "theta": stack("theta", nl),
        "theta_dot": stack("omega", nl),
        "activation": stack("u", nl),
        "exo_torque": stack("torque", nl),
        "theta_linear": stack("theta", li),
        "outcome": outcome(nl),
        "outcome_linear": outcome(li),
        "fall_time": stack("fall_time", nl),
        "Kpe": np.array([0.0, kpe]),
        "Kde": np.array([0.0, kde]),
        "spectral_abscissa": np.array([alpha0, alpha]),
        "step": nl[1].step,
        "rule": ASSISTED_RULES[rule],
    }


def sway_dataset(
    figure: str,
    panels: Sequence[SwayPanel],
    settings: SwaySettings,
    criteria: Criteria,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """The sway of every panel of a figure: dims ``panel``, ``case``, ``time``.

    ``criteria.horizon`` is ``settings.t_end`` (the outcomes are over the run).
    Variables: ``theta``, ``theta_dot``, ``activation``, ``exo_torque``
    (nonlinear) and ``theta_linear`` over (panel, case, time); ``outcome``,
    ``outcome_linear``, ``fall_time``, ``Kpe``, ``Kde`` and the linear
    ``spectral_abscissa`` over (panel, case); the panels' gain sets and delays
    as coordinates.
    """
    data = [_panel(p, settings, criteria) for p in panels]

    def stack(key):
        return np.stack([d[key] for d in data])

    three, two = ("panel", "case", "time"), ("panel", "case")
    flags = {
        "flag_values": OUTCOME_FLAGS["flag_values"],
        "flag_meanings": OUTCOME_FLAGS["flag_meanings"],
    }
    variables = {
        k: (three, stack(k), attrs(k))
        for k in ("theta", "theta_dot", "activation", "exo_torque", "theta_linear")
    }
    variables.update(
        {k: (two, stack(k), attrs(k, **flags)) for k in ("outcome", "outcome_linear")}
    )
    variables.update(
        {
            k: (two, stack(k), attrs(k))
            for k in ("fall_time", "Kpe", "Kde", "spectral_abscissa")
        }
    )
    per_panel = {
        "gains": ("panel", [p.gains for p in panels], attrs("gains")),
        "Kpb_bar": ("panel", [p.pair[0] for p in panels], attrs("Kpb_bar")),
        "Kdb_bar": ("panel", [p.pair[1] for p in panels], attrs("Kdb_bar")),
        "tau_b": ("panel", [p.tau_b for p in panels], attrs("tau_b")),
        "tau_e": ("panel", [p.tau_e for p in panels], attrs("tau_e")),
        "step": ("panel", [d["step"] for d in data], attrs("step")),
        "assisted_rule": (
            "panel",
            [d["rule"] for d in data],
            attrs("assisted_rule"),
        ),
    }
    s = settings
    return xr.Dataset(
        variables,
        coords={
            "panel": ("panel", [p.name for p in panels], attrs("panel")),
            "case": ("case", ["unassisted", "assisted"], attrs("case")),
            "time": ("time", data[0]["time"], attrs("time")),
            **per_panel,
        },
        attrs={
            "title": "Sway after a held lean: nonlinear model and linear prediction",
            "model": "nonlinear model, Sharafi & Uchida (2023) eqs. 17-22 with an "
            "exoskeleton; linear prediction: eq. 27 (docs/nonlinear.md)",
            "figure": figure,
            "theta0": s.theta0,
            "torque_limit": s.torque_limit,
            "velocity_model": s.options.velocity_model,
            "gravity": s.options.gravity,
            "theta_fall": criteria.theta_fall,
            "window": criteria.window,
            "decision_margin": criteria.margin,
            "Conventions": "CF-1.10",
            **provenance_attrs(modes=s.modes, config=config, what=f"sway {figure}"),
        },
    )


def trajectory_dataset(
    sim: Simulation,
    model: NonlinearModel,
    gains: Gains,
    theta0: float,
    omega0: float,
    outcome: int,
) -> xr.Dataset:
    """One simulated trajectory as a self-describing dataset (``simulate --out``)."""
    dims = ("time",)

    def val(a):
        return float(np.asarray(a).reshape(-1)[0])

    return xr.Dataset(
        {
            "theta": (dims, sim.theta, attrs("theta")),
            "theta_dot": (dims, sim.omega, attrs("theta_dot")),
            "activation": (dims, sim.u, attrs("activation")),
            "exo_torque": (dims, sim.torque, attrs("exo_torque")),
        },
        coords={"time": ("time", sim.time, attrs("time"))},
        attrs={
            "title": "Trajectory of the nonlinear balance model",
            "model": "linear (eq. 27)" if model.linear else "nonlinear (eqs. 17-22)",
            "tau_b": model.tau_b,
            "tau_e": math.nan if model.tau_e is None else model.tau_e,
            "exoskeleton": int(model.tau_e is not None),
            "Kpb_bar": val(gains.Kpb_bar),
            "Kdb_bar": val(gains.Kdb_bar),
            "Kpe": val(gains.Kpe),
            "Kde": val(gains.Kde),
            "torque_limit": val(gains.torque_limit),
            "velocity_model": model.velocity_model,
            "gravity": model.gravity,
            "theta0": float(theta0),
            "omega0": float(omega0),
            "step": sim.step,
            "outcome": OUTCOMES[outcome],
            "Conventions": "CF-1.10",
            **provenance_attrs(what="simulate"),
        },
    )


def system_trajectory_dataset(
    sim: Simulation,
    description: Mapping[str, str],
    start,
    outcome: int,
    *,
    tau_e: float | None,
    gains: tuple[float, float],
) -> xr.Dataset:
    """One trajectory of a linear model (``simulate --linear --model``): the
    variables of :func:`trajectory_dataset` (``theta`` the model's output, rad),
    the model and the held state in the attributes."""
    dims = ("time",)
    return xr.Dataset(
        {
            "theta": (dims, sim.theta, attrs("theta")),
            "theta_dot": (dims, sim.omega, attrs("theta_dot")),
            "activation": (dims, sim.u, attrs("activation")),
            "exo_torque": (dims, sim.torque, attrs("exo_torque")),
        },
        coords={"time": ("time", sim.time, attrs("time"))},
        attrs={
            "title": "Trajectory of a linear delay model",
            **dict(description),
            "tau_e": math.nan if tau_e is None else float(tau_e),
            "exoskeleton": int(tau_e is not None),
            "Kpe": float(gains[0]),
            "Kde": float(gains[1]),
            "theta0": float(start.lean),
            "held_state": np.asarray(start.history, float).ravel(),
            "push": np.asarray(start.push, float),
            "output_vector": np.asarray(start.output, float),
            "step": sim.step,
            "outcome": OUTCOMES[outcome],
            "Conventions": "CF-1.10",
            **provenance_attrs(what="simulate"),
        },
    )
