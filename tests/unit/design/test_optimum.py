"""Optimal gains against an independent slow global search.

The reference: a dense grid over the bounding box of the exact stable polygon
(:func:`delaystab.geometry.regions.exoskeleton_region` in the same window), the
spectral abscissa from the reference Galerkin path (``method="eig"``), then
polishing of the best grid points by Nelder–Mead (scipy) on that abscissa. The
reported optimum may never be worse than it by more than 1e-4 1/s, never better
than the truth at the reported gains, and its multiple-root equations hold to
1e-10.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from delaystab.design.multiple import ActiveSet, edge_double_roots, triple_roots
from delaystab.design.optimum import optimal_gains, pattern_search, pattern_searches
from delaystab.design.structure import exo_plane
from delaystab.geometry.outline import padded_window
from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.models import assisted_model
from delaystab.model.paper import REFLEX_POINTS, TAU_B_RANGE, TAU_E_RANGE
from delaystab.spectrum.rightmost import rightmost
from delaystab.spectrum.rootcount import count_roots_right_of
from delaystab.workflow.schema import default

from .reference import cluster_truth

#: the design command's defaults (the schema's)
KW = {"modes": 14, **{k: default(f"design.{k}") for k in ("grid", "rounds", "starts")}}


def _alpha_eig(g, tb, te, kpe, kde) -> np.ndarray:
    return np.asarray(
        rightmost(assisted_model(*g, tb, kpe, kde, te), method="eig").spectral_abscissa
    )


def slow_optimum(g, tb, te, window, n=101, polish=4):
    """Dense eig grid over the stable polygon's bounding box, then Nelder–Mead."""
    r = exoskeleton_region(*g, tb, te, window=window)
    box = r.frame if r.empty else r.bbox
    x0, x1, y0, y1 = padded_window(box, nonnegative=window == "first-quadrant")
    u, v = np.linspace(x0, x1, n), np.linspace(y0, y1, n)
    U, V = np.meshgrid(u, v, indexing="ij")
    a = _alpha_eig(g, tb, te, U, V)
    lo = 0.0 if window == "first-quadrant" else -np.inf

    def f(p):
        if p[0] < lo or p[1] < lo:
            return 1e9
        return float(_alpha_eig(g, tb, te, p[0], p[1]))

    best = float(a.min())
    for k in np.argsort(a, axis=None)[:polish]:
        i, j = np.unravel_index(k, a.shape)
        res = minimize(
            f,
            [U[i, j], V[i, j]],
            method="Nelder-Mead",
            options={
                "xatol": 1e-9,
                "fatol": 1e-12,
                "maxfev": 400,
                "initial_simplex": [
                    [U[i, j], V[i, j]],
                    [U[i, j] + (x1 - x0) / n, V[i, j]],
                    [U[i, j], V[i, j] + (y1 - y0) / n],
                ],
            },
        )
        best = min(best, float(res.fun))
    return best


def _truth(o, g, tb, te) -> float:
    """α at the reported gains: the reference Galerkin path, or at a multiple
    root (where it sees the cluster only to ~1e-4) the extended-precision one."""
    eig = float(_alpha_eig(g, tb, te, o.Kpe, o.Kde))
    multiple = np.isfinite(o.equations_residual)
    if multiple and o.spectral_abscissa < eig < o.spectral_abscissa + 1e-3:
        return cluster_truth(*g, tb, te, o.Kpe, o.Kde, o.spectral_abscissa)
    return eig


def _check(o, g, tb, te, window):
    # never better than the truth at the reported gains
    assert o.spectral_abscissa >= _truth(o, g, tb, te) - 1e-9
    if window == "first-quadrant":
        assert o.Kpe >= 0 and o.Kde >= 0
    if np.isfinite(o.equations_residual):
        assert o.equations_residual <= 1e-10
    if o.verified:
        dde = assisted_model(*g, tb, o.Kpe, o.Kde, te)
        assert count_roots_right_of(dde.shifted(o.spectral_abscissa + 1e-6)) == 0
    else:
        assert o.verification.reason


def test_p1_first_quadrant_and_plane():
    """The issue's example: at P1 the plane optimum is the triple real root of
    the trap (K_pe, K_de) ≈ (42.162, -159.297), α = -1.40849; the first-quadrant
    one is a real root tied with a pair on the edge K_de = 0."""
    g, tb, te = REFLEX_POINTS["P1"], 0.2, 0.1
    fq = optimal_gains(*g, tb, te, window="first-quadrant", **KW)
    _check(fq, g, tb, te, "first-quadrant")
    assert fq.kind == "real root + complex pair, edge K_de = 0" and fq.verified
    assert fq.Kde == 0.0
    pl = optimal_gains(*g, tb, te, window="plane", **KW)
    _check(pl, g, tb, te, "plane")
    assert pl.spectral_abscissa < fq.spectral_abscissa
    assert pl.spectral_abscissa == pytest.approx(-1.40849, abs=2e-4)
    assert abs(pl.Kpe - 42.162) < 0.05 and abs(pl.Kde + 159.297) < 0.05
    for o, w in ((fq, "first-quadrant"), (pl, "plane")):
        assert o.spectral_abscissa <= slow_optimum(g, tb, te, w, n=61, polish=2) + 1e-4


def test_triple_and_edge_candidates_solve_their_equations():
    plane = exo_plane(*REFLEX_POINTS["P0"], 0.2, 0.1)
    triples = triple_roots(plane, -8.0, 2.0)
    assert any(abs(c.sigma + 2.2) < 1e-3 for c in triples)  # the one near P0
    for c in [*triples, *edge_double_roots(plane, -8.0, 2.0)]:
        assert c.residual <= 1e-10
        order = 3 if c.kind.startswith("triple") else 2
        d = plane.derivatives(c.Kpe, c.Kde, c.sigma, order - 1)
        assert np.all(np.abs(d) <= 1e-10)
    assert ActiveSet(3, ()).square and ActiveSet(1, (1,), ("Kde",)).square
    assert not ActiveSet(1, (1,)).square


