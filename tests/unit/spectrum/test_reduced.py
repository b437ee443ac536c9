"""The fast rightmost-root engine against the reference path (eigenvalues of L).

Both paths must give the same spectral abscissa to 1e-8, the same root (up to
conjugation) wherever the rightmost root is unique, and the same ``flagged``.
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import (
    BodyConstants,
    assisted_model,
    pendulum_pda,
    reflex_model,
)
from delaystab.model.paper import (
    REFLEX_POINTS,
    TABLE1_KAB,
    TABLE1_MODES,
    TABLE1_SECTION_IIB,
    TABLE1_TAU,
    TAU_B_RANGE,
    TAU_E_RANGE,
)
from delaystab.spectrum import reduced as fastroots
from delaystab.spectrum.characteristic import (
    FLOOR_ULPS,
    characteristic,
    characteristic_derivative,
    newton_polish,
    newton_polish_flat,
    term_scale,
)
from delaystab.spectrum.galerkin import galerkin_eigenvalues, galerkin_operator
from delaystab.spectrum.reduced import (
    reduced_eigenvalues,
    reduced_operator,
    rightmost_reduced,
)
from delaystab.spectrum.rightmost import missed_roots, rightmost
from delaystab.spectrum.rootcount import count_roots_right_of

J = BodyConstants().inertia
TOL = 1e-8


def _same_root(a: np.ndarray, b: np.ndarray, atol: float = TOL) -> np.ndarray:
    return (np.abs(a - b) <= atol) | (np.abs(a - np.conj(b)) <= atol)


def _assert_same(fast, ref, *, tie_gap: float = 1e-6) -> None:
    """Same spectral abscissa and flag; same root unless two roots tie."""
    np.testing.assert_allclose(
        fast.spectral_abscissa, ref.spectral_abscissa, rtol=0, atol=TOL
    )
    np.testing.assert_array_equal(fast.flagged, ref.flagged)
    same = _same_root(fast.root, ref.root)
    # where they differ, the two roots must tie for rightmost
    tie = np.abs(fast.root.real - ref.root.real) <= tie_gap
    assert np.all(same | tie)


def _hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a point of one set to the other set (per row)."""
    d = np.abs(a[..., :, None] - b[..., None, :])
    return float(max(d.min(axis=-1).max(), d.min(axis=-2).max()))


# --------------------------------------------------------------- the identity
@pytest.mark.parametrize("modes", [2, 3, 5, 9, 14, 20])
@pytest.mark.parametrize("delays", [(0.2,), (0.2, 0.1), (0.07, 0.25, 0.13)])
def test_reduced_spectrum_is_the_galerkin_spectrum(modes, delays):
    rng = np.random.default_rng(modes * 100 + len(delays))
    k = len(delays)
    dde = LinearDDE(
        rng.uniform(-10, 10, 50),
        rng.uniform(-2, 2, 50),
        delays,
        P=rng.uniform(-30, 60, (50, k)),
        D=rng.uniform(-5, 10, (50, k)),
        A=rng.uniform(-0.9, 0.9, (50, k)) / k,
    )
    full = galerkin_eigenvalues(dde, modes)
    fast = reduced_eigenvalues(dde, modes)
    assert fast.shape == full.shape == (50, 2 * modes)
    scale = 1.0 + np.abs(full).max(axis=-1, keepdims=True)
    for i in range(50):
        assert _hausdorff(fast[i], full[i]) <= 1e-7 * scale[i, 0]
    # sorted by decreasing real part, like the reference
    assert np.all(np.diff(fast.real, axis=-1) <= 0)


def test_shared_eigenvalues_are_eigenvalues_of_every_L():
    red = reduced_operator((0.2, 0.1), 14)
    dde = assisted_model(2.13, 0.69, 0.2, [0.0, 500.0, 1500.0], [0.0, 50.0, 300.0], 0.1)
    L = galerkin_operator(dde.delays, 14).assemble(dde)
    for mu in red.fixed:
        smin = np.linalg.svd(L - mu * np.eye(28), compute_uv=False)[..., -1]
        assert np.all(smin <= 1e-9 * np.linalg.norm(L, 2, axis=(-2, -1)))


