"""The HDF5 layout of an area-map chunk file (one job's output).

One dataset per quantity with a leading ``combo`` axis (one entry per (τ_b, τ_e)
combination of the chunk); the closed-form boundary of combination ``i`` in
``boundary/{i:03d}`` and the outline of its stable set in ``outline/{i:03d}``, each
an (m, 2) array of (K_pe, K_de) in N·m/rad and N·m·s/rad with NaN rows between
pieces. Metadata of every dataset comes from :mod:`~delaystab.store.registry`.

With the design outputs on, a chunk also holds, per combination, the
optimum of :data:`DESIGN` (written only when given: files without them are the
files of before, dataset for dataset).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from typing import Any

import h5py
import numpy as np

from .atomic import atomic_path
from .integrity import (
    COMPLETE,
    VALUE_DIGEST,
    DamagedFileError,
    checksum_options,
    filterable,
    problem,
    value_digest,
)
from .registry import VARIABLES

__all__ = [
    "ARRAYS",
    "CHUNK_FORMAT",
    "DESIGN",
    "SCALARS",
    "read_chunk",
    "write_chunk",
]

#: Format version of the chunk files (2: ``outline`` group and the completeness
#: marker added).
CHUNK_FORMAT = 2

#: Per-combination scalars, in file order.
SCALARS = (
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
#: Per-combination arrays (the margin map and its axes), compressed.
ARRAYS = ("Kpe", "Kde", "spectral_abscissa", "frequency")
#: Per-combination results of the design (optional; ``kind`` is a string).
DESIGN = (
    "Kpe_opt",
    "Kde_opt",
    "alpha_opt",
    "kind",
    "verified",
    "verified_margin",
    "equations_residual",
    "tau_e_lower",
    "tau_e_upper",
    "tau_b_lower",
    "tau_b_upper",
    "gain_lower",
    "gain_upper",
)
#: Groups of per-combination polylines.
POLYLINES = ("boundary", "outline")


def write_chunk(
    path,
    fields: Mapping[str, np.ndarray],
    polylines: Mapping[str, Sequence[np.ndarray]],
    attrs: Mapping[str, Any],
) -> None:
    """Write one chunk file atomically.

    Parameters
    ----------
    path : path
        Target file.
    fields : mapping
        Every name of :data:`SCALARS` (shape ``(n,)``) and :data:`ARRAYS`
        (leading axis ``n``); those of :data:`DESIGN` if the design was computed.
    polylines : mapping
        ``boundary`` and ``outline``: ``n`` arrays of shape (m, 2) each.
    attrs : mapping
        File attributes (provenance, gains, chunk id).
    """
    with atomic_path(path) as tmp, h5py.File(tmp, "w", track_order=True) as f:
        for key, val in attrs.items():
            f.attrs[key] = val
        f.attrs["chunk_format"] = CHUNK_FORMAT
        for name in SCALARS:
            _dataset(f, name, fields[name])
        for name in ARRAYS:
            _dataset(f, name, fields[name], compression="gzip", shuffle=True)
        for group in POLYLINES:
            g = f.create_group(group)
            for i, line in enumerate(polylines[group]):
                _dataset(g, f"{i:03d}", line)
        design = [n for n in DESIGN if n in fields]
        for name in design:
            data = np.asarray(fields[name])
            if data.dtype.kind in "OUS":
                data = data.astype(h5py.string_dtype())
            _dataset(f, name, data)
        for name in (*SCALARS, *ARRAYS, *design):
            f[name].attrs.update(VARIABLES[name].attrs)
        f.attrs[COMPLETE] = True  # last: a file without it is not finished


def _dataset(group, name: str, data, **options) -> None:
    """A dataset with its checksum (every chunk file dataset has a leading axis)."""
    data = np.asarray(data)
    d = group.create_dataset(
        name, data=data, track_times=False, **checksum_options(data), **options
    )
    if not filterable(data):
        d.attrs[VALUE_DIGEST] = value_digest(d[()])


def read_chunk(path, fields: Collection[str] | None = None) -> dict[str, Any]:
    """A chunk file as a dict of arrays, the polyline lists, and ``attrs``.

    ``fields``, if given, names the datasets and polyline groups to read (the
    others, such as the margin maps, are not read); ``attrs`` is always there.

    Raises
    ------
    DamagedFileError
        If the file cannot be read or is incomplete; the message names the file and
        says how to recover (delete it and rerun the workflow).
    """
    why = problem(path, data=False)  # the values are checked as they are read
    if why is not None:
        raise _damaged(path, why)
    wanted = None if fields is None else set(fields)
    unknown = sorted((wanted or set()) - {*SCALARS, *ARRAYS, *DESIGN, *POLYLINES})
    if unknown:
        raise ValueError(f"read_chunk: no such chunk field(s): {', '.join(unknown)}")

    def want(name: str) -> bool:
        return wanted is None or name in wanted

    try:
        with h5py.File(path, "r") as f:
            out: dict[str, Any] = {
                name: f[name][()] for name in (*SCALARS, *ARRAYS) if want(name)
            }
            for name in DESIGN:
                if name in f and want(name):
                    data = f[name]
                    out[name] = data.asstr()[()] if name == "kind" else data[()]
            for group in POLYLINES:
                if group in f and want(group):
                    out[group] = [f[group][k][()] for k in sorted(f[group])]
            out["attrs"] = dict(f.attrs)
    except Exception as err:  # a Fletcher-32 mismatch, or any other damage
        why = f"HDF5 cannot read it ({type(err).__name__}: {err})"
        raise _damaged(path, why) from None
    return out


def _damaged(path, why: str) -> DamagedFileError:
    return DamagedFileError(
        f"{path}: damaged chunk file: {why}; delete it and run snakemake again "
        "to rebuild it (the workflow also sets damaged files aside by itself)"
    )
