"""The vector simulator of any retarded linear model against independent references.

(1) eq. 27 as a vector system (built-in ``paper``, ``DelaySystem.from_linear_dde``,
the model file ``config/models/eq27.yaml``) against the scalar simulator, which
is itself checked against solve_ivp and the spectrum (test_simulate.py); (2) an
ODE against the matrix exponential, with the order of convergence; (3) the decay
and growth rates of long runs against the rightmost root of det Δ
(``rightmost_system``, confirmed by the root count) for models the scalar
simulator cannot run; (4) the held states against their closed forms; (5) the
cost estimate against the steps taken.
"""

from __future__ import annotations

import importlib
import math
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from delaystab.model.bodies import build_model
from delaystab.model.modelfile import read_model_file
from delaystab.model.models import assisted_model
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.system import rightmost_system, verify_system
from delaystab.timedomain.linear import (
    file_start,
    model_start,
    simulate_linear,
)
from delaystab.timedomain.model import Gains, NonlinearModel
from delaystab.timedomain.recovery import Criteria, classify
from delaystab.timedomain.simulate import simulate
from delaystab.workflow.budget import linear_simulation_cost

ROOT = Path(__file__).resolve().parents[3]
linear_module = importlib.import_module("delaystab.timedomain.linear")

#: Largest difference allowed between the vector and the scalar simulator on
#: eq. 27 (rad, rad/s, 1, N m): the two perform the same operations in the same
#: order except the products of the feedback matrices, so they differ by
#: rounding only (measured up to 1e-14 for T_e in N m, 1e-16 for theta).
ROUNDING = 1e-12

#: (tau_e, Kpe, Kde, theta0, omega0): held leans and a push, unassisted, tau_e
#: on the coarse grid, and tau_e = 0.071 s off it (start-up on the fine grid,
#: then Hermite reading at a fraction of a step).
SCALAR_CASES = [
    (None, 0.0, 0.0, 0.05, 0.0),
    (0.1, 300.0, 100.0, 0.05, 0.0),
    (0.071, 100.0, 1000.0, 0.03, 0.0),
    (0.1, 300.0, 100.0, 0.0, 0.2),
]


def _scalar(tau_e, kpe, kde, theta0, omega0, kpb=2.13, kdb=0.69, **kw):
    model = NonlinearModel(0.2, tau_e, linear=True)
    return simulate(model, Gains(kpb, kdb, kpe, kde), theta0, omega0, **kw)


def _assert_same(a, b, tol=ROUNDING):
    assert a.step == b.step and a.start_step == b.start_step
    np.testing.assert_array_equal(a.time, b.time)
    for name in ("theta", "omega", "u", "torque"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y))
        np.testing.assert_allclose(x, y, rtol=0, atol=tol, err_msg=name)
    for name in ("peak", "max_abs_theta", "window_amplitude", "fall_time"):
        np.testing.assert_allclose(
            getattr(a, name), getattr(b, name), rtol=0, atol=tol, err_msg=name
        )


RUN = {"t_end": 10.0, "max_step": 0.005, "dt_out": 0.01, "theta_fall": 0.14 + 1e-6}


@pytest.mark.parametrize(("tau_e", "kpe", "kde", "theta0", "omega0"), SCALAR_CASES)
def test_the_paper_model_is_the_scalar_simulator(tau_e, kpe, kde, theta0, omega0):
    ref = _scalar(tau_e, kpe, kde, theta0, omega0, **RUN)
    system = build_model("paper", {}, tau_e=tau_e, gains=(kpe, kde))
    start = model_start("paper", {}, system, theta0, omega0)
    vec = simulate_linear(
        system,
        start.history,
        start.push,
        output=start.output,
        command=start.command,
        **RUN,
    )
    _assert_same(ref, vec)
    crit = Criteria(0.14, 10.0, 2.0, 1e-6)
    assert classify(ref, theta0, crit) == classify(vec, start.lean, crit)
    # the same equation by the generic conversion: gains / J on b = (0, 1)
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, tau_e)
    conv = DelaySystem.from_linear_dde(dde, None if tau_e is None else 1)
    vec2 = simulate_linear(conv, [theta0, 0.0], [0.0, omega0], output=[1, 0], **RUN)
    J = 60.0
    np.testing.assert_allclose(vec2.theta, ref.theta, rtol=0, atol=ROUNDING)
    np.testing.assert_allclose(vec2.omega, ref.omega, rtol=0, atol=ROUNDING)
    np.testing.assert_allclose(vec2.torque * J, ref.torque, rtol=0, atol=ROUNDING)
    assert np.all(np.isnan(vec2.u))


