"""The cost estimates of the time-domain commands against what the runs do.

The estimates refuse a command before it computes (``simulate``, ``recovery``);
they are checked here against counts and measurements of real runs: the number
of Runge-Kutta steps taken (counted by wrapping the step), the memory of the
ring buffer (traced), the CPU time (loosely: within a factor of four).
"""

from __future__ import annotations

import importlib
import math
import time
import tracemalloc

import numpy as np
import pytest

from delaystab.timedomain.basin import recovery_basin
from delaystab.timedomain.model import Gains, NonlinearModel
from delaystab.timedomain.recovery import Criteria
from delaystab.timedomain.simulate import simulate
from delaystab.workflow.budget import (
    STEP_SECONDS,
    RunCost,
    check_command,
    recovery_command_cost,
    simulate_command_cost,
    simulation_cost,
)

simulate_module = importlib.import_module("delaystab.timedomain.simulate")


def _gains(b: int, tau_e: bool) -> Gains:
    k = 300.0 if tau_e else 0.0
    return Gains(
        np.full(b, 2.13), np.full(b, 0.69), np.full(b, k), np.full(b, k / 3), math.inf
    )


@pytest.fixture
def count_steps(monkeypatch):
    """Wrap the RK4 step: ``calls[0]`` counts the steps every run takes."""
    calls = [0]
    original = simulate_module._RK4.step

    def step(self, *args):
        calls[0] += 1
        return original(self, *args)

    monkeypatch.setattr(simulate_module._RK4, "step", step)
    return calls


@pytest.mark.parametrize(
    ("tau_e", "max_step", "t_end"),
    [(None, 0.005, 3.0), (0.067, 0.005, 2.0), (0.0673, 0.003, 1.0), (0.1, 0.01, 0.3)],
)
def test_the_step_count_is_the_steps_simulate_takes(
    count_steps, tau_e, max_step, t_end
):
    model = NonlinearModel(0.2, tau_e, "linear", "linear", False)
    cost = simulation_cost(model, max_step, t_end, 2, 0.01)
    simulate(
        model,
        _gains(2, tau_e is not None),
        0.05,
        t_end=t_end,
        max_step=max_step,
        dt_out=0.01,
    )
    assert count_steps[0] == cost.steps


def test_the_command_costs_count_every_run(count_steps):
    """simulate: the run and its half-step check; recovery: scan, rounds, check
    (the check's three leans run by the command itself, counted here)."""
    model = NonlinearModel(0.2, None, "linear", "linear", False)
    h, cost = simulate_command_cost(model, 0.005, 3.0, 0.01)
    g = _gains(1, False)
    a = simulate(model, g, 0.05, t_end=3.0, max_step=0.005, dt_out=0.01)
    simulate(model, g, 0.05, t_end=3.0, max_step=a.step / 2, dt_out=0.01)
    assert h == a.step and count_steps[0] == cost.steps
    count_steps[0] = 0
    crit = Criteria(0.14, 3.0, 1.0, 1e-6)
    kw = {"scan_points": 2, "tol": 0.01, "refine": 1, "max_step": 0.01}
    r = recovery_basin(model, Gains(2.13, 0.69, 0.0, 0.0, math.inf), crit, **kw)
    simulate(model, g, np.zeros(3) + 0.05, t_end=3.0, max_step=r.step / 2)
    est = recovery_command_cost(
        model, 0.01, 3.0, theta_fall=0.14, scan_points=2, tol=0.01, refine=1
    )
    # every point recovers: the scan brackets nothing, the rounds are an upper
    # bound (the first bracket of width 0.07 to 0.01 takes 3 bisections)
    rounds = est.steps - count_steps[0]
    one = simulation_cost(model, 0.01, 3.0, 1).steps
    assert rounds == 3 * one