def test_pattern_search_finds_a_kink():
    def f(u, v):
        return np.maximum(np.abs(u - 1.0), 2 * np.abs(v + 0.5))

    x, fx = pattern_search(
        f, (3.0, 2.0), 5.0, (0.5, 0.5), (-9, -9), (9, 9), points=5, rounds=200
    )
    assert fx < 1e-8 and np.allclose(x, (1.0, -0.5), atol=1e-8)


def test_excluded_points_change_no_search_and_a_false_test_is_ignored():
    # the same searches with a cheap exact test "f > t", with a test that is
    # wrong around one minimum (it also excludes that search's centre), and
    # without: same ends, fewer evaluations
    def f(u, v):
        return np.minimum(
            np.maximum(np.abs(u - 1.0), 2 * np.abs(v + 0.5)),
            0.3 + np.hypot(u + 4.0, v - 3.0),
        )

    calls = []

    def counted(u, v):
        calls.append(np.size(u))
        return f(u, v)

    def exact(u, v, t):
        return f(u, v) > t + 1e-12

    def wrong(u, v, t):  # claims everything near (-4, 3) is worse
        return exact(u, v, t) | (np.hypot(u + 4.0, v - 3.0) < 2.0)

    starts = [(3.0, 2.0), (-3.0, 2.5), (0.0, -1.0)]
    args = (starts, [f(*x) for x in starts], (0.5, 0.5), (-9, -9), (9, 9))
    kw = {"points": 5, "rounds": 60}
    want = pattern_searches(counted, *args, **kw)
    n_all = sum(calls)
    for test in (exact, wrong):
        calls.clear()
        got = pattern_searches(counted, *args, **kw, worse=test)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])
        assert sum(calls) < n_all
    np.testing.assert_allclose(want[0][1], (-4.0, 3.0), atol=1e-6)


def _reference_search(f, x, fx, h, lower, upper, points, rounds):
    """The rule of :func:`pattern_search`, plainly: one start, every stencil
    point evaluated (its centre included), one call of ``f`` per point. Returns
    the end, its value and the number of rounds."""
    x, h = np.array(x, float), np.array(h, float)
    offs = np.linspace(-1.0, 1.0, points)
    n = 0
    while n < rounds:
        n += 1
        best, arg = np.inf, None
        for i, du in enumerate(offs):
            for j, dv in enumerate(offs):
                p = np.clip(x + np.array([du * h[0], dv * h[1]]), lower, upper)
                v = float(f(p[:1], p[1:])[0])
                if v < best:
                    best, arg = v, (i, j, p)
        i, j, p = arg
        if best < fx:
            x, fx = p, best
            if not (i in (0, points - 1) or j in (0, points - 1)):
                h = h / 3.0
        else:
            h = h / 3.0
        if np.all(h <= 1e-5 * (1.0 + np.abs(x))):
            break
    return x, fx, n


def test_lockstep_searches_follow_the_plain_rule_and_skip_known_centres():
    """Several searches in lockstep end exactly where the plain rule ends each
    alone, although a search's centre, whose value it knows, is evaluated only
    in its first round (its start's value may come from elsewhere)."""

    def f(u, v):
        return np.minimum(
            np.maximum(np.abs(u - 1.0), 2 * np.abs(v + 0.5)),
            0.3 + np.hypot(u + 4.0, v - 3.0),
        )

    sizes = []

    def counted(u, v):
        sizes.append(np.size(u))
        return f(u, v)

    starts = [(3.0, 2.0), (-3.0, 2.5), (0.0, -1.0)]
    f0s = [f(*x) + 0.01 for x in starts]  # e.g. a coarser map's values
    got = pattern_searches(
        counted, starts, f0s, (0.5, 0.5), (-9, -9), (9, 9), points=5, rounds=60
    )
    rounds = []
    for k, x0 in enumerate(starts):
        want = _reference_search(f, x0, f0s[k], (0.5, 0.5), (-9, -9), (9, 9), 5, 60)
        np.testing.assert_array_equal(got[0][k], want[0])
        assert got[1][k] == want[1]
        rounds.append(want[2])
    # 25 points a round, less every round's centre but the first
    total, skipped = 25 * sum(rounds), sum(rounds) - len(rounds)
    assert sum(sizes) == total - skipped


def _cases(n, seed):
    rng = np.random.default_rng(seed)
    names = sorted(REFLEX_POINTS)
    for k in range(n):
        kpb, kdb = REFLEX_POINTS[names[k % 4]]
        g = (kpb * rng.uniform(0.9, 1.1), kdb * rng.uniform(0.9, 1.1))
        yield g, rng.uniform(*TAU_B_RANGE), rng.uniform(*TAU_E_RANGE)


@pytest.mark.slow
@pytest.mark.parametrize("window", ["first-quadrant", "plane"])
def test_random_optima_never_worse_than_a_slow_global_search(window):
    worst = -np.inf
    for g, tb, te in _cases(20, 20231102):
        o = optimal_gains(*g, tb, te, window=window, **KW)
        _check(o, g, tb, te, window)
        ref = slow_optimum(g, tb, te, window)
        worst = max(worst, o.spectral_abscissa - ref)
        assert o.spectral_abscissa <= ref + 1e-4, (g, tb, te, o, ref)
    print(f"{window}: worst reported - slow search = {worst:.3g} 1/s")
