"""Sway of vector models: SystemTransfer and the shared stability gate."""

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from delaystab.model.bodies import build_model
from delaystab.model.models import BodyConstants, assisted_model
from delaystab.model.system import DelaySystem
from delaystab.spectrum.rightmost import rightmost
from delaystab.stochastic.measures import MEASURES, sway_measures
from delaystab.stochastic.sway import STATUS, stationary_sway, stationary_sway_system
from delaystab.stochastic.transfer import (
    MAX_DECAY,
    ScalarTransfer,
    SystemTransfer,
    model_channels,
    output_polynomial,
)

C = BodyConstants()
P0 = {"tau_b": 0.2, "Kpb": 2.13, "Kdb": 0.69}


def _pair(kpe=0.5, kde=0.1, tau_e=0.1):
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, tau_e)
    system = build_model("paper", P0, tau_e=tau_e, gains=(kpe, kde))
    return dde, system


@pytest.mark.parametrize("output", ["theta", "com", "cop"])
@pytest.mark.parametrize("noise_tau", [0.0, 0.1])
def test_vector_paper_model_gives_the_scalar_measures(output, noise_tau):
    # two independent evaluations of H: the scalar characteristic function in real
    # arithmetic against a batched solve of the 2x2 characteristic matrix; the
    # same poles, so the same nodes
    dde, system = _pair()
    poles = rightmost(dde, k=3).roots
    poly = output_polynomial(output, C)
    a = ScalarTransfer(dde, poles, 1 / C.inertia, poly, noise_tau)
    b = SystemTransfer(system, system.plane.b, [1.0, 0.0], poles, poly, noise_tau)
    assert a.decay == b.decay
    ma, mb = sway_measures(a), sway_measures(b)
    for name in MEASURES:
        x, y = float(ma.values[name]), float(mb.values[name])
        assert y == pytest.approx(x, rel=1e-9), name
    assert ma.band_limited == mb.band_limited


def test_vector_gate_agrees_with_the_scalar_gate_within_the_error_estimate():
    dde, system = _pair()
    ch = model_channels("paper", P0)
    a = stationary_sway(dde, noise_gain=1 / C.inertia, full_check=True)
    b = stationary_sway_system(system, ch.noise_b, ch.output_c, full_check=True)
    assert int(a.status) == int(b.status) == 0
    assert float(b.spectral_abscissa) == pytest.approx(
        float(a.spectral_abscissa), rel=1e-10
    )
    for name in MEASURES:
        x, y = float(a.measures.values[name]), float(b.measures.values[name])
        tol = float(a.measures.errors[name]) + float(b.measures.errors[name])
        assert abs(x - y) <= tol + 1e-12 * abs(x), name


def test_no_delay_oscillator_has_the_closed_form_variances():
    # J th'' + c th' + k th = n, x = (th, th'), E = diag(1, J):
    # sigma_th^2 = s2/(2ck), sigma_th'^2 = s2/(2cJ)
    J, c, k, s2 = 60.0, 40.0, 300.0, 2.0
    system = DelaySystem([[0, 1], [-k, -c]], E=np.diag([1, J]))
    for full in (False, True):
        r = stationary_sway_system(
            system, [0, 1], [1, 0], intensity=s2, full_check=full
        )
        assert STATUS[int(r.status)] == "stable"
        rms = float(r.measures.values["rms"])
        vel = float(r.measures.values["velocity_rms"])
        assert rms**2 == pytest.approx(s2 / (2 * c * k), rel=1e-9)
        assert vel**2 == pytest.approx(s2 / (2 * c * J), rel=1e-9)


def test_activation_model_tends_to_the_paper_model_as_the_lag_vanishes():
    paper = build_model("paper", P0)
    ch = model_channels("paper", P0)
    ref = stationary_sway_system(paper, ch.noise_b, ch.output_c)
    gaps = []
    for tau_a in (0.04, 0.02, 0.01):
        params = {**P0, "tau_a": tau_a}
        cha = model_channels("activation", params)
        r = stationary_sway_system(
            build_model("activation", params), cha.noise_b, cha.output_c
        )
        assert int(r.status) == 0
        gaps.append(
            max(
                abs(float(r.measures.values[m]) / float(ref.measures.values[m]) - 1)
                for m in ("rms", "velocity_rms", "f50", "f95")
            )
        )
    # first order in tau_a: the gap roughly halves with tau_a
    assert gaps[2] < 0.1
    assert 1.6 < gaps[0] / gaps[1] < 3.0 and 1.6 < gaps[1] / gaps[2] < 3.0


def _brute_variance(system, b, c):
    """sigma_y^2 / sigma^2 = (1/pi) int_0^inf |c^T Delta(iw)^-1 b|^2 dw, with
    Delta built here from the matrices and inverted by numpy.linalg.inv."""
    A0, A1, E = system.A0, system.A[0], system.E
    tau = system.delays[0]

    def h2(w):
        d = 1j * w * E - A0 - A1 * np.exp(-1j * w * tau)
        return abs(c @ np.linalg.inv(d) @ b) ** 2

    total = 0.0
    edges = [0.0, 1.0, 3.0, 10.0, 30.0, 100.0]
    for lo, hi in itertools.pairwise(edges):
        total += quad(h2, lo, hi, limit=500, epsabs=0, epsrel=1e-12)[0]
    total += quad(h2, 100.0, np.inf, limit=500, epsabs=0, epsrel=1e-10)[0]
    return total / math.pi