def test_reduced_matrix_shape_and_structure():
    red = reduced_operator((0.2, 0.1), 14)
    assert red.size == 15 and red.fixed.shape == (13,)
    dde = assisted_model(2.13, 0.69, 0.2, np.zeros((2, 3)), 1.0, 0.1)
    T = red.assemble(dde)
    assert T.shape == (2, 3, 15, 15)
    np.testing.assert_array_equal(
        T[..., 0, :], np.broadcast_to(np.eye(15)[1], (2, 3, 15))
    )
    np.testing.assert_array_equal(
        T[..., 2:, 2:], np.broadcast_to(red.Bt, (2, 3, 13, 13))
    )
    with pytest.raises(ValueError, match="delays"):
        red.assemble(reflex_model(2.13, 0.69, 0.2))


# ------------------------------------------------------------- random points
def _random_batches(seed: int, n_delays: int, per: int):
    """Seeded points across the paper's delay and gain ranges.

    τ_b, τ_e uniform in the Fig. 7 ranges; reflex gains around P0..P3; exoskeleton
    gains in the first quadrant up to the region's size (NOTES.md).
    """
    rng = np.random.default_rng(seed)
    for _ in range(n_delays):
        tb = rng.uniform(*TAU_B_RANGE)
        te = rng.uniform(*TAU_E_RANGE)
        kpb = rng.uniform(1.0, 4.0, per)
        kdb = rng.uniform(0.2, 1.8, per)
        kpe = rng.uniform(0.0, 0.6 * J / te**2, per)
        kde = rng.uniform(0.0, np.pi / 2 * J / te, per)
        yield assisted_model(kpb, kdb, tb, kpe, kde, te)


@pytest.fixture(scope="module")
def random_results():
    out = []
    for dde in _random_batches(20230907, 100, 100):
        out.append((dde, rightmost(dde, method="eig"), rightmost(dde, method="fast")))
    return out


def test_random_points_match_reference(random_results):
    n = sum(dde.size for dde, _, _ in random_results)
    assert n >= 10_000
    worst = 0.0
    for _dde, ref, fast in random_results:
        _assert_same(fast, ref)
        worst = max(worst, float(np.max(np.abs(fast.root - ref.root))))
        np.testing.assert_allclose(fast.residual, ref.residual, rtol=0, atol=1e-10)
        np.testing.assert_allclose(
            fast.galerkin,
            ref.galerkin,
            rtol=1e-6,
            atol=1e-8 * (1 + np.abs(ref.root)).max(),
        )
    # no tie among random points: the roots themselves agree
    assert worst <= TOL


def test_random_points_cover_both_stabilities_and_flags(random_results):
    stable = np.concatenate([r.stable for _, r, _ in random_results])
    flagged = np.concatenate([f.flagged for _, _, f in random_results])
    assert 0.1 < stable.mean() < 0.9
    # spurious top Galerkin eigenvalues occur in this range and are reproduced
    assert flagged.sum() >= 5


def test_random_points_rightmost_is_truly_rightmost(random_results):
    """Argument principle on the exact Δ: no root right of the reported one."""
    rng = np.random.default_rng(7)
    for dde, _, fast in random_results[::10]:
        for i in rng.choice(dde.size, 8, replace=False):
            sa = float(fast.spectral_abscissa[i])
            assert count_roots_right_of(dde[i], sa + 1e-7) == 0
            # and the reported root is one: a pair (or a real root) just left of it
            n = count_roots_right_of(dde[i], sa - 1e-7)
            assert n == (1 if abs(fast.root[i].imag) < 1e-9 else 2) or n >= 2


@pytest.mark.slow
def test_many_more_random_points_match_reference():
    for dde in _random_batches(99, 100, 500):
        _assert_same(rightmost(dde, method="fast"), rightmost(dde, method="eig"))