def test_a_fall_is_the_scalar_fall_and_a_batch_its_members():
    """P3 falls; a batch where most trajectories fall (so the batch is compacted
    as it runs) gives every member's own run."""
    kpb = np.array([3.5, 2.13, 3.5, 3.5, 3.5, 3.5])
    kdb = np.array([0.4, 0.69, 0.4, 0.6, 0.3, 0.4])
    th0 = np.array([0.05, 0.05, 0.02, 0.05, 0.05, 0.1])
    ref = _scalar(None, 0.0, 0.0, th0, 0.0, kpb=kpb, kdb=kdb, **RUN)
    assert np.sum(ref.fell) >= 4 and not ref.fell[1]
    A = np.zeros((6, 1, 2, 2))
    A[:, 0, 1, 0] = -313.6 * kpb / 60.0
    A[:, 0, 1, 1] = -313.6 * kdb / 60.0
    system = DelaySystem([[0.0, 1.0], [9.81, 0.0]], (0.2,), A)
    x0 = np.stack([th0, np.zeros(6)], axis=-1)
    vec = simulate_linear(system, x0, output=[1, 0], command=(0, [2.13, 0.69]), **RUN)
    for name in ("theta", "omega", "fall_time", "peak", "window_amplitude"):
        np.testing.assert_allclose(
            getattr(vec, name), getattr(ref, name), rtol=0, atol=ROUNDING
        )
    for i in range(6):
        one = simulate_linear(system[i], x0[i], output=[1, 0], **RUN)
        # shared matrices (one system) and per-trajectory ones: rounding apart
        np.testing.assert_allclose(one.theta, vec.theta[i], rtol=0, atol=ROUNDING)


def test_the_model_file_of_eq27_is_the_scalar_path():
    mf = read_model_file(ROOT / "config" / "models" / "eq27.yaml")
    system = mf.system.with_gains(300.0, 100.0)
    start = file_start(system, mf.output_c, 0.05)
    np.testing.assert_array_equal(start.history, [0.05, 0.0])
    vec = simulate_linear(system, start.history, output=start.output, **RUN)
    ref = _scalar(0.1, 300.0, 100.0, 0.05, 0.0, **RUN)
    # the file's coefficients are -313.6 (2.13, 0.69) / 60 rounded to 6 digits
    for name in ("theta", "omega", "torque"):
        np.testing.assert_allclose(
            getattr(vec, name), getattr(ref, name), rtol=0, atol=1e-9
        )


def _ode(E):
    A0 = np.array([[0.0, 1.0, 0.0], [-4.0, -0.4, 1.0], [0.5, 0.0, -2.0]])
    return DelaySystem(A0, E=E), np.linalg.solve(E, A0)


@pytest.mark.parametrize(
    "E", [np.eye(3), np.array([[2.0, 0, 0], [0, 1, 0.5], [0, 0, 4]])]
)
def test_an_ode_follows_the_matrix_exponential_at_fourth_order(E):
    system, F = _ode(E)
    x0 = np.array([0.3, -0.2, 0.1])
    errors = []
    for h in (0.04, 0.02, 0.01):
        runs = [
            simulate_linear(system, x0, output=c, t_end=4.0, max_step=h, dt_out=0.04)
            for c in np.eye(3)
        ]
        t = runs[0].time
        exact = np.stack([scipy.linalg.expm(F * s) @ x0 for s in t])
        got = np.stack([r.theta for r in runs], axis=-1)
        errors.append(np.max(np.abs(got - exact)))
        # the recorded rate is x'(t) = F x(t)
        rate = np.stack([r.omega for r in runs], axis=-1)
        np.testing.assert_allclose(rate, exact @ F.T, atol=100 * errors[-1])
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[0] < 1e-5
    assert np.all((orders > 3.7) & (orders < 4.3)), (errors, orders)


def test_with_delays_the_order_is_four():
    """Self-convergence on the double pendulum with its exoskeleton (two delays,
    four states): the error against a run at h/16 halves by 2^4 per halving."""
    system = build_model("double-pendulum", {}, tau_e=0.06, gains=(200.0, 30.0))
    start = model_start("double-pendulum", {}, system, 0.05, 0.1)

    def run(h):
        return simulate_linear(
            system, start.history, start.push, output=start.output, t_end=3.0,
            max_step=h, dt_out=0.02,
        ).theta  # fmt: skip

    fine = run(0.02 / 32)
    errors = np.array([np.max(np.abs(run(h) - fine)) for h in (0.02, 0.01, 0.005)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 3.5) & (orders < 4.5)), (errors, orders)


