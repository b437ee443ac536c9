"""The HDF5 layout of an area-map chunk file (one job's output).

One dataset per quantity with a leading ``combo`` axis (one entry per (τ_b, τ_e)
combination of the chunk); the closed-form boundary of combination ``i`` in
``boundary/{i:03d}`` and the outline of its stable set in ``outline/{i:03d}``, each
an (m, 2) array of (K_pe, K_de) in N·m/rad and N·m·s/rad with NaN rows between
pieces. Metadata of every dataset comes from :mod:`~delaystab.store.registry`.

With the design outputs on, a chunk also holds, per combination, the optimum of
:data:`DESIGN` (written only when given: files without them are the files of
before, dataset for dataset). The datasets of one combination are the fields of
:class:`ChunkRecord` and :class:`DesignRecord`: one definition, checked against
the registry when this module is imported.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field, fields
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
    "DESIGN_NUMERIC",
    "SCALARS",
    "ChunkRecord",
    "DesignRecord",
    "read_chunk",
    "write_chunk",
]

#: Format version of the chunk files (2: ``outline`` group and the completeness
#: marker added).
CHUNK_FORMAT = 2

_SCALAR, _ARRAY = {"layout": "scalar"}, {"layout": "array"}


@dataclass(frozen=True, eq=False)
class ChunkRecord:
    """The datasets of one combination in a chunk file (one field per variable of
    the registry, :data:`~delaystab.store.registry.VARIABLES`).

    The per-combination scalars come first, in file order (:data:`SCALARS`), then
    the margin map and its axes (:data:`ARRAYS`, compressed in the file). The
    study's result of one combination
    (:class:`~delaystab.study.areamap.ComboResult`) extends it.

    Attributes
    ----------
    tau_b, tau_e : float
        The delays (s).
    area, area_error, area_grid : float
        Exact area, its error estimate and the margin map's grid area.
    empty : bool
        The stable set is empty.
    max_residual, mode_disagreement : float
        Numerical health of the margin map.
    flagged_points, unverified_points : int
        Points whose rightmost Galerkin eigenvalue was spurious; points whose root
        the argument principle did not confirm.
    Kpe, Kde : ndarray
        The margin map's axes (N·m/rad, N·m·s/rad).
    spectral_abscissa, frequency : ndarray
        The margin map (1/s, rad/s).
    """

    tau_b: float = field(metadata=_SCALAR)
    tau_e: float = field(metadata=_SCALAR)
    area: float = field(metadata=_SCALAR)
    area_error: float = field(metadata=_SCALAR)
    area_grid: float = field(metadata=_SCALAR)
    empty: bool = field(metadata=_SCALAR)
    max_residual: float = field(metadata=_SCALAR)
    mode_disagreement: float = field(metadata=_SCALAR)
    flagged_points: int = field(metadata=_SCALAR)
    unverified_points: int = field(metadata=_SCALAR)
    Kpe: np.ndarray = field(metadata=_ARRAY, repr=False)
    Kde: np.ndarray = field(metadata=_ARRAY, repr=False)
    spectral_abscissa: np.ndarray = field(metadata=_ARRAY, repr=False)
    frequency: np.ndarray = field(metadata=_ARRAY, repr=False)


@dataclass(frozen=True)
class DesignRecord:
    """The design outputs of one combination (optional datasets of a chunk file,
    in file order; one field per variable of the registry).

    Attributes
    ----------
    Kpe_opt, Kde_opt : float
        First-quadrant gains of smallest spectral abscissa (N·m/rad, N·m·s/rad).
    alpha_opt : float
        The spectral abscissa there (1/s).
    kind : str
        The kind of optimum (the roots sharing the rightmost real part).
    verified : numpy.int8
        1 where the argument principle confirmed α, else 0.
    verified_margin : float
        The smallest margin of that count (NaN: none decided).
    equations_residual : float
        Residual of the multiple-root equations solved (1/s², NaN: none).
    tau_e_lower, tau_e_upper, tau_b_lower, tau_b_upper, gain_lower, gain_upper
        The delay (s) and gain-factor margins there (NaN: the end of the searched
        range, or no stable optimum).
    """

    Kpe_opt: float
    Kde_opt: float
    alpha_opt: float
    kind: str
    verified: np.int8
    verified_margin: float
    equations_residual: float
    tau_e_lower: float
    tau_e_upper: float
    tau_b_lower: float
    tau_b_upper: float
    gain_lower: float
    gain_upper: float


def _layout(kind: str) -> tuple[str, ...]:
    return tuple(f.name for f in fields(ChunkRecord) if f.metadata["layout"] == kind)


#: Per-combination scalars, in file order (the scalar fields of
#: :class:`ChunkRecord`).
SCALARS = _layout("scalar")
#: Per-combination arrays (the margin map and its axes), compressed.
ARRAYS = _layout("array")
#: Per-combination results of the design (optional; ``kind`` is a string): the
#: fields of :class:`DesignRecord`.
DESIGN = tuple(f.name for f in fields(DesignRecord))
#: The design's numeric fields (every field of :data:`DESIGN` but ``kind``).
DESIGN_NUMERIC = tuple(n for n in DESIGN if n != "kind")

_unregistered = [n for n in (*SCALARS, *ARRAYS, *DESIGN) if n not in VARIABLES]
if _unregistered:  # pragma: no cover - a field without metadata is a coding error
    raise ImportError(
        "chunk fields without an entry in store.registry.VARIABLES: "
        + ", ".join(_unregistered)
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
