"""One markdown table of the package's speed (``python -m delaystab bench --markdown``).

The table has one row per measurement: what was timed, the number, and the
command that gives it in detail. It is headed by the date (UTC), the machine (CPU
model, cores, numpy and its BLAS), the package version, the git commit and the
kernel form, so that a table pasted into a document says where it came from.

Each line of the table comes from one small function in :data:`LINES`: it takes
the :class:`Context` (the Galerkin order and the design settings, passed in by the
command from the configuration defaults) and returns its :class:`Row` objects. A
new feature adds its line by appending one such function.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

from .._version import __version__
from ..design.margins import margins
from ..design.optimum import optimal_gains
from ..geometry.regions import exoskeleton_region
from ..geometry.tau_e_max import tau_e_max
from ..model.models import assisted_model
from ..model.paper import REFLEX_POINTS
from ..spectrum.galerkin import galerkin_eigenvalues
from ..spectrum.rightmost import rightmost
from ..store.provenance import git_commit
from .timings import benchmark_simulation

__all__ = ["LINES", "Context", "Row", "header", "kernel_form", "markdown"]


@dataclass(frozen=True)
class Row:
    """One row of the table: what was timed, the number (with units), the command
    that gives it in detail."""

    what: str
    measured: str
    command: str


@dataclass(frozen=True)
class Context:
    """What the lines need from the configuration (the command passes its
    defaults, so that no default is repeated here).

    Attributes
    ----------
    modes : int
        Galerkin order N.
    design : mapping
        ``grid``, ``rounds``, ``starts``, ``tau_max``, ``gain_max`` of the design.
    """

    modes: int
    design: Mapping[str, float] = field(default_factory=dict)


def _best(func: Callable[[], object], repeat: int = 1) -> float:
    best = np.inf
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def _si(x: float) -> str:
    """A rate or time with three significant digits."""
    return f"{x:,.3g}" if abs(x) < 1000 else f"{x:,.0f}"


def tracking_chart(ctx: Context) -> list[Row]:
    """The tracking engine (``method="fast"``) on the 300 × 300 P0 chart
    (τ_b = 0.2 s, τ_e = 0.1 s, K_pe ∈ [0, 1500], K_de ∈ [0, 300]) against the
    stacked :func:`numpy.linalg.eigvals` of the full Galerkin matrices, the lower
    bound of the reference path (timed on every tenth row: its cost per point
    does not depend on the neighbours)."""
    n = 300
    kpe, kde = np.meshgrid(
        np.linspace(0, 1500, n), np.linspace(0, 300, n), indexing="ij"
    )
    grid = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1)
    rightmost(grid[:9, :9], ctx.modes)  # warm up the kernels and operators
    galerkin_eigenvalues(grid[:2, :2].ravel(), ctx.modes)
    res = {}

    def fast() -> None:
        res["fast"] = rightmost(grid, ctx.modes)

    t_fast = _best(fast)
    sample = grid[::10].ravel()
    t_eig = _best(lambda: galerkin_eigenvalues(sample, ctx.modes))
    fast_rate, eig_rate = grid.size / t_fast, sample.size / t_eig
    certified = float(np.mean(res["fast"].certified))
    cmd = "python -m delaystab bench --grid 300"
    return [
        Row(
            f"tracking engine, 300 × 300 P0 chart, N = {ctx.modes} "
            f"({certified:.1%} of the points certified)",
            f"{_si(fast_rate)} points/s",
            cmd,
        ),
        Row(
            "stacked eigvals of the full matrices (reference)",
            f"{_si(eig_rate)} points/s",
            cmd,
        ),
        Row("tracking engine / stacked eigvals", f"{fast_rate / eig_rate:.1f} ×", cmd),
    ]


def exact_area(ctx: Context) -> list[Row]:
    """One exact stable set and its area (P0, τ_b = 0.2 s, τ_e = 0.1 s, first
    quadrant), best of three."""
    exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    t = _best(lambda: exoskeleton_region(2.13, 0.69, 0.2, 0.1), 3)
    return [
        Row(
            "exact area (closed-form boundary), P0, first quadrant",
            f"{_si(t * 1e3)} ms per call",
            "python -m delaystab bench-area",
        )
    ]


def tau_e_star(ctx: Context) -> list[Row]:
    """τ_e* and its intervals by the witness walk, P0–P3 at τ_b = 0.2 s (CPU
    seconds, so that the machine's other load does not count)."""
    t0 = time.process_time()
    for name in ("P0", "P1", "P2", "P3"):
        tau_e_max(*REFLEX_POINTS[name], 0.2, scan_points=100)
    t = (time.process_time() - t0) / 4
    return [
        Row(
            "τ_e* and its intervals (witness walk), P0–P3, τ_b = 0.2 s",
            f"{_si(t)} CPU s per call",
            "python -m delaystab bench",
        )
    ]


def design_calls(ctx: Context) -> list[Row]:
    """One ``design`` computation (P1, τ_b = 0.2 s, τ_e = 0.1 s, first quadrant)
    and one ``margins`` computation (P0, τ_b = 0.2 s, τ_e = 0.05 s,
    (K_pe, K_de) = (500, 300))."""
    d = ctx.design
    kw = {k: int(d[k]) for k in ("grid", "rounds", "starts")}
    t_design = _best(
        lambda: optimal_gains(
            1.8, 1.0, 0.2, 0.1, window="first-quadrant", modes=ctx.modes, **kw
        )
    )
    t_margins = _best(
        lambda: margins(
            2.13,
            0.69,
            0.2,
            0.05,
            500.0,
            300.0,
            tau_max=float(d["tau_max"]),
            gain_max=float(d["gain_max"]),
        ),
        3,
    )
    cmd = "python -m delaystab bench-design"
    return [
        Row(
            "design (optimal gains, verified), P1, first quadrant",
            f"{_si(t_design)} s per call",
            cmd,
        ),
        Row("margins (τ_e, τ_b, gain), P0", f"{_si(t_margins * 1e3)} ms per call", cmd),
    ]


def simulator(ctx: Context) -> list[Row]:
    """The batched nonlinear simulator: 500 trajectories of 30 s (P1 with random
    exoskeleton gains, torque limit 20 N·m), summaries only."""
    out = benchmark_simulation(trajectories=500, t_end=30.0)
    return [
        Row(
            "nonlinear simulator, 500 trajectories of 30 s",
            f"{_si(out['trajectories_per_s'])} trajectories/s",
            "python -m delaystab bench-sim",
        )
    ]


def sway_map(ctx: Context) -> list[Row]:
    """One 101 × 101 sway map (P0, τ_b = 0.2 s, τ_e = 0.1 s, over its chart's
    window): rightmost roots, the stability count and the quadrature, in CPU
    seconds of this process."""
    from .sway import benchmark_sway_map

    out = benchmark_sway_map((0.0, 1500.0, 0.0, 800.0), 101, repeat=1)
    return [
        Row(
            "sway map under noise, 101 × 101, P0, τ_e = 0.1 s",
            f"{_si(float(out['map_cpu_s']))} CPU s per map",
            "python -m delaystab bench-sway",
        )
    ]


def model_charts(ctx: Context) -> list[Row]:
    """A certified 101 × 101 margin map of each built-in vector model over its
    exoskeleton plane (K_pe in 0..1000, K_de in 0..300, τ_e = 0.1 s), CPU
    seconds of this process."""
    from ..model.bodies import MODELS
    from .models import bench_model

    rows = []
    for name in sorted(MODELS):
        r = bench_model(name, points=100, nodes=ctx.modes, repeat=1, chart_side=101)
        rows.append(
            Row(
                f"margin map of the `{name}` model ({r['states']} states), "
                f"101 × 101, {100 * r['chart_certified']:.1f} % certified",
                f"{_si(r['chart_points'] / r['chart_cpu_seconds'])} points/CPU s "
                f"({r['chart_cpu_seconds']:.2f} CPU s)",
                "python -m delaystab bench-models",
            )
        )
    return rows


#: The lines of the table, in order: each a function of the :class:`Context`
#: returning its rows. Add a line by appending a function.
LINES: list[Callable[[Context], Sequence[Row]]] = [
    tracking_chart,
    exact_area,
    tau_e_star,
    design_calls,
    simulator,
    sway_map,
    model_charts,
]


def _cpu_model() -> str:
    try:
        text = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return platform.processor() or platform.machine() or "unknown CPU"
    for line in text.splitlines():
        if line.lower().startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine() or "unknown CPU"


def kernel_form() -> str:
    """The kernels' form: numba JIT and where numba caches the spectrum's
    kernels (what ``python -m delaystab kernels`` reports)."""
    from ..spectrum.polykernels import counts_right

    where = getattr(counts_right._cache, "_cache_path", "") or "no cache"
    if where != "no cache":
        try:  # a path inside the working directory is shown relative to it
            where = str(Path(where).resolve().relative_to(Path.cwd().resolve()))
        except ValueError:
            pass
    return f"numba JIT, cached in {where}"


def _load() -> str:
    try:
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def header() -> list[str]:
    """The lines above the table: date, machine, version, commit, kernels."""
    blas = [
        f"{i.get('internal_api', '?')} {i.get('version') or ''}".strip()
        for i in threadpool_info()
        if i.get("user_api") == "blas"
    ]
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return [
        f"- date: {now}",
        f"- machine: {_cpu_model()}, {os.cpu_count()} cores; numpy {np.__version__}"
        f", BLAS {', '.join(blas) or 'unknown'} (timed on 1 thread)",
        f"- delaystab {__version__}, git commit {git_commit()}",
        f"- kernels: {kernel_form()}",
        f"- load average when started: {_load()}",
    ]


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def markdown(
    ctx: Context, lines: Sequence[Callable[[Context], Sequence[Row]]] = LINES
) -> str:
    """The header and ONE table (what, measured, command) of every line, each
    timed with BLAS on one thread."""
    rows: list[Row] = []
    with threadpool_limits(limits=1):
        for line in lines:
            rows.extend(line(ctx))
    out = ["## delaystab benchmarks", "", *header(), ""]
    out += ["| what | measured | command |", "| --- | ---: | --- |"]
    out += [
        f"| {_cell(r.what)} | {_cell(r.measured)} | `{_cell(r.command)}` |"
        for r in rows
    ]
    return "\n".join(out) + "\n"