def _prony_rate(t: np.ndarray, y: np.ndarray, order: int = 6) -> float:
    """Growth rate of the dominant mode: linear prediction of ``order`` on
    uniformly sampled y, largest |root| of its characteristic polynomial."""
    y = y / np.max(np.abs(y))
    A = np.stack([y[i : len(y) - order + i] for i in range(order)], axis=1)
    coef, *_ = np.linalg.lstsq(A, y[order:], rcond=None)
    z = np.roots(np.concatenate([[1.0], -coef[::-1]]))
    return float(np.log(np.max(np.abs(z))) / (t[1] - t[0]))


RATE_CASES = [  # (model, parameters, tau_e, (Kpe, Kde), expected kind)
    ("activation", {"tau_a": 0.04}, 0.1, (150.0, 40.0), "stable complex"),
    ("activation", {"tau_a": 0.04, "Kpb": 3.5, "Kdb": 0.4}, None, (0, 0), "unstable"),
    ("double-pendulum", {}, None, (0, 0), "stable real"),  # defaults, tau_b 0.1
    # at tau_b = 0.14 s the reflexes alone cannot hold the body (next row); an
    # ankle exoskeleton (K_pe < 0, K_de > 0) at 0.1 s can
    ("double-pendulum", {"tau_b": 0.14}, 0.1, (-100.0, 80.0), "stable complex"),
    ("double-pendulum", {"tau_b": 0.14}, None, (0, 0), "unstable"),
]


