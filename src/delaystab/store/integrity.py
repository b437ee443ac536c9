"""Damaged and stale result files: detect them, name them, set them aside.

Every result is written atomically, so a damaged file means outside harm (a full
disk while copying, a truncated transfer, an editor, a flipped bit). Every
dataset a writer of the project stores carries a checksum: HDF5's Fletcher-32
filter (:func:`checksum_options`) on every dataset of at least one dimension, and
for a scalar dataset (which HDF5 cannot filter) the SHA-256 of its value in the
attribute :data:`VALUE_DIGEST`. :func:`problem` says why a file cannot be used:
it opens the file and reads every dataset, so that any error of HDF5 (a broken
header, bad metadata checksum, a chunk whose Fletcher-32 sum does not match) and a
scalar whose digest differs mark it damaged. :func:`quarantine` renames such files
to ``*.damaged`` so that the next workflow run rebuilds them (every result file is
a target of ``rule all``); with ``dry_run`` it only says what it would set
aside. :func:`content_sha256` fingerprints the chunk files that ``areas.nc``
indexes, so a reader can tell current results from leftovers: it hashes what a file
holds (every dataset and attribute) but not when it was written (the ``history``
timestamp), so two runs that compute the same numbers, on a laptop or through
SLURM, write the same index.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path

import h5py
import numpy as np

__all__ = [
    "VALUE_DIGEST",
    "DamagedFileError",
    "StaleResultError",
    "checksum_options",
    "content_sha256",
    "file_sha256",
    "filterable",
    "problem",
    "quarantine",
    "value_digest",
    "with_checksums",
]

#: File attribute a chunk writer sets as its very last step.
COMPLETE = "complete"

#: Attribute of a scalar dataset holding the SHA-256 of its value
#: (:func:`value_digest`): HDF5 filters, Fletcher-32 among them, need chunked
#: storage, which a scalar cannot have.
VALUE_DIGEST = "value_sha256"


class DamagedFileError(OSError):
    """A result file cannot be read; the message names it and how to recover."""


class StaleResultError(KeyError):
    """A result file does not belong to the current results."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


#: Attributes left out of :func:`content_sha256`: when a file was written, not what
#: it holds.
UNHASHED_ATTRS = frozenset({"history"})


def _hash_value(h, value) -> None:
    if isinstance(value, bytes):
        h.update(b"b" + value)
    elif isinstance(value, str):
        h.update(b"s" + value.encode())
    else:
        arr = np.asarray(value)
        if arr.dtype.kind == "O":
            for v in arr.ravel():
                _hash_value(h, v)
        else:
            h.update(f"{arr.dtype.str}{arr.shape}".encode())
            h.update(np.ascontiguousarray(arr).tobytes())


def content_sha256(path: str | Path) -> str:
    """SHA-256 of what an HDF5 file holds, independent of when it was written.

    Hashes, in sorted order, the path, dtype, shape and raw bytes of every dataset
    and the name and value of every attribute (of the root, groups and datasets)
    except those in :data:`UNHASHED_ATTRS`. Files with the same numbers and
    metadata have the same digest whatever their byte layout or write time.
    """
    h = hashlib.sha256()

    def attrs(obj) -> None:
        for key in sorted(obj.attrs):
            if key not in UNHASHED_ATTRS:
                h.update(b"@" + key.encode())
                _hash_value(h, obj.attrs[key])

    with h5py.File(path, "r") as f:
        attrs(f)
        names: list[str] = []
        f.visit(names.append)
        for name in sorted(names):
            obj = f[name]
            h.update(b"/" + name.encode())
            if isinstance(obj, h5py.Dataset):
                _hash_value(h, obj[()])
            attrs(obj)
    return h.hexdigest()


def filterable(data) -> bool:
    """Whether HDF5 can store a Fletcher-32 sum of the array ``data``: at least
    one dimension and fixed-size numbers (not variable-length strings)."""
    data = np.asarray(data)
    return data.ndim > 0 and data.dtype.kind in "biufc"