def test_random_points_k_and_candidates_and_no_polish():
    for dde in _random_batches(5, 5, 200):
        for kw in ({"k": 3}, {"candidates": 2}, {"candidates": 8}, {"rtol": 1e-4}):
            ref = rightmost(dde, method="eig", **kw)
            fast = rightmost(dde, method="fast", **kw)
            _assert_same(fast, ref)
            assert fast.roots.shape == ref.roots.shape
            ok = np.isfinite(ref.roots)
            np.testing.assert_array_equal(ok, np.isfinite(fast.roots))
            assert np.all(_same_root(fast.roots[ok], ref.roots[ok]))
        ref = rightmost(dde, method="eig", polish=False, k=2)
        fast = rightmost(dde, method="fast", polish=False, k=2)
        np.testing.assert_allclose(fast.root, ref.root, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(fast.galerkin, ref.galerkin, rtol=1e-9, atol=1e-9)
        assert np.all(np.isnan(fast.residual)) and not fast.flagged.any()


# ----------------------------------------------------------------- hard cases
def _bisect(pred, lo: float, hi: float, steps: int = 60) -> float:
    """A point where the boolean ``pred`` changes between ``lo`` and ``hi``."""
    plo = pred(lo)
    assert pred(hi) != plo
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if pred(mid) == plo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _p0(kpe, kde):
    return assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1)


def test_p0_unassisted_near_tie():
    """At P0 a real root and a complex pair nearly tie for rightmost (gap 0.007)."""
    for dde in (reflex_model(2.13, 0.69, 0.2), _p0(0.0, 0.0)):
        ref = rightmost(dde, method="eig", k=2)
        fast = rightmost(dde, method="fast", k=2)
        _assert_same(fast, ref, tie_gap=0)
        np.testing.assert_allclose(
            ref.roots.real, [-2.1764944349948, -2.1838656], atol=1e-6
        )
        assert abs(fast.root.imag) > 1.0  # the pair, not the real root


def test_branch_crossing_real_root_and_complex_pair():
    """Along K_de = 30 the rightmost root switches from a real root to a pair."""
    kde = 30.0

    def is_real(kpe: float) -> bool:
        return bool(rightmost(_p0(kpe, kde), method="eig").frequency < 1e-6)

    kx = _bisect(is_real, 55.0, 70.0)
    ref2 = rightmost(_p0(kx, kde), method="eig", k=2)
    # a genuine tie: a real root and a pair (|Im| ≈ 2.8) with equal real parts
    assert abs(ref2.roots[0].real - ref2.roots[1].real) < 1e-10
    assert sorted(abs(ref2.roots.imag).round(1)) == [0.0, 2.8]
    for d in (0.0, 1e-9, -1e-9, 1e-4, -1e-4, 1e-2, -1e-2, 1.0, -1.0):
        dde = _p0(kx + d, kde)
        ref, fast = rightmost(dde, method="eig"), rightmost(dde, method="fast")
        _assert_same(fast, ref, tie_gap=1e-8 if abs(d) < 1e-6 else 0)
        if abs(d) < 1e-6:  # a tie: either root, but an exact root of the two
            assert np.any(_same_root(fast.root, ref2.roots))
    # both sides, vectorized (a whole grid line through the crossing)
    kpe = kx + np.linspace(-5, 5, 1001)
    _assert_same(
        rightmost(_p0(kpe, kde), method="fast"),
        rightmost(_p0(kpe, kde), method="eig"),
        tie_gap=1e-8,
    )


def _double_root_gains(lam0: float, kpb=2.13, kdb=0.69, tb=0.2, te=0.1):
    """Exoskeleton gains (N·m units) that make λ0 a double real root of eq. 27.

    Δ(λ0) = Δ'(λ0) = 0 is linear in (K_pe, K_de)/J.
    """
    c = BodyConstants()
    a = c.torque_scale / c.inertia * kpb
    b = c.torque_scale / c.inertia * kdb
    F = (-(lam0**2) + c.E - (a + b * lam0) * np.exp(-lam0 * tb)) * np.exp(lam0 * te)
    G = (-2 * lam0 - (b - tb * (a + b * lam0)) * np.exp(-lam0 * tb)) * np.exp(lam0 * te)
    q = te * F + G
    p = F - q * lam0
    return p * c.inertia, q * c.inertia


