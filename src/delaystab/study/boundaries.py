"""Boundary curves and stable polygons as an xarray dataset (CF ragged arrays)."""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
import xarray as xr

from ..geometry.regions import StableRegion
from ..store.provenance import provenance_attrs
from ..store.registry import attrs, axis_attrs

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


def region_dataset(region: StableRegion, **extra: Any) -> xr.Dataset:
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
    **extra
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
    xattrs, yattrs = axis_attrs("gain", xn), axis_attrs("gain", yn)
    ds = xr.Dataset(
        {
            "branch_size": (
                "branch",
                sizes,
                attrs("branch_size", sample_dimension="point"),
            ),
            xn: ("point", pts[:, 0], xattrs),
            yn: ("point", pts[:, 1], yattrs),
            "omega": ("point", om, attrs("omega")),
            f"line_{xn}": ((), float(curves.line_x), axis_attrs("line", xn)),
            "ring_size": (
                "ring",
                np.array([len(r[2]) for r in rings], dtype=np.int64),
                attrs("ring_size", sample_dimension="vertex"),
            ),
            "ring_polygon": (
                "ring",
                np.array([r[0] for r in rings], dtype=np.int64),
                attrs("ring_polygon"),
            ),
            "ring_is_hole": (
                "ring",
                np.array([r[1] for r in rings], dtype=np.int8),
                attrs("ring_is_hole"),
            ),
            f"region_{xn}": ("vertex", verts[:, 0], axis_attrs("region", xn)),
            f"region_{yn}": ("vertex", verts[:, 1], axis_attrs("region", yn)),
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
            # -1: the gain plane of a vector system (no delay term of its own)
            "delay_term": -1 if curves.term is None else int(curves.term),
            "term_delay": float(curves.tau),
            "omega_max": float(curves.omega_max),
            "chord_tol": float(curves.chord_tol),
            "Conventions": "CF-1.10",
            **extra,
            **provenance_attrs(what="region_dataset"),
        },
    )
    return ds
