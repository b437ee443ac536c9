"""The stability gate: measures only where the model is verified stable."""

import numpy as np
import pytest

from delaystab.model.models import assisted_model, reflex_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.stochastic.measures import MEASURES
from delaystab.stochastic.sway import STATUS, stationary_sway

B = 1 / 60


@pytest.mark.parametrize("full_check", [False, True])
def test_unstable_points_get_nan_and_their_status(full_check):
    # P0 stable; P1, P2, P3 unstable at tau_b = 0.2 s (the paper)
    dde = reflex_model([2.13, 1.8, 3.5, 3.5], [0.69, 1.0, 1.6, 0.4], 0.2)
    r = stationary_sway(dde, noise_gain=B, full_check=full_check)
    assert [STATUS[s] for s in r.status] == ["stable"] + ["unstable"] * 3
    for name in MEASURES:
        assert np.isfinite(r.measures.values[name][0])
        assert np.all(np.isnan(r.measures.values[name][1:]))
        assert np.all(np.isnan(r.measures.errors[name][1:]))


def test_status_agrees_with_the_spectral_abscissa_over_a_map():
    kpe, kde = np.meshgrid(np.linspace(-100, 600, 9), np.linspace(-50, 150, 7))
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1)
    r = stationary_sway(dde, noise_gain=B)
    alpha = rightmost(dde).spectral_abscissa
    assert np.all((r.status == 0) == (alpha < 0))
    assert np.any(r.status == 0) and np.any(r.status == 1)
    assert np.all(np.isfinite(r.measures.values["rms"]) == (r.status == 0))


def test_all_unstable_batch_gives_all_nan():
    r = stationary_sway(reflex_model([1.8, 3.5], [1.0, 1.6], 0.2), noise_gain=B)
    assert np.all(r.status == 1)
    assert np.all(np.isnan(r.measures.values["rms"]))


@pytest.mark.parametrize(
    ("kw", "match"),
    [({"intensity": -1.0}, "noise intensity"), ({"band": (3.0, 1.0)}, "band")],
)
def test_bad_options_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        stationary_sway(reflex_model(2.13, 0.69, 0.2), noise_gain=B, **kw)
