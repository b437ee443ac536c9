"""Command-line interface: ``python -m delaystab COMMAND ...``.

Every command has ``--help``; ``--json`` prints machine-readable output; bad
arguments exit with status 2 and a one-line message that names the option.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence

import numpy as np

from . import __version__
from .galerkin import DEFAULT_MODES

__all__ = ["build_parser", "main"]


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


# ----------------------------------------------------------------- arg types
def _float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _positive(text: str) -> float:
    value = _float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0 s, got {text!r}")
    return value


def _nonnegative(text: str) -> float:
    value = _float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 s, got {text!r}")
    return value


def _fraction(text: str) -> float:
    value = _float(text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"must be in (0, 1), got {text!r}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an integer >= 2, got {text!r}"
        ) from None
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {text!r}")
    return value


def _grids(text: str) -> list[int]:
    try:
        values = [int(t) for t in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated integers, got {text!r}"
        ) from None
    if not values or min(values) < 2 or max(values) > 4000:
        raise argparse.ArgumentTypeError(f"grid sizes must be in 2..4000, got {text!r}")
    return values


def _modes(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an integer >= 2, got {text!r}"
        ) from None
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {text!r}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an integer >= 1, got {text!r}"
        ) from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def _count0(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an integer >= 0, got {text!r}"
        ) from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def _linspace(text: str) -> np.ndarray:
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected START:STOP:NUM, got {text!r}")
    start, stop = _float(parts[0]), _float(parts[1])
    try:
        num = int(parts[2])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"NUM must be an integer, got {parts[2]!r}"
        ) from None
    if not 1 <= num <= 10_000:
        raise argparse.ArgumentTypeError(f"NUM must be in 1..10000, got {num}")
    if stop < start:
        raise argparse.ArgumentTypeError(f"STOP must be >= START, got {text!r}")
    return np.linspace(start, stop, num)


def _emit(args: argparse.Namespace, payload: object, text: str) -> None:
    if args.json:
        print(json.dumps(payload, indent=None))
    else:
        print(text)


# -------------------------------------------------------------- commands
def _cmd_rightmost(args: argparse.Namespace) -> int:
    from .models import assisted_model
    from .stability import rightmost

    exo = args.tau_e is not None and args.tau_e > 0 and (args.kpe or args.kde)
    if not exo and (args.kpe or args.kde) and args.tau_e is None:
        raise _UsageError("--kpe/--kde need --tau-e")
    dde = assisted_model(
        args.kpb, args.kdb, args.tau_b, args.kpe, args.kde, args.tau_e if exo else None
    )
    r = rightmost(dde, args.modes, method=args.method)
    lam = complex(r.root)
    payload = {
        "real": float(r.spectral_abscissa),
        "imag": lam.imag,
        "residual": float(r.residual),
        "modes": args.modes,
        "stable": bool(r.stable),
        "flagged": bool(r.flagged),
    }
    text = (
        f"rightmost root {lam.real:.10g} {lam.imag:+.10g}j  "
        f"(|D| = {float(r.residual):.2e}, N = {args.modes}): "
        f"{'stable' if r.stable else 'unstable'}"
    )
    if np.isfinite(r.essential) and r.essential >= lam.real:
        text += f"; essential spectrum reaches Re = {float(r.essential):.4g}"
    _emit(args, payload, text)
    return 0


def _cmd_table1(args: argparse.Namespace) -> int:
    from .tables import table1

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
    _emit(args, rows, "\n".join(lines))
    return 0


def _cmd_chart(args: argparse.Namespace) -> int:
    from .charts import exoskeleton_chart, write_netcdf

    ds = exoskeleton_chart(
        args.kpb,
        args.kdb,
        args.tau_b,
        args.tau_e,
        args.kpe,
        args.kde,
        modes=args.modes,
        method=args.method,
    )
    write_netcdf(ds, args.out)
    stable = float((ds.spectral_abscissa < 0).mean())
    _emit(
        args,
        {
            "out": str(args.out),
            "points": int(ds.spectral_abscissa.size),
            "stable_fraction": stable,
        },
        f"wrote {args.out}: {ds.spectral_abscissa.size} points, "
        f"{100 * stable:.1f} % stable",
    )
    return 0


def _cmd_convergence(args: argparse.Namespace) -> int:
    from .convergence import galerkin_error
    from .models import reflex_model

    modes = list(range(2, args.max_modes + 1))
    err = galerkin_error(reflex_model(args.kpb, args.kdb, args.tau_b), modes)
    payload = [{"modes": n, "error": float(e)} for n, e in zip(modes, err, strict=True)]
    text = "\n".join(
        f"N = {n:2d}  |D(lambda_N)| = {e:.3e}" for n, e in zip(modes, err, strict=True)
    )
    _emit(args, payload, text)
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import benchmark_chart

    out = benchmark_chart(
        n=args.grid,
        modes=args.modes,
        loop_points=args.loop_points,
        threads=None if args.threads == 0 else args.threads,
        repeat=args.repeat,
    )
    width = max(len(k) for k in out)
    text = "\n".join(f"{k:>{width}}: {v}" for k, v in out.items())
    _emit(args, out, text)
    return 0


def _cmd_bench_area(args: argparse.Namespace) -> int:
    from .bench import benchmark_area

    out = benchmark_area(grids=tuple(args.grids), modes=args.modes)
    text = "\n".join(f"{k:>32}: {v}" for k, v in out.items())
    _emit(args, out, text)
    return 0


def _cmd_area(args: argparse.Namespace) -> int:
    from .regions import exoskeleton_region

    r = exoskeleton_region(
        args.kpb, args.kdb, args.tau_b, args.tau_e, window=args.window, rtol=args.rtol
    )
    payload = {
        "area": float(r.area),
        "error_estimate": float(r.error_estimate),
        "window": r.window,
        "empty": bool(r.empty),
        "bbox": [float(b) for b in r.bbox],
        "units": "N2 m2 s rad-2",
    }
    if r.empty:
        text = f"no stable exoskeleton gains in the {r.window} window: area 0"
    else:
        text = (
            f"stable area ({r.window}) = {r.area:.10g} N^2 m^2 s/rad^2 "
            f"(error estimate {r.error_estimate:.2g}); "
            f"K_pe in [{r.bbox[0]:.6g}, {r.bbox[1]:.6g}], "
            f"K_de in [{r.bbox[2]:.6g}, {r.bbox[3]:.6g}]"
        )
    _emit(args, payload, text)
    return 0


def _cmd_tau_e_max(args: argparse.Namespace) -> int:
    from .regions import tau_e_max

    if not args.tau_min < args.tau_max:
        raise _UsageError(
            f"--tau-min ({args.tau_min:g}) must be smaller than --tau-max "
            f"({args.tau_max:g})"
        )
    r = tau_e_max(
        args.kpb,
        args.kdb,
        args.tau_b,
        tau_range=(args.tau_min, args.tau_max),
        tol=args.tol,
        scan_points=args.scan_points,
    )
    payload = {
        "tau_e_max": r.tau_e_max,
        "intervals": [[a, b] for a, b in r.intervals],
        "tol": r.tol,
        "tau_range": list(r.tau_range),
    }
    spans = ", ".join(f"({a:.6g}, {b:.6g}]" for a, b in r.intervals) or "none"
    if r.tau_e_max is None:
        head = f"stabilizable for every tau_e up to {r.tau_range[1]:g} s"
    else:
        head = f"tau_e* = {r.tau_e_max:.6f} s (+- {r.tol / 2:.1g} s)"
    _emit(args, payload, f"{head}; stabilizable tau_e intervals: {spans}")
    return 0


def _cmd_boundary(args: argparse.Namespace) -> int:
    from .boundary_data import region_dataset
    from .charts import write_netcdf
    from .regions import exoskeleton_region

    r = exoskeleton_region(
        args.kpb, args.kdb, args.tau_b, args.tau_e, window=args.window
    )
    ds = region_dataset(
        r,
        model="assisted (Sharafi & Uchida 2023, eq. 27)",
        Kpb_bar=float(args.kpb),
        Kdb_bar=float(args.kdb),
        tau_b=float(args.tau_b),
        tau_e=float(args.tau_e),
    )
    write_netcdf(ds, args.out)
    payload = {
        "out": str(args.out),
        "branches": int(ds.sizes["branch"]),
        "points": int(ds.sizes["point"]),
        "area": float(r.area),
        "window": r.window,
    }
    _emit(
        args,
        payload,
        f"wrote {args.out}: {payload['branches']} branch piece(s), "
        f"{payload['points']} points, stable area {r.area:.8g}",
    )
    return 0


class _UsageError(Exception):
    pass


def _add_common(p: argparse.ArgumentParser, *, modes: bool = True) -> None:
    if modes:
        p.add_argument(
            "--modes",
            type=_modes,
            default=DEFAULT_MODES,
            metavar="N",
            help=f"Galerkin modes per state, >= 2 (default {DEFAULT_MODES})",
        )
    p.add_argument("--json", action="store_true", help="machine-readable output")


def _add_method(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--method",
        choices=("fast", "eig"),
        default="fast",
        help="Galerkin eigenvalues from the reduced (N+1)-matrices (fast, default) "
        "or the full 2N-matrices (eig, the reference); same results",
    )


def _add_reflex(p: argparse.ArgumentParser, *, required: bool = True) -> None:
    p.add_argument(
        "--tau-b",
        type=_positive,
        required=required,
        metavar="S",
        default=None if required else 0.2,
        help="reflex delay tau_b in s (> 0)",
    )
    p.add_argument(
        "--kpb",
        type=_float,
        required=required,
        metavar="X",
        default=None if required else 2.13,
        help="reflex activation gain K̄_pb in 1/rad",
    )
    p.add_argument(
        "--kdb",
        type=_float,
        required=required,
        metavar="Y",
        default=None if required else 0.69,
        help="reflex activation gain K̄_db in s/rad",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="delaystab", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser(
        "rightmost",
        help="rightmost characteristic root of eq. 27",
        description="Rightmost characteristic root of the assisted "
        "model (eq. 27); the reflex model (eq. 23) without --tau-e.",
    )
    _add_reflex(p)
    p.add_argument(
        "--tau-e",
        type=_nonnegative,
        metavar="S",
        help="exoskeleton delay tau_e in s (>= 0)",
    )
    p.add_argument(
        "--kpe",
        type=_float,
        default=0.0,
        metavar="X",
        help="exoskeleton gain K_pe in N m/rad",
    )
    p.add_argument(
        "--kde",
        type=_float,
        default=0.0,
        metavar="Y",
        help="exoskeleton gain K_de in N m s/rad",
    )
    _add_method(p)
    _add_common(p)
    p.set_defaults(func=_cmd_rightmost)

    p = sub.add_parser(
        "table1",
        help="the paper's Table I",
        description="Table I: rightmost Galerkin eigenvalues of the "
        "PDA pendulum for N = 3, 5, 7, 9, beside the printed values.",
    )
    _add_common(p, modes=False)
    p.set_defaults(func=_cmd_table1)

    p = sub.add_parser(
        "chart",
        help="stability chart over (K_pe, K_de)",
        description="Rightmost root over an inclusive linspace grid of "
        "exoskeleton gains, written as a NetCDF dataset.",
    )
    _add_reflex(p)
    p.add_argument(
        "--tau-e",
        type=_positive,
        required=True,
        metavar="S",
        help="exoskeleton delay tau_e in s (> 0)",
    )
    p.add_argument(
        "--kpe",
        type=_linspace,
        required=True,
        metavar="START:STOP:NUM",
        help="K_pe axis in N m/rad",
    )
    p.add_argument(
        "--kde",
        type=_linspace,
        required=True,
        metavar="START:STOP:NUM",
        help="K_de axis in N m s/rad",
    )
    p.add_argument("--out", required=True, metavar="FILE.nc", help="output file")
    _add_method(p)
    _add_common(p)
    p.set_defaults(func=_cmd_chart)

    p = sub.add_parser(
        "convergence",
        help="Fig. 3(a): |D(lambda_N)| against N",
        description="Residual of the rightmost Galerkin eigenvalue of "
        "the reflex model for N = 2..MAX (Fig. 3a).",
    )
    _add_reflex(p, required=False)
    p.add_argument("--max-modes", type=_modes, default=20, metavar="N")
    _add_common(p, modes=False)
    p.set_defaults(func=_cmd_convergence)

    p = sub.add_parser(
        "bench",
        help="points per second: reference vs fast path",
        description="Benchmark of the rightmost root on a GRID x GRID "
        "chart (P0, tau_b = 0.2 s, tau_e = 0.1 s): points per second of the "
        "reference path (eigenvalues of the full Galerkin matrices), of its "
        "eigenvalue call alone, of the fast path, their ratios and the worst "
        "difference of the fast path from the reference; on one thread.",
    )
    p.add_argument(
        "--grid", type=_count, default=300, help="grid points per axis (default 300)"
    )
    p.add_argument(
        "--loop-points",
        type=_count0,
        default=3000,
        help="points timed with the per-point loop (a sample of the grid; 0 skips)",
    )
    p.add_argument(
        "--threads",
        type=_count0,
        default=1,
        help="BLAS threads while timing (default 1; 0 leaves them as they are)",
    )
    p.add_argument(
        "--repeat",
        type=_count,
        default=1,
        help="report the best of this many runs of each timing (default 1)",
    )
    _add_common(p)
    p.set_defaults(func=_cmd_bench)

    def _exo_delay(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--tau-e",
            type=_positive,
            required=True,
            metavar="S",
            help="exoskeleton delay tau_e in s (> 0)",
        )

    def _window(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--window",
            choices=("first-quadrant", "plane"),
            default="first-quadrant",
            help="K_pe, K_de >= 0 (as the paper's Fig. 7; default) or the whole plane",
        )

    p = sub.add_parser(
        "area",
        help="exact area of the stable (K_pe, K_de) set",
        description="Exact area of the set of stabilizing exoskeleton gains "
        "(closed-form boundary, faces classified by the argument principle), in "
        "N^2 m^2 s/rad^2, with its error estimate.",
    )
    _add_reflex(p)
    _exo_delay(p)
    _window(p)
    p.add_argument(
        "--rtol",
        type=_fraction,
        default=1e-6,
        metavar="R",
        help="target relative error of the area (default 1e-6)",
    )
    _add_common(p, modes=False)
    p.set_defaults(func=_cmd_area)

    p = sub.add_parser(
        "tau-e-max",
        help="largest tolerable exoskeleton delay",
        description="End of the stabilizable exoskeleton-delay interval that "
        "starts at small tau_e (first quadrant), and every stabilizable interval "
        "in the scanned range.",
    )
    _add_reflex(p)
    p.add_argument(
        "--tau-min",
        type=_positive,
        default=1e-3,
        metavar="S",
        help="start of the tau_e scan in s (default 0.001)",
    )
    p.add_argument(
        "--tau-max",
        type=_positive,
        default=1.0,
        metavar="S",
        help="end of the tau_e scan in s (default 1)",
    )
    p.add_argument(
        "--tol",
        type=_positive,
        default=1e-5,
        metavar="S",
        help="bisection tolerance in s (default 1e-5)",
    )
    p.add_argument(
        "--scan-points",
        type=_count,
        default=200,
        metavar="N",
        help="uniform scan points before bisection (default 200)",
    )
    _add_common(p, modes=False)
    p.set_defaults(func=_cmd_tau_e_max)

    p = sub.add_parser(
        "boundary",
        help="closed-form stability boundary as NetCDF",
        description="D-subdivision curves in the (K_pe, K_de) plane and the "
        "stable polygons, written as a NetCDF dataset (CF ragged arrays).",
    )
    _add_reflex(p)
    _exo_delay(p)
    _window(p)
    p.add_argument("--out", required=True, metavar="FILE.nc", help="output file")
    _add_common(p, modes=False)
    p.set_defaults(func=_cmd_boundary)

    p = sub.add_parser(
        "bench-area",
        help="exact area vs grid area: time at equal accuracy",
        description="Times the exact area (P0, tau_b = 0.2 s, tau_e = 0.1 s, first "
        "quadrant) and grid areas of rightmost-root maps over the stable set's "
        "bounding box, and extrapolates the grid time needed for equal accuracy.",
    )
    p.add_argument(
        "--grids",
        type=_grids,
        default=[50, 100, 200, 400],
        metavar="N,N,...",
        help="grid sizes per axis (default 50,100,200,400)",
    )
    _add_common(p)
    p.set_defaults(func=_cmd_bench_area)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except (_UsageError, ValueError, TypeError) as exc:
        print(f"delaystab {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
