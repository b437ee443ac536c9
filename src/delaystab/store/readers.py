"""Readers of the workflow's results: one combination of the area map at a time.

``results/areas.nc`` opens with :func:`xarray.open_dataset`; the per-combination
data (margin maps, boundaries, outlines) live in the chunk files, and these
functions find them by gain-set name and delays. They only read the chunk files
that ``areas.nc`` indexes (with their SHA-256), so a reader never returns a
leftover of an earlier configuration or a file changed after the aggregate; a
damaged file is named, with how to rebuild it.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import xarray as xr

from .integrity import (
    DamagedFileError,
    StaleResultError,
    content_sha256,
    file_sha256,
    problem,
)
from .layout import AREAS
from .registry import attrs

__all__ = [
    "find_combination",
    "locate",
    "open_boundary",
    "open_margin_map",
    "open_outline",
    "read_polyline",
]


def _index(results_dir) -> tuple[Path, dict[str, list[list[str]]]]:
    """The chunk index of ``results/areas.nc``: what the current results hold."""
    areas = Path(results_dir) / AREAS
    if not areas.exists():
        raise FileNotFoundError(
            f"{areas} not found: the readers return what the aggregate indexed; run "
            "`snakemake -j2 results/areas.nc` first"
        )
    why = problem(areas)
    if why is not None:
        raise DamagedFileError(
            f"{areas}: damaged: {why}; delete it and run snakemake again (it is "
            "rebuilt from the chunk files)"
        )
    with h5py.File(areas, "r") as f:
        text = f.attrs.get("chunk_index")
    if text is None:
        raise StaleResultError(
            f"{areas} has no chunk index (written by delaystab 0.1): run "
            "`snakemake -j2 results/areas.nc --forcerun aggregate_areas` to index it"
        )
    return areas, json.loads(text)


def find_combination(
    results_dir, gains: str, tau_b: float, tau_e: float
) -> tuple[Path, int]:
    """The chunk file and index that hold one (gains, τ_b, τ_e) combination.

    Only the chunk files that ``results/areas.nc`` indexes count, and each must
    still be the file that was indexed (same content digest): leftovers of an earlier
    configuration are never returned. Delays are matched to 1e-9 s.

    Raises
    ------
    FileNotFoundError
        No ``results/areas.nc`` (the workflow has not been run).
    StaleResultError
        The gain set is not in the current results, or its chunk file changed
        after the aggregate (a :class:`KeyError`).
    KeyError
        The delays are not a combination of the current results.
    """
    root = Path(results_dir)
    areas, index = _index(root)
    if gains not in index:
        raise StaleResultError(
            f"gain set {gains!r} is not in the current results ({areas} has "
            f"{', '.join(index) or 'none'}); files under {root / 'area_map' / gains} "
            "would be leftovers of another configuration"
        )
    sha = {root / rel: digest for rel, digest in index[gains]}
    path, i = locate(list(sha), tau_b, tau_e, where=f"gains={gains!r}", folder=areas)
    # a content digest; indexes written by earlier builds hold the file bytes' digest
    try:
        digest = content_sha256(path)  # reads every value: checks every checksum
    except Exception as err:  # a Fletcher-32 mismatch, or any other damage
        raise DamagedFileError(
            f"{path}: damaged chunk file: HDF5 cannot read it "
            f"({type(err).__name__}: {err}); delete it and run snakemake again to "
            "rebuild it"
        ) from None
    if sha[path] not in (digest, file_sha256(path)):
        raise StaleResultError(
            f"{path} is not the file {areas} was made from (it changed or is "
            "missing since): run snakemake again to bring them together"
        )
    return path, i


def locate(files, tau_b: float, tau_e: float, *, where: str = "", folder=None):
    """The first of ``files`` holding (τ_b, τ_e) (to 1e-9 s) and its index."""
    for path in files:
        if not Path(path).exists():
            continue
        why = problem(path, data=False)  # the values are checked when read
        if why is not None:
            raise DamagedFileError(
                f"{path}: damaged chunk file: {why}; delete it and run snakemake "
                "again to rebuild it"
            )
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
