"""The nonlinear products: sway datasets, recovery chunks and their aggregate."""

import math

import numpy as np
import pytest
import xarray as xr

from delaystab.geometry.outline import padded_window
from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.models import BodyConstants, assisted_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.store.atomic import write_netcdf
from delaystab.study.recovery import (
    RECOVERY_HEADER,
    BasinSettings,
    aggregate_recovery,
    basin_axes,
    chunk_range,
    recovery_chunk,
    recovery_rows,
)
from delaystab.study.sway import (
    ModelOptions,
    SwayPanel,
    SwaySettings,
    assisted_gains,
    most_damped_gains,
    sway_dataset,
)
from delaystab.timedomain import Criteria, Gains, NonlinearModel, simulate

C = BodyConstants()
OPT = ModelOptions("linear", "linear")
P1 = ("P1", (1.8, 1.0), 0.2, 0.1)


def _chunk(k, size, total, limits=(math.inf, 20.0), res=2):
    start, stop = chunk_range(k, size, total)
    return recovery_chunk(
        "P1",
        (1.8, 1.0),
        0.2,
        0.1,
        chunk=k,
        start=start,
        stop=stop,
        resolution=res,
        torque_limits=limits,
        constants=C,
        options=OPT,
        criteria=Criteria(0.14, 4.0, 2.0, 1e-6),
        settings=BasinSettings(
            scan_points=2,
            tol=0.01,
            refine=1,
            reference_lean=0.05,
            max_step=0.005,
            step_check_points=1,
        ),
        modes=14,
    )


@pytest.fixture(scope="module")
def recovery_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("recovery")
    paths = []
    for k in range(3):  # 2 limits x 2 x 2 = 8 points in chunks of 3
        path = folder / f"chunk_{k:04d}.nc"
        write_netcdf(_chunk(k, 3, 8), path)
        paths.append(str(path))
    return paths


def test_the_map_window_is_the_chart_window():
    kpe, kde = basin_axes((1.8, 1.0), 0.2, 0.1, 5, C)
    region = exoskeleton_region(1.8, 1.0, 0.2, 0.1, constants=C)
    np.testing.assert_allclose(
        [kpe[0], kpe[-1], kde[0], kde[-1]], padded_window(region.bbox)
    )


def test_chunks_cover_the_map_and_carry_the_linear_verdict(recovery_files):
    with xr.open_dataset(recovery_files[1]) as ds:
        assert ds.point.values.tolist() == [3, 4, 5]
        assert list(ds.torque_limit.values) == [math.inf, 20.0, 20.0]
        for name in ds.variables:  # coordinates too: point had no units
            assert {"long_name", "units"} <= set(ds[name].attrs), name
        dde = assisted_model(1.8, 1.0, 0.2, ds.Kpe.values, ds.Kde.values, 0.1)
        np.testing.assert_allclose(
            ds.spectral_abscissa.values, rightmost(dde).spectral_abscissa
        )
    assert chunk_range(2, 3, 8) == (6, 8)


def test_the_aggregate_places_every_chunk(recovery_files):
    ds = aggregate_recovery(
        {"P1": recovery_files},
        [P1],
        torque_limits=(math.inf, 20.0),
        resolution=2,
        constants=C,
        attributes={"theta_fall": 0.14, "reference_lean": 0.05},
    )
    assert ds.basin.dims == ("gains", "torque_limit", "Kpe", "Kde")
    assert ds.basin.shape == (1, 2, 2, 2)
    flat = []
    for p in recovery_files:
        with xr.open_dataset(p) as chunk:
            flat.append(chunk.basin_lower.values)
    flat = np.concatenate(flat)
    np.testing.assert_array_equal(ds.basin_lower.values.reshape(-1), flat)
    kpe, kde = basin_axes((1.8, 1.0), 0.2, 0.1, 2, C)
    np.testing.assert_allclose(ds.Kpe_grid.values[0], kpe)
    np.testing.assert_allclose(ds.Kde_grid.values[0], kde)
    rows = recovery_rows(ds)
    assert len(rows) == 2 and len(rows[0]) == len(RECOVERY_HEADER)
    assert rows[0][3] == "none" and rows[1][3] == 20.0
    assert rows[0][4] == 4  # grid points per map


def test_most_damped_gains_is_the_minimum_of_its_grid():
    kpe, kde, alpha = most_damped_gains(
        (1.8, 1.0), 0.2, 0.1, constants=C, resolution=7, modes=14
    )
    dde = assisted_model(1.8, 1.0, 0.2, kpe, kde, 0.1)
    assert float(rightmost(dde).spectral_abscissa) == pytest.approx(alpha)
    x0, x1, y0, y1 = padded_window(exoskeleton_region(1.8, 1.0, 0.2, 0.1).bbox)
    X, Y = np.meshgrid(np.linspace(x0, x1, 7), np.linspace(y0, y1, 7), indexing="ij")
    grid = rightmost(assisted_model(1.8, 1.0, 0.2, X, Y, 0.1)).spectral_abscissa
    assert alpha == pytest.approx(grid.min()) and alpha < 0


def test_sway_dataset_holds_both_cases_and_the_linear_prediction():
    settings = SwaySettings(
        constants=C,
        options=OPT,
        theta0=0.05,
        t_end=3.0,
        dt_out=0.05,
        max_step=0.005,
        torque_limit=math.inf,
        gain_resolution=5,
        modes=14,
    )
    crit = Criteria(0.14, 3.0, 2.0, 1e-6)
    ds = sway_dataset(
        "fig5", [SwayPanel("fig5a", "P1", (1.8, 1.0), 0.2, 0.1)], settings, crit
    )
    assert ds.theta.dims == ("panel", "case", "time")
    kpe, kde = float(ds.Kpe[0, 1]), float(ds.Kde[0, 1])
    lin = simulate(
        NonlinearModel(0.2, 0.1, linear=True),
        Gains(1.8, 1.0, kpe, kde),
        0.05,
        t_end=3.0,
        max_step=0.005,
        dt_out=0.05,
        theta_fall=crit.stop_angle,
    )
    np.testing.assert_array_equal(ds.theta_linear.values[0, 1], lin.theta)
    assert ds.spectral_abscissa.values[0, 1] < 0 < ds.spectral_abscissa.values[0, 0]
    assert ds.outcome.attrs["flag_meanings"] == "recovers bounded falls undecided"
    for name in (*ds.data_vars, *ds.coords):
        assert {"long_name", "units"} <= set(ds[name].attrs), name


def test_the_assisted_gains_are_the_stable_sets_centroid():
    kpe, kde, alpha, rule = assisted_gains(
        (2.13, 0.69), 0.2, 0.1, constants=C, resolution=5, modes=14
    )
    region = exoskeleton_region(2.13, 0.69, 0.2, 0.1)
    c = region.polygons.centroid
    assert (kpe, kde, rule) == (pytest.approx(c.x), pytest.approx(c.y), 0)
    assert alpha < 0 and kpe > 0 and kde > 0
