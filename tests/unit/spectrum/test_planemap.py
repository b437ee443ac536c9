"""Certified tracking over a gain plane against the reference ``rightmost_system``."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model.bodies import build_model
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.planemap import margin_map, plane_root_bound
from delaystab.spectrum.system import (
    count_roots_right_of,
    rightmost_system,
    root_bound,
    verify_system,
)

N = 16
MODELS = ("paper", "activation", "double-pendulum")


def reference(system, g1, g2, k: int = 1):
    P, D = np.meshgrid(g1, g2, indexing="ij")
    batch = system.with_gains(P, D)
    return batch, rightmost_system(batch, N, k=k)


def assert_agrees(m, ref) -> None:
    np.testing.assert_allclose(
        m.result.spectral_abscissa, ref.spectral_abscissa, rtol=0, atol=1e-8
    )
    # the frequency too (the same root, not just the same real part)
    np.testing.assert_allclose(m.result.frequency, ref.frequency, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(m.result.flagged, ref.flagged)


@pytest.mark.parametrize(
    ("name", "params", "tau_e"),
    [
        ("paper", None, 0.1),
        ("paper", {"tau_d": 0.02, "J_exo": 2.0}, 0.05),
        ("activation", None, 0.1),
        ("activation", {"tau_a": 0.1}, 0.0),
        ("double-pendulum", None, 0.1),
        ("double-pendulum", {"tau_b": 0.12}, 0.05),
    ],
)
def test_dense_map_agrees_with_the_reference_across_the_boundary(name, params, tau_e):
    system = build_model(name, params, tau_e=tau_e)
    g1, g2 = np.linspace(0, 1000, 41), np.linspace(0, 300, 37)
    _, ref = reference(system, g1, g2)
    alpha = ref.spectral_abscissa
    # the map crosses the stability boundary and a real/complex transition
    assert (alpha < 0).any() and (alpha > 0).any()
    real = np.abs(ref.root.imag) < 1e-9
    assert real.any() and (~real).any()
    m = margin_map(system, g1, g2, N)
    assert_agrees(m, ref)
    assert m.certified.all() and m.verified.all()
    # most points are tracked, not recomputed by the reference
    assert m.reference.mean() < 0.2


def six_states() -> DelaySystem:
    """The double pendulum and the paper's pendulum, weakly coupled: 6 states,
    two delays, one plane acting on both bodies."""
    dp = build_model("double-pendulum", tau_e=0.1)
    pp = build_model("paper", tau_e=0.1)
    A0 = np.zeros((6, 6))
    A0[:4, :4], A0[4:, 4:] = dp.A0, pp.A0
    A0[4, 0] = 0.5
    A = np.zeros((2, 6, 6))
    A[0, :4, :4], A[1, 4:, 4:] = dp.A[0], pp.A[0]
    p, q = dp.plane, pp.plane
    plane = GainPlane(0.1, np.r_[p.b, q.b], np.r_[p.c1, q.c1], np.r_[p.c2, q.c2])
    return DelaySystem(A0, (0.1, 0.2), A, plane=plane)


def test_six_state_map_agrees_with_the_reference():
    system = six_states()
    g1, g2 = np.linspace(0, 1000, 21), np.linspace(0, 300, 17)
    _, ref = reference(system, g1, g2)
    alpha = ref.spectral_abscissa
    assert (alpha < 0).any() and (alpha > 0).any()
    m = margin_map(system, g1, g2, N)
    assert_agrees(m, ref)
    assert m.certified.all()


def neutral_and_ode_systems() -> list[DelaySystem]:
    """A neutral system, the same with a mass matrix (E = T), and an ODE plane."""
    T = np.eye(3) + 0.3 * np.random.default_rng(4).normal(size=(3, 3))
    plane = GainPlane(0.05, [0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0])
    A0 = np.array([[0, 1, 0], [4.0, -0.1, 1], [0, 0, -5.0]])
    A = np.array([[[0, 0, 0], [-6.0, -1.5, 0], [1.0, 0, 0]]])
    B = np.array([[[0, 0, 0], [0, -0.3, 0], [0, 0, 0]]])
    moved = GainPlane(0.05, T @ plane.b, plane.c1, plane.c2)
    return [
        DelaySystem(A0, (0.12,), A, neutral=(0.08,), B=B, plane=plane),
        DelaySystem(T @ A0, (0.12,), T @ A, E=T, neutral=(0.08,), B=T @ B,
                    plane=moved),
        DelaySystem(A0, plane=GainPlane(0.0, plane.b, plane.c1, plane.c2)),
    ]  # fmt: skip


@pytest.mark.parametrize("which", range(3))
def test_neutral_mass_matrix_and_ode_maps_agree_with_the_reference(which):
    system = neutral_and_ode_systems()[which]
    g1, g2 = np.linspace(-5, 40, 15), np.linspace(-2, 20, 13)
    P, D = np.meshgrid(g1, g2, indexing="ij")
    ref = rightmost_system(system.with_gains(P, D), 24)
    alpha = ref.spectral_abscissa
    assert (alpha < 0).any() and (alpha > 0).any()
    m = margin_map(system, g1, g2, 24)
    assert_agrees(m, ref)
    assert m.certified.all()


@pytest.mark.parametrize("name", MODELS)
def test_seeded_random_maps_agree_with_the_reference(name):
    rng = np.random.default_rng(20231)
    for _ in range(2):
        tau_e = float(rng.uniform(0.0, 0.2))
        g1 = np.sort(rng.uniform(-100, 1500, 17))
        g2 = rng.uniform(-30, 400, 15)  # unsorted: tracking must not care
        system = build_model(name, tau_e=tau_e)
        _, ref = reference(system, g1, g2)
        m = margin_map(system, g1, g2, N)
        ok = m.certified
        assert ok.mean() > 0.9
        np.testing.assert_allclose(
            m.result.spectral_abscissa[ok], ref.spectral_abscissa[ok], atol=1e-8
        )
        np.testing.assert_array_equal(m.result.flagged, ref.flagged)
        # points without a certificate are the reference's result, unverified
        assert not m.verified[~ok].any()
        np.testing.assert_allclose(
            m.result.spectral_abscissa[~ok], ref.spectral_abscissa[~ok], atol=1e-8
        )


@pytest.mark.parametrize("name", ["paper", "double-pendulum"])
def test_verified_agrees_with_verify_system(name):
    system = build_model(name, tau_e=0.1)
    g1, g2 = np.linspace(0, 1000, 5), np.linspace(0, 300, 4)
    batch, ref = reference(system, g1, g2)
    check = verify_system(batch, ref)
    m = margin_map(system, g1, g2, N)
    np.testing.assert_array_equal(m.verified, check.verified)


@pytest.mark.parametrize("name", MODELS)
def test_certificate_line_count_equals_the_independent_count(name):
    # the count behind each certificate, from count_roots_right_of (the
    # unbalanced bound, its own contour and refinement)
    system = build_model(name, tau_e=0.1)
    g1, g2 = np.linspace(0, 1000, 4), np.linspace(0, 300, 3)
    m = margin_map(system, g1, g2, N)
    P, D = np.meshgrid(g1, g2, indexing="ij")
    pick = (slice(None, None, 3), slice(None, None, 2))
    batch = system.with_gains(P[pick], D[pick])
    if name == "activation":  # a huge unbalanced bound: one point only
        batch, pick = batch[:1, :1], (slice(0, 1), slice(0, 1))
    n = count_roots_right_of(batch, m.line[pick])
    _, full = reference(system, g1, g2, k=4)
    roots = full.roots[pick]
    right = roots.real > m.line[pick][..., None]
    weight = np.where(np.abs(roots.imag) < 1e-9, 1, 2)
    np.testing.assert_array_equal(n, np.sum(np.where(right, weight, 0), axis=-1))


def test_a_missing_root_is_not_certified():
    # one tracked root per point: where the reference shows a second root right
    # of the line (the conjugate pair counts 2, a real root 1 more), the count
    # cannot match and the point must not be certified
    system = build_model("paper", tau_e=0.1)
    g1, g2 = np.linspace(0, 1000, 21), np.linspace(0, 300, 21)
    m = margin_map(system, g1, g2, N, candidates=1)
    _, full = reference(system, g1, g2, k=4)
    second = full.roots[..., 1].real
    gap = m.line
    crowded = np.isfinite(second) & (second > gap)
    assert crowded.any()
    assert not m.certified[crowded].any()
    assert not m.verified[crowded].any()
    # the rest is certified and right
    assert m.certified[~crowded].all()
    np.testing.assert_allclose(
        m.result.spectral_abscissa, full.spectral_abscissa, rtol=0, atol=1e-8
    )


@pytest.mark.parametrize("name", MODELS)
def test_balanced_root_bound_holds_every_root_right_of_sigma(name):
    system = build_model(name, tau_e=0.1)
    g1, g2 = np.linspace(0, 1000, 6), np.linspace(0, 300, 5)
    _, ref = reference(system, g1, g2, k=4)
    P, D = np.meshgrid(g1, g2, indexing="ij")
    for sigma in (-8.0, -3.0, 0.0):
        r = plane_root_bound(system, P, D, sigma)
        roots = ref.roots[ref.roots.real >= sigma]
        assert roots.size and np.all(np.abs(roots) <= r)
        # the balancing pays: the unbalanced bound is far larger for activation
        if name == "activation":
            assert r < 0.1 * root_bound(system.with_gains(1000.0, 300.0), sigma)


def test_bad_input_is_named():
    system = build_model("paper", tau_e=0.1)
    with pytest.raises(ValueError, match="plane"):
        margin_map(build_model("paper"), [0.0], [0.0])
    with pytest.raises(ValueError, match="batch shape"):
        margin_map(system.with_gains([1.0, 2.0], 0.0), [0.0], [0.0])
    with pytest.raises(ValueError, match="candidates"):
        margin_map(system, [0.0], [0.0], candidates=0)
    with pytest.raises(ValueError, match="g1, g2"):
        margin_map(system, [], [0.0])
