"""Commands on rightmost roots: ``rightmost``, ``table1``, ``chart``,
``convergence``."""

from __future__ import annotations

import argparse

import numpy as np

from ..model.models import assisted_model, reflex_model
from ..model.paper import REFLEX_POINTS
from ..spectrum.rightmost import rightmost, verify
from ..store.netcdf import write_fields
from ..study.chart_fields import exoskeleton_chart_fields
from ..study.tables import convergence_rows, table1
from .args import (
    MAX_EXO_GAIN,
    UsageError,
    add_exo_delay,
    add_json,
    add_method,
    add_modes,
    add_reflex,
    emit,
    integer,
    linspace,
    output_file,
)
from .models import (
    add_model_options,
    add_plane_options,
    bench_models,
    chart_model,
    convergence_model,
    model_chosen,
    require_plane_delay,
    require_reflex,
    rightmost_model,
    rightmost_payload,
)

__all__ = ["register"]


def _rightmost(args: argparse.Namespace) -> int:
    if model_chosen(args):
        return rightmost_model(args, emit, _rightmost_text)
    require_reflex(args)
    exo = bool(args.kpe or args.kde)
    if exo and args.tau_e is None:
        raise UsageError("--kpe/--kde need --tau-e")
    dde = assisted_model(
        args.kpb, args.kdb, args.tau_b, args.kpe, args.kde, args.tau_e if exo else None
    )
    r = rightmost(dde, args.modes, method=args.method)
    check = verify(dde, r)
    payload = rightmost_payload(r, check, args.modes)
    lam = complex(r.root)
    emit(args, payload, _rightmost_text(r, check, lam, args.modes, payload["verdict"]))
    return 0


def _rightmost_text(r, check, lam: complex, modes: int, verdict: str) -> str:
    text = (
        f"rightmost root {lam.real:.10g} {lam.imag:+.10g}j  "
        f"(|D| = {float(r.residual):.2e}, N = {modes}): {verdict}"
    )
    n = int(check.unstable_roots)
    if verdict != "unverified":
        text += (
            f" (argument principle: {n} root(s) with Re > 0, none right of the "
            "reported one)"
        )
    else:
        why = []
        if int(check.missed) != 0:
            why.append(
                "roots lie right of the reported one"
                if int(check.missed) > 0
                else "the count right of it is undetermined"
            )
        if n < 0:
            why.append("a root lies within rounding of the imaginary axis")
        if not np.isfinite(r.residual) or float(r.residual) >= 1e-6:
            why.append("Newton did not converge on the exact characteristic function")
        text += " -- NOT VERIFIED: " + ("; ".join(why) or "the checks disagree")
        text += (
            f"; the engine's verdict would be {'stable' if r.stable else 'unstable'}"
        )
    if bool(r.flagged):
        text += (
            "; flagged: the rightmost Galerkin eigenvalue was spurious, the root is "
            "the best surviving candidate"
        )
    if np.isfinite(r.essential) and r.essential >= lam.real:
        text += f"; essential spectrum reaches Re = {float(r.essential):.4g}"
    return text


def _table1(args: argparse.Namespace) -> int:
    rows = table1()
    lines = [
        "Table I: rightmost eigenvalues of the PDA inverted pendulum "
        "(tau = 0.2 s, K_ab = 54 N m s^2/rad)",
        f"{'K_pb':>6} {'K_db':>5} {'N':>3} {'computed':>22} {'paper (Sec. II-B)':>20}",
    ]
    for r in rows:
        lines.append(
            f"{r['Kpb']:6.0f} {r['Kdb']:5.0f} {r['modes']:3d} "
            f"{r['real']:10.4f} {r['imag']:+9.4f}j "
            f"{r['paper_real']:9.2f} {r['paper_imag']:+7.2f}j"
        )
    emit(args, rows, "\n".join(lines))
    return 0


def _chart(args: argparse.Namespace) -> int:
    for name, axis in (("--kpe", args.kpe), ("--kde", args.kde)):
        if np.max(np.abs(axis)) > MAX_EXO_GAIN:
            raise UsageError(f"{name}: gains must be within +-{MAX_EXO_GAIN:g}")
    if model_chosen(args):
        return chart_model(args, emit, write_fields)
    require_reflex(args)
    require_plane_delay(args)
    # plain fields written by h5netcdf: the command imports no xarray or pandas
    fields = exoskeleton_chart_fields(
        args.kpb,
        args.kdb,
        args.tau_b,
        args.tau_e,
        args.kpe,
        args.kde,
        modes=args.modes,
        method=args.method,
    )
    write_fields(fields, args.out)
    alpha = fields.data_vars["spectral_abscissa"][1]
    stable = float((alpha < 0).mean())
    emit(
        args,
        {"out": str(args.out), "points": int(alpha.size), "stable_fraction": stable},
        f"wrote {args.out}: {alpha.size} points, {100 * stable:.1f} % stable",
    )
    return 0