def checksum_options(data) -> dict[str, bool]:
    """Keyword arguments of ``h5py``'s ``create_dataset`` that store a checksum.

    Fletcher-32 where :func:`filterable` (HDF5 then stores the dataset chunked;
    the values are unchanged, only the file's bytes differ); nothing for a scalar
    or a string dataset, which gets :data:`VALUE_DIGEST` instead.
    """
    return {"fletcher32": True} if filterable(data) else {}


def value_digest(value) -> str:
    """SHA-256 of a value's dtype, shape and bytes (strings: their UTF-8 bytes)."""
    h = hashlib.sha256()
    _hash_value(h, value)
    return h.hexdigest()


def with_checksums(ds):
    """A shallow copy of the :class:`xarray.Dataset` ``ds`` whose variables are
    written with checksums: the Fletcher-32 encoding where :func:`filterable`,
    :data:`VALUE_DIGEST` on the others (scalars, strings)."""
    out = ds.copy(deep=False)
    for var in out.variables.values():
        # times are stored as numbers: filterable like them
        if var.ndim and var.dtype.kind in "biufcmM":
            var.encoding = {**var.encoding, "fletcher32": True}
        else:
            var.attrs = {**var.attrs, VALUE_DIGEST: value_digest(_stored(var.values))}
    return out


def _stored(value) -> np.ndarray:
    """``value`` as h5py reads it back: strings as bytes."""
    a = np.asarray(value)
    if a.dtype.kind in "OU":
        return np.vectorize(lambda v: str(v).encode(), otypes=[object])(a)
    return a


def _check_dataset(name: str, obj: h5py.Dataset) -> str | None:
    try:
        value = obj[()]  # reading runs the Fletcher-32 check of every chunk
    except Exception as err:  # a checksum mismatch, a broken chunk index, ...
        return (
            f"the data of {name!r} cannot be read, its checksum or layout is broken "
            f"({type(err).__name__}: {err})"
        )
    stored = obj.attrs.get(VALUE_DIGEST)
    if stored is not None:
        if isinstance(stored, bytes):
            stored = stored.decode()
        if value_digest(value) != stored:
            return f"the value of {name!r} does not match its stored digest"
    return None


def problem(path: str | Path, *, data: bool = True) -> str | None:
    """Why the HDF5/NetCDF result ``path`` cannot be used, or ``None`` if it can.

    A file that HDF5 cannot open or read (truncated, garbage, a bad metadata or
    Fletcher-32 checksum: any exception of h5py), a chunk file (``.h5``) without
    its completeness marker, a NetCDF result without delaystab's provenance
    attributes and a scalar whose value differs from its :data:`VALUE_DIGEST` are
    damaged. ``data=False`` checks the structure only (every header, no values):
    for readers that read, and so check, the values they use.
    """
    path = Path(path)
    try:
        with h5py.File(path, "r") as f:
            if path.suffix == ".h5" and not f.attrs.get(COMPLETE, False):
                return "its writer did not finish it (no completeness marker)"
            if path.suffix == ".nc" and "history" not in f.attrs:
                return "it has no provenance attributes (not a delaystab result)"
            names: list[str] = []
            f.visit(names.append)  # every object's header must be readable
            for name in names:
                obj = f[name]
                dict(obj.attrs)
                if data and isinstance(obj, h5py.Dataset):
                    why = _check_dataset(name, obj)
                    if why is not None:
                        return why
    except Exception as err:  # whatever h5py raises (OSError, RuntimeError, ...)
        return f"HDF5 cannot read it ({type(err).__name__}: {err})"
    return None


def quarantine(
    paths: Iterable[str | Path], *, dry_run: bool = False
) -> list[tuple[Path, str]]:
    """Rename every damaged file among ``paths`` to ``<name>.damaged``.

    Files that do not exist are skipped. Returns the (new path, reason) of each
    file set aside, so that a caller can say what will be rebuilt. With
    ``dry_run`` nothing is renamed: the list says what would be.
    """
    moved = []
    for p in map(Path, paths):
        if not p.is_file():
            continue
        why = problem(p)
        if why is not None:
            target = p.with_name(p.name + ".damaged")
            if not dry_run:
                p.replace(target)
            moved.append((target, why))
    return moved