@pytest.mark.slow
@pytest.mark.parametrize(("name", "params", "tau_e", "gains", "kind"), RATE_CASES)
def test_long_runs_decay_and_grow_at_the_rightmost_root(
    name, params, tau_e, gains, kind
):
    system = build_model(name, params, tau_e=tau_e, gains=gains)
    r = rightmost_system(system)
    assert bool(verify_system(system, r).verified)
    alpha, root = float(r.spectral_abscissa), complex(r.root)
    assert kind.split()[0] == ("stable" if alpha < 0 else "unstable")
    if kind.endswith("real"):
        assert root.imag == 0
    start = model_start(name, params, system, 0.05)
    t_end = 20.0 if alpha > 0.5 else 40.0
    s = simulate_linear(
        system, start.history, output=start.output, t_end=t_end, max_step=0.005,
        dt_out=0.05,
    )  # fmt: skip
    late = s.time >= t_end / 2
    assert _prony_rate(s.time[late], s.theta[late]) == pytest.approx(alpha, abs=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("gains", [(300.0, 100.0), (0.0, 0.0)])
def test_two_delays_a_mass_matrix_and_a_plane_off_the_grid(gains):
    """A system no built-in model is: two reflex delays, E != I, the plane delay
    0.071 s off the coarse grid; its rate is its verified rightmost root."""
    system = DelaySystem(
        [[0.0, 1.0], [9.81, 0.0]],
        (0.2, 0.05),
        [[[0, 0], [-11.1328, -3.6064]], [[0, 0], [-2.0, -0.5]]],
        E=[[1.0, 0.0], [0.0, 2.0]],
        plane=GainPlane(0.071, (0, 1 / 30), (1, 0), (0, 1)),
        gains=gains,
    )
    r = rightmost_system(system)
    assert bool(verify_system(system, r).verified)
    alpha = float(r.spectral_abscissa)
    t_end = 20.0 if alpha > 0.5 else 40.0
    s = simulate_linear(
        system, [0.05, 0.0], output=[1, 0], t_end=t_end, max_step=0.005, dt_out=0.05
    )
    late = s.time >= t_end / 2
    assert _prony_rate(s.time[late], s.theta[late]) == pytest.approx(alpha, abs=1e-3)


def test_held_states_are_at_rest():
    """The lag states hold the value their delayed input holds them at: the
    muscle torque S K_pb theta0, the exoskeleton torque K_pe theta0."""
    S = 313.6
    act = build_model("activation", {"Kpb": 2.0}, tau_e=0.1, gains=(100.0, 10.0))
    st = model_start("activation", {"Kpb": 2.0}, act, 0.05, 0.1)
    np.testing.assert_allclose(st.history, [0.05, 0.0, S * 2.0 * 0.05], rtol=1e-14)
    np.testing.assert_array_equal(st.push, [0.0, 0.1, 0.0])
    paper = build_model("paper", {"tau_d": 0.02}, tau_e=0.1, gains=([100, 200], 10))
    st = model_start("paper", {"tau_d": 0.02}, paper, 0.05)
    np.testing.assert_allclose(st.history, [[0.05, 0, 5.0], [0.05, 0, 10.0]])
    # held, a run of tau_a -> 0 approaches eq. 27 (first order in tau_a)
    kw = {"t_end": 3.0, "max_step": 0.001, "dt_out": 0.01}
    ref = _scalar(None, 0.0, 0.0, 0.05, 0.0, **kw)
    errs = []
    for tau_a in (4e-3, 2e-3):
        s = build_model("activation", {"tau_a": tau_a})
        st = model_start("activation", {"tau_a": tau_a}, s, 0.05)
        run = simulate_linear(s, st.history, output=st.output, **kw)
        errs.append(np.max(np.abs(run.theta - ref.theta)))
    assert 0.4 < errs[1] / errs[0] < 0.6 and errs[1] < 1e-3
    # the double pendulum leans as one body: its COM lean is theta0
    dp = build_model("double-pendulum")
    st = model_start("double-pendulum", {}, dp, 0.05, output="com-lean")
    assert st.output @ st.history == pytest.approx(0.05, rel=1e-14)
    np.testing.assert_array_equal(st.history, [0.05, 0.05, 0.0, 0.0])


def test_bad_systems_and_states_are_refused():
    neutral = DelaySystem(np.eye(2), (0.2,), [np.zeros((2, 2))], neutral=(0.1,),
                          B=[0.5 * np.eye(2)])  # fmt: skip
    with pytest.raises(ValueError, match="neutral"):
        simulate_linear(neutral, [1.0, 0.0], output=[1, 0], t_end=1.0, max_step=0.01)
    ok = DelaySystem(np.eye(2), (0.2,), [np.zeros((2, 2))])
    with pytest.raises(ValueError, match="history"):
        simulate_linear(ok, [1.0, 0.0, 0.0], output=[1, 0], t_end=1.0, max_step=0.01)
    with pytest.raises(ValueError, match="output"):
        simulate_linear(ok, [1.0, 0.0], output=[1, 0, 0], t_end=1.0, max_step=0.01)
    with pytest.raises(ValueError, match="t_end"):
        simulate_linear(ok, [1.0, 0.0], output=[1, 0], t_end=math.inf, max_step=0.01)
    with pytest.raises(ValueError, match="x0"):
        file_start(ok, [1.0, 0.0], x0=[1.0])


def test_an_undelayed_plane_is_part_of_a0():
    """tau_p = 0: the same run as the feedback written into A0."""
    A0 = np.array([[0.0, 1.0], [9.81, 0.0]])
    A = [[[0.0, 0.0], [-11.1328, -3.6064]]]
    plane = GainPlane(0.0, (0, 1 / 60), (1, 0), (0, 1))
    with_plane = DelaySystem(A0, (0.2,), A, plane=plane, gains=(300.0, 100.0))
    folded = DelaySystem(A0 - [[0, 0], [5.0, 100 / 60]], (0.2,), A)
    a = simulate_linear(with_plane, [0.05, 0], output=[1, 0], t_end=5.0,
                        max_step=0.005, dt_out=0.01)  # fmt: skip
    b = simulate_linear(folded, [0.05, 0], output=[1, 0], t_end=5.0,
                        max_step=0.005, dt_out=0.01)  # fmt: skip
    np.testing.assert_allclose(a.theta, b.theta, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.torque, 300 * a.theta + 100 * a.omega, atol=1e-12)


def test_the_cost_estimate_counts_the_steps(monkeypatch):
    calls = [0]
    original = linear_module._RK4.step

    def step(self, *args):
        calls[0] += 1
        return original(self, *args)

    monkeypatch.setattr(linear_module._RK4, "step", step)
    for tau_e, max_step in ((None, 0.005), (0.067, 0.005), (0.0673, 0.003)):
        gains = (0, 0) if tau_e is None else (100.0, 10.0)
        system = build_model("activation", {}, tau_e=tau_e, gains=gains)
        calls[0] = 0
        simulate_linear(system, np.eye(3)[0] * 0.01, output=np.eye(3)[0], t_end=2.0,
                        max_step=max_step, dt_out=0.01)  # fmt: skip
        cost = linear_simulation_cost(system, max_step, 2.0, 1, 0.01)
        assert calls[0] == cost.steps


def test_the_ring_memory_is_what_the_estimate_says():
    b, max_step = 400, 2e-4
    system = build_model("double-pendulum", {}, tau_e=None)
    x0 = np.tile([0.01, 0.01, 0.0, 0.0], (b, 1))
    cost = linear_simulation_cost(system, max_step, 0.002, b)
    tracemalloc.start()
    try:
        simulate_linear(system, x0, output=np.eye(4)[0], t_end=0.002, max_step=max_step)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    ring = cost.memory_mb * 1e6
    assert ring > 10e6  # the ring dominates what is held
    assert 0.9 * ring < peak < 1.5 * ring