def test_the_ring_buffer_memory_is_what_simulate_holds():
    model = NonlinearModel(0.2, None, "linear", "linear", False)
    b, max_step = 400, 2e-4
    cost = simulation_cost(model, max_step, 0.002, b)
    tracemalloc.start()
    try:
        simulate(model, _gains(b, False), 0.05, t_end=0.002, max_step=max_step)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    ring = cost.memory_mb * 1e6
    assert ring > 10e6  # the ring dominates what is held
    assert 0.9 * ring < peak < 1.5 * ring


def test_the_cpu_time_is_right_within_a_factor_of_four():
    model = NonlinearModel(0.2, None, "linear", "linear", False)
    g = _gains(200, False)
    simulate(model, g, 0.05, t_end=0.1, max_step=0.005)  # compile the kernels
    cost = simulation_cost(model, 0.005, 10.0, 200)
    start = time.process_time()
    simulate(model, g, 0.05, t_end=10.0, max_step=0.005)
    spent = time.process_time() - start
    assert cost.cpu_hours * 3600 / 4 < spent < 4 * cost.cpu_hours * 3600
    assert STEP_SECONDS[0] > 0


def test_check_command_names_the_options_the_limit_and_how_to_raise_it():
    raise_with = {"max_cpu_hours": "--a", "max_job_memory_mb": "--b"}
    limits = {"max_cpu_hours": 1.0, "max_job_memory_mb": 100.0}
    assert check_command(RunCost(10, 0.5, 50.0), limits, "--x", raise_with) is None
    why = check_command(RunCost(10, 2.0, 50.0), limits, "--x", raise_with)
    assert why.startswith("--x:") and "limits.max_cpu_hours = 1" in why
    assert "raise it with --a" in why
    why = check_command(RunCost(10, 0.5, 500.0), limits, "--x", raise_with)
    assert "limits.max_job_memory_mb = 100" in why and "--b" in why


def test_a_recovery_job_takes_at_most_the_estimated_steps(count_steps):
    """A real recovery-map job (the study function a workflow job runs): the scan
    and the half-step check are counted exactly, the refinement rounds are an
    upper bound (a bracket may close early or never open)."""
    from delaystab.model.models import BodyConstants
    from delaystab.study.recovery import BasinSettings, ModelOptions, recovery_chunk
    from delaystab.workflow.budget import recovery_job_cost

    nonlinear = {
        "max_step": 0.005,
        "horizon": 4.0,
        "theta_fall": 0.14,
        "basin": {"scan_points": 2, "tol": 0.01, "refine": 1, "step_check_points": 1},
    }
    # no reflex, a limited exoskeleton: one of the four points recovers up to
    # 0.05 rad, a bracket the rounds refine and the half-step check rechecks
    recovery_chunk(
        "P",
        (0.0, 0.0),
        0.2,
        0.1,
        chunk=0,
        start=0,
        stop=4,
        resolution=2,
        torque_limits=(30.0,),
        constants=BodyConstants(),
        options=ModelOptions("linear", "linear"),
        criteria=Criteria(0.14, 4.0, 2.0, 1e-6),
        settings=BasinSettings(
            scan_points=2,
            tol=0.01,
            refine=1,
            reference_lean=0.05,
            max_step=0.005,
            step_check_points=1,
        ),
        modes=14,
    )
    model = NonlinearModel(0.2, 0.1, "linear", "linear", False)
    est = recovery_job_cost(model, nonlinear, 4)
    scan = simulation_cost(model, 0.005, 4.0, 4 * 5, 0.01)
    one = simulation_cost(model, 0.005, 4.0, 4)
    check = simulation_cost(model, scan_step(model) / 2, 4.0, 2)
    # 3 rounds at most: brackets of 0.07 rad halved to 0.01 rad
    assert est.steps == scan.steps + 3 * one.steps + check.steps
    assert scan.steps < count_steps[0] <= est.steps  # some brackets refined
    # what the job took after the scan: whole rounds and at most one check
    rest = count_steps[0] - scan.steps
    assert any(
        rest == r * one.steps + c * check.steps for r in range(4) for c in (0, 1)
    ), rest


def scan_step(model) -> float:
    from delaystab.timedomain.steps import step_grid

    return step_grid(model, 0.005, 0.01).coarse
