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

__all__ = ["register"]

# the design engines (scipy.optimize among them) are imported by the commands that
# run them, so that the other commands of the CLI start without them


def _design(args: argparse.Namespace) -> int:
    from ..design.optimum import optimal_gains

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
    from ..design.margins import margins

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
    lines = [
        _interval("tau_e", m.tau_e.lower, m.tau_e.upper, " s", "0", f"{m.tau_max:g}"),
        _interval("tau_b", m.tau_b.lower, m.tau_b.upper, " s", "0", f"{m.tau_max:g}"),
        _interval(
            "gain factor k (k K_pe, k K_de)",
            m.gain.lower,
            m.gain.upper,
            "",
            "0",
            f"{m.gain_max:g}",
        ),
    ]
    emit(args, m.as_dict(), "\n".join(lines))
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "design",
        help="exoskeleton gains of fastest decay (smallest spectral abscissa)",
        description="Exoskeleton gains (K_pe, K_de) minimizing the spectral "
        "abscissa of eq. 27 for the given wearer and device delay: exact "
        "multiple-root candidates, a margin map and a local search on the verified "
        "abscissa; the result is checked by an argument-principle count.",
    )
    add_reflex(p)
    add_exo_delay(p)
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
        "searched range.",
    )
    add_reflex(p)
    add_exo_delay(p)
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
