"""Boundary curves and stable polygons as an xarray dataset (CF ragged arrays)."""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
import xarray as xr

from .provenance import provenance_attrs
from .regions import StableRegion

__all__ = ["region_dataset"]


def _rings(geom) -> list[tuple[int, bool, np.ndarray]]:
    """(polygon index, is_hole, vertices) of every ring of a (multi)polygon."""
    out = []
    for i, poly in enumerate(shapely.get_parts(geom)):
        if poly.is_empty:
            continue
        out.append((i, False, np.asarray(poly.exterior.coords)))
        for hole in poly.interiors:
            out.append((i, True, np.asarray(hole.coords)))
    return out


def region_dataset(region: StableRegion, **attrs: Any) -> xr.Dataset:
    """The D-subdivision curves and the stable polygons of a region.

    Layout (CF-1.10 contiguous ragged arrays):

    * ``branch_size(branch)`` with ``sample_dimension = "point"``; per point the
      gains ``<x>(point)``, ``<y>(point)`` (names from the region's axes, e.g.
      ``Kpe``, ``Kde``) and the crossing frequency ``omega(point)``;
    * ``line_<x>``: the ω = 0 line (a real root crosses zero there);
    * ``ring_size(ring)`` with ``sample_dimension = "vertex"``, ``ring_polygon``,
      ``ring_is_hole`` and ``region_<x>(vertex)``, ``region_<y>(vertex)``: the
      stable set's polygons (closed rings).

    Parameters
    ----------
    region : StableRegion
    **attrs
        Extra global attributes (e.g. the model parameters).
    """
    curves = region.curves
    ax = curves.axes
    xn, yn = ax.names
    xu, yu = ax.units
    pts = np.concatenate(curves.branches) if curves.branches else np.zeros((0, 2))
    om = np.concatenate(curves.omegas) if curves.omegas else np.zeros(0)
    sizes = np.array([len(b) for b in curves.branches], dtype=np.int64)
    rings = _rings(region.polygons)
    verts = np.concatenate([r[2] for r in rings]) if rings else np.zeros((0, 2))
    xattrs = {"long_name": f"gain {xn}", "units": xu}
    yattrs = {"long_name": f"gain {yn}", "units": yu}
    ds = xr.Dataset(
        {
            "branch_size": (
                "branch",
                sizes,
                {
                    "long_name": "number of points of each omega > 0 branch piece",
                    "sample_dimension": "point",
                },
            ),
            xn: ("point", pts[:, 0], xattrs),
            yn: ("point", pts[:, 1], yattrs),
            "omega": (
                "point",
                om,
                {
                    "long_name": "crossing frequency: roots +-i omega on the boundary",
                    "units": "rad s-1",
                },
            ),
            f"line_{xn}": (
                (),
                float(curves.line_x),
                {
                    "long_name": f"omega = 0 boundary: the line {xn} = const",
                    "units": xu,
                },
            ),
            "ring_size": (
                "ring",
                np.array([len(r[2]) for r in rings], dtype=np.int64),
                {
                    "long_name": "number of vertices of each stable-set ring",
                    "sample_dimension": "vertex",
                },
            ),
            "ring_polygon": (
                "ring",
                np.array([r[0] for r in rings], dtype=np.int64),
                {"long_name": "index of the polygon the ring belongs to"},
            ),
            "ring_is_hole": (
                "ring",
                np.array([r[1] for r in rings], dtype=np.int8),
                {"long_name": "1 for a hole, 0 for an outer ring", "units": "1"},
            ),
            f"region_{xn}": ("vertex", verts[:, 0], xattrs),
            f"region_{yn}": ("vertex", verts[:, 1], yattrs),
        },
        attrs={
            "title": "Closed-form stability boundary (D-subdivision) and stable set",
            "area": float(region.area),
            "area_units": f"({xu}) ({yu})",
            "area_error_estimate": float(region.error_estimate),
            "empty": int(region.empty),
            "window": region.window,
            "frame": np.asarray(region.frame, float),
            "bbox": np.asarray(region.bbox, float),
            "delay_term": int(curves.term),
            "term_delay": float(curves.tau),
            "omega_max": float(curves.omega_max),
            "chord_tol": float(curves.chord_tol),
            "Conventions": "CF-1.10",
            **attrs,
            **provenance_attrs(what="region_dataset"),
        },
    )
    return ds