@pytest.mark.parametrize("lam0", [-1.8, -1.0, -0.4, 0.0, 0.6])
def test_real_complex_transition(lam0):
    """A real pair merging into a complex pair at the rightmost root.

    Off the transition (a pair split by more than ~1e-6) both paths agree to 1e-8.
    At the exact double root the root itself is ill-conditioned: Newton stops once
    |Δ| ≤ FLOOR_ULPS·ε·scale, which near a double root is anywhere within
    d = √(2·FLOOR_ULPS·ε·scale/|Δ''|) of λ0 (~1e-6; where inside depends on the
    rounding of the BLAS build), so there both are checked against λ0 at d.
    """
    kpe, kde = _double_root_gains(lam0)
    dde = _p0(kpe, kde)
    lam = np.asarray(lam0 + 0j)
    h = 1e-4
    d2 = abs(
        complex(characteristic_derivative(dde, lam + h))
        - complex(characteristic_derivative(dde, lam - h))
    ) / (2 * h)
    d = np.sqrt(2 * FLOOR_ULPS * np.finfo(float).eps * float(term_scale(dde, lam)) / d2)
    assert 1e-8 < d < 3e-6
    ref, fast = rightmost(dde, method="eig"), rightmost(dde, method="fast")
    assert abs(ref.spectral_abscissa - lam0) < d
    assert abs(fast.spectral_abscissa - lam0) < d
    # both sides of the transition (a real pair on one, a complex pair on the other)
    rel = np.array([-1e-2, -1e-4, -1e-6, -1e-8, 1e-8, 1e-6, 1e-4, 1e-2])
    line = _p0(kpe * (1 + rel), kde)
    ref, fast = rightmost(line, method="eig"), rightmost(line, method="fast")
    _assert_same(fast, ref, tie_gap=0)
    assert np.any(fast.frequency < 1e-9) and np.any(fast.frequency > 1e-6)
    assert not fast.flagged.any()
    for i in range(line.size):  # the other root of the close pair is not missed
        assert count_roots_right_of(line[i], fast.spectral_abscissa[i] + 1e-6) == 0


def test_newton_converges_at_a_close_pair_of_roots():
    """Regression: steps that are rounding noise (Δ' small) used to stay above the
    step tolerance, so a close pair's right root was 'not converged' and missed."""
    kpe, kde = _double_root_gains(-1.0)
    dde = _p0(kpe * (1 + 1e-8), kde)  # two real roots 3.3e-4 apart
    start = np.array([-0.9998347214, -1.0001652868])
    for polish in (newton_polish, newton_polish_flat):
        pr = polish(_p0(np.full(2, kpe * (1 + 1e-8)), kde), start)
        assert pr.converged.all()
        np.testing.assert_allclose(
            pr.root.real, [-0.999834722, -1.000165286], atol=1e-8
        )
    assert abs(rightmost(dde, method="eig").spectral_abscissa + 0.999834722) < 1e-8


def test_triple_root_is_ill_conditioned_for_both_paths():
    """Near P0 a real root and the pair merge into a triple root at λ = -2.2.

    There the root is only determined to (ε·scale/|Δ'''|)^(1/3), about 1e-4: the
    paths need not agree to 1e-8 (nor does either with the exact -2.2), only
    within that conditioning.
    """
    dde = _p0(*_double_root_gains(-2.2))
    for method in ("eig", "fast"):
        assert abs(rightmost(dde, method=method).spectral_abscissa + 2.2) < 1e-3


@pytest.mark.parametrize("kde", [0.0, 100.0, 250.0])
def test_points_next_to_the_stability_boundary(kde):
    def stable(kpe: float) -> bool:
        return bool(rightmost(_p0(kpe, kde), method="eig").stable)

    kb = _bisect(stable, 100.0, 1500.0)
    d = np.array([0.0, -1e-9, 1e-9, -1e-6, 1e-6, -1e-3, 1e-3, -1.0, 1.0])
    line = _p0(kb + d, kde)
    ref, fast = rightmost(line, method="eig"), rightmost(line, method="fast")
    _assert_same(fast, ref, tie_gap=0)
    assert abs(ref.spectral_abscissa[0]) < 1e-9
    far = np.abs(d) >= 1e-6
    np.testing.assert_array_equal(fast.stable[far], ref.stable[far])
    assert fast.stable[far].any() and not fast.stable[far].all()


@pytest.mark.parametrize("name", sorted(REFLEX_POINTS))
def test_reflex_points_and_their_charts(name):
    kpb, kdb = REFLEX_POINTS[name]
    kpe, kde = np.meshgrid(
        np.linspace(0, 1500, 31), np.linspace(0, 300, 31), indexing="ij"
    )
    dde = assisted_model(kpb, kdb, 0.2, kpe, kde, 0.1)
    _assert_same(rightmost(dde, method="fast"), rightmost(dde, method="eig"))
    one = reflex_model(kpb, kdb, 0.2)
    _assert_same(rightmost(one, method="fast"), rightmost(one, method="eig"))