def _convergence(args: argparse.Namespace) -> int:
    if model_chosen(args):
        return convergence_model(args, emit)
    require_reflex(args, required=False)
    if args.tau_e is not None or args.kpe or args.kde:
        raise UsageError("--tau-e/--kpe/--kde: need --model or --model-file")
    tau_b, kpb, kdb = (
        default if value is None else value
        for value, default in zip(
            (args.tau_b, args.kpb, args.kdb), (0.2, *REFLEX_POINTS["P0"]), strict=True
        )
    )
    modes = list(range(2, args.max_modes + 1))
    rows = convergence_rows(reflex_model(kpb, kdb, tau_b), modes)
    payload = [{"modes": n, "error": float(e)} for n, e in rows]
    text = "\n".join(f"N = {n:2d}  |D(lambda_N)| = {float(e):.3e}" for n, e in rows)
    emit(args, payload, text)
    return 0


def _bench_models(args: argparse.Namespace) -> int:
    return bench_models(args, emit)


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "rightmost",
        help="rightmost characteristic root of eq. 27",
        description="Rightmost characteristic root of the assisted "
        "model (eq. 27); the reflex model (eq. 23) without exoskeleton gains. "
        "With --model or --model-file: of that linear model (--tau-b, --kpb, "
        "--kdb where the model has them; the exoskeleton plane --tau-e, --kpe, "
        "--kde; --modes is the number of collocation intervals N).",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_plane_options(p, exoskeleton=True)
    add_method(p)
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_rightmost)

    p = sub.add_parser(
        "table1",
        help="the paper's Table I",
        description="Table I: rightmost Galerkin eigenvalues of the "
        "PDA pendulum for N = 3, 5, 7, 9, beside the printed values.",
    )
    add_json(p)
    p.set_defaults(func=_table1)

    p = sub.add_parser(
        "chart",
        help="stability chart over (K_pe, K_de)",
        description="Rightmost root over an inclusive linspace grid of "
        "exoskeleton gains, written as a NetCDF dataset. With --model or "
        "--model-file: of that model over its gain plane (--tau-e is the plane "
        "delay; --modes the collocation intervals N; --method fast, the default, "
        "tracks roots along K_pe and certifies each point by a root count, eig "
        "collocates every point, the reference; reduced is refused).",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_exo_delay(p, required=False)
    for name, help_ in (
        ("--kpe", "K_pe axis in N m/rad"),
        ("--kde", "K_de axis in N m s/rad"),
    ):
        p.add_argument(
            name, type=linspace, required=True, metavar="START:STOP:NUM", help=help_
        )
    p.add_argument(
        "--out", type=output_file, required=True, metavar="FILE.nc", help="output file"
    )
    add_method(p)
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_chart)

    p = sub.add_parser(
        "convergence",
        help="Fig. 3(a): |D(lambda_N)| against N",
        description="Residual of the rightmost Galerkin eigenvalue of "
        "the reflex model for N = 2..MAX (Fig. 3a); default P0 at tau_b = 0.2 s. "
        "With --model or --model-file: the error of the rightmost collocation "
        "eigenvalue of that model against the Newton-polished root for even N = "
        "2..MAX, with the rate in digits per node.",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_plane_options(p)
    p.add_argument("--max-modes", type=integer(2, 64), default=20, metavar="N")
    add_json(p)
    p.set_defaults(func=_convergence)

    p = sub.add_parser(
        "bench-models",
        help="rightmost roots per second of each built-in model",
        description="Rightmost roots per second over a square grid of "
        "exoskeleton gains, for each built-in model, on one core: the reference "
        "(collocation, Newton on det Delta; no root count) and the certified "
        "tracking that chart --model uses, and the time of an S x S chart.",
    )
    p.add_argument("--points", type=integer(1, 10**6), default=2500, metavar="P")
    p.add_argument("--repeat", type=integer(1, 100), default=3, metavar="R")
    p.add_argument(
        "--chart-side",
        type=integer(2, 1001),
        default=101,
        metavar="S",
        help="the timed chart (certified tracking) has S x S points",
    )
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_bench_models)
