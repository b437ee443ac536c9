"""The witness of τ_e*: stable just below τ_e*, and its exact τ_e⁺ is τ_e*."""

import pytest

from delaystab.design.tolerant import most_tolerant_gains
from delaystab.model.models import assisted_model
from delaystab.spectrum.rootcount import count_roots_right_of


@pytest.mark.slow
def test_p2_witness_of_tau_e_max():
    t = most_tolerant_gains(3.5, 1.6, 0.2, scan_points=100)
    assert t is not None
    # the paper: P2 at tau_b = 0.2 s is stabilizable up to about 0.071 s
    assert 0.0705 <= t.tau_e_max <= 0.0725
    assert t.Kpe >= 0 and t.Kde >= 0
    dde = assisted_model(3.5, 1.6, 0.2, t.Kpe, t.Kde, t.tau_e_at)
    assert count_roots_right_of(dde) == 0  # stable where it was taken
    # its own exact upper tau_e margin closes the gap to tau_e* (bisection tol)
    assert t.tau_e_at < t.tau_e_upper <= t.tau_e_max + 1e-5
    assert t.tau_e_max - t.tau_e_upper < 1e-4
