"""Commands on the nonlinear model in time: ``simulate`` and ``recovery``.

Every outcome printed is verified: the run is repeated with half the step and
the outcome is kept only if it holds with a margin larger than the difference
of the two runs (else ``undecided``). Definitions: ``docs/nonlinear.md``.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..spectrum.rightmost import missed_roots, rightmost
from ..store.atomic import write_netcdf
from ..timedomain.basin import BASIN_STATUS, DECIDED, UNDECIDED_STATUS, recovery_basin
from ..timedomain.linear import (
    OUTPUTS,
    Start,
    file_start,
    model_start,
    simulate_linear,
)
from ..timedomain.model import GRAVITY_MODELS, VELOCITY_MODELS, Gains, NonlinearModel
from ..timedomain.recovery import (
    FALLS,
    OUTCOMES,
    RECOVERS,
    UNDECIDED,
    Criteria,
    classify,
)
from ..timedomain.simulate import Simulation, simulate
from ..workflow.budget import (
    recovery_command_cost,
    simulate_command_cost,
    simulate_system_command_cost,
)
from ..workflow.schema import default, nonlinear_relations, schema_range
from .args import (
    MAX_EXO_GAIN,
    UsageError,
    add_json,
    add_limits,
    add_reflex,
    bounded,
    check_limits,
    delay,
    emit,
    from_schema,
    output_file,
)
from .models import (
    add_model_options,
    model_chosen,
    model_description,
    model_system,
    require_reflex,
)

__all__ = ["register"]

#: Largest |push| omega0 accepted, rad/s: it carries the body past the largest
#: fall angle (1 rad) within 10 ms; nothing beyond it is a question of balance.
MAX_PUSH = 100.0

#: Option of each config key the commands share with the config.
OPTIONS = {
    "nonlinear.window": "--window",
    "nonlinear.horizon": "--horizon",
    "nonlinear.sway.t_end": "--t-end",
    "nonlinear.decision_margin": "--margin",
    "nonlinear.theta_fall": "--theta-fall",
    "nonlinear.basin.tol": "--tol",
    "nonlinear.basin.scan_points": "--scan-points",
}


def _relations(args: argparse.Namespace, **keys: str) -> None:
    """Refuse what the config refuses between these keys (``key=attribute``)."""
    values = {
        f"nonlinear.{k.replace('__', '.')}": getattr(args, a) for k, a in keys.items()
    }
    for key, allowed in nonlinear_relations(values, OPTIONS.__getitem__):
        raise UsageError(f"argument {OPTIONS[key]}: got {values[key]:g}; {allowed}")


def _model(args: argparse.Namespace) -> tuple[NonlinearModel, Gains]:
    """Model and gains from the options; UsageError naming a bad combination."""
    exo = bool(args.kpe or args.kde or args.torque_limit)
    if exo and args.tau_e is None:
        raise UsageError("--kpe/--kde/--torque-limit need --tau-e")
    if args.linear:
        for flag, value, plain in (
            ("--torque-limit", args.torque_limit, None),
            ("--gravity", args.gravity, "linear"),
            ("--velocity-model", args.velocity_model, "linear"),
        ):
            if value != plain:
                raise UsageError(
                    f"--linear switches every nonlinearity off; drop {flag}"
                )
    model = NonlinearModel(
        args.tau_b, args.tau_e, args.velocity_model, args.gravity, args.linear
    )
    limit = math.inf if args.torque_limit is None else args.torque_limit
    return model, Gains(args.kpb, args.kdb, args.kpe, args.kde, limit)


def _run(model, gains, theta0, omega0, crit: Criteria, step: float, dt_out):
    try:
        return simulate(
            model,
            gains,
            theta0,
            omega0,
            t_end=crit.horizon,
            max_step=step,
            dt_out=dt_out,
            theta_fall=crit.stop_angle,
            window=crit.window,
        )
    except ValueError as exc:
        _no_common_step(exc, step)
        raise


def _no_common_step(exc: ValueError, step: float) -> None:
    if "common step" in str(exc):
        raise UsageError(f"argument --max-step: {step:g} s: {exc}") from None


def verified_outcome(a: Simulation, b: Simulation, theta0, crit: Criteria):
    """The outcome of the finer run ``b``, checked against the run ``a`` at twice
    its step; (codes, error estimate in rad).

    Both runs fall: falls (a trajectory crosses the fall angle with non-zero
    speed, and both steps see it). One falls, the other not: undecided. Neither:
    ``b`` classified with a margin of at least twice the difference of the
    deciding quantities (peak lean, final amplitude) of the two runs.
    """
    err = np.maximum(
        np.abs(a.peak - b.peak),
        np.nan_to_num(np.abs(a.window_amplitude - b.window_amplitude)),
    )
    both = a.fell & b.fell
    err = np.where(a.fell == b.fell, err, np.inf)
    err = np.where(both, np.abs(a.fall_time - b.fall_time), err)
    codes = np.where(both, FALLS, UNDECIDED).astype(np.int8).ravel()
    for i in np.flatnonzero(~np.ravel(a.fell) & ~np.ravel(b.fell)):
        margin = max(crit.margin, 2.0 * float(np.ravel(err)[i]))
        if math.isfinite(margin) and margin < crit.theta_fall:
            c = Criteria(crit.theta_fall, crit.horizon, crit.window, margin)
            codes[i] = np.ravel(classify(b, theta0, c))[i]
    return codes.reshape(np.shape(err)), err


def _json_list(a: np.ndarray) -> list:
    return [None if not math.isfinite(x) else float(x) for x in np.asarray(a).ravel()]


def _simulate(args: argparse.Namespace) -> int:
    from ..study.sway import trajectory_dataset  # xarray: on first use

    if model_chosen(args):
        return _simulate_model(args)
    require_reflex(args)
    for flag, value in (("--x0", args.x0), ("--output", args.output)):
        if value is not None:
            raise UsageError(f"{flag}: needs --model or --model-file")
    if args.theta0 is None:
        args.theta0 = default("nonlinear.sway")["theta0"]
    if args.omega0 is None:
        args.omega0 = 0.0
    model, gains = _model(args)
    _relations(args, window="window", sway__t_end="t_end")
    _relations(args, decision_margin="margin", theta_fall="theta_fall")
    try:
        _, cost = simulate_command_cost(model, args.max_step, args.t_end, args.dt_out)
    except ValueError as exc:
        _no_common_step(exc, args.max_step)
        raise
    check_limits(args, cost, "--t-end/--max-step/--dt-out")
    crit = Criteria(args.theta_fall, args.t_end, args.window, args.margin)
    a = _run(model, gains, args.theta0, args.omega0, crit, args.max_step, args.dt_out)
    b = _run(model, gains, args.theta0, args.omega0, crit, a.step / 2, args.dt_out)
    _finite_summaries(a, b)
    codes, err = verified_outcome(a, b, args.theta0, crit)
    outcome = OUTCOMES[int(codes)]
    if args.out:
        write_netcdf(
            trajectory_dataset(
                a, model, gains, args.theta0, args.omega0, OUTCOMES.index(outcome)
            ),
            args.out,
        )
    payload = {
        "time": _json_list(a.time),
        "theta": _json_list(a.theta),
        "omega": _json_list(a.omega),
        "u": _json_list(a.u),
        "T_e": _json_list(a.torque),
        "outcome": outcome,
        "model": "linear" if model.linear else "nonlinear",
        "step_s": a.step,
        "fall_time_s": _json_list(a.fall_time)[0],
        "max_abs_theta_rad": float(a.max_abs_theta),
        "peak_rad": float(a.peak),
        "final_amplitude_rad": _json_list(a.window_amplitude)[0],
        "error_estimate_rad": _json_list(err)[0],
    }
    if args.out:
        payload["out"] = str(args.out)
    fall = payload["fall_time_s"]
    final = payload["final_amplitude_rad"]
    text = (
        f"{payload['model']} model, step {a.step:g} s: {outcome}; largest "
        f"|theta| {float(a.max_abs_theta):.4g} rad (peaks after t = 0 up to "
        f"{float(a.peak):.4g} rad); "
        + (
            f"falls at t = {fall:.4g} s"
            if fall is not None
            else f"final amplitude {final:.3g} rad over the last {crit.window:g} s"
        )
        + f"; half-step error estimate {float(err):.2g} rad"
    )
    emit(args, payload, text)
    return 0


def _state_vector(text: str) -> list[float]:
    """``--x0``: a JSON list of finite numbers."""
    import json

    try:
        value = json.loads(text)
    except json.JSONDecodeError:
        value = None
    ok = (
        isinstance(value, list)
        and value
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    )
    if not ok or not all(math.isfinite(v) for v in value):
        raise argparse.ArgumentTypeError(
            f"expected a JSON list of finite numbers (the held state), got {text!r}"
        )
    return [float(v) for v in value]


def _model_start(args: argparse.Namespace, system):
    """The held state, push, output and command of a model run (docs/model.md)."""
    from ..model.modelfile import read_model_file

    if args.x0 is not None:
        for flag, value in (("--theta0", args.theta0), ("--omega0", args.omega0)):
            if value is not None:
                raise UsageError(
                    f"{flag}: --x0 gives the whole held state; drop {flag}"
                )
        if len(args.x0) != system.n:
            raise UsageError(
                f"--x0: got {len(args.x0)} numbers; the model has {system.n} states"
            )
    theta0 = default("nonlinear.sway")["theta0"] if args.theta0 is None else args.theta0
    if args.model_file is not None:
        if args.output not in (None, "theta"):
            raise UsageError(
                f"--output {args.output}: a model file defines one output (output.c)"
            )
        if args.omega0:
            raise UsageError(
                "--omega0: a model file names no velocity state; give the held state "
                "with --x0"
            )
        mf = read_model_file(args.model_file)
        return file_start(system, mf.output_c, theta0, args.x0)
    start = model_start(
        args.model,
        dict(args.param),
        system,
        theta0,
        args.omega0 or 0.0,
        args.output or "theta",
    )
    if args.x0 is None:
        return start
    x = np.asarray(args.x0)
    return Start(
        x, np.zeros_like(x), start.output, start.command, float(start.output @ x)
    )


def _run_linear(system, start, crit: Criteria, step: float, dt_out):
    try:
        return simulate_linear(
            system,
            start.history,
            start.push,
            output=start.output,
            t_end=crit.horizon,
            max_step=step,
            dt_out=dt_out,
            theta_fall=crit.stop_angle,
            window=crit.window,
            command=start.command,
        )
    except ValueError as exc:
        _no_common_step(exc, step)
        raise


def _model_summary(args: argparse.Namespace, system, what: dict) -> dict:
    """The model of a run for its JSON: the description, every parameter of a
    built-in model (defaults filled in; null where derived) and the plane."""
    from ..model.bodies import model_parameters
    from .models import REFLEX_OPTIONS

    out: dict = dict(what)
    if args.model is not None:
        params = dict(args.param)
        for attr, _, name in REFLEX_OPTIONS:
            if getattr(args, attr, None) is not None:
                params[name] = getattr(args, attr)
        out["parameters"] = {
            k: None if v is None else np.asarray(v).tolist()
            for k, v in model_parameters(args.model, params).items()
        }
    p = system.plane
    out["plane"] = (
        None
        if p is None
        else {"tau": p.tau, "gains": [float(system.g1), float(system.g2)]}
    )
    return out


def _simulate_model(args: argparse.Namespace) -> int:
    """``simulate --linear`` on the model of ``--model``/``--model-file``."""
    from ..spectrum.system import rightmost_system, verify_system
    from ..study.sway import system_trajectory_dataset  # xarray: on first use

    flag = "--model" if args.model is not None else "--model-file"
    if not args.linear:
        raise UsageError(
            f"{flag}: needs --linear; the nonlinear muscle model (eqs. 17-22) is the "
            "paper's body only (drop --model/--model-file for it)"
        )
    for opt, value, plain in (
        ("--torque-limit", args.torque_limit, None),
        ("--gravity", args.gravity, "linear"),
        ("--velocity-model", args.velocity_model, "linear"),
    ):
        if value != plain:
            raise UsageError(f"--linear switches every nonlinearity off; drop {opt}")
    system = model_system(args)
    if system.is_neutral:
        raise UsageError(
            "--model-file: the model is neutral (a term B x'(t - sigma)); the "
            "time-domain solver takes retarded models only"
        )
    _relations(args, window="window", sway__t_end="t_end")
    _relations(args, decision_margin="margin", theta_fall="theta_fall")
    start = _model_start(args, system)
    try:
        _, cost = simulate_system_command_cost(
            system, args.max_step, args.t_end, args.dt_out
        )
    except ValueError as exc:
        _no_common_step(exc, args.max_step)
        raise
    check_limits(args, cost, "--t-end/--max-step/--dt-out")
    crit = Criteria(args.theta_fall, args.t_end, args.window, args.margin)
    a = _run_linear(system, start, crit, args.max_step, args.dt_out)
    b = _run_linear(system, start, crit, a.step / 2, args.dt_out)
    _finite_summaries(a, b)
    codes, err = verified_outcome(a, b, start.lean, crit)
    outcome = OUTCOMES[int(codes)]
    r = rightmost_system(system)
    check = verify_system(system, r)
    alpha = float(r.spectral_abscissa)
    stable = bool(r.stable) if bool(check.verified) else None
    what = model_description(args)
    if args.out:
        tau_e = system.plane.tau if system.plane is not None else None
        gains = (float(system.g1), float(system.g2))
        ds = system_trajectory_dataset(
            a, what, start, OUTCOMES.index(outcome), tau_e=tau_e, gains=gains
        )
        write_netcdf(ds, args.out)
    payload = {
        "time": _json_list(a.time),
        "theta": _json_list(a.theta),
        "omega": _json_list(a.omega),
        "u": _json_list(a.u),
        "T_e": _json_list(a.torque),
        "outcome": outcome,
        "model": "linear",
        "step_s": a.step,
        "fall_time_s": _json_list(a.fall_time)[0],
        "max_abs_theta_rad": float(a.max_abs_theta),
        "peak_rad": float(a.peak),
        "final_amplitude_rad": _json_list(a.window_amplitude)[0],
        "error_estimate_rad": _json_list(err)[0],
        "linear_spectral_abscissa": alpha,
        "linearly_stable": stable,
        "linear_model": _model_summary(args, system, what),
        "held_state": [float(v) for v in np.ravel(start.history)],
        "output": args.output or "theta",
    }
    if args.out:
        payload["out"] = str(args.out)
    fall = payload["fall_time_s"]
    final = payload["final_amplitude_rad"]
    verdict = {True: "stable", False: "unstable", None: "unverified"}[stable]
    label = f"{args.model} model" if args.model else f"model {args.model_file}"
    text = (
        f"linear {label}, step {a.step:g} s: {outcome}; largest "
        f"|output| {float(a.max_abs_theta):.4g} rad (peaks after t = 0 up to "
        f"{float(a.peak):.4g} rad); "
        + (
            f"falls at t = {fall:.4g} s"
            if fall is not None
            else f"final amplitude {final:.3g} rad over the last {crit.window:g} s"
        )
        + f"; half-step error estimate {float(err):.2g} rad; rightmost root "
        f"Re = {alpha:.6g} 1/s ({verdict} by the root count)"
    )
    emit(args, payload, text)
    return 0


def _finite_summaries(*runs: Simulation) -> None:
    """Refuse to report a run whose summaries overflowed (no verdict with NaN)."""
    for sim in runs:
        for name in ("max_abs_theta", "peak"):
            if not np.all(np.isfinite(getattr(sim, name))):
                raise UsageError(
                    "the integration overflowed (non-finite lean): no outcome is "
                    "given; use a smaller --omega0 or --theta0, or a smaller "
                    "--max-step"
                )


def _linear_verdict(model: NonlinearModel, gains: Gains) -> tuple[float, bool | None]:
    dde = model.linearized(gains)
    r = rightmost(dde)
    verified = int(missed_roots(dde, r, mask=np.array(True))) == 0
    alpha = float(r.spectral_abscissa)
    return alpha, (alpha < 0) if verified else None


def _recovery(args: argparse.Namespace) -> int:
    model, gains = _model(args)
    _relations(args, window="window", horizon="horizon")
    _relations(args, decision_margin="margin", theta_fall="theta_fall")
    _relations(
        args,
        basin__tol="tol",
        theta_fall="theta_fall",
        basin__scan_points="scan_points",
    )
    try:
        cost = recovery_command_cost(
            model,
            args.max_step,
            args.horizon,
            theta_fall=args.theta_fall,
            scan_points=args.scan_points,
            tol=args.tol,
            refine=args.refine,
        )
    except ValueError as exc:
        _no_common_step(exc, args.max_step)
        raise
    check_limits(args, cost, "--horizon/--max-step/--tol/--refine")
    crit = Criteria(args.theta_fall, args.horizon, args.window, args.margin)
    kw = {
        "scan_points": args.scan_points,
        "tol": args.tol,
        "refine": args.refine,
        "max_step": args.max_step,
    }
    try:
        r = recovery_basin(model, gains, crit, **kw)
    except ValueError as exc:
        _no_common_step(exc, args.max_step)
        raise
    # with half the step: the basin stays within tol of its bracket (the lean one
    # tol below it recovers, one tol above does not), the fall angle's outcome holds
    tol = args.tol
    leans = np.array([r.basin_lower - tol, r.basin_upper + tol, crit.theta_fall])
    check = np.isfinite(leans) & (leans > 0) & (leans <= crit.theta_fall)
    check[2] = True
    trial = np.where(check, leans, crit.theta_fall)
    lo, hi, fall = classify(
        _run(model, gains, trial, 0.0, crit, r.step / 2, None), trial, crit
    )
    status = int(r.status)
    at_fall = int(r.outcome_at(crit.theta_fall))
    moved = (check[0] and lo != RECOVERS) or (check[1] and hi in (RECOVERS, UNDECIDED))
    if status == DECIDED and moved:
        status = UNDECIDED_STATUS
    if fall != at_fall:
        at_fall = UNDECIDED
    alpha, stable = _linear_verdict(model, gains)
    cyc = r.cycle
    payload = {
        "basin_rad": float(r.basin_lower) if status == DECIDED else None,
        "basin_status": BASIN_STATUS[status],
        "basin_lower_rad": float(r.basin_lower),
        "basin_upper_rad": _json_list(r.basin_upper)[0],
        "outcome_at_fall_angle": OUTCOMES[at_fall],
        "scan": [
            {"theta0": float(x), "outcome": OUTCOMES[int(o)]}
            for x, o in zip(r.leans, r.outcomes.ravel(), strict=True)
        ],
        "limit_cycle": None
        if not np.isfinite(cyc.amplitude)
        else {"amplitude_rad": float(cyc.amplitude), "period_s": float(cyc.period)},
        "linear_spectral_abscissa": alpha,
        "linearly_stable": stable,
        "step_s": r.step,
    }
    basin = payload["basin_rad"]
    text = (
        f"recovery basin: {'undecided' if basin is None else f'{basin:.4f} rad'} "
        f"({payload['basin_status']}, to {args.tol:g} rad); a lean of "
        f"{crit.theta_fall:g} rad {payload['outcome_at_fall_angle']}; linear "
        f"spectral abscissa {alpha:.4g} 1/s"
    )
    if payload["limit_cycle"]:
        lc = payload["limit_cycle"]
        text += (
            f"; limit cycle {lc['amplitude_rad']:.4g} rad, period "
            f"{lc['period_s']:.4g} s"
        )
    emit(args, payload, text)
    return 0


def _add_model(p: argparse.ArgumentParser, *, reflex_required: bool = True) -> None:
    add_reflex(p, defaults=None if reflex_required else (None, None, None))
    p.add_argument(
        "--tau-e",
        type=delay,
        metavar="S",
        help="exoskeleton delay tau_e in s (1e-3 to 2; omit: no exoskeleton)",
    )
    p.add_argument(
        "--kpe",
        type=bounded(MAX_EXO_GAIN),
        default=0.0,
        metavar="X",
        help="exoskeleton gain K_pe in N m/rad",
    )
    p.add_argument(
        "--kde",
        type=bounded(MAX_EXO_GAIN),
        default=0.0,
        metavar="Y",
        help="exoskeleton gain K_de in N m s/rad",
    )
    p.add_argument(
        "--torque-limit",
        type=from_schema("nonlinear.sway.torque_limit", "N m"),
        metavar="NM",
        help="exoskeleton torque limit in N m (> 0; default: none)",
    )
    p.add_argument(
        "--velocity-model",
        choices=VELOCITY_MODELS,
        default=default("nonlinear.velocity_model"),
        help="torque-velocity factors: eq. 22 (linear, default) or "
        "eq. 21 as printed (ashby)",
    )
    p.add_argument(
        "--gravity",
        choices=GRAVITY_MODELS,
        default=default("nonlinear.gravity"),
        help="gravitational torque m g l theta (linear) or m g l sin theta",
    )
    p.add_argument(
        "--linear",
        action="store_true",
        help="switch every nonlinearity off: exactly eq. 27",
    )
    for flag, key, unit, meta, text in (
        ("--max-step", "max_step", "s", "S", "largest integration step in s"),
        ("--theta-fall", "theta_fall", "rad", "RAD", "fall angle in rad"),
        ("--window", "window", "s", "S", "final window of the sway amplitude in s"),
        ("--margin", "decision_margin", "rad", "RAD", "decision margin in rad"),
    ):
        _schema_option(p, flag, f"nonlinear.{key}", unit, meta, text)
    add_limits(p)


def _schema_option(p, flag: str, key: str, unit: str, meta: str, text: str) -> None:
    """An option whose default and range are those of the config's ``key``."""
    d = default(key)
    p.add_argument(
        flag,
        type=from_schema(key, unit),
        default=d,
        metavar=meta,
        help=f"{text}, {schema_range(key).describe(unit)} (default {d:g}, the "
        f"config's {key})",
    )


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    _register_simulate(sub)
    _register_recovery(sub)


