"""Commands of exoskeleton design: ``design`` (optimal gains), ``margins``."""

from __future__ import annotations

import argparse

from ..workflow.schema import default, schema_range
from .args import (
    add_exo_delay,
    add_json,
    add_modes,
    add_reflex,
    add_window,
    emit,
    finite,
    from_schema,
)
from .models import (
    add_model_options,
    model_chosen,
    model_description,
    model_system,
    plane_delay,
    require_plane_delay,
    require_reflex,
)

__all__ = ["register"]

# the design engines (scipy.optimize among them) are imported by the commands that
# run them, so that the other commands of the CLI start without them


def _chosen_system(args: argparse.Namespace):
    """The system of ``--model``/``--model-file`` with its plane delay (``--tau-e``
    or the model file's ``plane.tau``), gains free."""
    plane_delay(args)  # a clear error naming --tau-e when there is none
    return model_system(args, plane=True)


def _design(args: argparse.Namespace) -> int:
    if model_chosen(args):
        from ..design.optimum import optimal_gains_system

        o = optimal_gains_system(
            _chosen_system(args),
            window=args.window,
            grid=args.grid,
            rounds=args.rounds,
            starts=args.starts,
            nodes=args.modes,
        )
    else:
        from ..design.optimum import optimal_gains

        require_reflex(args)
        require_plane_delay(args)
        o = optimal_gains(
            args.kpb,
            args.kdb,
            args.tau_b,
            args.tau_e,
            window=args.window,
            modes=args.modes,
            grid=args.grid,
            rounds=args.rounds,
            starts=args.starts,
        )
    payload = {
        "Kpe": o.Kpe,
        "Kde": o.Kde,
        "spectral_abscissa": o.spectral_abscissa,
        "kind": o.kind,
        "verified": o.verified,
    }
    if model_chosen(args):
        payload["model"] = model_description(args)
    head = (
        f"optimal gains ({o.window}): K_pe = {o.Kpe:.6g} N m/rad, "
        f"K_de = {o.Kde:.6g} N m s/rad; spectral abscissa "
        f"{o.spectral_abscissa:.8g} 1/s ({o.kind})"
    )
    if not o.stable:
        head += (
            "; the smallest abscissa found is >= 0: no stabilizing gains were found "
            "in this window"
        )
    if o.verified:
        tail = "verified: no root of the exact Delta right of alpha + 1e-6 (count)"
    else:
        tail = f"NOT verified: {o.verification.reason}"
    emit(args, payload, f"{head}\n{tail}")
    return 0


def _interval(name: str, lo, hi, unit: str, low_end: str, high_end: str) -> str:
    a = f"{lo:.6g}" if lo is not None else f"{low_end} (searched)"
    b = f"{hi:.6g}" if hi is not None else f"{high_end} (searched)"
    return f"{name}: stable from {a} to {b}{unit}"


def _margins(args: argparse.Namespace) -> int:
    if model_chosen(args):
        from ..design.margins import margins_system

        m = margins_system(
            _chosen_system(args),
            args.kpe,
            args.kde,
            tau_max=args.tau_max,
            gain_max=args.gain_max,
        )
    else:
        from ..design.margins import margins

        require_reflex(args)
        require_plane_delay(args)
        m = margins(
            args.kpb,
            args.kdb,
            args.tau_b,
            args.tau_e,
            args.kpe,
            args.kde,
            tau_max=args.tau_max,
            gain_max=args.gain_max,
        )
    if m.tau_b_undefined:
        tau_b = f"tau_b: not defined ({m.tau_b_undefined})"
    else:
        tau_b = _interval(
            "tau_b", m.tau_b.lower, m.tau_b.upper, " s", "0", f"{m.tau_max:g}"
        )
    payload = m.as_dict()
    if model_chosen(args):
        payload["model"] = model_description(args)
        if m.tau_b_undefined:
            payload["tau_b_undefined"] = m.tau_b_undefined
    lines = [
        _interval("tau_e", m.tau_e.lower, m.tau_e.upper, " s", "0", f"{m.tau_max:g}"),
        tau_b,
        _interval(
            "gain factor k (k K_pe, k K_de)",
            m.gain.lower,
            m.gain.upper,
            "",
            "0",
            f"{m.gain_max:g}",
        ),
    ]
    emit(args, payload, "\n".join(lines))
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "design",
        help="exoskeleton gains of fastest decay (smallest spectral abscissa)",
        description="Exoskeleton gains (K_pe, K_de) minimizing the spectral "
        "abscissa of eq. 27 for the given wearer and device delay: exact "
        "multiple-root candidates, a margin map and a local search on the verified "
        "abscissa; the result is checked by an argument-principle count. With "
        "--model or --model-file: of that model's PD gain plane (--tau-e its "
        "delay), counted on det Delta.",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_exo_delay(p, required=False)
    add_window(p)
    for key, text in (
        ("grid", "points per axis of the starting margin map"),
        ("starts", "local searches from this many local minima of the map"),
        ("rounds", "largest number of rounds of each local search"),
    ):
        d = default(f"design.{key}")
        r = schema_range(f"design.{key}")
        p.add_argument(
            f"--{key}",
            type=from_schema(f"design.{key}"),
            default=d,
            metavar="N",
            help=f"{text}, {int(r.lo)}..{int(r.hi)} (default {d})",
        )
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_design)

    p = sub.add_parser(
        "margins",
        help="delay and gain margins of a stable gain point",
        description="Intervals of tau_e, of tau_b (each changed alone) and of the "
        "factor k of the exoskeleton gains over which eq. 27 stays stable, from "
        "the exact crossing frequencies; null where stability holds over the whole "
        "searched range. With --model or --model-file: of that model (--tau-e its "
        "plane delay, --kpe/--kde its plane gains; tau_b its one non-plane delay).",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_exo_delay(p, required=False)
    for name, help_ in (
        ("--kpe", "exoskeleton gain K_pe in N m/rad"),
        ("--kde", "exoskeleton gain K_de in N m s/rad"),
    ):
        p.add_argument(name, type=finite, required=True, metavar="X", help=help_)
    t, g = default("design.tau_max"), default("design.gain_max")
    p.add_argument(
        "--tau-max",
        type=from_schema("design.tau_max", "s"),
        default=t,
        metavar="S",
        help=f"delays are searched over (0, S] (default {t:g} s)",
    )
    p.add_argument(
        "--gain-max",
        type=from_schema("design.gain_max"),
        default=g,
        metavar="K",
        help=f"gain factors are searched over [0, K] (default {g:g})",
    )
    add_json(p)
    p.set_defaults(func=_margins)