def test_merged_and_undelayed_exoskeleton():
    for te in (0.0, 0.2):
        dde = assisted_model(3.5, 1.6, 0.2, np.linspace(0, 800, 50), 40.0, te)
        _assert_same(rightmost(dde, method="fast"), rightmost(dde, method="eig"))


# --------------------------------------------------------- neutral equations
@pytest.mark.parametrize("modes", [*TABLE1_MODES, 14])
def test_table1_pendulum_neutral(modes):
    gains = np.array(list(TABLE1_SECTION_IIB))
    dde = pendulum_pda(gains[:, 0], gains[:, 1], TABLE1_KAB, TABLE1_TAU)
    for polish in (False, True):
        ref = rightmost(dde, modes, method="eig", polish=polish)
        fast = rightmost(dde, modes, method="fast", polish=polish)
        np.testing.assert_allclose(fast.galerkin, ref.galerkin, rtol=1e-10)
        _assert_same(fast, ref, tie_gap=0)


def test_random_neutral_equations_with_three_delays():
    rng = np.random.default_rng(3)
    m = 500
    dde = LinearDDE(
        rng.uniform(-5, 15, m),
        rng.uniform(-1, 1, m),
        (0.08, 0.21, 0.15),
        P=rng.uniform(0, 40, (m, 3)),
        D=rng.uniform(0, 8, (m, 3)),
        A=rng.uniform(-0.3, 0.3, (m, 3)),
    )
    ref, fast = rightmost(dde, method="eig"), rightmost(dde, method="fast")
    _assert_same(fast, ref)
    np.testing.assert_array_equal(fast.essential, ref.essential)


# ------------------------------------------------------------- API, memory
def test_shapes_scalar_grid_and_empty():
    one = rightmost(_p0(500.0, 50.0), method="fast")
    assert one.root.shape == () and one.galerkin.shape == (1,)
    grid = rightmost(_p0(np.zeros((3, 4)), np.ones((3, 4))), method="fast", k=2)
    assert grid.root.shape == (3, 4) and grid.roots.shape == (3, 4, 2)
    empty = rightmost(_p0(np.zeros(0), 0.0), method="fast")
    assert empty.root.shape == (0,) and empty.spectral_abscissa.shape == (0,)


def test_method_keyword():
    dde = _p0(500.0, 50.0)
    assert rightmost(dde).root == rightmost(dde, method="fast").root
    with pytest.raises(ValueError, match="method"):
        rightmost(dde, method="dense")
    with pytest.raises(ValueError, match="k must"):
        rightmost_reduced(dde, k=0)


def test_the_old_name_of_the_reduced_engine_warns_and_runs_it():
    kpe, kde = np.meshgrid(np.linspace(0, 1500, 5), np.linspace(0, 300, 4))
    dde = _p0(kpe, kde)
    with pytest.warns(DeprecationWarning, match="rightmost_reduced"):
        old = fastroots.rightmost_fast(dde, candidates=6)
    new = rightmost_reduced(dde, candidates=6)
    np.testing.assert_array_equal(old.root, new.root)
    np.testing.assert_array_equal(old.flagged, new.flagged)


