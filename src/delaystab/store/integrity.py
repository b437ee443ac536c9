"""Damaged and stale result files: detect them, name them, set them aside.

Every result is written atomically, so a damaged file means outside harm (a full
disk while copying, a truncated transfer, an editor). :func:`problem` says why a
file cannot be used; :func:`quarantine` renames such files to ``*.damaged`` so that
the next workflow run rebuilds them (every result file is a target of ``rule
all``). :func:`content_sha256` fingerprints the chunk files that ``areas.nc``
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
    "DamagedFileError",
    "StaleResultError",
    "content_sha256",
    "file_sha256",
    "problem",
    "quarantine",
]

#: File attribute a chunk writer sets as its very last step.
COMPLETE = "complete"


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


def problem(path: str | Path) -> str | None:
    """Why the HDF5/NetCDF result ``path`` cannot be used, or ``None`` if it can.

    A file that HDF5 cannot open (truncated, garbage), a chunk file (``.h5``)
    without its completeness marker and a NetCDF result without delaystab's
    provenance attributes are damaged.
    """
    path = Path(path)
    try:
        with h5py.File(path, "r") as f:
            if path.suffix == ".h5" and not f.attrs.get(COMPLETE, False):
                return "its writer did not finish it (no completeness marker)"
            if path.suffix == ".nc" and "history" not in f.attrs:
                return "it has no provenance attributes (not a delaystab result)"
            for name in f:  # every object's header must be readable
                f.get(name)
    except OSError as err:
        return f"HDF5 cannot read it ({err})"
    return None


def quarantine(paths: Iterable[str | Path]) -> list[tuple[Path, str]]:
    """Rename every damaged file among ``paths`` to ``<name>.damaged``.

    Files that do not exist are skipped. Returns the (new path, reason) of each
    file set aside, so that a caller can say what will be rebuilt.
    """
    moved = []
    for p in map(Path, paths):
        if not p.is_file():
            continue
        why = problem(p)
        if why is not None:
            target = p.with_name(p.name + ".damaged")
            p.replace(target)
            moved.append((target, why))
    return moved
