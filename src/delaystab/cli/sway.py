"""Commands on stationary sway under noise: ``sway-stats``, ``bench-sway``."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ..workflow.schema import default
from .args import (
    UsageError,
    add_json,
    add_method,
    add_modes,
    add_reflex,
    emit,
    finite,
    integer,
    positive_in,
    within,
)
from .models import add_model_options, add_plane_options, model_chosen, require_reflex

__all__ = ["register"]

#: Longest --simulate duration, s (the simulator's bound).
MAX_SIMULATE = 3600.0


def _band(text: str) -> float:
    value = finite(text)
    if not 0 <= value <= 100:
        raise argparse.ArgumentTypeError(f"must be in [0, 100] Hz, got {text!r}")
    return value


def _units(output: str) -> dict[str, str]:
    from ..stochastic.transfer import OUTPUT_UNITS

    y, v = OUTPUT_UNITS[output]
    return {
        "rms": y,
        "velocity_rms": v,
        "mean_distance": y,
        "mean_velocity": v,
        "mean_frequency": "Hz",
        "f50": "Hz",
        "f95": "Hz",
        "centroidal_frequency": "Hz",
        "frequency_dispersion": "1",
        "band": "Hz",
    }


def _sway_model(args: argparse.Namespace, band: tuple[float, float]):
    """The sway of the model of ``--model``/``--model-file`` (vector path) and
    its channels ``(system, b_n, c_y, output polynomial)``."""
    from ..model.modelfile import read_model_file
    from ..stochastic.sway import stationary_sway_system
    from ..stochastic.transfer import model_channels
    from .models import model_system

    if args.simulate is not None and args.output == "cop":
        raise UsageError(
            "--simulate with --output cop: on a model the simulation records the "
            "output and its rate, not the acceleration; use --output theta or com"
        )
    system = model_system(args)
    if system.is_neutral:
        raise UsageError(
            "--model-file: the model is neutral (a term B x'(t - sigma)); the sway "
            "quadrature needs a retarded model"
        )
    if args.model_file is not None:
        if args.output != "theta":
            raise UsageError(
                f"--output {args.output}: a model file defines one output "
                "(output.c); use --output theta"
            )
        mf = read_model_file(args.model_file)
        if mf.noise_b is None:
            raise UsageError(
                "--model-file: the model has neither noise.b nor plane.b; the "
                "noise input is undefined"
            )
        b, c, poly = mf.noise_b, mf.output_c, (1.0, 0.0, 0.0)
    else:
        try:
            ch = model_channels(args.model, dict(args.param), args.output)
        except ValueError as err:
            raise UsageError(str(err)) from None
        b, c, poly = ch.noise_b, ch.output_c, ch.output
    res = stationary_sway_system(
        system,
        b,
        c,
        output=poly,
        noise_tau=args.noise_tau,
        intensity=args.noise_intensity,
        band=band,
        modes=args.modes,
        full_check=True,
    )
    return res, (system, b, c, poly)


def _sway_stats(args: argparse.Namespace) -> int:
    from ..model.models import BodyConstants, assisted_model
    from ..stochastic.measures import MEASURES
    from ..stochastic.sway import STATUS, stationary_sway
    from ..stochastic.transfer import output_polynomial

    lo, hi = args.band
    if not lo < hi:
        raise UsageError(f"--band: F_LO must be < F_HI, got {lo:g} {hi:g}")
    if args.simulate is not None and args.output == "cop" and args.noise_tau == 0:
        raise UsageError(
            "--simulate with --output cop needs --noise-tau > 0 (under white noise "
            "the centre of pressure has no finite variance to estimate)"
        )
    if model_chosen(args):
        res, channels = _sway_model(args, (lo, hi))
    else:
        require_reflex(args)
        exo = bool(args.kpe or args.kde)
        if exo and args.tau_e is None:
            raise UsageError("--kpe/--kde need --tau-e")
        c = BodyConstants()
        dde = assisted_model(
            args.kpb,
            args.kdb,
            args.tau_b,
            args.kpe,
            args.kde,
            args.tau_e if exo else None,
        )
        res = stationary_sway(
            dde,
            noise_gain=1.0 / c.inertia,
            output=output_polynomial(args.output, c),
            noise_tau=args.noise_tau,
            intensity=args.noise_intensity,
            band=(lo, hi),
            modes=args.modes,
            method=args.method,
            full_check=True,
        )
    status = STATUS[int(res.status)]
    if status != "stable":
        why = (
            "the model is unstable"
            if status == "unstable"
            else "the stability of the model could not be verified"
        )
        print(
            f"delaystab sway-stats: refused: {why} (rightmost root Re = "
            f"{float(res.spectral_abscissa):.6g} 1/s, status {status}): an unstable "
            "model has no stationary sway",
            file=sys.stderr,
        )
        return 1
    m = res.measures
    payload: dict = {k: float(m.values[k]) for k in MEASURES}
    payload["band"] = [lo, hi]
    payload["units"] = _units(args.output)
    payload["error_estimate"] = {k: float(m.errors[k]) for k in MEASURES}
    payload["output"] = args.output
    payload["noise"] = {"intensity": args.noise_intensity, "tau": args.noise_tau}
    payload["band_limited"] = list(m.band_limited)
    payload["spectral_abscissa"] = float(res.spectral_abscissa)
    if m.band_limited:
        payload["note"] = (
            f"{', '.join(m.band_limited)}: the integral over all frequencies "
            f"diverges; values over [0, {hi:g}] Hz"
        )
    if args.simulate is not None:
        if model_chosen(args):
            payload["simulated"] = _simulated_model(args, *channels)
        else:
            payload["simulated"] = _simulated(args, dde, c)
    emit(args, payload, _text(payload))
    return 0


def _estimates(args: argparse.Namespace, y, v, step: float) -> dict:
    """Batch-means estimates of the simulated output ``y`` and, where its rate has
    a finite variance, of its rate ``v`` (None: not estimated)."""
    from ..stochastic.simulate import batch_means, rms_estimate

    pairs = [("rms", rms_estimate(y)), ("mean_distance", batch_means(abs(y)))]
    if v is not None:
        pairs += [
            ("velocity_rms", rms_estimate(v)),
            ("mean_velocity", batch_means(abs(v))),
        ]
    out = {name: {"value": est.value, "stderr": est.stderr} for name, est in pairs}
    out.update(
        duration=args.simulate,
        replicates=args.replicates,
        step=step,
        seed=args.seed,
        method="Euler-Maruyama, batch means (20 per replicate)",
    )
    return out


def _simulated(args: argparse.Namespace, dde, c) -> dict:
    from ..stochastic.simulate import simulate_sway
    from ..stochastic.transfer import output_polynomial

    s = simulate_sway(
        dde,
        noise_gain=1.0 / c.inertia,
        intensity=args.noise_intensity,
        noise_tau=args.noise_tau,
        duration=args.simulate,
        replicates=args.replicates,
        seed=args.seed,
    )
    o0, _, o2 = output_polynomial(args.output, c)
    y = o0 * s.theta + o2 * s.acceleration
    return _estimates(args, y, o0 * s.rate if o2 == 0 else None, s.step)


def _simulated_model(args: argparse.Namespace, system, b, c, poly) -> dict:
    from ..stochastic.simulate import simulate_system
    from ..stochastic.transfer import SystemTransfer

    s = simulate_system(
        system,
        b,
        c,
        intensity=args.noise_intensity,
        noise_tau=args.noise_tau,
        duration=args.simulate,
        replicates=args.replicates,
        seed=args.seed,
    )
    o0 = poly[0]
    decay = SystemTransfer(system, b, c, np.zeros(1, complex), poly, args.noise_tau)
    # the rate has a finite variance where the decay is >= 2: it is y'
    v = o0 * s.rate if decay.decay >= 2 else None
    return _estimates(args, o0 * s.output, v, s.step)


def _text(p: dict) -> str:
    units = p["units"]
    lines = [
        f"stationary sway of {p['output']} (rightmost root Re = "
        f"{p['spectral_abscissa']:.4g} 1/s, verified stable); noise intensity "
        f"{p['noise']['intensity']:g} N^2 m^2 s, tau_n = {p['noise']['tau']:g} s"
    ]
    sim = p.get("simulated", {})
    for k in (
        "rms",
        "velocity_rms",
        "mean_distance",
        "mean_velocity",
        "mean_frequency",
        "f50",
        "f95",
        "centroidal_frequency",
        "frequency_dispersion",
    ):
        line = (
            f"{k:>22}: {p[k]:.6g} {units[k]}  (quadrature error estimate "
            f"{p['error_estimate'][k]:.1e})"
        )
        if k in p["band_limited"]:
            line += f" [over 0-{p['band'][1]:g} Hz]"
        if k in sim:
            e = sim[k]
            z = (e["value"] - p[k]) / e["stderr"] if e["stderr"] > 0 else math.nan
            line += f"  simulated {e['value']:.6g} +- {e['stderr']:.2g} ({z:+.1f} SE)"
        lines.append(line)
    lines.append(f"band: {p['band'][0]:g}-{p['band'][1]:g} Hz")
    if "note" in p:
        lines.append(f"note: {p['note']}")
    if sim:
        lines.append(
            f"simulated: {sim['duration']:g} s x {sim['replicates']} replicates, "
            f"step {sim['step']:g} s, seed {sim['seed']}"
        )
    return "\n".join(lines)


def _bench_sway(args: argparse.Namespace) -> int:
    from ..bench.sway import benchmark_sway_map
    from ..geometry.outline import padded_window
    from ..geometry.regions import exoskeleton_region

    # the window of the Fig. 4 chart of this panel
    region = exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    out = benchmark_sway_map(
        padded_window(region.bbox), args.grid, pair=(2.13, 0.69), repeat=args.repeat
    )
    width = max(len(k) for k in out)
    emit(args, out, "\n".join(f"{k:>{width}}: {v}" for k, v in out.items()))
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "sway-stats",
        help="posturography measures of stationary sway under noise",
        description="Stationary sway of the assisted model (eq. 27; the reflex "
        "model without exoskeleton gains) driven by a torque noise at the ankle: "
        "RMS, mean distance and velocity, mean frequency, f50, f95, centroidal "
        "frequency and frequency dispersion (Prieto et al. 1996), from the "
        "closed-loop transfer function. Refused (exit 1) where the model is not "
        "verified stable. With --model or --model-file: of that linear model "
        "(options as rightmost; the noise is a torque at the ankle or the model "
        "file's noise.b, theta is the model's output; --modes is the number of "
        "collocation intervals N).",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_plane_options(p, exoskeleton=True)
    s2 = default("sway_stats.noise.intensity")
    p.add_argument(
        "--noise-intensity",
        type=positive_in("N^2 m^2 s"),
        default=s2,
        metavar="S2",
        help=f"sigma^2 of the white torque noise in N^2 m^2 s (> 0; default {s2:g})",
    )
    tn = default("sway_stats.noise.tau")
    p.add_argument(
        "--noise-tau",
        type=within(0.0, 10.0),
        default=float(tn),
        metavar="S",
        help=f"low-pass time constant of the noise in s, 0 to 10 (0: white; "
        f"default {tn:g})",
    )
    p.add_argument(
        "--output",
        choices=("theta", "com", "cop"),
        default=default("sway_stats.output"),
        help="theta (ankle angle, rad; of a model file its output.c), com (centre "
        "of mass, m) or cop (centre of pressure, m); com and cop are not defined "
        "for every model",
    )
    band = default("sway_stats.band")
    p.add_argument(
        "--band",
        type=_band,
        nargs=2,
        default=[float(b) for b in band],
        metavar=("F_LO", "F_HI"),
        help=f"analysis band in Hz, 0 <= F_LO < F_HI <= 100 (default "
        f"{band[0]:g} {band[1]:g})",
    )
    p.add_argument(
        "--simulate",
        type=within(1.0, MAX_SIMULATE),
        metavar="T",
        help=f"also simulate T s (1 to {MAX_SIMULATE:g}) per replicate "
        "(Euler-Maruyama) and print the estimates with their standard errors",
    )
    p.add_argument(
        "--replicates",
        type=integer(2, 64),
        default=4,
        metavar="R",
        help="independent simulated runs, 2..64 (default 4)",
    )
    p.add_argument(
        "--seed", type=integer(0), default=0, metavar="N", help="simulation seed"
    )
    add_method(p)
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_sway_stats)

    p = sub.add_parser(
        "bench-sway",
        help="time a sway map (one core)",
        description="Seconds for one panel's sway map (P0, tau_b = 0.2 s, tau_e "
        "= 0.1 s) over its chart window: the whole map and the quadrature alone.",
    )
    p.add_argument(
        "--grid", type=integer(5, 401), default=101, metavar="N", help="points per axis"
    )
    p.add_argument("--repeat", type=integer(1, 20), default=3, metavar="R")
    add_json(p)
    p.set_defaults(func=_bench_sway)
