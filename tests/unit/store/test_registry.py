"""The metadata registry: one entry per variable, used by every writer."""

from __future__ import annotations

import pytest
import xarray as xr

from delaystab.store.registry import VARIABLES, attrs, axis_attrs, label


def test_attrs_carry_long_name_and_units_and_extras():
    a = attrs("tau_b", comment="x")
    assert a == {"long_name": "reflex delay tau_b", "units": "s", "comment": "x"}


def test_unknown_variables_are_refused_not_invented():
    with pytest.raises(KeyError, match="not in the metadata registry"):
        attrs("tau_x")
    assert label("not_a_variable") == "not_a_variable"


def test_every_entry_is_complete():
    for name, var in VARIABLES.items():
        assert var.long_name.strip(), name
        assert var.units.strip(), name
        assert "  " not in var.long_name, name


def test_labels_show_units_for_people():
    assert label("Kpe") == "$K_{pe}$ (N·m/rad)"
    assert label("spectral_abscissa") == r"Re $\lambda_{\mathrm{rightmost}}$ (1/s)"
    assert label("tau_e") == r"exoskeleton delay $\tau_e$ (s)"
    # dimensionless flags have no unit label
    assert label("empty") == VARIABLES["empty"].long_name


def test_axis_attrs_take_the_gain_units():
    a = axis_attrs("boundary", "Kde")
    assert a == {
        "long_name": "closed-form boundary of the stable set, Kde",
        "units": "N m s rad-1",
    }
    with pytest.raises(KeyError):
        axis_attrs("boundary", "nope")


def test_written_datasets_use_the_registry(small_results):
    """areas-style writers and the chart/boundary datasets take their attrs here."""
    from delaystab.store.readers import open_margin_map

    da = open_margin_map(small_results, "P0", 0.2, 0.1)
    assert da.attrs["units"] == VARIABLES["spectral_abscissa"].units
    assert da.Kpe.attrs == VARIABLES["Kpe"].attrs
    assert isinstance(da, xr.DataArray)
