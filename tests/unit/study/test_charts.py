"""Chart datasets: margin map, boundary and outline, self-describing."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.models import BodyConstants, assisted_model, pendulum_pda
from delaystab.spectrum.rightmost import rightmost
from delaystab.store.registry import VARIABLES
from delaystab.study.charts import (
    exoskeleton_chart,
    exoskeleton_panel,
    pendulum_chart,
    reflex_chart,
)

C = BodyConstants()


def _check_self_describing(ds):
    for name in ds.variables:
        assert ds[name].attrs.get("units") and ds[name].attrs.get("long_name"), name


def test_pendulum_chart_is_the_rightmost_root_on_the_window():
    ds = pendulum_chart(54.0, 0.2, (0, 3600, 0, 700), resolution=7, modes=14)
    assert ds.spectral_abscissa.dims == ("Kpb", "Kdb")
    np.testing.assert_array_equal(ds.Kpb.values, np.linspace(0, 3600, 7))
    kp, kd = np.meshgrid(ds.Kpb.values, ds.Kdb.values, indexing="ij")
    ref = rightmost(pendulum_pda(kp, kd, 54.0, 0.2), method="eig")
    np.testing.assert_allclose(ds.spectral_abscissa, ref.spectral_abscissa, atol=1e-8)
    assert ds.Kpb.attrs == VARIABLES["Kpb"].attrs
    assert ds.boundary_x.attrs["units"] == "N m rad-1"
    assert ds.attrs["chart"] == "fig2" and ds.attrs["stable_area"] > 0
    _check_self_describing(ds)


def test_reflex_chart_records_its_points():
    ds = reflex_chart(
        0.2, (0, 4, 0, 2), {"P0": [2.13, 0.69]}, resolution=5, modes=14, constants=C
    )
    assert ds.spectral_abscissa.dims == ("Kpb_bar", "Kdb_bar")
    assert "P0" in ds.attrs["points"]
    _check_self_describing(ds)


def test_panel_window_is_fitted_to_the_exact_region():
    ds = exoskeleton_panel(
        "fig4a", "P0", (2.13, 0.69), 0.2, 0.1, resolution=9, modes=14, constants=C
    )
    region = exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    assert float(ds.Kpe[-1]) == pytest.approx(region.bbox[1] * 1.04)
    assert ds.attrs["stable_area"] == region.area
    # the outline is the region's boundary: its extent is the region's box
    assert np.nanmax(ds.boundary_x.values) == pytest.approx(region.bbox[1])
    _check_self_describing(ds)


def test_exoskeleton_chart_both_methods_agree():
    kpe, kde = np.linspace(0, 1500, 5), np.linspace(0, 300, 4)
    fast = exoskeleton_chart(2.13, 0.69, 0.2, 0.1, kpe, kde)
    ref = exoskeleton_chart(2.13, 0.69, 0.2, 0.1, kpe, kde, method="eig")
    np.testing.assert_allclose(fast.spectral_abscissa, ref.spectral_abscissa, atol=1e-8)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    direct = rightmost(assisted_model(2.13, 0.69, 0.2, P, D, 0.1))
    np.testing.assert_array_equal(fast.spectral_abscissa, direct.spectral_abscissa)
    _check_self_describing(fast)
