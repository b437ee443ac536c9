"""The chart file written without xarray equals xarray's, attribute by attribute."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import xarray as xr

from delaystab.store.atomic import write_netcdf
from delaystab.store.netcdf import Fields, write_fields
from delaystab.study.chart_fields import exoskeleton_chart_fields


def _layout(path) -> dict:
    """Every object's dtype, shape, fill value and attributes (dimension-scale
    references by name only)."""
    out = {}
    with h5py.File(path) as f:
        out["/"] = {k: repr(v) for k, v in f.attrs.items() if k != "_NCProperties"}

        def visit(name, obj):
            refs = {"DIMENSION_LIST", "REFERENCE_LIST"}
            out[name] = (
                str(obj.dtype),
                obj.shape,
                repr(obj.fillvalue),
                {k: repr(v) for k, v in obj.attrs.items() if k not in refs},
                sorted(obj.attrs),
            )

        f.visititems(visit)
    return out


def test_a_chart_file_is_the_file_xarray_writes(tmp_path):
    fields = exoskeleton_chart_fields(
        1.8, 1.0, 0.2, 0.1, np.linspace(0, 800, 12), np.linspace(-200, 200, 9)
    )
    ours, theirs = tmp_path / "ours.nc", tmp_path / "theirs.nc"
    write_fields(fields, ours)
    write_netcdf(fields.to_xarray(), theirs)
    assert _layout(ours) == _layout(theirs)
    with xr.open_dataset(ours) as a, xr.open_dataset(theirs) as b:
        assert a.identical(b)
        assert a.spectral_abscissa.dims == ("Kpe", "Kde")


def test_a_coordinate_must_index_its_dimension(tmp_path):
    bad = Fields({}, {"x": ("y", np.arange(3.0), {})}, {})
    with pytest.raises(ValueError, match="coordinate 'x' must be the index of 'y'"):
        write_fields(bad, tmp_path / "bad.nc")
    assert not list(tmp_path.iterdir())  # nothing half-written
