"""One area-map combination: exact area, margin map, health; and chunks of them."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.models import BodyConstants, assisted_model, reflex_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.store.chunks import ARRAYS, SCALARS
from delaystab.study.areamap import chunk_fields, compute_chunk, compute_combination

KW = {
    "modes": 14,
    "resolution": 11,
    "window": "first-quadrant",
    "constants": BodyConstants(),
    "health_modes_offset": 4,
}


def test_a_combination_against_its_independent_parts():
    r = compute_combination(2.13, 0.69, 0.2, 0.1, **KW)
    region = exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    assert r.area == region.area and r.area_error == region.error_estimate
    assert not r.empty
    # the map's corner (0, 0) is the unassisted model
    alpha0 = float(rightmost(reflex_model(2.13, 0.69, 0.2)).spectral_abscissa)
    assert r.Kpe[0] == 0.0 and r.Kde[0] == 0.0
    assert r.spectral_abscissa[0, 0] == pytest.approx(alpha0, abs=1e-12)
    # every map point is the rightmost root at its gains
    P, D = np.meshgrid(r.Kpe, r.Kde, indexing="ij")
    ref = rightmost(assisted_model(2.13, 0.69, 0.2, P, D, 0.1), method="eig")
    np.testing.assert_allclose(r.spectral_abscissa, ref.spectral_abscissa, atol=1e-8)
    # an 11 x 11 grid area is a rough cross-check of the exact area
    assert r.area_grid == pytest.approx(r.area, rel=0.1)
    assert r.max_residual < 1e-8 and r.mode_disagreement < 1e-6
    assert r.unverified_points == 0
    assert r.boundary.shape[1] == 2 and r.outline.shape[1] == 2


def test_an_empty_region_gives_zero_area_and_still_a_map():
    r = compute_combination(3.5, 1.6, 0.2, 0.1, **KW)  # P2: not stabilizable
    assert r.empty and r.area == 0.0 and r.area_grid == 0.0
    assert r.spectral_abscissa.shape == (11, 11)
    assert np.all(r.spectral_abscissa > 0)
    assert r.outline.shape == (0, 2)


def test_threads_do_not_change_a_single_bit():
    combos = ((0.15, 0.06), (0.2, 0.1), (0.2, 0.06))
    one = compute_chunk(2.13, 0.69, combos, threads=1, **KW)
    two = compute_chunk(2.13, 0.69, combos, threads=2, **KW)
    f1, l1 = chunk_fields(one)
    f2, l2 = chunk_fields(two)
    for name in (*SCALARS, *ARRAYS):
        assert f1[name].tobytes() == f2[name].tobytes(), name
    assert f1["spectral_abscissa"].shape == (3, 11, 11)
    for group in ("boundary", "outline"):
        for a, b in zip(l1[group], l2[group], strict=True):
            assert a.tobytes() == b.tobytes()
    assert [r.tau_e for r in one] == [0.06, 0.1, 0.06]
