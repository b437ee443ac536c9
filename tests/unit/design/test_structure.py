"""Δ⁽ⁿ⁾ and G against finite differences and the characteristic function."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.design import reference
from delaystab.design.kernels import real_pair_trace
from delaystab.design.multiple import ActiveSet, _equations
from delaystab.design.structure import (
    derivatives,
    exo_plane,
    scan_roots,
)
from delaystab.model.dde import LinearDDE
from delaystab.spectrum.characteristic import (
    characteristic,
    characteristic_derivative,
    kernel_arrays,
)


def test_derivatives_match_delta_and_finite_differences(rng):
    dde = LinearDDE(3.0, -0.4, (0.2, 0.07), P=[5.0, -2.0], D=[1.5, 0.7], A=[0.3, -0.2])
    lam = rng.uniform(-3, 1, 6) + 1j * rng.uniform(-5, 5, 6)
    d = derivatives(dde, lam, 4)
    np.testing.assert_allclose(d[0], characteristic(dde, lam), rtol=1e-13)
    np.testing.assert_allclose(d[1], characteristic_derivative(dde, lam), rtol=1e-13)
    h = 1e-5
    for n in range(1, 4):
        fd = (derivatives(dde, lam + h, n)[n] - derivatives(dde, lam - h, n)[n]) / (
            2 * h
        )
        np.testing.assert_allclose(fd, d[n + 1], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("te", [0.1, 0.2])  # separate and merged delay terms
def test_plane_derivatives_equal_the_model_s(te, rng):
    plane = exo_plane(1.8, 1.0, 0.2, te)
    lam = rng.uniform(-3, 1, 5) + 1j * rng.uniform(0, 9, 5)
    got = plane.derivatives(300.0, 150.0, lam, 3)
    want = derivatives(plane.model(300.0, 150.0), lam, 3)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_tangent_line_gives_a_double_real_root():
    plane = exo_plane(2.13, 0.69, 0.2, 0.1)
    for lam in (-2.5, -1.0, 0.3):
        kpe, kde = plane.line_through(lam)
        d = plane.derivatives(kpe, kde, lam, 1)
        assert np.all(np.abs(d) < 1e-10)


def test_scan_roots_finds_every_sign_change():
    roots = scan_roots(np.sin, 0.5, 10.0, 200)
    np.testing.assert_allclose(roots, [np.pi, 2 * np.pi, 3 * np.pi], atol=1e-12)


@pytest.mark.parametrize("order", [0, 1, 2, 5])
def test_compiled_derivatives_equal_the_numpy_form(order, rng):
    dde = LinearDDE(3.0, -0.4, (0.2, 0.07), P=[5.0, -2.0], D=[1.5, 0.7], A=[0.3, -0.2])
    lam = (rng.uniform(-3, 1, 8) + 1j * rng.uniform(-40, 40, 8)).reshape(2, 4)
    got = derivatives(dde, lam, order)
    want = reference.derivatives(dde, lam, order)
    assert got.shape == want.shape == (order + 1, 2, 4)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)


def test_real_pair_trace_equals_the_numpy_continuation():
    # a real root tied with a pair (P1, tau_b = 0.2 s, tau_e = 0.1 s): the compiled
    # continuation against one numpy Newton solve per sigma from the previous omega
    plane = exo_plane(1.8, 1.0, 0.2, 0.1)
    c0, c1, P, D, A, taus = kernel_arrays(plane.rest)
    sigmas = np.linspace(-0.5, -1.4, 10)
    n, w, x, y = real_pair_trace(
        c0[0], c1[0], P[0], D[0], A[0], taus, plane.tau, sigmas, 8.0, 30
    )
    assert n > 3
    omega = 8.0
    for i in range(n):
        p = reference.real_pair_point(plane, float(sigmas[i]), omega)
        assert p is not None
        omega = p[0]
        kpe, kde = plane.axes.to_user(x[i], y[i])
        np.testing.assert_allclose([w[i], kpe, kde], p, rtol=1e-10)
        # both roots solve Delta at the traced gains
        lam = np.array([sigmas[i], sigmas[i] + 1j * w[i]])
        d = plane.derivatives(float(kpe), float(kde), lam, 0)[0]
        assert np.all(np.abs(d) < 1e-8 * (1 + abs(kpe) + abs(kde)))
    if n < sigmas.size:  # where the trace stops, the numpy form fails too
        assert reference.real_pair_point(plane, float(sigmas[n]), omega) is None


def test_compiled_active_set_residuals_equal_the_numpy_form():
    """``multiple._equations`` (one kernel call) against ``reference.equations``
    (built from ``ExoPlane.derivatives``), element by element, for every kind of
    active set the solves use."""
    rng = np.random.default_rng(5)
    sets = [
        ActiveSet(3, ()),
        ActiveSet(2, (), ("Kde",)),
        ActiveSet(1, (1,)),
        ActiveSet(0, (2,)),
        ActiveSet(1, (1, 1)),
    ]
    for _ in range(40):
        plane = exo_plane(
            rng.uniform(1, 4), rng.uniform(0.2, 2), rng.uniform(0.07, 0.26), 0.1
        )
        for s in sets:
            omegas = tuple(rng.uniform(0.1, 10.0, len(s.pairs)))
            args = (rng.uniform(0, 1500), rng.uniform(0, 300), rng.uniform(-3, 0.5))
            a = _equations(plane, *args, omegas, s)
            b = reference.equations(plane, *args, omegas, s)
            assert a.shape == (s.real + 2 * sum(s.pairs),)
            np.testing.assert_array_equal(a, b)


def _unknowns(s: ActiveSet, rng, fix_sigma: bool):
    """Random unknowns of :func:`.kernels.solve_active` for ``s``: σ (unless
    fixed), the ω_j, the free gains (user units)."""
    free = [g not in s.fixed for g in ("Kpe", "Kde")]
    z = [] if fix_sigma else [rng.uniform(-3, 0.5)]
    z += list(rng.uniform(0.1, 10.0, len(s.pairs)))
    z += [
        rng.uniform(0, 1500) if g == "Kpe" else rng.uniform(0, 300)
        for g, f in zip(("Kpe", "Kde"), free, strict=True)
        if f
    ]
    return np.array(z), np.array(free, dtype=np.int64)


@pytest.mark.parametrize("te", [0.1, 0.2])  # separate and merged delay terms
def test_newton_jacobian_matches_finite_differences(te):
    """The analytic Jacobian of the compiled Newton solve (``_active_system``)
    against central differences of its residuals, which equal
    ``multiple._equations`` (the reference of the solves)."""
    from delaystab.design.kernels import _active_system

    rng = np.random.default_rng(11)
    sets = [
        (ActiveSet(3, ()), False),
        (ActiveSet(2, (), ("Kde",)), False),
        (ActiveSet(1, (1,), ("Kpe",)), False),
        (ActiveSet(1, (1, 1)), False),
        (ActiveSet(1, (1,)), True),
        (ActiveSet(0, (1,), ("Kpe",)), True),
        (ActiveSet(0, (2,)), False),
    ]
    for _ in range(10):
        plane = exo_plane(
            rng.uniform(1, 4), rng.uniform(0.2, 2), rng.uniform(0.07, 0.26), te
        )
        sx, sy = plane.axes.scale
        ox, oy = plane.axes.offset
        for s, fix in sets:
            z, free = _unknowns(s, rng, fix)
            sigma = rng.uniform(-3, 0.5) if fix else np.nan
            n = z.size
            system = (
                *plane.rest_arrays,
                plane.tau,
                sx,
                sy,
                ox,
                oy,
                sigma,
                len(s.pairs),
                s.real,
                np.array(s.pairs, np.int64),
                free,
            )
            F, J = np.empty(n), np.empty((n, n))
            _active_system(system, z, F, J)
            sg = sigma if fix else z[0]
            nw = len(s.pairs)
            g = iter(z[(0 if fix else 1) + nw :])
            kpe, kde = (next(g) if f else 0.0 for f in free)
            ws = z[(0 if fix else 1) : (0 if fix else 1) + nw]
            np.testing.assert_allclose(
                F, _equations(plane, kpe, kde, sg, ws, s), rtol=1e-12, atol=1e-9
            )
            for j in range(n):
                h = 1e-6 * (1.0 + abs(z[j]))
                Fp, Fm, Jt = np.empty(n), np.empty(n), np.empty((n, n))
                _active_system(system, z + h * np.eye(n)[j], Fp, Jt)
                _active_system(system, z - h * np.eye(n)[j], Fm, Jt)
                fd = (Fp - Fm) / (2 * h)
                scale = 1e-6 * (1.0 + np.max(np.abs(J)))
                np.testing.assert_allclose(J[:, j], fd, rtol=1e-5, atol=scale)


def test_newton_refine_finds_the_closed_form_multiple_roots(monkeypatch):
    """From perturbed starts, the compiled Newton solve of ``refine`` alone (its
    hybrd fallback disabled) recovers the triple real roots and the edge double
    roots that :func:`triple_roots` and :func:`edge_double_roots` give in closed
    form, and agrees with the hybrd path (:func:`multiple._refine_hybrd`)."""
    from delaystab.design import multiple
    from delaystab.design.multiple import edge_double_roots, refine, triple_roots

    _refine_hybrd = multiple._refine_hybrd
    monkeypatch.setattr(multiple, "_refine_hybrd", lambda *a, **k: None)

    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(12):
        plane = exo_plane(
            rng.uniform(1, 4), rng.uniform(0.2, 2), rng.uniform(0.07, 0.26), 0.1
        )
        exact = [(c, ActiveSet(3, ())) for c in triple_roots(plane, -15.0, 2.0)] + [
            (c, ActiveSet(2, (), ("Kde",) if c.Kde == 0.0 else ("Kpe",)))
            for c in edge_double_roots(plane, -15.0, 2.0)
        ]
        for c, s in exact:
            if max(abs(c.Kpe), abs(c.Kde)) > 1e5:
                continue
            d = 1.0 + 1e-4 * rng.standard_normal(3)
            kpe, kde = c.Kpe * d[1], c.Kde * d[2]
            sigma = c.sigma + 1e-4 * (1 + abs(c.sigma)) * rng.standard_normal()
            new = refine(plane, kpe, kde, s, sigma, ())
            old = _refine_hybrd(plane, kpe, kde, s, sigma, ())
            assert new is not None and old is not None
            assert new.residual <= 1e-10
            scale = 1.0 + max(abs(c.Kpe), abs(c.Kde))
            for a, b in ((new, c), (new, old)):
                assert abs(a.sigma - b.sigma) <= 1e-6 * (1 + abs(b.sigma))
                assert abs(a.Kpe - b.Kpe) <= 1e-6 * scale
                assert abs(a.Kde - b.Kde) <= 1e-6 * scale
            checked += 1
    assert checked >= 15
