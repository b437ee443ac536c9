"""Stability charts: the rightmost root over a plane of exoskeleton gains."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .galerkin import DEFAULT_MODES
from .models import BodyConstants, assisted_model
from .provenance import atomic_path, provenance_attrs
from .stability import RightmostResult, rightmost

__all__ = ["exoskeleton_chart", "write_netcdf"]

GAIN_ATTRS = {
    "Kpe": {"long_name": "exoskeleton proportional gain K_pe", "units": "N m rad-1"},
    "Kde": {"long_name": "exoskeleton derivative gain K_de", "units": "N m s rad-1"},
}


def root_variables(res: RightmostResult, dims: tuple[str, str]) -> dict:
    """The rightmost-root variables of a chart dataset, with CF attributes.

    ``spectral_abscissa`` (1/s), ``frequency`` (rad/s), ``residual`` (1/s²) and
    ``flagged`` (spurious top Galerkin eigenvalue) over ``dims``.
    """
    return {
        "spectral_abscissa": (
            dims,
            res.spectral_abscissa,
            {
                "long_name": "real part of the rightmost characteristic root",
                "units": "s-1",
            },
        ),
        "frequency": (
            dims,
            res.frequency,
            {
                "long_name": "angular frequency |Im| of the rightmost root",
                "units": "rad s-1",
            },
        ),
        "residual": (
            dims,
            res.residual,
            {
                "long_name": "|characteristic function| at the polished root",
                "units": "s-2",
            },
        ),
        "flagged": (
            dims,
            res.flagged.astype(np.int8),
            {
                "long_name": "rightmost Galerkin eigenvalue spurious (1) or not",
                "units": "1",
            },
        ),
    }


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
    method : {"fast", "eig"}
        Passed to :func:`~delaystab.stability.rightmost`: the reduced-matrix engine
        (default) or the reference eigenvalues of the full Galerkin matrices.

    Returns
    -------
    xarray.Dataset
        Dims ``Kpe``, ``Kde``; variables ``spectral_abscissa`` (1/s), ``frequency``
        (rad/s), ``residual`` and ``flagged``.
    """
    c = constants or BodyConstants()
    kpe = np.asarray(Kpe, float)
    kde = np.asarray(Kde, float)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    dde = assisted_model(Kpb_bar, Kdb_bar, tau_b, P, D, tau_e, c)
    res = rightmost(dde, modes, method=method)
    dims = ("Kpe", "Kde")
    ds = xr.Dataset(
        root_variables(res, dims),
        coords={
            "Kpe": ("Kpe", kpe, GAIN_ATTRS["Kpe"]),
            "Kde": ("Kde", kde, GAIN_ATTRS["Kde"]),
        },
        attrs={
            "title": "Stability chart of the exoskeleton-assisted balance model",
            "model": "assisted (Sharafi & Uchida 2023, eq. 27)",
            "Kpb_bar": float(Kpb_bar),
            "Kdb_bar": float(Kdb_bar),
            "tau_b": float(tau_b),
            "tau_e": float(tau_e),
            "mass": c.mass,
            "length": c.length,
            "inertia": c.inertia,
            "gravity": c.gravity,
            "torque_scale": c.torque_scale,
            "Conventions": "CF-1.10",
            "rightmost_method": method,
            **provenance_attrs(modes=modes, what="exoskeleton_chart"),
        },
    )
    return ds


def write_netcdf(ds: xr.Dataset, path) -> None:
    """Write a dataset as NetCDF-4 (h5netcdf), atomically."""
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
