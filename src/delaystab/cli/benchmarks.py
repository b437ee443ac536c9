"""Benchmark commands: ``bench`` (rightmost-root engines; ``--markdown``: one
table of the main figures), ``bench-area``, ``bench-sim`` (the time-domain
simulator), ``bench-design``. Thin entries over :mod:`delaystab.bench`."""

from __future__ import annotations

import argparse

from ..workflow.schema import default
from .args import add_json, add_modes, emit, grids, integer, positive_in

__all__ = ["register"]

# The benchmarks import every engine; each command imports them when it runs, so
# that the other commands of the CLI start without them.


def _design_defaults() -> dict[str, float]:
    return {
        k: default(f"design.{k}")
        for k in ("grid", "rounds", "starts", "tau_max", "gain_max")
    }


def _bench(args: argparse.Namespace) -> int:
    if args.markdown:
        if args.json:
            raise SystemExit("bench: --markdown and --json exclude each other")
        from ..bench.report import Context, markdown

        print(markdown(Context(modes=args.modes, design=_design_defaults())), end="")
        return 0
    from ..bench import benchmark_chart, benchmark_tau_e_max

    out = benchmark_chart(
        n=args.grid,
        modes=args.modes,
        loop_points=args.loop_points,
        threads=None if args.threads == 0 else args.threads,
        repeat=args.repeat,
    )
    if not args.skip_tau_e_max:
        out.update(benchmark_tau_e_max())
    out["kernels"] = "numba JIT"
    width = max(len(k) for k in out)
    emit(args, out, "\n".join(f"{k:>{width}}: {v}" for k, v in out.items()))
    return 0


def _bench_area(args: argparse.Namespace) -> int:
    from ..bench import benchmark_area

    out = benchmark_area(grids=tuple(args.grids), modes=args.modes)
    emit(args, out, "\n".join(f"{k:>32}: {v}" for k, v in out.items()))
    return 0


def _bench_sim(args: argparse.Namespace) -> int:
    from ..bench import benchmark_simulation

    out = benchmark_simulation(
        trajectories=args.trajectories,
        t_end=args.t_end,
        max_step=args.max_step,
        threads=None if args.threads == 0 else args.threads,
    )
    width = max(len(k) for k in out)
    emit(args, out, "\n".join(f"{k:>{width}}: {v}" for k, v in out.items()))
    return 0


def _register_bench_sim(sub) -> None:
    p = sub.add_parser(
        "bench-sim",
        help="trajectories per second of the time-domain simulator",
        description="Benchmark of the batched simulator of the nonlinear model: P1 "
        "with random exoskeleton gains (tau_e = 0.1 s, torque limit 20 N m) from a "
        "0.05 rad lean, summaries only, on one thread.",
    )
    p.add_argument(
        "--trajectories",
        type=integer(1, 100000),
        default=2000,
        help="trajectories in the batch (default 2000)",
    )
    p.add_argument(
        "--t-end",
        type=positive_in("s"),
        default=30.0,
        metavar="S",
        help="simulated time in s (default 30)",
    )
    d = default("nonlinear.max_step")
    p.add_argument(
        "--max-step",
        type=positive_in("s"),
        default=d,
        metavar="S",
        help=f"largest step in s (default {d:g})",
    )
    p.add_argument(
        "--threads",
        type=integer(0),
        default=1,
        help="BLAS threads while timing (default 1; 0 leaves them as they are)",
    )
    add_json(p)
    p.set_defaults(func=_bench_sim)


def _bench_design(args: argparse.Namespace) -> int:
    from ..bench import benchmark_design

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
        "difference of the fast path from the reference; on one thread. Then "
        "the CPU seconds per call of tau_e* and its intervals (P0-P3 at tau_b = "
        "0.2 and 0.256 s): the witness walk against the scan with bisection.",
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
    p.add_argument(
        "--skip-tau-e-max",
        action="store_true",
        help="leave out the tau_e* timings (about 10 s)",
    )
    p.add_argument(
        "--markdown",
        action="store_true",
        help="instead: ONE markdown table (what, measured, command) of the main "
        "figures (tracking engine vs eigvals, exact area, tau_e*, design, margins, "
        "simulator), headed by date, machine, version, commit and kernel form; "
        "under a minute",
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
    _register_bench_sim(sub)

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