@pytest.mark.parametrize("output", ["theta", "com"])
def test_double_pendulum_variance_matches_brute_force_quadrature(output):
    system = build_model("double-pendulum")
    ch = model_channels("double-pendulum", None, output)
    r = stationary_sway_system(system, ch.noise_b, ch.output_c, full_check=True)
    assert int(r.status) == 0
    ref = _brute_variance(system, ch.noise_b, ch.output_c)
    assert float(r.measures.values["rms"]) ** 2 == pytest.approx(ref, rel=1e-7)


def test_double_pendulum_com_is_the_mass_weighted_segment_position():
    from delaystab.model.bodies import segments_from_body

    seg = segments_from_body(60.0, 1.75)
    c = model_channels("double-pendulum", None, "com").output_c
    # the rigid body tilted by th at the ankle: COM at (total moment)/(total mass)
    moment = seg["m1"] * seg["c1"] + seg["m2"] * (seg["L1"] + seg["c2"])
    assert c[0] + c[1] == pytest.approx(moment / (seg["m1"] + seg["m2"]), rel=1e-12)
    with pytest.raises(ValueError, match="--output cop"):
        model_channels("double-pendulum", None, "cop")


def test_decay_follows_the_matrices():
    _, system = _pair()
    poles = np.zeros(3, complex)
    tf = SystemTransfer(system, system.plane.b, [1.0, 0.0], poles)
    assert tf.decay == 2  # theta: c^T b = 0, c^T A0 b != 0
    assert SystemTransfer(system, system.plane.b, [0.0, 1.0], poles).decay == 1
    w = np.array([1e5, 2e5])
    h = np.abs(tf(w))
    assert h[0] / h[1] == pytest.approx(4.0, rel=1e-3)  # |H| ~ w^-2
    col = SystemTransfer(system, system.plane.b, [1.0, 0.0], poles, noise_tau=0.1)
    assert col.decay == 3
    # a chain x1' = x2, x2' = x3, x3' = -x1 - x2 - x3 + n: c = e1 decays like w^-3
    chain = DelaySystem([[0, 1, 0], [0, 0, 1], [-1, -1, -1]])
    assert SystemTransfer(chain, [0, 0, 1], [1, 0, 0], poles).decay == MAX_DECAY


def test_neutral_and_bad_vectors_are_refused():
    neutral = DelaySystem([[0, 1], [-1, -1]], neutral=[0.1], B=[[[0, 0], [0, 0.3]]])
    with pytest.raises(ValueError, match="retarded"):
        stationary_sway_system(neutral, [0, 1], [1, 0])
    _, system = _pair()
    with pytest.raises(ValueError, match=r"noise\.b"):
        SystemTransfer(system, [0, 1, 0], [1, 0], np.zeros(3, complex))
    with pytest.raises(ValueError, match=r"output\.c"):
        SystemTransfer(system, [0, 1], [0, 0], np.zeros(3, complex))


def test_unstable_model_gets_nan_and_status_unstable():
    system = build_model("paper", {**P0, "Kpb": 0.5})
    ch = model_channels("paper", P0)
    for full in (False, True):
        r = stationary_sway_system(system, ch.noise_b, ch.output_c, full_check=full)
        assert STATUS[int(r.status)] == "unstable"
        assert np.isnan(float(r.measures.values["rms"]))


@pytest.mark.parametrize("noise_tau", [0.0, 0.1])
def test_vector_simulator_reproduces_the_scalar_simulator(noise_tau):
    from delaystab.stochastic.simulate import simulate_sway, simulate_system

    dde, system = _pair()
    kw = {"duration": 30.0, "burn_in": 5.0, "replicates": 2, "seed": 3}
    a = simulate_sway(dde, noise_gain=1 / C.inertia, noise_tau=noise_tau, **kw)
    b = simulate_system(system, system.plane.b, [1.0, 0.0], noise_tau=noise_tau, **kw)
    assert a.step == b.step and a.theta.shape == b.output.shape
    scale = np.max(np.abs(a.theta))
    assert np.max(np.abs(b.output - a.theta)) <= 1e-9 * scale
    assert np.max(np.abs(b.rate - a.rate)) <= 1e-9 * np.max(np.abs(a.rate))


@pytest.mark.parametrize("output", ["theta", "com"])
def test_double_pendulum_simulation_within_3_standard_errors(output):
    from delaystab.stochastic.simulate import rms_estimate, simulate_system

    system = build_model("double-pendulum")
    ch = model_channels("double-pendulum", None, output)
    r = stationary_sway_system(system, ch.noise_b, ch.output_c)
    sim = simulate_system(
        system, ch.noise_b, ch.output_c, duration=600.0, replicates=4, seed=1
    )
    for name, record in (("rms", sim.output), ("velocity_rms", sim.rate)):
        est = rms_estimate(record)
        assert abs(est.value - float(r.measures.values[name])) < 3 * est.stderr, name
