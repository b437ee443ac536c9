"""The batched simulator against independent references.

(1) its order of convergence on smooth cases, (2) the linear flag against the
spectrum of eq. 27, (3) the nonlinear model against scipy's solve_ivp with the
method of steps (tests/unit/timedomain/reference.py), plus a closed form, batch
consistency and bad inputs.
"""

import math

import numpy as np
import pytest

from delaystab.model.models import assisted_model
from delaystab.spectrum.rightmost import missed_roots, rightmost
from delaystab.timedomain.model import Gains, NonlinearModel
from delaystab.timedomain.simulate import simulate, step_grid

from .reference import reference_solution

E = 9.81


def _errors(model, gains, theta0, omega0, steps, ref, t_end):
    out = []
    for h in steps:
        s = simulate(
            model, gains, theta0, omega0, t_end=t_end, max_step=h, dt_out=steps[0]
        )
        assert s.step == pytest.approx(h)
        out.append(np.max(np.abs(s.theta - ref(s.time)[0])))
    return np.array(out)


@pytest.mark.parametrize(
    ("gains", "tau_e", "theta0", "omega0", "kw", "steps"),
    [
        # P1 assisted, nonlinear fits and sin gravity, held lean (no clip)
        ((1.8, 1.0, 300.0, 150.0), 0.1, 0.02, 0.0, {"gravity": "sin"}, 0.02),
        # P0 unassisted, a push: omega jumps at t = 0, the jump is on the grid
        ((2.13, 0.69), None, 0.0, 0.15, {}, 0.02),
        # P2 assisted, tau_e = 0.071 s off the coarse grid after the start-up
        ((3.5, 1.6, 100.0, 1000.0), 0.071, 0.03, 0.0, {}, 0.01),
    ],
    ids=["lean", "push", "offgrid-delay"],
)
def test_fourth_order_convergence_on_smooth_cases(
    gains, tau_e, theta0, omega0, kw, steps
):
    kpb, kdb, *exo = gains
    kpe, kde = exo or (0.0, 0.0)
    ref = reference_solution(
        kpb,
        kdb,
        0.2,
        kpe,
        kde,
        tau_e,
        theta0=theta0,
        omega0=omega0,
        t_end=4.0,
        sin_gravity=kw.get("gravity") == "sin",
    )
    model = NonlinearModel(0.2, tau_e, **kw)
    g = Gains(kpb, kdb, kpe, kde)
    err = _errors(model, g, theta0, omega0, (steps, steps / 2, steps / 4), ref, 4.0)
    order = np.log2(err[:-1] / err[1:])
    assert np.all(err < 1e-6)
    assert np.all((order > 3.6) & (order < 4.6)), (err, order)


def _prony_rate(t: np.ndarray, y: np.ndarray, order: int = 6) -> float:
    """Growth rate of the dominant mode: linear prediction of ``order`` on
    uniformly sampled y, largest |root| of its characteristic polynomial."""
    y = y / np.max(np.abs(y))
    A = np.stack([y[i : len(y) - order + i] for i in range(order)], axis=1)
    coef, *_ = np.linalg.lstsq(A, y[order:], rcond=None)
    z = np.roots(np.concatenate([[1.0], -coef[::-1]]))
    return float(np.log(np.max(np.abs(z))) / (t[1] - t[0]))


RATE_POINTS = [  # (Kpb_bar, Kdb_bar, Kpe, Kde, tau_e, expected kind)
    (2.13, 0.69, 0.0, 0.0, None, "stable complex"),  # P0 unassisted
    (3.5, 0.4, 0.0, 0.0, None, "unstable complex"),  # P3
    (3.5, 1.6, 0.0, 0.0, None, "unstable complex"),  # P2
    (1.8, 1.0, 0.0, 0.0, None, "unstable real"),  # P1: static instability
    (1.0, 0.5, 0.0, 0.0, None, "unstable real"),
    (1.8, 1.0, 152.5, 0.0, 0.1, "stable real"),
    (2.13, 0.69, 178.0, 376.0, 0.1, "stable real"),
    (1.8, 1.0, 600.0, 300.0, 0.1, "stable complex"),
]


