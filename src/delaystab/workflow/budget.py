"""What a configuration asks of the machine, estimated before any job starts.

The estimates are simple cost models calibrated on the default run (2-core
machine, one thread per job): an area-map combination costs about
``0.03 s + 2e-5 s × resolution²`` (region, margin map, health checks), a chart
``0.5 s + 2e-5 s × resolution²``, one τ_e* probe about 10 ms. Memory of an
area-map job is dominated by the margin maps it holds: about ``300 B`` per map
point of the combination being computed and ``48 B`` per point of every map of
the chunk. They are meant to catch a mistake (a delay typed in ms, a 10 000-point
axis, a 2001² map in chunks of 75) before it runs for days or exhausts memory,
not to schedule: :func:`check_budget` refuses what exceeds the ``limits`` section.

The commands ``simulate`` and ``recovery`` are held to the same limits:
:func:`simulate_command_cost` and :func:`recovery_command_cost` count their
integration steps from the step grid (about ``2e-4 s + 5e-8 s × batch`` each) and
their memory (ring buffers, output series, JSON) before anything is integrated,
and :func:`check_command` says which limit a call would exceed;
:func:`simulate_system_command_cost` does the same for ``simulate --linear`` on a
vector model (about ``2.5e-4 s + 6e-8 s × batch × n`` per step for n states).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..timedomain.basin import CYCLE_SAMPLE
from ..timedomain.linear import system_grid
from ..timedomain.steps import step_grid

__all__ = [
    "Budget",
    "RunCost",
    "check_budget",
    "check_command",
    "estimate",
    "linear_simulation_cost",
    "nonlinear_estimate",
    "recovery_command_cost",
    "recovery_job_cost",
    "simulate_command_cost",
    "simulate_system_command_cost",
    "simulation_cost",
]

#: Seconds per area-map combination: constant and per map point.
COMBO_SECONDS = (0.03, 2e-5)
#: Seconds per chart: constant and per chart point.
CHART_SECONDS = (0.5, 2e-5)
#: Seconds per τ_e* probe (one τ_e of the scan or of a bisection).
PROBE_SECONDS = 0.01
#: Bisection probes per change of a τ_e* scan (tolerance 1e-5 s over a scan step).
PROBES_PER_CHANGE = 20
#: Bytes per point of the map being computed, and per stored map point.
WORKING_BYTES, STORED_BYTES = 300, 48
#: Memory of a job besides its maps (interpreter, libraries), MB.
BASE_MB = 200
#: The τ_e* scan range (s).
TAU_SCAN = (1e-3, 1.0)


def _count(axis: Any) -> int:
    return int(axis["num"]) if isinstance(axis, Mapping) else len(axis)


def _span(axis: Any) -> tuple[float, float]:
    if isinstance(axis, Mapping):
        return float(axis["start"]), float(axis["stop"])
    return float(min(axis)), float(max(axis))


@dataclass(frozen=True)
class Budget:
    """The estimated cost of a run."""

    combinations: int
    cpu_hours: float
    job_memory_mb: float


def estimate(config: Mapping[str, Any]) -> Budget:
    """The cost of a schema-valid config (see the module docstring)."""
    a = config["area_map"]
    combos = len(a["gains"]) * _count(a["tau_b"]) * _count(a["tau_e"])
    res2 = int(a["resolution"]) ** 2
    seconds = combos * (COMBO_SECONDS[0] + COMBO_SECONDS[1] * res2)
    charts = config["charts"]
    n_charts = 2 + len(charts["fig4"]) + len(charts["fig5"])
    seconds += n_charts * (
        CHART_SECONDS[0] + CHART_SECONDS[1] * charts["resolution"] ** 2
    )
    t = config["tau_e_max"]
    probes = int(t["scan_points"]) + 4 * PROBES_PER_CHANGE
    seconds += len(t["gains"]) * _count(t["tau_b"]) * probes * PROBE_SECONDS
    chunk = min(int(a["chunk_size"]), _count(a["tau_b"]) * _count(a["tau_e"]))
    memory = BASE_MB + (res2 * WORKING_BYTES + chunk * res2 * STORED_BYTES) / 1e6
    return Budget(combos, seconds / 3600.0, memory)


def _ratio(longer: float, shorter: float) -> float:
    return longer / shorter if shorter > 0 else np.inf


def delay_ratios(config: Mapping[str, Any]) -> list[tuple[str, float]]:
    """(keys, largest delay ratio) of every model the config builds."""
    a = config["area_map"]
    (b0, b1), (e0, e1) = _span(a["tau_b"]), _span(a["tau_e"])
    out = [("area_map.tau_b / area_map.tau_e", max(_ratio(b1, e0), _ratio(e1, b0)))]
    t0, t1 = _span(config["tau_e_max"]["tau_b"])
    scan = max(_ratio(t1, TAU_SCAN[0]), _ratio(TAU_SCAN[1], t0))
    out.append(("tau_e_max.tau_b (the tau_e scan covers 1 ms to 1 s)", scan))
    for fig in ("fig4", "fig5"):
        for i, p in enumerate(config["charts"][fig]):
            r = max(_ratio(p["tau_b"], p["tau_e"]), _ratio(p["tau_e"], p["tau_b"]))
            out.append((f"charts.{fig}[{i}].tau_b / tau_e", r))
    return out


def check_budget(config: Mapping[str, Any], error) -> None:
    """Refuse a config beyond its ``limits``; ``error(path, value, allowed)`` raises."""
    lim = config["limits"]
    for keys, ratio in delay_ratios(config):
        if ratio > lim["max_delay_ratio"]:
            error(
                keys,
                f"delay ratio {ratio:.3g}",
                f"at most limits.max_delay_ratio = {lim['max_delay_ratio']:g} (delays "
                "are in seconds: 0.2 s = 200 ms)",
            )
    b = estimate(config)
    if b.combinations > lim["max_combinations"]:
        error(
            "area_map.gains x area_map.tau_b x area_map.tau_e",
            f"{b.combinations} combinations",
            f"at most limits.max_combinations = {lim['max_combinations']}",
        )
    if b.job_memory_mb > lim["max_job_memory_mb"]:
        error(
            "area_map.resolution, area_map.chunk_size",
            f"about {b.job_memory_mb:.0f} MB per area-map job",
            f"at most limits.max_job_memory_mb = {lim['max_job_memory_mb']:g}; lower "
            "the resolution or the chunk size, or raise the limit",
        )
    try:
        nl_hours, nl_memory = nonlinear_estimate(config)
    except ValueError as exc:  # no common step of the delays and the tail samples
        error("nonlinear.max_step", config["nonlinear"]["max_step"], str(exc))
        raise  # pragma: no cover - error() raises
    if nl_memory > lim["max_job_memory_mb"]:
        error(
            "nonlinear.max_step, nonlinear.basin.chunk_size",
            f"about {nl_memory:.0f} MB per nonlinear job",
            f"at most limits.max_job_memory_mb = {lim['max_job_memory_mb']:g}; "
            "raise the step or lower the chunk size, or raise the limit",
        )
    hours = b.cpu_hours + nl_hours
    if hours > lim["max_cpu_hours"]:
        error(
            "nonlinear.max_step, nonlinear.horizon, nonlinear.basin"
            if nl_hours > b.cpu_hours
            else "area_map, charts, tau_e_max",
            f"about {hours:.3g} CPU hours",
            f"at most limits.max_cpu_hours = {lim['max_cpu_hours']:g}; shrink the "
            "study or raise the limit",
        )


# ------------------------------------------------------------ time-domain work
#: Seconds per integration step of a batch of b trajectories: ``a + b c`` (one
#: Python-level RK4 step, measured at 150-230 µs for b up to 2000 on the 2-core
#: machine, one thread).
STEP_SECONDS = (2e-4, 5e-8)
#: Bytes per entry of a batch's ring buffer: θ, ω and both limits of ω̇ (float64).
RING_BYTES = 32
#: Bytes per output time of one ``simulate`` trajectory: the four series of each
#: of its two runs while integrating and in the result (2 × 96 B), their JSON (five
#: lists of Python floats and the text, about 260 B), rounded up.
OUTPUT_BYTES = 500
#: Memory of a command besides its arrays (interpreter, numpy, numba), MB.
COMMAND_BASE_MB = 300


@dataclass(frozen=True)
class RunCost:
    """The estimated cost of one command: integration steps, CPU time, memory."""

    steps: int
    cpu_hours: float
    memory_mb: float

    def __add__(self, other: RunCost) -> RunCost:
        return RunCost(
            self.steps + other.steps,
            self.cpu_hours + other.cpu_hours,
            max(self.memory_mb, other.memory_mb),
        )


def simulation_cost(
    model, max_step: float, t_end: float, batch: int, *outputs: float | None
) -> RunCost:
    """What :func:`~delaystab.timedomain.simulate.simulate` asks for one batch.

    The steps are those of its step grid (:func:`~delaystab.timedomain.steps.
    step_grid`, cheap to find): :math:`n = \\lceil T/h \\rceil` coarse steps, of
    which the start-up phase takes ``ratio`` fine steps each. CPU time
    :math:`n (a + b c)` (:data:`STEP_SECONDS`), memory the ring buffer of
    :math:`\\tau_{max}/h_{fine}` entries per trajectory (the output series are
    counted by the caller, who knows what it keeps of them). Raises
    :class:`ValueError` (from the step grid) when no common step exists.
    """
    grid = step_grid(model, max_step, *outputs)
    coarse = math.ceil(t_end / grid.coarse - 1e-9)
    steps = coarse + min(grid.switch, coarse) * (grid.ratio - 1)
    seconds = steps * (STEP_SECONDS[0] + STEP_SECONDS[1] * batch)
    depth = grid.ratio * (math.ceil(max(model.delays) / grid.coarse) + 2) + 1
    return RunCost(steps, seconds / 3600.0, depth * batch * RING_BYTES / 1e6)


def simulate_command_cost(model, max_step: float, t_end: float, dt_out: float):
    """``simulate``: the run and its check at half the step, both with outputs.

    Returns (the step of the first run, the cost).
    """
    h = step_grid(model, max_step, dt_out).coarse
    cost = simulation_cost(model, max_step, t_end, 1, dt_out) + simulation_cost(
        model, h / 2, t_end, 1, dt_out
    )
    outputs = math.floor(t_end / dt_out + 1e-9) + 1
    memory = COMMAND_BASE_MB + cost.memory_mb + outputs * OUTPUT_BYTES / 1e6
    return h, RunCost(cost.steps, cost.cpu_hours, memory)


#: Seconds per integration step of :func:`~delaystab.timedomain.linear.
#: simulate_linear` for b trajectories of n states: ``a + b n c`` (measured at
#: 130-220 µs for one trajectory, 500-650 µs for 2000 of 2-4 states, one thread).
LINEAR_STEP_SECONDS = (2.5e-4, 6e-8)
#: Bytes per state entry of the linear simulator's ring: x and both limits of x'.
LINEAR_RING_BYTES = 24


def linear_simulation_cost(
    system, max_step: float, t_end: float, batch: int, *outputs: float | None
) -> RunCost:
    """What :func:`~delaystab.timedomain.linear.simulate_linear` asks for ``batch``
    trajectories of ``system`` (n states): the steps of its grid
    (:func:`~delaystab.timedomain.linear.system_grid`), CPU time
    :math:`n_{steps}(a + b n c)` (:data:`LINEAR_STEP_SECONDS`), memory the ring
    of :math:`\\tau_{max}/h_{fine}` entries of n states per trajectory."""
    grid = system_grid(system, max_step, *outputs)
    coarse = math.ceil(t_end / grid.coarse - 1e-9)
    steps = coarse + min(grid.switch, coarse) * (grid.ratio - 1)
    a, c = LINEAR_STEP_SECONDS
    seconds = steps * (a + c * batch * system.n)
    tau = system.tau_max
    depth = grid.ratio * (math.ceil(tau / grid.coarse) + 2) + 1
    memory = depth * batch * system.n * LINEAR_RING_BYTES / 1e6
    return RunCost(steps, seconds / 3600.0, memory)


def simulate_system_command_cost(system, max_step: float, t_end: float, dt_out: float):
    """``simulate --linear`` on a model: :func:`simulate_command_cost` for the
    vector simulator (the run and its check at half the step, with outputs).

    Returns (the step of the first run, the cost).
    """
    h = system_grid(system, max_step, dt_out).coarse
    cost = linear_simulation_cost(
        system, max_step, t_end, 1, dt_out
    ) + linear_simulation_cost(system, h / 2, t_end, 1, dt_out)
    outputs = math.floor(t_end / dt_out + 1e-9) + 1
    memory = COMMAND_BASE_MB + cost.memory_mb + outputs * OUTPUT_BYTES / 1e6
    return h, RunCost(cost.steps, cost.cpu_hours, memory)


def recovery_command_cost(
    model,
    max_step: float,
    horizon: float,
    *,
    theta_fall: float,
    scan_points: int,
    tol: float,
    refine: int,
) -> RunCost:
    """``recovery``: the scan, the refinement rounds, the half-step check.

    The scan simulates ``scan_points + 2`` leans (with the 0.01 s tail of the
    limit-cycle check), each round ``refine`` leans until the first bracket
    (at most ``theta_fall / scan_points`` wide) is below ``tol``:
    :math:`\\lceil \\log(w/tol) / \\log(refine + 1) \\rceil` rounds; the check
    three leans at half the step.
    """
    scan = simulation_cost(model, max_step, horizon, scan_points + 2, CYCLE_SAMPLE)
    rounds = _rounds(theta_fall, scan_points, tol, refine)
    one = simulation_cost(model, max_step, horizon, refine)
    h = step_grid(model, max_step).coarse
    check = simulation_cost(model, h / 2, horizon, 3)
    total = scan + check
    for _ in range(rounds):
        total = total + one
    tail = (min(horizon / 3, 10.0) / CYCLE_SAMPLE + 1) * (scan_points + 2) * 8
    return RunCost(
        total.steps, total.cpu_hours, COMMAND_BASE_MB + total.memory_mb + tail / 1e6
    )


def _rounds(theta_fall: float, scan_points: int, tol: float, refine: int) -> int:
    """Refinement rounds from a first bracket of ``theta_fall / scan_points``."""
    width = theta_fall / scan_points
    return max(0, math.ceil(math.log(max(width / tol, 1.0)) / math.log(refine + 1)))


def recovery_job_cost(model, nonlinear: Mapping[str, Any], size: int) -> RunCost:
    """One recovery-map job of ``size`` points (the ``nonlinear`` config section).

    The scan of ``scan_points + 3`` leans per point (with the limit-cycle tail),
    at most :func:`_rounds` refinement rounds of ``refine`` leans per point, and
    the half-step check of two leans at ``step_check_points`` points; memory: the
    scan's ring buffer and tail (without :data:`BASE_MB`).
    """
    b = nonlinear["basin"]
    step, horizon = float(nonlinear["max_step"]), float(nonlinear["horizon"])
    rounds = _rounds(nonlinear["theta_fall"], b["scan_points"], b["tol"], b["refine"])
    leans = size * (int(b["scan_points"]) + 3)
    scan = simulation_cost(model, step, horizon, leans, CYCLE_SAMPLE)
    total = scan
    one = simulation_cost(model, step, horizon, size * int(b["refine"]))
    for _ in range(rounds):
        total = total + one
    checked = min(int(b["step_check_points"]), size)
    if checked:
        h = step_grid(model, step, CYCLE_SAMPLE).coarse
        total = total + simulation_cost(model, h / 2, horizon, 2 * checked)
    tail = (min(horizon / 3, 10.0) / CYCLE_SAMPLE + 1) * 8 * leans
    return RunCost(total.steps, total.cpu_hours, scan.memory_mb + tail / 1e6)


def nonlinear_estimate(config: Mapping[str, Any]) -> tuple[float, float]:
    """(CPU hours, memory of the largest job in MB) of the nonlinear jobs.

    Every recovery-map job of every Fig. 5 panel (its points in chunks): the scan
    of ``scan_points + 3`` leans per point, the refinement rounds of ``refine``
    leans per point (as :func:`recovery_command_cost`), the half-step check of two
    leans at ``step_check_points`` points; every sway job: four trajectories per
    Fig. 4/5 panel with their output series (96 B per output time). Zero when
    ``nonlinear.enabled`` is false.
    """
    from ..timedomain.model import NonlinearModel

    nl = config["nonlinear"]
    if not nl["enabled"]:
        return 0.0, 0.0
    b, s = nl["basin"], nl["sway"]
    step = float(nl["max_step"])
    points = len(b["torque_limits"]) * int(b["resolution"]) ** 2
    chunk = min(int(b["chunk_size"]), points)
    full, last = divmod(points, chunk)
    seconds, memory = 0.0, 0.0
    for p in config["charts"]["fig5"]:
        model = NonlinearModel(p["tau_b"], p["tau_e"])
        for size, jobs in ((chunk, full), (last, 1 if last else 0)):
            if jobs:
                job = recovery_job_cost(model, nl, size)
                seconds += jobs * job.cpu_hours * 3600
                memory = max(memory, job.memory_mb)
    t_end, dt_out = float(s["t_end"]), float(s["dt_out"])
    outputs = math.floor(t_end / dt_out + 1e-9) + 1
    for fig in ("fig4", "fig5"):
        sway_mb = 0.0
        for p in config["charts"][fig]:
            for model in (
                NonlinearModel(p["tau_b"]),
                NonlinearModel(p["tau_b"], p["tau_e"]),
            ):
                c = simulation_cost(model, step, t_end, 1, dt_out)
                seconds += 2 * c.cpu_hours * 3600  # nonlinear and linearized
                sway_mb += 2 * (c.memory_mb + outputs * 96 / 1e6)
        memory = max(memory, sway_mb)
    return seconds / 3600.0, BASE_MB + memory


def check_command(
    cost: RunCost, limits: Mapping[str, float], options: str, raise_with: str
) -> str | None:
    """Why a command of cost ``cost`` is beyond ``limits`` (the config's
    ``limits`` section), naming the ``options`` that drive it and how to raise the
    limit (``raise_with``: the option of each limit, by key); ``None`` if within.
    """
    mem, cpu = limits["max_job_memory_mb"], limits["max_cpu_hours"]
    if cost.memory_mb > mem:
        return (
            f"{options}: about {cost.memory_mb:.0f} MB; at most "
            f"limits.max_job_memory_mb = {mem:g} (raise it with "
            f"{raise_with['max_job_memory_mb']})"
        )
    if cost.cpu_hours > cpu:
        return (
            f"{options}: about {cost.steps:.3g} integration steps, "
            f"{cost.cpu_hours:.3g} CPU hours; at most limits.max_cpu_hours = "
            f"{cpu:g} (raise it with {raise_with['max_cpu_hours']})"
        )
    return None