def test_memory_is_bounded_by_the_chunk(monkeypatch):
    """Eigenvalue calls never see more than CHUNK matrices; results do not depend
    on the chunking."""
    kpe, kde = np.meshgrid(np.linspace(0, 1500, 40), np.linspace(0, 300, 30))
    dde = _p0(kpe, kde)
    whole = rightmost_reduced(dde)
    sizes = []
    eigenvalues = fastroots.hessenberg_eigenvalues

    def spy(first, *args):
        sizes.append(first.shape[0])
        return eigenvalues(first, *args)

    monkeypatch.setattr(fastroots, "CHUNK", 97)
    monkeypatch.setattr(fastroots, "hessenberg_eigenvalues", spy)
    chunked = rightmost_reduced(dde)
    assert max(sizes) <= 97 and sum(sizes) == dde.size
    np.testing.assert_allclose(chunked.root, whole.root, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(chunked.flagged, whole.flagged)


def test_newton_polish_flat_equals_newton_polish():
    rng = np.random.default_rng(11)
    dde = _p0(rng.uniform(0, 1500, 300), rng.uniform(0, 300, 300))
    lam0 = rng.uniform(-5, 2, 300) + 1j * rng.uniform(-20, 20, 300)
    lam0[:5] = np.nan  # failures are kept as failures
    a = newton_polish(dde, lam0)
    b = newton_polish_flat(dde, lam0)
    np.testing.assert_array_equal(a.converged, b.converged)
    ok = np.isfinite(a.root)
    np.testing.assert_array_equal(ok, np.isfinite(b.root))
    np.testing.assert_allclose(b.root[ok], a.root[ok], rtol=0, atol=1e-12)
    assert b.iterations <= a.iterations
    with pytest.raises(ValueError, match="1-D"):
        newton_polish_flat(dde, lam0[:, None])


# ------------------------------------------------------ chart, CLI and bench
def test_chart_uses_the_fast_path_and_equals_the_reference(tmp_path):
    from delaystab.study.charts import exoskeleton_chart

    kpe, kde = np.linspace(0, 1500, 21), np.linspace(0, 300, 17)
    fast = exoskeleton_chart(2.13, 0.69, 0.2, 0.1, kpe, kde)
    ref = exoskeleton_chart(2.13, 0.69, 0.2, 0.1, kpe, kde, method="eig")
    assert fast.attrs["rightmost_method"] == "fast"
    assert ref.attrs["rightmost_method"] == "eig"
    np.testing.assert_allclose(
        fast.spectral_abscissa, ref.spectral_abscissa, rtol=0, atol=TOL
    )
    np.testing.assert_array_equal(fast.flagged, ref.flagged)


def test_cli_chart_method_and_bench(tmp_path, capsys):
    import json

    from delaystab.cli import main

    out = tmp_path / "c.nc"
    args = ["chart", "--tau-b", "0.2", "--kpb", "2.13", "--kdb", "0.69"]
    args += ["--tau-e", "0.1", "--kpe", "0:1500:5", "--kde", "0:300:4"]
    assert main([*args, "--out", str(out), "--method", "eig", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["points"] == 20
    with pytest.raises(SystemExit) as exc:
        main([*args, "--out", str(out), "--method", "dense"])
    assert exc.value.code == 2
    assert "--method" in capsys.readouterr().err
    bench = ["bench", "--grid", "12", "--loop-points", "20", "--skip-tau-e-max"]
    assert main([*bench, "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    for key in (
        "reference_points_per_s",
        "fast_points_per_s",
        "speedup_fast_over_reference",
        "speedup_fast_over_eigvals_only",
        "worst_abs_error_spectral_abscissa",
    ):
        assert key in rep
    assert rep["threads"] == 1 and rep["grid_points"] == 144
    assert rep["worst_abs_error_spectral_abscissa"] <= TOL
    assert rep["points_root_differs"] == rep["points_flagged_differs"] == 0


# ------------------------------------------------------------- root clusters
def _assisted_G(lam, kpb, kdb, tb, te):
    """J·Δ with the exoskeleton term removed, times e^(λτ_e): Δ = 0 on the real
    axis exactly where K_pe + K_de λ = G(λ) (in extended precision)."""
    c = BodyConstants()
    lam = np.asarray(lam, np.longdouble)
    a = np.longdouble(c.torque_scale) / np.longdouble(c.inertia)
    E = np.longdouble(c.mass * c.gravity * c.length) / np.longdouble(c.inertia)
    rest = -(lam**2) + E - a * (kpb + kdb * lam) * np.exp(-lam * np.longdouble(tb))
    return np.longdouble(c.inertia) * rest * np.exp(lam * np.longdouble(te))


def _secant_gains(r1, r3, kpb=1.8, kdb=1.0, tb=0.2, te=0.1):
    """Gains whose line K_pe + K_de λ meets G at λ = r1 and λ = r3 (real roots)."""
    g1, g3 = _assisted_G(r1, kpb, kdb, tb, te), _assisted_G(r3, kpb, kdb, tb, te)
    kde = (g3 - g1) / (np.longdouble(r3) - np.longdouble(r1))
    return float(g1 - kde * np.longdouble(r1)), float(kde)


def _real_roots(kpe, kde, lo, hi, kpb=1.8, kdb=1.0, tb=0.2, te=0.1, n=20001):
    """Every real root of Δ in [lo, hi], bisected in extended precision: the
    independent reference (no Galerkin matrix, no Newton)."""

    def h(x):
        return _assisted_G(x, kpb, kdb, tb, te) - (
            np.longdouble(kpe) + np.longdouble(kde) * np.asarray(x, np.longdouble)
        )

    x = np.linspace(np.longdouble(lo), np.longdouble(hi), n)
    v = h(x) >= 0
    out = []
    for i in np.flatnonzero(v[1:] != v[:-1]):
        a, b = x[i], x[i + 1]
        for _ in range(80):
            m = (a + b) / 2
            if (h(m) >= 0) == (h(a) >= 0):
                a = m
            else:
                b = m
        out.append(float((a + b) / 2))
    return np.array(out)


def _conditioning(dde, root: float) -> float:
    """How well a simple root is determined in double precision: Δ is evaluated
    to about ε·(size of its terms), so the root to that over |Δ'| (times 20)."""
    lam = np.asarray(root + 0j)
    scale = float(term_scale(dde, lam))
    slope = abs(complex(characteristic_derivative(dde, lam)))
    return max(np.finfo(float).eps * scale / slope, 1e-12)


#: The inflection point of G at P1, τ_b = 0.2 s, τ_e = 0.1 s: a triple real root.
P1_TRIPLE = -1.4084918246799114


def test_p1_triple_cluster_reports_the_rightmost_member():
    """The issue's trap: three real roots within 7.5e-4 of each other at P1.

    The fast engine's Galerkin eigenvalues there are a pair (Im 1e-4) and a real
    one (rounding in the 15 × 15 eigenproblem is amplified to its cube root), which
    Newton polished to the middle and left roots only. The cluster rule finds the
    missing, rightmost one by deflated Newton. The roots are only determined to
    about 3e-8 in double precision here (|Δ'| ~ 1e-7·|Δ'''|), so both paths are
    checked against the extended-precision reference at that level.
    """
    kpe, kde = _secant_gains(-1.408869, -1.408121)
    assert abs(kpe - 42.16224) < 1e-5 and abs(kde + 159.29653) < 1e-5  # the issue's
    exact = _real_roots(kpe, kde, -1.42, -1.40)
    assert exact.size == 3
    np.testing.assert_allclose(exact, [-1.408869, -1.4084857, -1.408121], atol=1e-6)
    dde = assisted_model(1.8, 1.0, 0.2, kpe, kde, 0.1)
    atol = _conditioning(dde, exact.max())
    assert 1e-8 < atol < 1e-6  # ill-conditioned, but far below the gaps (3.6e-4)
    for method in ("fast", "eig"):
        r = rightmost(dde, method=method, k=3)
        assert abs(r.spectral_abscissa - exact.max()) < atol, method
        assert not r.flagged
        # all three members are reported, in order
        np.testing.assert_allclose(np.sort(r.roots.real)[::-1], exact[::-1], atol=1e-7)
    # the argument principle on the exact Δ: three roots right of the cluster's
    # left side, none right of its right side; inside the cluster |Δ| is below
    # its rounding floor on the line and the count says it cannot decide (-1)
    assert count_roots_right_of(dde.shifted(-1.415)) == 3
    assert count_roots_right_of(dde.shifted(-1.400)) == 0
    assert count_roots_right_of(dde.shifted(-1.4083)) == -1


@pytest.mark.parametrize("spread", [3e-4, 1e-3, 1e-2, 5e-2])
def test_three_real_roots_around_the_inflection(spread):
    """Secants across the inflection of G: three real roots, the right one found."""
    kpe, kde = _secant_gains(P1_TRIPLE - spread, P1_TRIPLE + 1.2 * spread)
    exact = _real_roots(kpe, kde, P1_TRIPLE - 3 * spread, P1_TRIPLE + 3 * spread)
    assert exact.size == 3
    dde = assisted_model(1.8, 1.0, 0.2, kpe, kde, 0.1)
    atol = _conditioning(dde, exact.max())
    assert atol < 1e-6
    fast, ref = rightmost(dde, method="fast"), rightmost(dde, method="eig")
    for r in (fast, ref):
        assert abs(r.spectral_abscissa - exact.max()) < atol
        # at the narrowest spread the members are within rounding of each other
        # for some BLAS builds and deflation can miss the middle one: then the
        # point is flagged, and the count must not show a missed root right of it
        # (it is undetermined there: |Δ| is below its rounding on the line)
        assert not r.flagged or (spread < 1e-3 and missed_roots(dde, r) <= 0)
    np.testing.assert_allclose(
        fast.spectral_abscissa, ref.spectral_abscissa, rtol=0, atol=max(atol, TOL)
    )


def test_exact_triple_root_at_p1_within_its_conditioning():
    """At the inflection itself both paths land within (ε·scale/|Δ'''|)^(1/3)."""
    c = BodyConstants()
    g = [float(_assisted_G(P1_TRIPLE + h, 1.8, 1.0, 0.2, 0.1)) for h in (-1e-4, 1e-4)]
    kde = (g[1] - g[0]) / 2e-4
    kpe = float(_assisted_G(P1_TRIPLE, 1.8, 1.0, 0.2, 0.1)) - kde * P1_TRIPLE
    assert c.inertia > 0
    dde = assisted_model(1.8, 1.0, 0.2, kpe, kde, 0.1)
    for method in ("eig", "fast"):
        r = rightmost(dde, method=method)
        assert abs(r.spectral_abscissa - P1_TRIPLE) < 1e-3


@pytest.mark.parametrize("gap", [1e-5, 1e-3, 1e-1])
def test_two_close_real_roots(gap):
    """A secant near a double root: exactly two close real roots, the right one."""
    lam0 = -1.0
    kpe, kde = _secant_gains(lam0 - gap / 2, lam0 + gap / 2, 2.13, 0.69, 0.2, 0.1)
    exact = _real_roots(kpe, kde, lam0 - 0.5, lam0 + 0.5, 2.13, 0.69, 0.2, 0.1)
    dde = _p0(kpe, kde)
    assert exact.size == 2
    atol = max(_conditioning(dde, exact.max()), TOL)
    for method in ("fast", "eig"):
        r = rightmost(dde, method=method)
        assert abs(r.spectral_abscissa - exact.max()) < atol
        assert not r.flagged


def _real_root_and_pair(sigma, kpb=1.8, kdb=1.0, tb=0.2, te=0.1):
    """Gains with a real root σ and a pair σ ± iω (equal real parts) and that ω.

    K_pe + K_de λ = G(λ) at λ = σ and λ = σ + iω: the line gives
    Re G(σ + iω) = G(σ), solved for the smallest ω > 0 by bisection.
    """
    from scipy.optimize import brentq

    c = BodyConstants()
    a = c.torque_scale / c.inertia

    def G(lam):
        rest = -(lam**2) + c.E - a * (kpb + kdb * lam) * np.exp(-lam * tb)
        return c.inertia * rest * np.exp(lam * te)

    w = np.linspace(1e-4, 40, 40001)
    f = G(sigma + 1j * w).real - G(sigma).real
    i = np.flatnonzero(np.sign(f[1:]) != np.sign(f[:-1]))[0]
    om = brentq(lambda x: G(sigma + 1j * x).real - G(sigma).real, w[i], w[i + 1])
    kde = G(sigma + 1j * om).imag / om
    return float(G(sigma).real - kde * sigma), float(kde), om


@pytest.mark.parametrize("sigma", [-1.405, -1.40, -1.3, -1.0, -0.5])
def test_real_root_and_pair_with_equal_real_parts(sigma):
    """A real root and a pair tied for rightmost (the kink of α at an optimum)."""
    kpe, kde, om = _real_root_and_pair(sigma)
    dde = assisted_model(1.8, 1.0, 0.2, kpe, kde, 0.1)
    for lam in (sigma, sigma + 1j * om):  # both are exact roots
        assert abs(complex(characteristic(dde, np.asarray(lam + 0j)))) < 1e-9
    fast, ref = rightmost(dde, method="fast"), rightmost(dde, method="eig")
    if count_roots_right_of(dde.shifted(sigma + 1e-6)) == 0:  # the tie is rightmost
        for r in (fast, ref):
            assert abs(r.spectral_abscissa - sigma) < 1e-8
        assert count_roots_right_of(dde.shifted(sigma - 1e-6)) == 3
    _assert_same(fast, ref, tie_gap=1e-8)
    assert not fast.flagged and not ref.flagged