def _register_simulate(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="sway of the nonlinear model after a held lean",
        description="Simulate the nonlinear model (eqs. 17-22 with an exoskeleton) "
        "from a held lean theta0 (or a push omega0) and classify the trajectory: "
        "recovers, falls, bounded or undecided (docs/nonlinear.md). With --linear "
        "and --model or --model-file: any linear model (docs/model.md, 'In the "
        "time domain'); theta is then the model's output.",
    )
    _add_model(p, reflex_required=False)
    add_model_options(p)
    d = default("nonlinear.sway")
    lean = schema_range("nonlinear.theta_fall").hi
    p.add_argument(
        "--theta0",
        type=bounded(lean),
        metavar="RAD",
        help=f"held lean in rad, within +-{lean:g} (the largest fall angle; default "
        f"{d['theta0']:g})",
    )
    p.add_argument(
        "--omega0",
        type=bounded(MAX_PUSH),
        metavar="RAD/S",
        help=f"angular velocity at t = 0 in rad/s, within +-{MAX_PUSH:g} (a push; "
        "default 0)",
    )
    p.add_argument(
        "--x0",
        type=_state_vector,
        metavar="JSON",
        help="with --model/--model-file: the whole held state x(t <= 0) as a JSON "
        "list of n numbers (state order in docs/model.md), instead of "
        "--theta0/--omega0",
    )
    p.add_argument(
        "--output",
        choices=OUTPUTS,
        help="with --model: the recorded output, theta (the ankle angle; default) or "
        "com-lean (the lean of the centre of mass, rad)",
    )
    _schema_option(p, "--t-end", "nonlinear.sway.t_end", "s", "S", "simulated time")
    _schema_option(p, "--dt-out", "nonlinear.sway.dt_out", "s", "S", "output step")
    p.add_argument(
        "--out",
        type=output_file,
        metavar="FILE.nc",
        help="write the trajectory as NetCDF",
    )
    add_json(p)
    p.set_defaults(func=_simulate)


def _register_recovery(sub) -> None:
    p = sub.add_parser(
        "recovery",
        help="recovery basin: the largest lean the body recovers from",
        description="Recovery basin of one gain point: scan of leans up to the "
        "fall angle, then refinement of the first failure (docs/nonlinear.md).",
    )
    _add_model(p)
    _schema_option(
        p, "--horizon", "nonlinear.horizon", "s", "S", "simulated time T in s"
    )
    for flag, key, unit, meta, text in (
        ("--scan-points", "scan_points", "", "N", "scan leans k theta_fall / N"),
        ("--tol", "tol", "rad", "RAD", "width of the final bracket in rad"),
        ("--refine", "refine", "", "N", "leans per bracket and round"),
    ):
        _schema_option(p, flag, f"nonlinear.basin.{key}", unit, meta, text)
    add_json(p)
    p.set_defaults(func=_recovery)
