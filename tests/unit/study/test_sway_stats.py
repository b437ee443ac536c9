"""The sway maps of the pipeline against the exact stable set and QUADPACK."""

import math

import numpy as np
import pytest
import shapely

from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.models import BodyConstants, assisted_model, reflex_model
from delaystab.study.sway_stats import (
    SWAY_HEADER,
    SwayStatsPanel,
    SwayStatsSettings,
    sway_rows,
    sway_stats_dataset,
)

from ..stochastic.reference import integral_reference

C = BodyConstants()
PANELS = [
    SwayStatsPanel("fig4a", "P0", (2.13, 0.69), 0.2, 0.1),
    SwayStatsPanel("fig5b", "P2", (3.5, 1.6), 0.2, 0.071),
]


def _settings(output="theta", resolution=9):
    return SwayStatsSettings(C, 14, resolution, 2.0, 0.0, output, (0.15, 5.0), 12, 1)


@pytest.fixture(scope="module")
def ds():
    return sway_stats_dataset(PANELS, _settings())


def test_measures_exactly_inside_the_exact_stable_set(ds):
    for i, p in enumerate(PANELS):
        region = exoskeleton_region(*p.pair, p.tau_b, p.tau_e, constants=C)
        X, Y = np.meshgrid(ds.Kpe.values[i], ds.Kde.values[i], indexing="ij")
        pts = shapely.points(X, Y)
        inside = shapely.contains(region.polygons, pts)
        far = shapely.distance(region.polygons.boundary, pts) > 1e-3 * np.ptp(X)
        status = ds.status.values[i]
        assert np.all((status == 0)[far] == inside[far])
        assert np.all(np.isfinite(ds.rms.values[i]) == (status == 0))
        assert np.any(status == 0) and np.any(status == 1)


def test_rms_at_a_map_point_against_quadpack(ds):
    i = 0
    a, b = np.argwhere(ds.status.values[i] == 0)[3]
    kpe, kde = float(ds.Kpe.values[i, a]), float(ds.Kde.values[i, b])
    dde = assisted_model(2.13, 0.69, 0.2, kpe, kde, 0.1, C)
    ref = math.sqrt(2.0 * integral_reference(dde, 1 / C.inertia, 0) / math.pi)
    assert float(ds.rms.values[i, a, b]) == pytest.approx(ref, rel=1e-8)


def test_unassisted_reference_and_ratio(ds):
    ref = math.sqrt(
        2.0
        * integral_reference(reflex_model(2.13, 0.69, 0.2), 1 / C.inertia, 0)
        / math.pi
    )
    assert float(ds.unassisted_rms.values[0]) == pytest.approx(ref, rel=1e-9)
    assert math.isnan(float(ds.unassisted_rms.values[1]))  # P2 alone is unstable
    assert np.allclose(
        ds.reduction_ratio.values[0], ds.rms.values[0] / ref, equal_nan=True
    )
    assert np.all(np.isnan(ds.reduction_ratio.values[1]))


def test_fastest_decay_is_no_slower_than_any_grid_point(ds):
    for i in range(len(PANELS)):
        alpha = np.where(
            ds.status.values[i] == 0, ds.spectral_abscissa.values[i], np.inf
        )
        assert float(ds.fastest_decay_alpha.values[i]) <= alpha.min() + 1e-9


def test_metadata_from_the_registry(ds):
    assert ds.rms.attrs["units"] == "rad"
    assert ds.mean_velocity.attrs["units"] == "rad s-1"
    assert "long_name" in ds.reduction_ratio.attrs
    assert ds.status.attrs["flag_meanings"] == "stable unstable unverified"
    assert ds.attrs["band_limited"] == "none"


def test_table_rows(ds):
    rows = sway_rows(ds)
    assert len(rows) == 2 and all(len(r) == len(SWAY_HEADER) for r in rows)
    for i, r in enumerate(rows):
        row = dict(zip(SWAY_HEADER, r, strict=True))
        # the refined minimum: no worse than the map's, and its RMS is the RMS at
        # its gains (QUADPACK)
        assert 0 < row["least_rms"] <= float(np.nanmin(ds.rms.values[i]))
        p = PANELS[i]
        dde = assisted_model(*p.pair, p.tau_b, row["least_rms_Kpe_Nm_per_rad"],
                             row["least_rms_Kde_Nms_per_rad"], p.tau_e, C)  # fmt: skip
        ref = math.sqrt(2.0 * integral_reference(dde, 1 / C.inertia, 0) / math.pi)
        assert row["least_rms"] == pytest.approx(ref, rel=1e-7)
        assert row["alpha_at_least_rms_per_s"] < 0
        assert row["rms_at_fastest_over_least_rms"] == pytest.approx(
            row["rms_at_fastest_decay"] / row["least_rms"]
        )


def test_cop_output_is_band_limited_and_in_metres():
    out = sway_stats_dataset(PANELS[:1], _settings("cop", 5))
    assert out.rms.attrs["units"] == "m"
    assert "rms" in out.attrs["band_limited"]
    assert "diverges" in out.attrs["band_limited_note"]
