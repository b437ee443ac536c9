"""The ``chart`` margin map of any linear model over its gain plane.

The rightmost root of a :class:`~delaystab.model.system.DelaySystem` over a grid of
plane gains :math:`(g_1, g_2)` = :math:`(K_{pe}, K_{de})`, as plain fields with the
variable names of the scalar chart (:mod:`~delaystab.study.chart_fields`), except
that the residual is the scale-free ``relative_residual`` (the units of
:math:`|\\det\\Delta|` depend on the model).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from ..geometry.outline import boundary_polyline, padded_window, region_outline
from ..geometry.regions import stable_region
from ..model.system import DelaySystem
from ..spectrum.planemap import margin_map
from ..spectrum.system import DEFAULT_NODES, relative_residual, rightmost_system
from ..store.netcdf import Fields
from ..store.provenance import provenance_attrs
from ..store.registry import attrs, axis_attrs
from .chart_fields import gain_coords, root_variables
from .models import plane_axes

__all__ = ["CHART_METHODS", "model_chart_fields", "model_panel"]

#: ``fast``: certified tracking (:func:`~delaystab.spectrum.planemap.margin_map`);
#: ``eig``: the reference, collocation of every point
#: (:func:`~delaystab.spectrum.system.rightmost_system`), no certificate.
CHART_METHODS = ("fast", "eig")


def model_chart_fields(
    system: DelaySystem,
    Kpe,
    Kde,
    *,
    nodes: int = DEFAULT_NODES,
    description: Mapping[str, object] | None = None,
    method: str = "fast",
) -> Fields:
    """Rightmost root of ``system`` over the grid ``Kpe`` × ``Kde`` of plane gains.

    Parameters
    ----------
    system : DelaySystem
        One system with a gain plane (its own gains are replaced).
    Kpe, Kde : array_like
        The two gain axes (1-D), :math:`g_1` and :math:`g_2`.
    nodes : int
        Collocation intervals N.
    description : mapping, optional
        Extra dataset attributes (the model and its parameters).
    method : {"fast", "eig"}
        ``fast``: rows tracked from their neighbours and each point certified by
        an argument-principle count (``certified`` 1), the reference where a
        certificate fails; ``eig``: the reference at every point (``certified``
        0 everywhere: no count is made).
    """
    if method not in CHART_METHODS:
        raise ValueError(f"method: got {method!r}; must be one of {CHART_METHODS}")
    if system.plane is None:
        raise ValueError("plane: the model has no gain plane to chart")
    if system.shape != ():
        raise ValueError(f"system: one system, got batch shape {system.shape}")
    kpe = np.asarray(Kpe, float)
    kde = np.asarray(Kde, float)
    if method == "fast":
        fast = margin_map(system, kpe, kde, nodes)
        res, rel, certified = fast.result, fast.relative_residual, fast.verified
        how = "certified tracking: Newton on det along Kpe + argument-principle count"
    else:
        P, D = np.meshgrid(kpe, kde, indexing="ij")
        batch = system.with_gains(P, D)
        res = rightmost_system(batch, nodes)
        rel = relative_residual(batch, np.nan_to_num(res.root))
        rel = np.where(np.isfinite(res.root), rel, np.nan)
        certified = np.zeros(res.root.shape, bool)
        how = "chebyshev collocation + Newton on det"
    dims = ("Kpe", "Kde")
    return Fields(
        {
            "spectral_abscissa": (
                dims,
                res.spectral_abscissa,
                attrs("spectral_abscissa"),
            ),
            "frequency": (dims, res.frequency, attrs("frequency")),
            "relative_residual": (dims, rel, attrs("relative_residual")),
            "flagged": (dims, res.flagged.astype(np.int8), attrs("flagged")),
            "certified": (dims, certified.astype(np.int8), attrs("certified")),
        },
        {"Kpe": ("Kpe", kpe, attrs("Kpe")), "Kde": ("Kde", kde, attrs("Kde"))},
        {
            "title": "Stability chart of a linear delay model over its gain plane",
            **dict(description or {}),
            "states": system.n,
            "plane_tau": system.plane.tau,
            "Conventions": "CF-1.10",
            "rightmost_method": how,
            **provenance_attrs(modes=nodes, what="model_chart"),
        },
    )


def model_panel(
    name: str,
    gains: str,
    system: DelaySystem,
    tau_b: float,
    tau_e: float,
    *,
    resolution: int,
    modes: int,
    config: Mapping[str, object] | None = None,
    description: Mapping[str, object] | None = None,
) -> xr.Dataset:
    """A Fig. 4/5-type panel of any model: margin map and exact boundary.

    The chart dataset of :func:`delaystab.study.charts.exoskeleton_panel` (same
    variables, dimensions and attributes ``gains``, ``tau_b``, ``tau_e``,
    ``stable_area``) for one system with a PD plane
    :math:`(K_{pe}, K_{de})`: the stable set from
    :func:`~delaystab.geometry.regions.stable_region` on the system, the margin
    map by certified tracking (:func:`~delaystab.spectrum.planemap.margin_map`)
    over the padded bounding box of the set, plus ``relative_residual`` and
    ``certified``; ``description`` (the model) goes into the attributes.
    """
    axes = plane_axes()
    region = stable_region(system, None, window="first-quadrant", axes=axes)
    x0, x1, y0, y1 = padded_window(region.bbox)
    x = np.linspace(x0, x1, resolution)
    y = np.linspace(y0, y1, resolution)
    fast = margin_map(system, x, y, modes)
    dims = axes.names
    variables = root_variables(fast.result, dims)
    variables["relative_residual"] = (
        dims,
        fast.relative_residual,
        attrs("relative_residual"),
    )
    variables["certified"] = (dims, fast.verified.astype(np.int8), attrs("certified"))
    for kind, dim, pts in (
        ("boundary", "boundary_point", region_outline(region)),
        ("dsubdivision", "curve_point", boundary_polyline(region)),
    ):
        for k, suffix in enumerate("xy"):
            variables[f"{kind}_{suffix}"] = (dim, pts[:, k], axis_attrs(kind, dims[k]))
    return xr.Dataset(
        variables,
        coords=gain_coords(axes, x, y),
        attrs={
            "chart": name,
            **dict(description or {}),
            "gains": gains,
            "tau_b": float(tau_b),
            "tau_e": float(tau_e),
            "states": system.n,
            "stable_area": float(region.area),
            "stable_area_error": float(region.error_estimate),
            "stable_set_empty": int(region.empty),
            **provenance_attrs(modes=modes, config=config, what=f"chart {name}"),
        },
    )
