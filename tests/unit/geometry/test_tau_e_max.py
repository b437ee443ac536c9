"""The largest tolerable exoskeleton delay τ_e* and its stabilizable intervals.

References: the paper's printed τ_e* ≈ 0.071 s for P2, and the core's eigenvalues
on both sides of every reported τ_e*.
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.regions import exoskeleton_region
from delaystab.geometry.tau_e_max import _quadrant_nonempty, tau_e_max
from delaystab.model.models import BodyConstants, assisted_model
from delaystab.model.paper import REFLEX_POINTS, TAU_B_RANGE, TAU_E_RANGE
from delaystab.spectrum.rightmost import rightmost

P0, P1, P2, P3 = (REFLEX_POINTS[k] for k in ("P0", "P1", "P2", "P3"))


def test_tau_e_max_of_p2_matches_the_paper():
    r = tau_e_max(*P2, 0.2, scan_points=100)
    assert 0.0705 <= r.tau_e_max <= 0.0725  # paper: "approximately 0.071 s"
    assert r.intervals[0] == (0.0, r.tau_e_max)
    # the stable region comes back at much larger exoskeleton delays
    assert len(r.intervals) >= 2 and r.intervals[1][0] > 0.3
    # independent check with the core's eigenvalues on both sides of tau_e*
    t = r.tau_e_max
    before = exoskeleton_region(*P2, 0.2, t - 3e-4)
    assert not before.empty
    p = before.polygons.representative_point()
    assert bool(rightmost(assisted_model(*P2, 0.2, p.x, p.y, t - 3e-4)).stable)
    after = exoskeleton_region(*P2, 0.2, t + 3e-4, window="plane")
    _, x1, y0, y1 = after.bbox
    assert x1 < 0  # the stable pocket has left the quadrant through K_pe = 0
    u = np.linspace(0.0, 200.0, 41)
    v = np.linspace(max(y0, 0.0), max(y1, 1.0), 41)
    U, V = np.meshgrid(u, v, indexing="ij")
    assert not rightmost(assisted_model(*P2, 0.2, U, V, t + 3e-4)).stable.any()


def test_tau_e_max_is_null_for_p0():
    r = tau_e_max(*P0, 0.2, scan_points=40)
    assert r.tau_e_max is None
    assert r.intervals == [(0.0, 1.0)]


def test_area_is_non_increasing_in_tau_e():
    """The paper's finding over its delay ranges, for P0-P3 (coarse grid)."""
    tau_bs = np.linspace(*TAU_B_RANGE, 4)
    tau_es = np.linspace(*TAU_E_RANGE, 6)
    for gains in (P0, P1, P2, P3):
        for tb in tau_bs:
            areas = [
                exoskeleton_region(*gains, tb, te, rtol=1e-4).area for te in tau_es
            ]
            assert np.all(np.diff(areas) <= 0), (gains, tb, areas)


@pytest.mark.parametrize(
    ("gains", "tau_b"), [((3.5, 1.6), 0.2), ((3.5, 0.4), 0.2), ((2.13, 0.69), 0.256)]
)
def test_witness_shortcut_gives_the_same_answers_as_building_the_region(gains, tau_b):
    c = BodyConstants()
    witness = None
    for tau_e in (0.02, 0.05, 0.07, 0.0719, 0.1, 0.3, 0.5, 0.8):
        with_w, point = _quadrant_nonempty(*gains, tau_b, tau_e, c, 1e-6, witness)
        without, _ = _quadrant_nonempty(*gains, tau_b, tau_e, c, 1e-6, None)
        assert with_w == without, tau_e
        if point is not None:
            assert point[0] >= 0 and point[1] >= 0
            witness = point


def test_argument_errors():
    with pytest.raises(ValueError, match="tau_range"):
        tau_e_max(*P0, 0.2, tau_range=(0.0, 1.0), scan_points=10)
    with pytest.raises(ValueError, match="tol"):
        tau_e_max(*P0, 0.2, tol=0.0, scan_points=10)
    with pytest.raises(ValueError, match="scan_points"):
        tau_e_max(*P0, 0.2, scan_points=1)
