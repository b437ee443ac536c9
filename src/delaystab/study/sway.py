"""Sway after a lean at the settings of a Fig. 4/5 panel, beside the linear prediction.

Two cases per panel: *unassisted* (the reflex loop alone) and *assisted* (the
exoskeleton at the most damped gain point of the panel's chart window, found on a
grid with :func:`delaystab.spectrum.rightmost`). Each is simulated with the
nonlinear model (:mod:`delaystab.timedomain`) and with its linearization
(eq. 27, the ``linear`` flag) from the same held lean.
"""

from __future__ import annotations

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

__all__ = ["ModelOptions", "most_damped_gains", "sway_dataset", "trajectory_dataset"]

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


def sway_dataset(
    name: str,
    gains: str,
    pair: Sequence[float],
    tau_b: float,
    tau_e: float,
    *,
    constants: BodyConstants,
    options: ModelOptions,
    theta0: float,
    t_end: float,
    dt_out: float,
    max_step: float,
    criteria: Criteria,
    torque_limit: float,
    gain_resolution: int,
    modes: int,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """The sway dataset of one panel: dims ``case`` (unassisted, assisted), ``time``.

    ``criteria.horizon`` must equal ``t_end`` (the outcomes are over the run).
    Variables: ``theta``, ``theta_dot``, ``activation``, ``exo_torque`` (nonlinear)
    and ``theta_linear`` over (case, time); ``outcome``, ``outcome_linear``,
    ``fall_time``, ``Kpe``, ``Kde``, ``spectral_abscissa`` per case.
    """
    kpe, kde, alpha = most_damped_gains(
        pair, tau_b, tau_e, constants=constants, resolution=gain_resolution, modes=modes
    )
    alpha0 = float(
        rightmost(
            assisted_model(*pair, tau_b, constants=constants), modes
        ).spectral_abscissa
    )
    cases = (
        (None, Gains(*pair)),
        (tau_e, Gains(*pair, kpe, kde, torque_limit)),
    )
    runs = {"nonlinear": [], "linear": []}
    kw = {"t_end": t_end, "dt_out": dt_out, "max_step": max_step}
    for te, g in cases:
        nl = NonlinearModel(
            tau_b, te, options.velocity_model, options.gravity, constants=constants
        )
        lin = NonlinearModel(tau_b, te, linear=True, constants=constants)
        runs["nonlinear"].append(_run(nl, g, theta0, criteria, **kw))
        g_lin = Gains(g.Kpb_bar, g.Kdb_bar, g.Kpe, g.Kde)
        runs["linear"].append(_run(lin, g_lin, theta0, criteria, **kw))
    nl, li = runs["nonlinear"], runs["linear"]
    time = nl[0].time

    def stack(field, sims):
        return np.stack([getattr(s, field) for s in sims])

    def outcome(sims):
        return np.array([classify(s, theta0, criteria) for s in sims], dtype=np.int8)

    dims = ("case", "time")
    ds = xr.Dataset(
        {
            "theta": (dims, stack("theta", nl), attrs("theta")),
            "theta_dot": (dims, stack("omega", nl), attrs("theta_dot")),
            "activation": (dims, stack("u", nl), attrs("activation")),
            "exo_torque": (dims, stack("torque", nl), attrs("exo_torque")),
            "theta_linear": (dims, stack("theta", li), attrs("theta_linear")),
            "outcome": ("case", outcome(nl), attrs("outcome", **OUTCOME_FLAGS)),
            "outcome_linear": (
                "case",
                outcome(li),
                attrs("outcome_linear", **OUTCOME_FLAGS),
            ),
            "fall_time": ("case", stack("fall_time", nl), attrs("fall_time")),
            "Kpe": ("case", [0.0, kpe], attrs("Kpe")),
            "Kde": ("case", [0.0, kde], attrs("Kde")),
            "spectral_abscissa": (
                "case",
                [alpha0, alpha],
                attrs("spectral_abscissa"),
            ),
        },
        coords={
            "case": ("case", ["unassisted", "assisted"], attrs("case")),
            "time": ("time", time, attrs("time")),
        },
        attrs=_sway_attrs(
            name,
            gains,
            pair,
            tau_b,
            tau_e,
            theta0,
            torque_limit,
            nl[0].step,
            nl[1].step,
            options,
            criteria,
            modes,
            config,
        ),
    )
    return ds


def _sway_attrs(
    name,
    gains,
    pair,
    tau_b,
    tau_e,
    theta0,
    torque_limit,
    step0,
    step1,
    options,
    criteria,
    modes,
    config,
) -> dict[str, Any]:
    return {
        "title": "Sway after a held lean: nonlinear model and linear prediction",
        "model": "nonlinear model, Sharafi & Uchida (2023) eqs. 17-22 with an "
        "exoskeleton; linear prediction: eq. 27 (docs/nonlinear.md)",
        "chart": name,
        "gains": gains,
        "Kpb_bar": float(pair[0]),
        "Kdb_bar": float(pair[1]),
        "tau_b": float(tau_b),
        "tau_e": float(tau_e),
        "theta0": float(theta0),
        "torque_limit": float(torque_limit),
        "velocity_model": options.velocity_model,
        "gravity": options.gravity,
        "theta_fall": criteria.theta_fall,
        "window": criteria.window,
        "decision_margin": criteria.margin,
        "step_unassisted": step0,
        "step_assisted": step1,
        "assisted_gains": "the most damped grid point of the chart window (eq. 27)",
        "Conventions": "CF-1.10",
        **provenance_attrs(modes=modes, config=config, what=f"sway {name}"),
    }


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
            "tau_e": -1.0 if model.tau_e is None else model.tau_e,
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
