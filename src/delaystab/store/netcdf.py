"""A dataset as plain arrays, and its NetCDF-4 file written without xarray.

xarray and pandas take about half a second to import, more than a whole
300 × 300 chart takes to compute; the ``chart`` command writes its file with
h5netcdf directly. :func:`write_fields` writes what ``xarray.Dataset(...)
.to_netcdf(engine="h5netcdf")`` writes for the same :class:`Fields` (dimension
scales in the order of the coordinates, ``_FillValue`` NaN on floating-point
variables, attributes as h5netcdf stores them, the checksums of
:func:`~delaystab.store.atomic.write_netcdf`); the tests compare the two files
attribute by attribute and as datasets.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .atomic import atomic_path
from .integrity import VALUE_DIGEST, checksum_options, filterable, value_digest

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr

__all__ = ["Fields", "write_fields"]


@dataclass(frozen=True)
class Fields:
    """What :class:`xarray.Dataset` takes: data variables, coordinates, attributes.

    ``data_vars``: name -> (dims, values, attrs); ``coords``: name -> (dim,
    values, attrs), one 1-D index coordinate per dimension, in dimension order.
    """

    data_vars: Mapping[str, tuple[tuple[str, ...], np.ndarray, Mapping[str, Any]]]
    coords: Mapping[str, tuple[str, np.ndarray, Mapping[str, Any]]]
    attrs: Mapping[str, Any]

    def to_xarray(self) -> xr.Dataset:
        """The same data as an :class:`xarray.Dataset`."""
        import xarray as xr

        return xr.Dataset(
            {k: (d, v, dict(a)) for k, (d, v, a) in self.data_vars.items()},
            coords={k: (d, v, dict(a)) for k, (d, v, a) in self.coords.items()},
            attrs=dict(self.attrs),
        )


def _fill(values: np.ndarray):
    return np.nan if values.dtype.kind == "f" else None


def write_fields(fields: Fields, path) -> None:
    """Write ``fields`` as NetCDF-4 (h5netcdf), atomically, as xarray would."""
    import h5netcdf

    with atomic_path(path) as tmp, h5netcdf.File(tmp, "w") as f:
        for name, (dim, values, _) in fields.coords.items():
            if name != dim:
                raise ValueError(f"coordinate {name!r} must be the index of {dim!r}")
            f.dimensions[dim] = np.shape(values)[0]
        for name, (dim, values, attrs) in fields.coords.items():
            _variable(f, name, (dim,), values, attrs)
        for name, (dims, values, attrs) in fields.data_vars.items():
            _variable(f, name, tuple(dims), values, attrs)
        for key, value in fields.attrs.items():
            f.attrs[key] = value


def _variable(f, name: str, dims: tuple[str, ...], values, attrs) -> None:
    values = np.asarray(values)
    fill = _fill(values)
    v = f.create_variable(
        name, dims, values.dtype, fillvalue=fill, **checksum_options(values)
    )
    v[...] = values
    if fill is not None:
        v.attrs["_FillValue"] = fill
    for key, value in attrs.items():
        v.attrs[key] = value
    if not filterable(values):
        v.attrs[VALUE_DIGEST] = value_digest(v[()])
