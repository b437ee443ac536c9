"""Stability charts: the rightmost root over a gain plane, with its exact boundary.

A chart dataset holds the margin map (the rightmost root at every grid point, from
:func:`delaystab.spectrum.rightmost`) over two gains and, for the charts of the
workflow, the closed-form boundary and the outline of the stable set. The charts
of Figs. 2 (PDA pendulum), 3(b) (reflex model) and 4–5 (assisted model) are
:func:`pendulum_chart`, :func:`reflex_chart` and :func:`exoskeleton_panel`;
:func:`exoskeleton_chart` is a bare margin map on a given grid (the ``chart``
command).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from ..geometry.axes import GainAxes, exoskeleton_scale, pendulum_scale, reflex_scale
from ..geometry.outline import boundary_polyline, padded_window, region_outline
from ..geometry.regions import StableRegion, exoskeleton_region, stable_region
from ..model.dde import LinearDDE
from ..model.models import BodyConstants, assisted_model, pendulum_pda, reflex_model
from ..spectrum.galerkin import DEFAULT_MODES
from ..spectrum.rightmost import rightmost
from ..store.provenance import provenance_attrs
from ..store.registry import axis_attrs
from .chart_fields import (
    exoskeleton_chart_fields,
    gain_coords,
    root_variables,
)

__all__ = [
    "exoskeleton_chart",
    "exoskeleton_panel",
    "pendulum_chart",
    "reflex_chart",
    "root_variables",
]

Model = Callable[[np.ndarray, np.ndarray], LinearDDE]


def exoskeleton_chart(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    Kpe: np.ndarray,
    Kde: np.ndarray,
    *,
    modes: int = DEFAULT_MODES,
    constants: BodyConstants | None = None,
    method: str = "fast",
) -> xr.Dataset:
    """Rightmost root of the assisted model (eq. 27) over a (K_pe, K_de) grid.

    Parameters
    ----------
    Kpb_bar, Kdb_bar : float
        Reflex activation gains.
    tau_b, tau_e : float
        Reflex and exoskeleton delays in s.
    Kpe, Kde : 1-D array
        Grid axes in N·m/rad and N·m·s/rad.
    modes : int
        Galerkin order.
    constants : BodyConstants, optional
    method : {"fast", "reduced", "eig"}
        Passed to :func:`~delaystab.spectrum.rightmost`: the tracking engine
        (default), the reduced eigensolve, or the reference eigenvalues of the full
        Galerkin matrices.

    Returns
    -------
    xarray.Dataset
        Dims ``Kpe``, ``Kde``; variables ``spectral_abscissa`` (1/s), ``frequency``
        (rad/s), ``residual`` and ``flagged``.
    """
    return exoskeleton_chart_fields(
        Kpb_bar,
        Kdb_bar,
        tau_b,
        tau_e,
        Kpe,
        Kde,
        modes=modes,
        constants=constants,
        method=method,
    ).to_xarray()


def _chart_dataset(
    name: str,
    region: StableRegion,
    axes: GainAxes,
    model: Model,
    window: Sequence[float],
    *,
    resolution: int,
    modes: int,
    config: Mapping[str, Any] | None,
    extra: Mapping[str, Any],
) -> xr.Dataset:
    """Margin map over ``window`` plus the region's boundary and outline."""
    dims = axes.names
    x = np.linspace(window[0], window[1], resolution)
    y = np.linspace(window[2], window[3], resolution)
    res = rightmost(model(*np.meshgrid(x, y, indexing="ij")), modes)
    poly = region_outline(region)
    curves = boundary_polyline(region)
    curve_vars = {}
    for kind, dim, pts in (
        ("boundary", "boundary_point", poly),
        ("dsubdivision", "curve_point", curves),
    ):
        for k, suffix in enumerate("xy"):
            curve_vars[f"{kind}_{suffix}"] = (
                dim,
                pts[:, k],
                axis_attrs(kind, dims[k]),
            )
    return xr.Dataset(
        {**root_variables(res, dims), **curve_vars},
        coords=gain_coords(axes, x, y),
        attrs={
            "chart": name,
            **extra,
            "stable_area": float(region.area),
            "stable_area_error": float(region.error_estimate),
            "stable_set_empty": int(region.empty),
            **provenance_attrs(modes=modes, config=config, what=f"chart {name}"),
        },
    )


def pendulum_chart(
    Kab: float,
    tau: float,
    window: Sequence[float],
    *,
    resolution: int,
    modes: int,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """Fig. 2: the PDA pendulum over (K_pb, K_db) in ``window`` (N·m units)."""
    axes = pendulum_scale()
    region = stable_region(pendulum_pda(0.0, 0.0, Kab, tau), 0, axes=axes, clip=window)

    def model(X, Y):
        return pendulum_pda(X, Y, Kab, tau)

    extra = {"model": "PDA inverted pendulum (Sec. II-A)", "Kab": Kab, "tau": tau}
    return _chart_dataset(
        "fig2",
        region,
        axes,
        model,
        window,
        resolution=resolution,
        modes=modes,
        config=config,
        extra=extra,
    )


def reflex_chart(
    tau_b: float,
    window: Sequence[float],
    points: Mapping[str, Sequence[float]],
    *,
    resolution: int,
    modes: int,
    constants: BodyConstants,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """Fig. 3(b): the unassisted model over (K̄pb, K̄db) in ``window``.

    ``points`` (name: [K̄pb, K̄db]) are recorded for the figure to mark.
    """
    axes = reflex_scale(constants)
    region = stable_region(
        reflex_model(0.0, 0.0, tau_b, constants), 0, axes=axes, clip=window
    )

    def model(X, Y):
        return reflex_model(X, Y, tau_b, constants)

    extra = {
        "model": "unassisted biomechanical model (eq. 23)",
        "tau_b": tau_b,
        "points": repr({k: list(v) for k, v in points.items()}),
    }
    return _chart_dataset(
        "fig3b",
        region,
        axes,
        model,
        window,
        resolution=resolution,
        modes=modes,
        config=config,
        extra=extra,
    )


def exoskeleton_panel(
    name: str,
    gains: str,
    pair: Sequence[float],
    tau_b: float,
    tau_e: float,
    *,
    resolution: int,
    modes: int,
    constants: BodyConstants,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """A panel of Figs. 4–5: the assisted model over a window fitted to its region."""
    axes = exoskeleton_scale(constants)
    region = exoskeleton_region(pair[0], pair[1], tau_b, tau_e, constants=constants)

    def model(X, Y):
        return assisted_model(pair[0], pair[1], tau_b, X, Y, tau_e, constants)

    extra = {
        "model": "exoskeleton-assisted model (eq. 27)",
        "gains": gains,
        "Kpb_bar": float(pair[0]),
        "Kdb_bar": float(pair[1]),
        "tau_b": tau_b,
        "tau_e": tau_e,
    }
    return _chart_dataset(
        name,
        region,
        axes,
        model,
        padded_window(region.bbox),
        resolution=resolution,
        modes=modes,
        config=config,
        extra=extra,
    )
