"""The aggregate of the Fig. 7 study: every chunk into one dataset and two tables.

:func:`aggregate` stacks the chunk files of every gain set into the ``areas``
dataset over (``gains``, ``tau_b``, ``tau_e``) (``results/areas.nc``);
:func:`areas_table` and :func:`health_table` are its long-format CSV rows.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..store.chunks import read_chunk
from ..store.integrity import content_sha256
from ..store.provenance import provenance_attrs
from ..store.registry import attrs
from .health import (
    HEALTH_MASKS,
    HEALTH_MEANINGS,
    HealthTolerances,
    exceeded,
    health_flags,
)

__all__ = ["aggregate", "areas_table", "health_table"]

#: Per-combination quantities copied from the chunk files (floats; NaN = missing).
_FIELDS = (
    "area",
    "area_error",
    "area_grid",
    "max_residual",
    "mode_disagreement",
    "flagged_points",
    "unverified_points",
)
_DIMS = ("gains", "tau_b", "tau_e")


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
    results_dir: str | Path | None = None,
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
    tolerances : HealthTolerances
        Limits of the ``health`` bit mask.
    resolution : int
        Margin-map points per axis (the share of unverified points is per map).
    config : mapping, optional
        The effective configuration, for the provenance attributes.
    modes : int
        Galerkin order N, for the provenance attributes.
    results_dir : path, optional
        The results folder: the dataset's ``chunk_index`` attribute records every
        chunk file (path relative to it) with its SHA-256, so that the readers
        (:mod:`delaystab.store.readers`) return only these files' data.
    """
    names = list(gains)
    fields, empty = _collect(chunk_files, names, tau_b, tau_e)
    health = health_flags(fields, tolerances, resolution)
    with np.errstate(divide="ignore"):
        log10 = np.where(fields["area"] > 0, np.log10(fields["area"]), np.nan)
    data = {
        "area": fields["area"],
        "area_grid": fields["area_grid"],
        "area_error": fields["area_error"],
        "log10_area": log10,
        "empty": empty.astype(np.int8),
        "max_residual": fields["max_residual"],
        "mode_disagreement": fields["mode_disagreement"],
        "flagged_points": fields["flagged_points"].astype(np.int64),
        "unverified_points": fields["unverified_points"].astype(np.int64),
    }
    variables = {k: (_DIMS, v, attrs(k)) for k, v in data.items()}
    variables["health"] = (
        _DIMS,
        health,
        attrs(
            "health",
            flag_masks=np.array(HEALTH_MASKS, np.int8),
            flag_meanings=HEALTH_MEANINGS,
        ),
    )
    coords = {
        "gains": ("gains", np.array(names, dtype=object), attrs("gains")),
        "tau_b": ("tau_b", np.asarray(tau_b, float), attrs("tau_b")),
        "tau_e": ("tau_e", np.asarray(tau_e, float), attrs("tau_e")),
        # named Kpb/Kdb in areas.nc since version 0.1 (the activation gains)
        "Kpb": ("gains", np.array([gains[n][0] for n in names]), attrs("Kpb_bar")),
        "Kdb": ("gains", np.array([gains[n][1] for n in names]), attrs("Kdb_bar")),
    }
    return xr.Dataset(
        variables,
        coords=coords,
        attrs={
            "title": "Area of the stable exoskeleton-gain region (Sharafi & Uchida "
            "2023, Fig. 7)",
            "Conventions": "CF-1.10",
            "margin_map_resolution": int(resolution),
            "chunk_index": json.dumps(chunk_index(chunk_files, names, results_dir)),
            **{f"tolerance_{k}": v for k, v in vars(tolerances).items()},
            **provenance_attrs(modes=modes, config=config, what="aggregate areas"),
        },
    )


def chunk_index(chunk_files, names, results_dir) -> dict[str, list[list[str]]]:
    """Gain set -> [[chunk file relative to ``results_dir``, its digest], ...].

    The digest is :func:`~delaystab.store.integrity.content_sha256`: the same
    numbers give the same index on every machine and scheduler.
    """
    out = {}
    for name in names:
        rows = []
        for path in chunk_files[name]:
            rel = Path(path).resolve()
            if results_dir is not None:
                rel = Path(os.path.relpath(rel, Path(results_dir).resolve()))
            rows.append([rel.as_posix(), content_sha256(path)])
        out[name] = rows
    return out


def _collect(chunk_files, names, tau_b, tau_e):
    """Every combination's fields from the chunk files; each must appear once."""
    shape = (len(names), len(tau_b), len(tau_e))
    fields = {k: np.full(shape, np.nan) for k in _FIELDS}
    empty = np.zeros(shape, dtype=bool)
    filled = np.zeros(shape, dtype=bool)
    for g, name in enumerate(names):
        for path in chunk_files[name]:
            data = read_chunk(path, fields=("tau_b", "tau_e", "empty", *_FIELDS))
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
    return fields, empty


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


#: Header of ``results/tables/areas.csv``.
AREAS_HEADER = (
    "gains",
    "Kpb_bar",
    "Kdb_bar",
    "tau_b_s",
    "tau_e_s",
    "area_N2m2s_per_rad2",
    "area_grid_N2m2s_per_rad2",
    "area_error_N2m2s_per_rad2",
    "empty",
    "health",
)


def areas_table(ds: xr.Dataset) -> list[list[Any]]:
    """One row per (gains, τ_b, τ_e) of the ``areas`` dataset (:data:`AREAS_HEADER`)."""
    rows = []
    for g, name in enumerate(ds.gains.values):
        for i, tb in enumerate(ds.tau_b.values):
            for j, te in enumerate(ds.tau_e.values):
                rows.append(
                    [
                        name,
                        float(ds.Kpb[g]),
                        float(ds.Kdb[g]),
                        float(tb),
                        float(te),
                        repr(float(ds.area[g, i, j])),
                        repr(float(ds.area_grid[g, i, j])),
                        repr(float(ds.area_error[g, i, j])),
                        int(ds.empty[g, i, j]),
                        int(ds.health[g, i, j]),
                    ]
                )
    return rows


#: Header of ``results/tables/health.csv``.
HEALTH_HEADER = (
    "gains",
    "tau_b_s",
    "tau_e_s",
    "health_mask",
    "exceeded",
    "max_residual",
    "mode_disagreement",
    "flagged_points",
    "unverified_points",
)


def health_table(ds: xr.Dataset) -> list[list[Any]]:
    """One row per unhealthy combination (:data:`HEALTH_HEADER`)."""
    rows = []
    for g, i, j in np.argwhere(ds.health.values != 0):
        mask = int(ds.health.values[g, i, j])
        rows.append(
            [
                ds.gains.values[g],
                float(ds.tau_b.values[i]),
                float(ds.tau_e.values[j]),
                mask,
                " ".join(exceeded(mask)),
                repr(float(ds.max_residual.values[g, i, j])),
                repr(float(ds.mode_disagreement.values[g, i, j])),
                int(ds.flagged_points.values[g, i, j]),
                int(ds.unverified_points.values[g, i, j]),
            ]
        )
    return rows