@pytest.mark.slow
def test_linear_decay_and_growth_rates_are_the_spectral_abscissa():
    """A long simulation with the linear flag decays or grows at the real part of
    the rightmost root of eq. 27 (to 1e-3 1/s), at stable and unstable points with
    real and complex rightmost roots."""
    kinds = set()
    for kpb, kdb, kpe, kde, tau_e, kind in RATE_POINTS:
        dde = assisted_model(kpb, kdb, 0.2, kpe, kde, tau_e)
        r = rightmost(dde)
        assert missed_roots(dde, r, mask=np.array(True)) == 0
        alpha, freq = float(r.spectral_abscissa), float(r.frequency)
        assert kind == ("stable" if alpha < 0 else "unstable") + (
            " complex" if freq > 1e-6 else " real"
        )
        kinds.add(kind)
        model = NonlinearModel(0.2, tau_e, linear=True)
        t_end = 20.0 if alpha > 0.5 else 40.0
        s = simulate(
            model,
            Gains(kpb, kdb, kpe, kde),
            0.05,
            t_end=t_end,
            max_step=0.005,
            dt_out=0.05,
        )
        late = s.time >= t_end / 2
        fitted = _prony_rate(s.time[late], s.theta[late])
        assert fitted == pytest.approx(alpha, abs=1e-3), (kind, kpb, kdb, kpe, kde)
    assert kinds == {
        "stable complex",
        "unstable complex",
        "stable real",
        "unstable real",
    }


# (kwargs of the reference, what must be active, step for 1e-6 rad). The clip and
# the saturation put kinks in the right-hand side at times off the grid, where
# the fixed-step method is of order 1-2 (docs/nonlinear.md); the last-but-one case
# (K_de = 1000 N m s/rad saturating at 200 N m) has the largest kinks: 7e-5 rad at
# 5 ms, 7e-6 at 2.5 ms, 1.4e-6 at 1.25 ms.
NONLINEAR_CASES = [
    (dict(kpb=2.13, kdb=0.69, tau_b=0.2, theta0=0.1), "none", 0.005),
    (
        dict(
            kpb=1.8,
            kdb=1.0,
            tau_b=0.2,
            kpe=300,
            kde=100,
            tau_e=0.1,
            theta0=0.08,
            limit=20.0,
        ),
        "saturation",
        0.005,
    ),
    (
        dict(
            kpb=3.5,
            kdb=1.6,
            tau_b=0.2,
            kpe=100,
            kde=1000,
            tau_e=0.071,
            theta0=0.0,
            omega0=0.8,
        ),
        "clip",
        0.005,
    ),
    (
        dict(
            kpb=3.5,
            kdb=1.6,
            tau_b=0.2,
            kpe=100,
            kde=1000,
            tau_e=0.071,
            theta0=0.0,
            omega0=0.6,
            limit=200.0,
        ),
        "clip+saturation",
        0.000625,
    ),
    (
        dict(
            kpb=2.13,
            kdb=0.69,
            tau_b=0.2,
            kpe=400,
            kde=150,
            tau_e=0.067,
            theta0=0.12,
            sin_gravity=True,
            ashby=True,
            limit=40.0,
        ),
        "saturation",
        0.005,
    ),
]


@pytest.mark.parametrize(
    ("case", "active", "step"),
    [
        c if c[2] >= 0.005 else pytest.param(*c, marks=pytest.mark.slow)
        for c in NONLINEAR_CASES
    ],
)
def test_agrees_with_an_independent_dde_integrator(case, active, step):
    """Within 1e-6 rad of solve_ivp (method of steps, DOP853, rtol 1e-12), with
    the clip and the torque saturation active as stated."""
    ref = reference_solution(t_end=6.0, **case)
    model = NonlinearModel(
        case["tau_b"],
        case.get("tau_e"),
        "ashby" if case.get("ashby") else "linear",
        "sin" if case.get("sin_gravity") else "linear",
    )
    g = Gains(
        case["kpb"],
        case["kdb"],
        case.get("kpe", 0.0),
        case.get("kde", 0.0),
        case.get("limit", np.inf),
    )
    s = simulate(
        model,
        g,
        case["theta0"],
        case.get("omega0", 0.0),
        t_end=6.0,
        max_step=step,
        dt_out=0.01,
        theta_fall=0.14,
    )
    assert not s.fell
    err = np.max(np.abs(s.theta - ref(s.time)[0]))
    assert err < 1e-6, err
    clipped = np.any(np.abs(s.u) >= 1.0)
    saturated = np.any(np.abs(s.torque) >= case.get("limit", np.inf))
    assert clipped == ("clip" in active)
    assert saturated == ("saturation" in active)


def test_small_leans_follow_the_linearization():
    """(nonlinear - linear) / theta0 -> 0 like theta0 (quadratic nonlinearity)."""
    g = Gains(1.8, 1.0, 300.0, 150.0)
    diffs = []
    for th0 in (1e-2, 5e-3, 2.5e-3):
        kw = {"t_end": 5.0, "max_step": 0.005, "dt_out": 0.01}
        nl = simulate(NonlinearModel(0.2, 0.1), g, th0, **kw).theta
        li = simulate(NonlinearModel(0.2, 0.1, linear=True), g, th0, **kw).theta
        diffs.append(np.max(np.abs(nl - li)) / th0)
    ratio = np.array(diffs[:-1]) / np.array(diffs[1:])
    assert np.all((ratio > 1.8) & (ratio < 2.2)), diffs


