"""Readers of the workflow's results: one combination of the area map at a time.

``results/areas.nc`` opens with :func:`xarray.open_dataset`; the per-combination
data (margin maps, boundaries, outlines) live in the chunk files, and these
functions find them by gain-set name and delays.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import xarray as xr

from .registry import attrs

__all__ = [
    "find_combination",
    "locate",
    "open_boundary",
    "open_margin_map",
    "open_outline",
    "read_polyline",
]


def find_combination(
    results_dir, gains: str, tau_b: float, tau_e: float
) -> tuple[Path, int]:
    """The chunk file and index that hold one (gains, τ_b, τ_e) combination.

    Delays are matched to 1e-9 s. Raises :class:`FileNotFoundError` when the gain
    set has no chunk files and :class:`KeyError` when no file holds the delays.
    """
    folder = Path(results_dir) / "area_map" / gains
    files = sorted(folder.glob("chunk_*.h5"))
    if not files:
        raise FileNotFoundError(f"no chunk files for gain set {gains!r} in {folder}")
    return locate(files, tau_b, tau_e, where=f"gains={gains!r}", folder=folder)


def locate(files, tau_b: float, tau_e: float, *, where: str = "", folder=None):
    """The first of ``files`` holding (τ_b, τ_e) (to 1e-9 s) and its index."""
    for path in files:
        with h5py.File(path, "r") as f:
            tb, te = f["tau_b"][()], f["tau_e"][()]
        hit = np.flatnonzero(
            np.isclose(tb, tau_b, rtol=0, atol=1e-9)
            & np.isclose(te, tau_e, rtol=0, atol=1e-9)
        )
        if hit.size:
            return Path(path), int(hit[0])
    place = folder if folder is not None else ", ".join(str(f) for f in files)
    raise KeyError(
        f"combination {where}, tau_b={tau_b}, tau_e={tau_e} is not in {place}"
    )


def open_margin_map(
    results_dir, gains: str, tau_b: float, tau_e: float
) -> xr.DataArray:
    """The margin map of one combination as a DataArray over (``Kpe``, ``Kde``).

    Parameters
    ----------
    results_dir : path
        The workflow's ``results`` folder.
    gains : str
        Gain-set name (a key of ``reflex_gains``).
    tau_b, tau_e : float
        Delays in s, as on the configured axes (matched to 1e-9 s).

    Returns
    -------
    xarray.DataArray
        ``spectral_abscissa`` (1/s) with coordinates ``Kpe``, ``Kde`` and the
        combination's area, delays and gains as attributes.
    """
    path, i = find_combination(results_dir, gains, tau_b, tau_e)
    with h5py.File(path, "r") as f:
        alpha = f["spectral_abscissa"][i]
        kpe, kde = f["Kpe"][i], f["Kde"][i]
        extra = {k: f[k][i].item() for k in ("tau_b", "tau_e", "area", "area_grid")}
        extra.update(
            {
                k: f.attrs[k]
                for k in ("gains", "Kpb_bar", "Kdb_bar", "galerkin_modes")
                if k in f.attrs
            }
        )
    return xr.DataArray(
        alpha,
        dims=("Kpe", "Kde"),
        coords={"Kpe": ("Kpe", kpe, attrs("Kpe")), "Kde": ("Kde", kde, attrs("Kde"))},
        name="spectral_abscissa",
        attrs=attrs("spectral_abscissa", **extra),
    )


def _polyline(results_dir, group: str, gains: str, tau_b: float, tau_e: float):
    return read_polyline(*find_combination(results_dir, gains, tau_b, tau_e), group)


def read_polyline(path, i: int, group: str) -> np.ndarray:
    """Polyline ``group`` (``boundary`` or ``outline``) of combination ``i``."""
    with h5py.File(path, "r") as f:
        if group not in f:
            raise KeyError(
                f"{path} has no {group!r} group (written by an older version); "
                "delete it and rerun the workflow to rebuild it"
            )
        return f[group][f"{i:03d}"][()]


def open_boundary(results_dir, gains: str, tau_b: float, tau_e: float) -> np.ndarray:
    """The closed-form boundary of one combination: (m, 2), NaN between branches.

    Every D-subdivision branch in the combination's frame and its ω = 0 line, in
    (K_pe, K_de) units.
    """
    return _polyline(results_dir, "boundary", gains, tau_b, tau_e)


def open_outline(results_dir, gains: str, tau_b: float, tau_e: float) -> np.ndarray:
    """The outline of one combination's stable set: (m, 2), NaN between rings."""
    return _polyline(results_dir, "outline", gains, tau_b, tau_e)
