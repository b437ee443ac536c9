"""The aggregate: chunk files into areas.nc and its tables."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.geometry.regions import exoskeleton_region
from delaystab.store.chunks import read_chunk
from delaystab.store.registry import VARIABLES
from delaystab.study.aggregate import (
    AREAS_HEADER,
    HEALTH_HEADER,
    aggregate,
    areas_table,
    health_table,
)
from delaystab.study.health import HealthTolerances

from ..conftest import SMALL_GAINS

TOL = HealthTolerances(1e-6, 1e-6, 0.0, 0.02)
TB, TE = np.array([0.15, 0.2]), np.array([0.06, 0.1])


def _files(results):
    return {g: sorted((results / "area_map" / g).glob("*.h5")) for g in SMALL_GAINS}


def test_the_dataset_holds_every_chunk_value(small_results):
    ds = aggregate(
        _files(small_results),
        SMALL_GAINS,
        TB,
        TE,
        tolerances=TOL,
        resolution=11,
        config={"x": 1},
        modes=14,
    )
    assert ds.area.dims == ("gains", "tau_b", "tau_e")
    assert list(ds.gains.values) == ["P0", "P2"]
    for name in ds.variables:
        if name in ("Kpb", "Kdb"):
            assert ds[name].attrs == VARIABLES[f"{name}_bar"].attrs
        else:
            assert ds[name].attrs["long_name"] == VARIABLES[name].long_name, name
    for g, files in _files(small_results).items():
        for path in files:
            chunk = read_chunk(path)
            for tb, te, area in zip(
                chunk["tau_b"], chunk["tau_e"], chunk["area"], strict=True
            ):
                assert float(ds.area.sel(gains=g, tau_b=tb, tau_e=te)) == area
    # independent: the exact area of one combination, computed afresh
    ref = exoskeleton_region(2.13, 0.69, 0.2, 0.1).area
    assert float(ds.area.sel(gains="P0", tau_b=0.2, tau_e=0.1)) == ref
    assert float(ds.area.sel(gains="P2", tau_b=0.2, tau_e=0.1)) == 0.0
    assert np.isnan(float(ds.log10_area.sel(gains="P2", tau_b=0.2, tau_e=0.1)))
    assert ds.attrs["config_sha256"] and ds.attrs["galerkin_modes"] == 14
    rows = areas_table(ds)
    assert len(rows) == 8 and len(rows[0]) == len(AREAS_HEADER)
    unhealthy = [(g, tb, te) for g, tb, te, *_ in health_table(ds)]
    expected = [
        (str(ds.gains.values[g]), float(ds.tau_b[i]), float(ds.tau_e[j]))
        for g, i, j in np.argwhere(ds.health.values != 0)
    ]
    assert unhealthy == expected
    assert all(len(r) == len(HEALTH_HEADER) for r in health_table(ds))


def test_strict_tolerances_fill_the_health_table(small_results):
    strict = HealthTolerances(1e-6, 1e-6, 0.0, 0.0)
    ds = aggregate(
        _files(small_results),
        SMALL_GAINS,
        TB,
        TE,
        tolerances=strict,
        resolution=11,
        modes=14,
    )
    rows = health_table(ds)
    nonempty = int((ds.area.values > 0).sum())
    assert len(rows) == nonempty
    assert all("area_disagreement" in r[4] for r in rows)


def test_a_missing_or_stale_chunk_is_an_error_naming_it(small_results):
    files = _files(small_results)
    files["P0"] = files["P0"][:1]
    with pytest.raises(ValueError, match="no chunk holds combination P0"):
        aggregate(files, SMALL_GAINS, TB, TE, tolerances=TOL, resolution=11, modes=14)
    with pytest.raises(ValueError, match="not on the configured axis"):
        aggregate(
            _files(small_results),
            SMALL_GAINS,
            TB,
            np.array([0.06, 0.11]),
            tolerances=TOL,
            resolution=11,
            modes=14,
        )