def test_without_feedback_the_body_falls_as_the_closed_form():
    """u = 0, no exoskeleton: theta = theta0 cosh(sqrt(E) t), so the fall time is
    arccosh(theta_fall / theta0) / sqrt(E)."""
    s = simulate(
        NonlinearModel(0.2),
        Gains(0.0, 0.0),
        np.array([0.01, 0.05]),
        t_end=5.0,
        max_step=0.005,
        dt_out=0.05,
        theta_fall=0.14,
    )
    expected = np.arccosh(0.14 / np.array([0.01, 0.05])) / math.sqrt(E)
    np.testing.assert_allclose(s.fall_time, expected, atol=2e-5)
    early = s.time < expected[:, None] - 0.05
    np.testing.assert_allclose(
        s.theta[early],
        (np.array([0.01, 0.05])[:, None] * np.cosh(math.sqrt(E) * s.time))[early],
        rtol=1e-7,
    )
    assert np.all(np.isnan(s.theta[s.time[None, :] > s.fall_time[:, None]]))
    assert np.all(np.isnan(s.window_amplitude))


def test_a_batch_equals_its_trajectories_one_by_one(rng):
    """Vectorization and dropping fallen trajectories change no number."""
    n = 12
    kpe, kde = rng.uniform(0, 900, n), rng.uniform(0, 600, n)
    th0 = rng.uniform(0.01, 0.13, n)
    model = NonlinearModel(0.2, 0.1)
    kw = {"t_end": 8.0, "max_step": 0.005, "dt_out": 0.1, "theta_fall": 0.14}
    batch = simulate(model, Gains(3.5, 0.4, kpe, kde, 30.0), th0, **kw)
    assert 2 <= batch.fell.sum() < n  # some trajectories were dropped on the way
    for i in range(n):
        one = simulate(model, Gains(3.5, 0.4, kpe[i], kde[i], 30.0), th0[i], **kw)
        np.testing.assert_array_equal(one.theta, batch.theta[i])
        for f in ("peak", "max_abs_theta", "fall_time", "window_amplitude"):
            np.testing.assert_array_equal(getattr(one, f), getattr(batch, f)[i])


def test_the_step_grid():
    g = step_grid(NonlinearModel(0.2, 0.071), 0.005, 0.01)
    assert (g.coarse, g.ratio) == (pytest.approx(0.005), 5)
    assert g.switch * g.coarse >= 3 * 0.2 - 1e-12
    g = step_grid(NonlinearModel(0.2, 0.1), 0.005)
    assert g.ratio == 1
    # 0.0673 s falls on coarse / 50 only
    g = step_grid(NonlinearModel(0.2, 0.0673), 0.005)
    assert g.ratio == 50 and g.fine == pytest.approx(1e-4)
    # a delay on no grid down to coarse / 64: one fine grid through the whole run
    g = step_grid(NonlinearModel(0.2, 0.06733), 0.005)
    assert g.ratio == 1 and g.coarse == pytest.approx(1e-5)


def test_outputs_and_their_units():
    s = simulate(
        NonlinearModel(0.2, 0.1),
        Gains(1.8, 1.0, 500.0, 0.0, 20.0),
        0.08,
        t_end=1.0,
        max_step=0.005,
        dt_out=0.1,
    )
    np.testing.assert_allclose(s.time, np.arange(11) * 0.1)
    # T_e(0) = sat(Kpe theta0) = min(40, 20) N m; u(0) = Kpb theta0
    assert s.torque[0] == pytest.approx(20.0)
    assert s.u[0] == pytest.approx(1.8 * 0.08)
    assert s.theta[0] == 0.08 and s.omega[0] == 0.0


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"t_end": 0.0}, "t_end"),
        ({"t_end": np.inf}, "t_end"),
        ({"theta_fall": 0.0}, "theta_fall"),
        ({"window": -1.0}, "window"),
        ({"theta0": np.nan}, "theta0"),
        ({"max_step": 0.0}, "max_step"),
    ],
)
def test_bad_inputs(kw, match):
    args = {"t_end": 1.0, "max_step": 0.005, "theta0": 0.05, **kw}
    th0 = args.pop("theta0")
    with pytest.raises(ValueError, match=match):
        simulate(NonlinearModel(0.2), Gains(2.13, 0.69), th0, **args)


def test_inconsistent_gains_and_options():
    with pytest.raises(ValueError, match="without tau_e"):
        simulate(
            NonlinearModel(0.2), Gains(2.13, 0.69, 100.0), 0.05, t_end=1, max_step=0.005
        )
    with pytest.raises(ValueError, match="torque limit"):
        simulate(
            NonlinearModel(0.2, 0.1, linear=True),
            Gains(2.13, 0.69, 1, 1, 5.0),
            0.05,
            t_end=1,
            max_step=0.005,
        )
