"""The design stack on vector systems with a PD gain plane (SystemPlane).

References, none of them the code under test:

* the scalar eq. 27 (closed forms, :mod:`delaystab.design.reference`, and the
  scalar design itself) for the paper model and for ``DelaySystem.from_linear_dde``;
* mpmath (30 digits) for det Δ and its derivatives of the vector models;
* an independent dense :func:`~delaystab.spectrum.planemap.margin_map` for the
  optimum of the activation and two-segment models;
* a brute-force scan of each delay / gain factor with
  :func:`~delaystab.spectrum.system.count_roots_right_of` for the margins.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from delaystab.design import reference
from delaystab.design.margins import margins, margins_system
from delaystab.design.multiple import triple_roots
from delaystab.design.optimum import optimal_gains, optimal_gains_system
from delaystab.design.structure import exo_plane, scan_roots, system_plane
from delaystab.geometry.outline import padded_window
from delaystab.geometry.regions import stable_region
from delaystab.model.bodies import build_model
from delaystab.model.models import BodyConstants
from delaystab.model.system import DelaySystem, GainPlane
from delaystab.spectrum.planemap import margin_map
from delaystab.spectrum.system import count_roots_right_of
from delaystab.workflow.schema import default

#: the design command's defaults (the schema's)
KW = {k: default(f"design.{k}") for k in ("grid", "rounds", "starts")}
POINTS = {"P0": (2.13, 0.69), "P1": (1.8, 1.0), "P2": (3.5, 1.6), "P3": (3.5, 0.4)}
LAMBDAS = np.array([-1.3, 0.2 + 3.0j, -2.0 + 10.0j, 7.0j, 1.5 - 0.4j])
J = 60.0


def _paper(g, tau_b=0.2, tau_e=0.1) -> DelaySystem:
    return build_model("paper", {"tau_b": tau_b, "Kpb": g[0], "Kdb": g[1]},
                       tau_e=tau_e)  # fmt: skip


def _activation(tau_b=0.2, tau_e=0.1, tau_a=0.04, g=(2.13, 0.69)) -> DelaySystem:
    params = {"tau_b": tau_b, "Kpb": g[0], "Kdb": g[1], "tau_a": tau_a}
    return build_model("activation", params, tau_e=tau_e)


def _pendulum(tau_b=0.1, tau_e=0.05) -> DelaySystem:
    return build_model("double-pendulum", {"tau_b": tau_b}, tau_e=tau_e)


# ------------------------------------------------------------- derivatives
@pytest.mark.parametrize("name", sorted(POINTS))
def test_reduced_derivatives_equal_the_scalar_closed_form(name):
    # eq. 27 as a vector system: q1 = 1, so the reduced function is the scalar Δ
    ex = exo_plane(*POINTS[name], 0.2, 0.1)
    sp = system_plane(DelaySystem.from_linear_dde(ex.dde, ex.term), ex.axes)
    kpe, kde = 500.0, 300.0
    dde = ex.model(kpe, kde)
    want = reference.derivatives(dde, LAMBDAS, 3)
    got = sp.derivatives(kpe, kde, LAMBDAS, 3)
    scale = np.abs(want) + np.abs(want[0])
    assert np.all(np.abs(got - want) <= 1e-11 * scale)
    # and G^(n) = (R e^{λτ})^(n) of the closed form
    gs = reference.derivatives(ex.rest, LAMBDAS, 3)
    e = np.exp(LAMBDAS * ex.tau)
    G1 = (gs[1] + ex.tau * gs[0]) * e
    assert np.allclose(sp.G(LAMBDAS, 1)[1], G1, rtol=1e-11, atol=0)


def _mp_det(system: DelaySystem, lam):
    """det Δ(λ) in mpmath from the matrices (30 digits)."""
    n = system.n
    M = mpmath.matrix(n, n)
    for i in range(n):
        for j in range(n):
            v = lam * system.E[i, j] - system.A0[i, j]
            for k, t in enumerate(system.delays):
                v -= system.A[k, i, j] * mpmath.exp(-lam * t)
            if system.plane is not None:
                p = system.plane
                g = system.g1 * p.c1[j] + system.g2 * p.c2[j]
                v += p.b[i] * g * mpmath.exp(-lam * p.tau)
            M[i, j] = v
    return mpmath.det(M)


@pytest.mark.parametrize("model", ["activation", "double-pendulum"])
def test_det_derivatives_against_mpmath(model):
    mpmath.mp.dps = 30
    base = _activation() if model == "activation" else _pendulum()
    sp = system_plane(base)
    kpe, kde = 300.0, 150.0
    at = sp.model(kpe, kde)
    for lam in (0.3 + 2.0j, -1.0 + 6.0j):
        got = sp.det_derivatives(kpe, kde, np.asarray(lam), 3)
        want = [complex(mpmath.diff(lambda z: _mp_det(at, z), mpmath.mpc(lam), n))
                for n in range(4)]  # fmt: skip
        for n in range(4):
            tol = 1e-10 * (abs(want[n]) + abs(want[0]))
            assert abs(got[n] - want[n]) <= tol, (n, got[n], want[n])
        # the reduced Δ̃ = -det Δ / q1: its derivatives by Leibniz from det Δ's
        _, q1, _ = base.plane_functions(np.asarray(lam))
        red = sp.derivatives(kpe, kde, np.asarray(lam), 0)[0]
        assert abs(red - (-complex(want[0]) / q1)) <= 1e-10 * abs(red)


def test_system_plane_refuses_what_it_cannot_do():
    s = _activation()
    with pytest.raises(ValueError, match="one system"):
        system_plane(s.with_gains([1.0, 2.0], 0.0))  # a batch
    odd = DelaySystem(
        s.A0, s.delays, s.A, plane=GainPlane(0.1, s.plane.b, s.plane.c1, s.plane.c1)
    )
    with pytest.raises(ValueError, match="PD plane"):
        optimal_gains_system(odd, **KW)


# ------------------------------------------------ equal to the scalar design
def _same_optimum(o, ref, scale=1.0, gains=1e-8, fold=False):
    """α* to 1e-8 (relative to 1 + |α|), the gains to ``gains``, the same kind and
    verdict. ``fold``: the optimum is the lowest point of one pair along an edge,
    where α is quadratic in the gain (a gain error δ moves α by ~δ²): the search
    and the exact solve there tie in α to rounding, and either may be reported."""
    kinds = (ref.kind, ref.kind + " (local search)") if fold else (ref.kind,)
    assert o.kind in kinds
    assert o.verified == ref.verified
    a, b = o.spectral_abscissa, ref.spectral_abscissa
    assert abs(a - b) <= 1e-8 * (1 + abs(b))
    for u, v in ((o.Kpe * scale, ref.Kpe), (o.Kde * scale, ref.Kde)):
        assert abs(u - v) <= gains * (1 + abs(v))


@pytest.mark.parametrize(
    ("name", "tau_e"),
    [("P0", 0.1)]
    + [pytest.param(n, t, marks=pytest.mark.slow)
       for n in POINTS for t in (0.1, 0.05) if (n, t) != ("P0", 0.1)],
)  # fmt: skip
def test_paper_model_and_linear_dde_equal_the_scalar_design(name, tau_e):
    g = POINTS[name]
    ref = optimal_gains(*g, 0.2, tau_e, modes=14, **KW)
    # P2 at tau_e = 0.1 s cannot be stabilized: its optimum is such a fold
    fold = {"fold": True, "gains": 1e-5} if (name, tau_e) == ("P2", 0.1) else {}
    o = optimal_gains_system(_paper(g, tau_e=tau_e), nodes=14, **KW)
    _same_optimum(o, ref, **fold)
    ex = exo_plane(*g, 0.2, tau_e)
    lin = DelaySystem.from_linear_dde(ex.dde, ex.term)  # gains P_e = K_pe / J
    _same_optimum(optimal_gains_system(lin, nodes=14, **KW), ref, scale=J, **fold)


def _stable_points():
    """A stable first-quadrant point of each wearer at tau_e = 0.05 s (checked)."""
    return {"P0": (500.0, 300.0), "P1": (400.0, 250.0), "P2": (3000.0, 800.0),
            "P3": (2000.0, 600.0)}  # fmt: skip


@pytest.mark.parametrize("name", sorted(POINTS))
def test_margins_equal_the_scalar_margins(name):
    g, (kpe, kde) = POINTS[name], _stable_points()[name]
    assert count_roots_right_of(_paper(g, tau_e=0.05).with_gains(kpe, kde)) == 0
    ref = margins(*g, 0.2, 0.05, kpe, kde, tau_max=1.0, gain_max=50.0)
    ex = exo_plane(*g, 0.2, 0.05)
    lin = DelaySystem.from_linear_dde(ex.dde, ex.term)
    for system, s in ((_paper(g, tau_e=0.05), 1.0), (lin, J)):
        m = margins_system(system, kpe / s, kde / s, tau_max=1.0, gain_max=50.0)
        for key in ("tau_e", "tau_b", "gain"):
            a, b = getattr(m, key), getattr(ref, key)
            for u, v in ((a.lower, b.lower), (a.upper, b.upper)):
                assert (u is None) == (v is None), (key, u, v)
                if v is not None:
                    assert abs(u - v) <= 1e-8 * abs(v), (key, u, v)
        assert m.tau_b_undefined == ""


# ------------------------------------------------ other models, independently
def _dense_minimum(system, window="first-quadrant", n=121) -> float:
    """The smallest verified α of an independent dense margin map over the
    stable set's padded bounding box (the design's own map is 41 x 41)."""
    r = stable_region(system, None, window=window)
    x0, x1, y0, y1 = padded_window(r.bbox, nonnegative=window == "first-quadrant")
    m = margin_map(system, np.linspace(x0, x1, n), np.linspace(y0, y1, n))
    alpha = np.where(m.verified, m.result.spectral_abscissa, np.inf)
    return float(alpha.min())


@pytest.mark.slow
@pytest.mark.parametrize("model", ["activation", "double-pendulum"])
def test_optimum_no_worse_than_a_dense_map(model):
    system = _activation() if model == "activation" else _pendulum()
    o = optimal_gains_system(system, nodes=14, **KW)
    ref = _dense_minimum(system)
    print(f"{model}: alpha* = {o.spectral_abscissa:.10g}, dense map {ref:.10g}")
    assert o.spectral_abscissa <= ref + 1e-6
    assert o.Kpe >= 0 and o.Kde >= 0
    assert o.verification.margin is not None  # some count decided
    # nothing right of the reported α (count on det Δ at the gains)
    at = system.with_gains(o.Kpe, o.Kde)
    line = o.spectral_abscissa + o.verification.margin
    assert count_roots_right_of(at, line) == 0
    assert o.stable


def _stable(system) -> bool:
    n = int(count_roots_right_of(system, -1e-9))
    assert n >= 0
    return n == 0


def _check_interval(iv, current, make, hi, rel=2e-3):
    """Stable just inside each finite end, unstable just outside; a brute-force
    scan between the ends finds no unstable value."""
    lo_end = iv.lower if iv.lower is not None else 0.0
    hi_end = iv.upper if iv.upper is not None else hi
    for t in np.linspace(lo_end, hi_end, 12)[1:-1]:
        assert _stable(make(t)), t
    if iv.upper is not None:
        assert _stable(make(iv.upper * (1 - rel)))
        assert not _stable(make(iv.upper * (1 + rel)))
    if iv.lower is not None:
        assert _stable(make(iv.lower * (1 + rel)))
        assert not _stable(make(iv.lower * (1 - rel)))
    assert lo_end < current < hi_end


@pytest.mark.slow
@pytest.mark.parametrize("model", ["activation", "double-pendulum"])
def test_margins_against_a_brute_force_scan(model):
    if model == "activation":
        tb, te, (kpe, kde) = 0.2, 0.1, (300.0, 200.0)

        def build(tau_b=tb, tau_e=te):
            return _activation(tau_b=tau_b, tau_e=tau_e)
    else:
        tb, te, (kpe, kde) = 0.1, 0.05, (100.0, 50.0)

        def build(tau_b=tb, tau_e=te):
            return _pendulum(tau_b=tau_b, tau_e=tau_e)

    m = margins_system(build(), kpe, kde, tau_max=1.0, gain_max=50.0)
    print(model, m)
    assert any(iv.upper is not None for iv in (m.tau_e, m.tau_b, m.gain))
    _check_interval(m.tau_e, te, lambda t: build(tau_e=t).with_gains(kpe, kde), 1.0)
    _check_interval(m.tau_b, tb, lambda t: build(tau_b=t).with_gains(kpe, kde), 1.0)
    _check_interval(m.gain, 1.0, lambda k: build().with_gains(k * kpe, k * kde), 50.0)


@pytest.mark.slow
def test_tau_b_margin_is_undefined_with_two_non_plane_delays():
    s = _activation()
    two = DelaySystem(s.A0, (0.2, 0.3), np.stack([s.A[0], 0.1 * s.A[0]]), plane=s.plane)
    m = margins_system(two, 300.0, 200.0, tau_max=1.0, gain_max=50.0)
    assert np.isnan(m.tau_b.lower) and np.isnan(m.tau_b.upper)
    assert "2 distinct non-plane delays" in m.tau_b_undefined
    # the other margins are still those of the reduced function (checked ends)
    if m.tau_e.upper is not None:
        assert _stable(two.with_plane_tau(m.tau_e.upper * 0.998).with_gains(300, 200))
        assert not _stable(
            two.with_plane_tau(m.tau_e.upper * 1.002).with_gains(300, 200)
        )


def test_margins_system_refuses_an_unstable_point():
    with pytest.raises(ValueError, match="not stable"):
        # P1 is unstable without assistance
        margins_system(_activation(g=POINTS["P1"]), 0.0, 0.0, tau_max=1.0,
                       gain_max=50.0)  # fmt: skip


def test_combination_design_system_gives_the_scalar_record():
    from delaystab.design.verify import verified_abscissa
    from delaystab.study.design_point import (
        DesignSettings,
        combination_design,
        combination_design_system,
    )

    g, tb, te = POINTS["P1"], 0.2, 0.1
    settings = DesignSettings(True, 3, 12, 1.0, 50.0)
    kpe, kde = np.linspace(0.0, 900.0, 21), np.linspace(0.0, 400.0, 21)
    U, V = np.meshgrid(kpe, kde, indexing="ij")
    alpha = verified_abscissa(exo_plane(*g, tb, te).model(U, V), 14)
    ref = combination_design(*g, tb, te, (kpe, kde, alpha), settings=settings,
                             constants=BodyConstants(), modes=14)  # fmt: skip
    rec = combination_design_system(
        _paper(g, tb, te), (kpe, kde, alpha), settings=settings, nodes=14
    )
    assert rec.kind == ref.kind and rec.verified == ref.verified
    for name in ("Kpe_opt", "Kde_opt", "alpha_opt", "tau_e_upper", "tau_b_upper",
                 "gain_lower", "gain_upper"):  # fmt: skip
        a, b = getattr(rec, name), getattr(ref, name)
        assert (np.isnan(a) and np.isnan(b)) or abs(a - b) <= 1e-8 * (1 + abs(b))


def test_closed_form_triple_roots_of_a_system_are_triple_roots():
    # mpmath: det Δ, Δ', Δ'' vanish at σ (relative to Δ''') at the candidate gains
    mpmath.mp.dps = 30
    sp = system_plane(_pendulum(tau_e=0.1))
    found = triple_roots(sp, -8.0, 2.0)
    assert len(found) >= 1
    for c in found:
        at = sp.model(c.Kpe, c.Kde)
        sigma = mpmath.mpf(c.sigma)
        d = [
            abs(complex(mpmath.diff(lambda z, at=at: _mp_det(at, z), sigma, n)))
            for n in range(4)
        ]
        assert max(d[:3]) <= 1e-12 * d[3], (c, d)


def test_a_pole_of_F_is_not_taken_for_a_multiple_root():
    # activation with tau_a = 0.5 s: q1 has a zero at -1/tau_a = -2 1/s, where G''
    # changes sign through infinity; the sign change is found and refused
    sp = system_plane(_activation(tau_a=0.5))
    changes = scan_roots(lambda x: sp.G(x, 2)[2].real, -8.0, 2.0, 600)
    assert any(abs(s + 2.0) < 1e-9 for s in changes)
    assert all(abs(c.sigma + 2.0) > 1e-6 for c in triple_roots(sp, -8.0, 2.0))
