"""The Fig. 7 parameter study: area-map chunks, their HDF5 files, the aggregate.

One *combination* is a gain set (K̄pb, K̄db) with a reflex delay τ_b and an
exoskeleton delay τ_e. For each combination a job computes

* the stable set in the (K_pe, K_de) plane from the closed-form boundary
  (:func:`delaystab.regions.exoskeleton_region`): its exact area and curves;
* a *margin map*: the rightmost root on a grid over a window fitted to that set;
* the grid area of the margin map (sub-cell accuracy), as a cross-check;
* numerical health: the largest polish residual, the agreement of N with N + 4 at
  sampled points, and the number of points whose rightmost Galerkin eigenvalue
  was spurious.

Chunks of combinations are written to one HDF5 file each
(:func:`write_chunk`); :func:`aggregate` stacks them into an :mod:`xarray`
dataset over (``gains``, ``tau_b``, ``tau_e``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import xarray as xr

from .charts import GAIN_ATTRS
from .galerkin import DEFAULT_MODES
from .models import BodyConstants, assisted_model
from .provenance import atomic_path, provenance_attrs
from .stability import missed_roots, rightmost

__all__ = [
    "ComboResult",
    "HealthTolerances",
    "aggregate",
    "compute_chunk",
    "open_boundary",
    "open_margin_map",
    "read_chunk",
    "write_chunk",
]

#: Format version of the chunk files.
CHUNK_FORMAT = 1


@dataclass(frozen=True)
class HealthTolerances:
    """Limits beyond which a combination's numbers are not to be trusted.

    Parameters
    ----------
    max_residual : float
        Largest :math:`|\\Delta(\\lambda)|` at the polished rightmost roots (1/s²).
    max_mode_disagreement : float
        Largest :math:`|\\alpha_N - \\alpha_{N+\\delta}|` at the sampled points (1/s).
    max_unverified_fraction : float
        Largest share of margin-map points whose rightmost Galerkin eigenvalue was
        spurious and whose reported root the argument-principle count could not
        confirm as the rightmost (:func:`delaystab.stability.missed_roots`).
    max_area_disagreement : float
        Largest :math:`|A_{grid}/A_{exact} - 1|` for a non-empty stable set.
    """

    max_residual: float = 1e-6
    max_mode_disagreement: float = 1e-6
    max_unverified_fraction: float = 0.0
    max_area_disagreement: float = 0.02


@dataclass(frozen=True, eq=False)
class ComboResult:
    """Everything computed for one (gains, τ_b, τ_e) combination."""

    tau_b: float
    tau_e: float
    area: float
    area_error: float
    area_grid: float
    empty: bool
    Kpe: np.ndarray
    Kde: np.ndarray
    spectral_abscissa: np.ndarray
    frequency: np.ndarray
    max_residual: float
    mode_disagreement: float
    flagged_points: int
    unverified_points: int
    boundary: np.ndarray = field(repr=False)


def padded_window(
    bbox, frac: float = 0.04, nonnegative: bool = True
) -> tuple[float, float, float, float]:
    """A box ``frac`` larger than ``bbox`` on each side, clipped to gains >= 0."""
    x0, x1, y0, y1 = bbox
    px, py = frac * (x1 - x0), frac * (y1 - y0)
    x0, x1, y0, y1 = x0 - px, x1 + px, y0 - py, y1 + py
    if nonnegative:
        x0, y0 = max(x0, 0.0), max(y0, 0.0)
    return x0, x1, y0, y1


def boundary_polyline(region) -> np.ndarray:
    """Every boundary branch of a region and its ω = 0 line, (m, 2), NaN-separated.

    In the region's user units; the line spans the region's frame.
    """
    curves = region.curves
    parts = []
    for xy in curves.branches:
        parts += [np.asarray(xy, float), np.full((1, 2), np.nan)]
    x0, x1, y0, y1 = region.frame
    if x0 <= curves.line_x <= x1:
        parts += [
            np.array([[curves.line_x, y0], [curves.line_x, y1]]),
            np.full((1, 2), np.nan),
        ]
    return np.concatenate(parts) if parts else np.zeros((0, 2))


def region_outline(region) -> np.ndarray:
    """Outline of the stable set (every polygon ring), (m, 2), NaN-separated."""
    if region.empty:
        return np.zeros((0, 2))
    parts = []
    for poly in getattr(region.polygons, "geoms", [region.polygons]):
        for ring in (poly.exterior, *poly.interiors):
            parts += [np.asarray(ring.coords, float), np.full((1, 2), np.nan)]
    return np.concatenate(parts)


def compute_combination(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    *,
    modes: int = DEFAULT_MODES,
    resolution: int = 101,
    window: str = "first-quadrant",
    constants: BodyConstants | None = None,
    health_modes_offset: int = 4,
) -> ComboResult:
    """Exact region, margin map and health of one combination (see module doc)."""
    from .regions import exoskeleton_region, grid_area

    c = constants or BodyConstants()
    region = exoskeleton_region(
        Kpb_bar, Kdb_bar, tau_b, tau_e, window=window, constants=c
    )
    x0, x1, y0, y1 = padded_window(region.bbox, nonnegative=window == "first-quadrant")
    kpe, kde = np.linspace(x0, x1, resolution), np.linspace(y0, y1, resolution)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    dde = assisted_model(Kpb_bar, Kdb_bar, tau_b, P, D, tau_e, c)
    res = rightmost(dde, modes)
    alpha = res.spectral_abscissa
    area_grid = grid_area(kpe, kde, alpha)
    # N vs N + offset on a fixed 5 x 5 sub-grid
    idx = np.linspace(0, resolution - 1, 5).round().astype(int)
    sample = np.ix_(idx, idx)
    hi = rightmost(dde[sample], modes + health_modes_offset)
    both = ~res.flagged[sample] & ~hi.flagged
    dis = np.abs(alpha[sample] - hi.spectral_abscissa)[both]
    finite_res = res.residual[~res.flagged & np.isfinite(res.residual)]
    return ComboResult(
        tau_b=float(tau_b),
        tau_e=float(tau_e),
        area=float(region.area),
        area_error=float(region.error_estimate),
        area_grid=float(area_grid),
        empty=bool(region.empty),
        Kpe=kpe,
        Kde=kde,
        spectral_abscissa=alpha,
        frequency=res.frequency,
        max_residual=float(finite_res.max()) if finite_res.size else 0.0,
        mode_disagreement=float(dis.max()) if dis.size else 0.0,
        flagged_points=int(res.flagged.sum()),
        unverified_points=int(np.count_nonzero(missed_roots(dde, res))),
        boundary=boundary_polyline(region),
    )


def compute_chunk(
    Kpb_bar: float,
    Kdb_bar: float,
    combos: Sequence[tuple[float, float]],
    *,
    threads: int = 1,
    **kwargs: Any,
) -> list[ComboResult]:
    """:func:`compute_combination` for every (τ_b, τ_e) of a chunk.

    ``threads`` worker threads share the combinations; BLAS is pinned to one thread
    per worker, so the numbers do not depend on ``threads`` (bit for bit).
    """
    from threadpoolctl import threadpool_limits

    def one(tb_te: tuple[float, float]) -> ComboResult:
        return compute_combination(Kpb_bar, Kdb_bar, tb_te[0], tb_te[1], **kwargs)

    with threadpool_limits(limits=1):
        if threads <= 1 or len(combos) == 1:
            return [one(tt) for tt in combos]
        with ThreadPoolExecutor(max_workers=threads) as pool:
            return list(pool.map(one, combos))


_SCALARS = (
    "tau_b",
    "tau_e",
    "area",
    "area_error",
    "area_grid",
    "empty",
    "max_residual",
    "mode_disagreement",
    "flagged_points",
    "unverified_points",
)
_ARRAYS = ("Kpe", "Kde", "spectral_abscissa", "frequency")


def write_chunk(path, results: Sequence[ComboResult], attrs: Mapping[str, Any]) -> None:
    """Write a chunk's combinations to one HDF5 file, atomically.

    Layout: one dataset per quantity with a leading ``combo`` axis; the boundary
    curves of combination ``i`` in ``boundary/{i:03d}`` ((m, 2), NaN-separated
    branches, K_pe and K_de in N·m/rad and N·m·s/rad).
    """
    with atomic_path(path) as tmp, h5py.File(tmp, "w", track_order=True) as f:
        for key, val in attrs.items():
            f.attrs[key] = val
        f.attrs["chunk_format"] = CHUNK_FORMAT
        for name in _SCALARS:
            f.create_dataset(
                name,
                data=np.array([getattr(r, name) for r in results]),
                track_times=False,
            )
        for name in _ARRAYS:
            f.create_dataset(
                name,
                data=np.stack([getattr(r, name) for r in results]),
                track_times=False,
                compression="gzip",
                shuffle=True,
            )
        g = f.create_group("boundary")
        for i, r in enumerate(results):
            g.create_dataset(f"{i:03d}", data=r.boundary, track_times=False)
        _describe_h5(f)


_H5_UNITS = {
    "tau_b": ("reflex delay tau_b", "s"),
    "tau_e": ("exoskeleton delay tau_e", "s"),
    "area": ("exact area of the stable set in the (Kpe, Kde) window", "N2 m2 s rad-2"),
    "area_error": ("error estimate of the exact area", "N2 m2 s rad-2"),
    "area_grid": ("area of {spectral_abscissa < 0} on the margin map", "N2 m2 s rad-2"),
    "empty": ("stable set empty", "1"),
    "max_residual": ("largest |Delta| at polished rightmost roots", "s-2"),
    "mode_disagreement": (
        "largest |alpha_N - alpha_N+offset| at sampled points",
        "s-1",
    ),
    "flagged_points": ("margin-map points with a spurious rightmost eigenvalue", "1"),
    "unverified_points": (
        "flagged points whose root the argument principle did not confirm",
        "1",
    ),
    "Kpe": (GAIN_ATTRS["Kpe"]["long_name"], GAIN_ATTRS["Kpe"]["units"]),
    "Kde": (GAIN_ATTRS["Kde"]["long_name"], GAIN_ATTRS["Kde"]["units"]),
    "spectral_abscissa": ("real part of the rightmost characteristic root", "s-1"),
    "frequency": ("angular frequency |Im| of the rightmost root", "rad s-1"),
}


def _describe_h5(f: h5py.File) -> None:
    for name, (long_name, units) in _H5_UNITS.items():
        if name in f:
            f[name].attrs["long_name"] = long_name
            f[name].attrs["units"] = units


def read_chunk(path) -> dict[str, Any]:
    """A chunk file as a dict of arrays (and ``attrs``, ``boundary`` list)."""
    with h5py.File(path, "r") as f:
        out: dict[str, Any] = {name: f[name][()] for name in (*_SCALARS, *_ARRAYS)}
        out["boundary"] = [f["boundary"][k][()] for k in sorted(f["boundary"])]
        out["attrs"] = dict(f.attrs)
    return out


def health_flags(
    ds_like: Mapping[str, np.ndarray], tol: HealthTolerances, resolution: int
) -> np.ndarray:
    """Bit mask of exceeded tolerances: 1 residual, 2 modes, 4 unverified, 8 area."""
    flags = np.zeros(np.shape(ds_like["area"]), dtype=np.int8)
    flags |= np.where(ds_like["max_residual"] > tol.max_residual, 1, 0).astype(np.int8)
    flags |= np.where(
        ds_like["mode_disagreement"] > tol.max_mode_disagreement, 2, 0
    ).astype(np.int8)
    frac = ds_like["unverified_points"] / float(resolution**2)
    flags |= np.where(frac > tol.max_unverified_fraction, 4, 0).astype(np.int8)
    area, grid = ds_like["area"], ds_like["area_grid"]
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(area > 0, np.abs(grid / area - 1.0), 0.0)
    flags |= np.where(rel > tol.max_area_disagreement, 8, 0).astype(np.int8)
    return flags


HEALTH_MEANINGS = (
    "polish_residual mode_disagreement unverified_points area_disagreement"
)


def aggregate(
    chunk_files: Mapping[str, Sequence[str | Path]],
    gains: Mapping[str, Sequence[float]],
    tau_b: np.ndarray,
    tau_e: np.ndarray,
    *,
    tolerances: HealthTolerances,
    resolution: int,
    config: Mapping[str, Any] | None = None,
    modes: int,
) -> xr.Dataset:
    """Stack chunk files into the ``areas`` dataset over (gains, tau_b, tau_e).

    Parameters
    ----------
    chunk_files : mapping
        Gain-set name to the list of its chunk files.
    gains : mapping
        Gain-set name to (K̄pb, K̄db), in the order of the ``gains`` dimension.
    tau_b, tau_e : 1-D arrays
        The delay axes.
    """
    names = list(gains)
    shape = (len(names), len(tau_b), len(tau_e))
    fields = {
        k: np.full(shape, np.nan)
        for k in (
            "area",
            "area_error",
            "area_grid",
            "max_residual",
            "mode_disagreement",
            "flagged_points",
            "unverified_points",
        )
    }
    empty = np.zeros(shape, dtype=bool)
    filled = np.zeros(shape, dtype=bool)
    for g, name in enumerate(names):
        for path in chunk_files[name]:
            data = read_chunk(path)
            ib = _index_of(tau_b, data["tau_b"], path, "tau_b")
            ie = _index_of(tau_e, data["tau_e"], path, "tau_e")
            for key, arr in fields.items():
                arr[g, ib, ie] = data[key]
            empty[g, ib, ie] = data["empty"]
            filled[g, ib, ie] = True
    if not filled.all():
        missing = np.argwhere(~filled)[0]
        raise ValueError(
            f"no chunk holds combination {names[missing[0]]}, "
            f"tau_b={tau_b[missing[1]]}, tau_e={tau_e[missing[2]]}"
        )
    health = health_flags(fields, tolerances, resolution)
    with np.errstate(divide="ignore"):
        log10 = np.where(fields["area"] > 0, np.log10(fields["area"]), np.nan)
    dims = ("gains", "tau_b", "tau_e")
    aunits = "N2 m2 s rad-2"
    ds = xr.Dataset(
        {
            "area": (
                dims,
                fields["area"],
                {
                    "long_name": "exact area of the stable (Kpe, Kde) set",
                    "units": aunits,
                },
            ),
            "area_grid": (
                dims,
                fields["area_grid"],
                {
                    "long_name": "area of the stable set from the margin map",
                    "units": aunits,
                },
            ),
            "area_error": (
                dims,
                fields["area_error"],
                {"long_name": "error estimate of the exact area", "units": aunits},
            ),
            "log10_area": (
                dims,
                log10,
                {
                    "long_name": "log10 of the exact area (NaN where empty)",
                    "units": "1",
                },
            ),
            "empty": (
                dims,
                empty.astype(np.int8),
                {"long_name": "stable set empty (1) or not (0)", "units": "1"},
            ),
            "max_residual": (
                dims,
                fields["max_residual"],
                {
                    "long_name": "largest |Delta| at polished rightmost roots",
                    "units": "s-2",
                },
            ),
            "mode_disagreement": (
                dims,
                fields["mode_disagreement"],
                {
                    "long_name": "largest |alpha_N - alpha_N+offset| at sampled points",
                    "units": "s-1",
                },
            ),
            "flagged_points": (
                dims,
                fields["flagged_points"].astype(np.int64),
                {
                    "long_name": "margin-map points with spurious rightmost eigenvalue",
                    "units": "1",
                },
            ),
            "unverified_points": (
                dims,
                fields["unverified_points"].astype(np.int64),
                {
                    "long_name": "flagged points whose root the argument principle "
                    "did not confirm as the rightmost",
                    "units": "1",
                },
            ),
            "health": (
                dims,
                health,
                {
                    "long_name": "numerical health: 0 healthy, else bit mask of "
                    "exceeded tolerances",
                    "units": "1",
                    "flag_masks": np.array([1, 2, 4, 8], np.int8),
                    "flag_meanings": HEALTH_MEANINGS,
                },
            ),
        },
        coords={
            "gains": (
                "gains",
                np.array(names, dtype=object),
                {"long_name": "reflex gain set", "units": "1"},
            ),
            "tau_b": (
                "tau_b",
                np.asarray(tau_b, float),
                {"long_name": "reflex delay tau_b", "units": "s"},
            ),
            "tau_e": (
                "tau_e",
                np.asarray(tau_e, float),
                {"long_name": "exoskeleton delay tau_e", "units": "s"},
            ),
            "Kpb": (
                "gains",
                np.array([gains[n][0] for n in names], float),
                {"long_name": "reflex activation gain Kpb_bar", "units": "rad-1"},
            ),
            "Kdb": (
                "gains",
                np.array([gains[n][1] for n in names], float),
                {"long_name": "reflex activation gain Kdb_bar", "units": "s rad-1"},
            ),
        },
        attrs={
            "title": "Area of the stable exoskeleton-gain region (Sharafi & Uchida "
            "2023, Fig. 7)",
            "Conventions": "CF-1.10",
            "margin_map_resolution": int(resolution),
            **{f"tolerance_{k}": v for k, v in vars(tolerances).items()},
            **provenance_attrs(modes=modes, config=config, what="aggregate areas"),
        },
    )
    return ds


def _index_of(axis: np.ndarray, values: np.ndarray, path, name: str) -> np.ndarray:
    axis = np.asarray(axis, float)
    idx = np.searchsorted(axis, values)
    idx = np.clip(idx, 0, len(axis) - 1)
    left = np.clip(idx - 1, 0, len(axis) - 1)
    best = np.where(np.abs(axis[left] - values) < np.abs(axis[idx] - values), left, idx)
    if not np.allclose(axis[best], values, rtol=0, atol=1e-12):
        raise ValueError(
            f"{path}: {name} values {values} are not on the configured "
            f"axis (stale chunk file?)"
        )
    return best


def _find_combo(results_dir, gains: str, tau_b: float, tau_e: float):
    folder = Path(results_dir) / "area_map" / gains
    files = sorted(folder.glob("chunk_*.h5"))
    if not files:
        raise FileNotFoundError(f"no chunk files for gain set {gains!r} in {folder}")
    for path in files:
        with h5py.File(path, "r") as f:
            tb, te = f["tau_b"][()], f["tau_e"][()]
        hit = np.flatnonzero(
            np.isclose(tb, tau_b, rtol=0, atol=1e-9)
            & np.isclose(te, tau_e, rtol=0, atol=1e-9)
        )
        if hit.size:
            return path, int(hit[0])
    raise KeyError(
        f"combination gains={gains!r}, tau_b={tau_b}, tau_e={tau_e} is not in {folder}"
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
    path, i = _find_combo(results_dir, gains, tau_b, tau_e)
    with h5py.File(path, "r") as f:
        alpha = f["spectral_abscissa"][i]
        kpe, kde = f["Kpe"][i], f["Kde"][i]
        attrs = {k: f[k][i].item() for k in ("tau_b", "tau_e", "area", "area_grid")}
        attrs.update(
            {
                k: f.attrs[k]
                for k in ("gains", "Kpb_bar", "Kdb_bar", "galerkin_modes")
                if k in f.attrs
            }
        )
    return xr.DataArray(
        alpha,
        dims=("Kpe", "Kde"),
        coords={
            "Kpe": ("Kpe", kpe, GAIN_ATTRS["Kpe"]),
            "Kde": ("Kde", kde, GAIN_ATTRS["Kde"]),
        },
        name="spectral_abscissa",
        attrs={
            "long_name": "real part of the rightmost characteristic root",
            "units": "s-1",
            **attrs,
        },
    )


def open_boundary(results_dir, gains: str, tau_b: float, tau_e: float) -> np.ndarray:
    """The closed-form boundary of one combination: (m, 2), NaN between branches."""
    path, i = _find_combo(results_dir, gains, tau_b, tau_e)
    with h5py.File(path, "r") as f:
        return f["boundary"][f"{i:03d}"][()]


def chunk_attrs(
    gains: str,
    pair: Sequence[float],
    chunk: int,
    *,
    modes: int,
    resolution: int,
    window: str,
    config: Mapping[str, Any] | None,
) -> dict[str, Any]:
    """Attributes of a chunk file (provenance included)."""
    return {
        "gains": gains,
        "Kpb_bar": float(pair[0]),
        "Kdb_bar": float(pair[1]),
        "chunk": int(chunk),
        "resolution": int(resolution),
        "window": window,
        **provenance_attrs(
            modes=modes, config=config, what=f"area map {gains} chunk {chunk}"
        ),
    }
