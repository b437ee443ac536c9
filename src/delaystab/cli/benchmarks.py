"""Benchmark commands: ``bench`` (rightmost-root engines), ``bench-area``."""

from __future__ import annotations

import argparse

from ..bench import benchmark_area, benchmark_chart, benchmark_design
from ..workflow.schema import default
from .args import add_json, add_modes, emit, grids, integer

__all__ = ["register"]


def _bench(args: argparse.Namespace) -> int:
    out = benchmark_chart(
        n=args.grid,
        modes=args.modes,
        loop_points=args.loop_points,
        threads=None if args.threads == 0 else args.threads,
        repeat=args.repeat,
    )
    width = max(len(k) for k in out)
    emit(args, out, "\n".join(f"{k:>{width}}: {v}" for k, v in out.items()))
    return 0


def _bench_area(args: argparse.Namespace) -> int:
    out = benchmark_area(grids=tuple(args.grids), modes=args.modes)
    emit(args, out, "\n".join(f"{k:>32}: {v}" for k, v in out.items()))
    return 0


def _bench_design(args: argparse.Namespace) -> int:
    d = {k: default(f"design.{k}") for k in ("grid", "rounds", "starts")}
    out = benchmark_design(
        modes=args.modes,
        tau_max=default("design.tau_max"),
        gain_max=default("design.gain_max"),
        repeat=args.repeat,
        **d,
    )
    emit(args, out, "\n".join(f"{k:>32}: {v}" for k, v in out.items()))
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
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
        "--grid",
        type=integer(1, 2000),
        default=300,
        help="grid points per axis, 1..2000 (default 300)",
    )
    p.add_argument(
        "--loop-points",
        type=integer(0),
        default=3000,
        help="points timed with the per-point loop (a sample of the grid; 0 skips)",
    )
    p.add_argument(
        "--threads",
        type=integer(0),
        default=1,
        help="BLAS threads while timing (default 1; 0 leaves them as they are)",
    )
    p.add_argument(
        "--repeat",
        type=integer(1, 100),
        default=1,
        help="report the best of this many runs of each timing (default 1)",
    )
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_bench)

    p = sub.add_parser(
        "bench-area",
        help="exact area vs grid area: time at equal accuracy",
        description="Times the exact area (P0, tau_b = 0.2 s, tau_e = 0.1 s, first "
        "quadrant) and grid areas of rightmost-root maps over the stable set's "
        "bounding box, and extrapolates the grid time needed for equal accuracy.",
    )
    p.add_argument(
        "--grids",
        type=grids,
        default=[50, 100, 200, 400],
        metavar="N,N,...",
        help="grid sizes per axis (default 50,100,200,400)",
    )
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_bench_area)

    p = sub.add_parser(
        "bench-design",
        help="seconds per design call and per margins call",
        description="Times the design command's computation (P1, tau_b = 0.2 s, "
        "tau_e = 0.1 s, first quadrant and plane) and the margins command's "
        "(P0, tau_b = 0.2 s, tau_e = 0.05 s, K_pe = 500, K_de = 300), best of "
        "REPEAT runs, on one thread, with the configured design defaults.",
    )
    p.add_argument(
        "--repeat",
        type=integer(1, 100),
        default=3,
        help="report the best of this many runs (default 3)",
    )
    add_modes(p)
    add_json(p)
    p.set_defaults(func=_bench_design)
