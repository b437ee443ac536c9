"""The ``chart`` command's margin map as plain fields (no xarray, no geometry).

:func:`exoskeleton_chart_fields` is the rightmost root of the assisted model over
a (K_pe, K_de) grid with its CF metadata, as a :class:`~delaystab.store.netcdf.
Fields` that :func:`~delaystab.store.netcdf.write_fields` writes and
:meth:`~delaystab.store.netcdf.Fields.to_xarray` turns into the dataset of
:func:`delaystab.study.charts.exoskeleton_chart`.
"""

from __future__ import annotations

import numpy as np

from ..geometry.axes import GainAxes, exoskeleton_scale
from ..model.models import BodyConstants, assisted_model
from ..spectrum.galerkin import DEFAULT_MODES
from ..spectrum.rightmost import rightmost
from ..spectrum.roots import RightmostResult
from ..store.netcdf import Fields
from ..store.provenance import provenance_attrs
from ..store.registry import attrs

__all__ = [
    "exoskeleton_chart_fields",
    "gain_coords",
    "root_variables",
]


def root_variables(res: RightmostResult, dims: tuple[str, str]) -> dict:
    """The rightmost-root variables of a chart dataset, with CF attributes.

    ``spectral_abscissa`` (1/s), ``frequency`` (rad/s), ``residual`` (1/s²) and
    ``flagged`` (spurious top Galerkin eigenvalue) over ``dims``.
    """
    return {
        "spectral_abscissa": (dims, res.spectral_abscissa, attrs("spectral_abscissa")),
        "frequency": (dims, res.frequency, attrs("frequency")),
        "residual": (dims, res.residual, attrs("residual")),
        "flagged": (dims, res.flagged.astype(np.int8), attrs("flagged")),
    }


def gain_coords(axes: GainAxes, x: np.ndarray, y: np.ndarray) -> dict:
    """The two gain axes as index coordinates, with CF attributes."""
    xn, yn = axes.names
    return {xn: (xn, x, attrs(xn)), yn: (yn, y, attrs(yn))}


def _constants_attrs(c: BodyConstants) -> dict[str, float]:
    """The body constants as dataset attributes."""
    return {
        "mass": c.mass,
        "length": c.length,
        "inertia": c.inertia,
        "gravity": c.gravity,
        "torque_scale": c.torque_scale,
    }


def exoskeleton_chart_fields(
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
) -> Fields:
    """Rightmost root of the assisted model (eq. 27) over a (K_pe, K_de) grid.

    Parameters and content as :func:`delaystab.study.charts.exoskeleton_chart`,
    returned as plain :class:`~delaystab.store.netcdf.Fields`.
    """
    c = constants or BodyConstants()
    kpe = np.asarray(Kpe, float)
    kde = np.asarray(Kde, float)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    dde = assisted_model(Kpb_bar, Kdb_bar, tau_b, P, D, tau_e, c)
    res = rightmost(dde, modes, method=method)
    axes = exoskeleton_scale(c)
    return Fields(
        root_variables(res, axes.names),
        gain_coords(axes, kpe, kde),
        {
            "title": "Stability chart of the exoskeleton-assisted balance model",
            "model": "assisted (Sharafi & Uchida 2023, eq. 27)",
            "Kpb_bar": float(Kpb_bar),
            "Kdb_bar": float(Kdb_bar),
            "tau_b": float(tau_b),
            "tau_e": float(tau_e),
            **_constants_attrs(c),
            "Conventions": "CF-1.10",
            "rightmost_method": method,
            **provenance_attrs(modes=modes, what="exoskeleton_chart"),
        },
    )
