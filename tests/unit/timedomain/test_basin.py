"""The basin search: exact answers from synthetic oracles and the linear model."""

import numpy as np
import pytest

from delaystab.timedomain.basin import (
    DECIDED,
    NONMONOTONE,
    UNDECIDED_STATUS,
    bracket,
    recovery_basin,
    refine_brackets,
    scan_leans,
)
from delaystab.timedomain.model import Gains, NonlinearModel
from delaystab.timedomain.recovery import (
    BOUNDED,
    FALLS,
    RECOVERS,
    UNDECIDED,
    Criteria,
)
from delaystab.timedomain.simulate import simulate

CRIT = Criteria(theta_fall=0.14, horizon=30.0, window=2.0, margin=1e-6)
TOL = 1e-4


def _oracle(rule):
    """An oracle from ``rule(point, lean) -> outcome`` (vectorized by hand)."""

    def oracle(points, leans):
        return np.array(
            [[rule(p, x) for x in row] for p, row in zip(points, leans, strict=True)],
            dtype=np.int8,
        )

    return oracle


def _search(rule, n, refine):
    leans = scan_leans(0.14, 7, TOL)
    oracle = _oracle(rule)
    out = oracle(np.arange(n), np.broadcast_to(leans, (n, leans.size)))
    lo, hi, st = bracket(out, leans)
    return refine_brackets(lo, hi, st, oracle, tol=TOL, refine=refine)


@pytest.mark.parametrize("refine", [1, 3, 7])
def test_monotone_basins_are_found_to_the_tolerance(refine):
    edges = np.array([0.0, 5e-5, 0.0123456, 0.05, 0.1399, 0.2])

    def rule(p, x):
        return RECOVERS if x <= edges[p] else (FALLS if p % 2 else BOUNDED)

    lo, hi, st = _search(rule, edges.size, refine)
    assert np.all(st == DECIDED)
    inside = (edges >= TOL) & (edges < 0.14)
    # lo recovers, hi does not, and they are at most tol apart
    assert np.all(lo[inside] <= edges[inside]) and np.all(hi[inside] > edges[inside])
    assert np.all(hi[inside] - lo[inside] <= TOL)
    assert lo[0] == 0 and lo[1] == 0  # even the smallest lean fails
    assert lo[-1] == 0.14 and np.isinf(hi[-1])  # every lean recovers


def test_non_monotone_and_undecided_are_reported():
    def rule(p, x):
        if p == 0:  # recovers on (0, 0.03] and again on [0.07, 0.09]
            return RECOVERS if x <= 0.03 or 0.07 <= x <= 0.09 else FALLS
        if p == 1:  # small cycle: fails below 0.011, recovers above (no basin at 0)
            return BOUNDED if x < 0.011 else RECOVERS
        if p == 2:  # the outcome at the boundary cannot be decided
            return RECOVERS if x < 0.05 else (UNDECIDED if x < 0.06 else FALLS)
        return RECOVERS if x < 0.08 else FALLS

    lo, hi, st = _search(rule, 4, 3)
    assert st.tolist() == [NONMONOTONE, NONMONOTONE, UNDECIDED_STATUS, DECIDED]
    assert lo[0] <= 0.03 < hi[0] and hi[0] - lo[0] <= TOL  # first interval's end
    assert lo[1] == 0.0
    assert lo[3] < 0.08 <= hi[3] and hi[3] - lo[3] <= TOL


def test_scan_leans_and_bad_settings():
    leans = scan_leans(0.14, 7, 1e-4, (0.05,))
    np.testing.assert_allclose(
        leans, [1e-4, 0.02, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12, 0.14]
    )
    with pytest.raises(ValueError, match="tol"):
        scan_leans(0.14, 7, 0.05)
    with pytest.raises(ValueError, match="scan points"):
        scan_leans(0.14, 0, 1e-4)
    with pytest.raises(ValueError, match="extra lean"):
        scan_leans(0.14, 7, 1e-4, (0.2,))


@pytest.mark.slow
def test_a_torque_limited_exoskeleton_alone_holds_up_to_its_static_limit():
    """Muscles off, exoskeleton saturating at L: a lean held beyond L / (m g l)
    falls (the saturated torque cannot match gravity, so the body accelerates
    outward and the torque stays saturated); below it the well damped loop (its
    linear roots at -2.5 +- 3.8j and slower) brings the body back. The basin is
    L / (m g l)."""
    L, mgl = 30.0, 60 * 9.81
    g = Gains(0.0, 0.0, np.array([1200.0, 900.0]), np.array([300.0, 250.0]), L)
    r = recovery_basin(
        NonlinearModel(0.2, 0.1),
        g,
        CRIT,
        scan_points=7,
        tol=TOL,
        refine=3,
        max_step=0.005,
    )
    assert np.all(r.status == DECIDED)
    assert np.all(r.basin <= L / mgl) and np.all(L / mgl < r.basin_upper)
    assert np.all(r.basin_upper - r.basin <= TOL)


@pytest.mark.slow
def test_the_linear_model_recovers_from_every_lean_or_from_none():
    """The linear model is homogeneous: a lean x gives x times the unit lean's
    trajectory, so the final amplitude over x is the same for every lean, and a
    lean falls iff x * rho > theta_fall (rho: the unit lean's largest peak). The
    basin is theta_fall where the unit lean recovers without overshooting its
    lean (rho < 1), else 0."""
    model = NonlinearModel(0.2, 0.1, linear=True)
    X, Y = np.meshgrid([0.0, 300.0, 600.0, 900.0], [0.0, 150.0, 450.0], indexing="ij")
    g = Gains(1.8, 1.0, X, Y)
    unit = simulate(
        model, g, 1.0, t_end=CRIT.horizon, max_step=0.005, window=CRIT.window
    )
    ratio = unit.window_amplitude
    assert np.all(np.abs(ratio - 0.5) > 1e-3)
    assert np.all(unit.peak[ratio < 0.5] < 1)
    r = recovery_basin(model, g, CRIT, scan_points=7, tol=TOL, refine=3, max_step=0.005)
    expected = np.where(ratio < 0.5, CRIT.theta_fall, 0.0)
    assert 0 < np.sum(ratio < 0.5) < ratio.size
    np.testing.assert_array_equal(r.basin, expected)
    assert np.all(r.status == DECIDED)


def test_without_feedback_no_lean_recovers():
    r = recovery_basin(
        NonlinearModel(0.2),
        Gains(np.zeros(2), 0.0),
        CRIT,
        scan_points=3,
        tol=TOL,
        refine=3,
        max_step=0.005,
    )
    assert np.all(r.basin == 0) and np.all(r.status == DECIDED)
    assert np.all(r.outcomes == FALLS)
    assert np.all(r.outcome_at(0.14) == FALLS)
    with pytest.raises(KeyError):
        r.outcome_at(0.05)
