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
from .integrity import COMPLETE, DamagedFileError, problem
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
            f.create_dataset(name, data=np.asarray(fields[name]), track_times=False)
        for name in ARRAYS:
            f.create_dataset(
                name,
                data=np.asarray(fields[name]),
                track_times=False,
                compression="gzip",
                shuffle=True,
            )
        for group in POLYLINES:
            g = f.create_group(group)
            for i, line in enumerate(polylines[group]):
                g.create_dataset(f"{i:03d}", data=line, track_times=False)
        design = [n for n in DESIGN if n in fields]
        for name in design:
            data = np.asarray(fields[name])
            if data.dtype.kind in "OUS":
                data = data.astype(h5py.string_dtype())
            f.create_dataset(name, data=data, track_times=False)
        for name in (*SCALARS, *ARRAYS, *design):
            f[name].attrs.update(VARIABLES[name].attrs)
        f.attrs[COMPLETE] = True  # last: a file without it is not finished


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
    why = problem(path)
    if why is not None:
        raise DamagedFileError(
            f"{path}: damaged chunk file: {why}; delete it and run snakemake again "
            "to rebuild it (the workflow also sets damaged files aside by itself)"
        )
    wanted = None if fields is None else set(fields)
    unknown = sorted((wanted or set()) - {*SCALARS, *ARRAYS, *DESIGN, *POLYLINES})
    if unknown:
        raise ValueError(f"read_chunk: no such chunk field(s): {', '.join(unknown)}")

    def want(name: str) -> bool:
        return wanted is None or name in wanted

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
    return out
