#!/usr/bin/env python3
"""Compare two HDF5/NetCDF4 files value by value, bit for bit.

Used by run_slurm_test.sh to check that a SLURM run and a local run of the
workflow produced the same numbers. Byte-level `cmp` is too strict for these
formats: writers embed creation timestamps (NetCDF `history`, ...) and HDF5
may lay out the same objects differently. This script therefore compares

* the set of groups and datasets (by path) and their kinds,
* every dataset's dtype, shape and raw bytes (so NaN payloads and -0.0 count;
  object references are compared by the path of the object they point to),
* every attribute of every object and of the root, except attributes that
  are timestamps: named `history` or with a name containing date/time-stamp
  words (`date_created`, `creation_time`, `timestamp`, ...), or whose string
  value contains a date with a time of day (e.g. 2024-05-01T12:00).

With ``--values-only`` attributes are not compared and datasets that only the
second file has are reported as added, not as a difference: that is the check
that a refactoring kept every number (A the old results, B the new ones). A and B
may be folders: every ``.nc``/``.h5`` file of A is compared with the file of the
same relative path in B, and every ``.csv`` file byte for byte.

Usage: compare_results.py [--values-only] A B   (exit 0 if equal, 1 if not, 2 on error)
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import h5py
import numpy as np

IGNORED_ATTR_NAME = re.compile(
    r"^history$|date|timestamp|creation_time|modification_time|created|modified",
    re.IGNORECASE,
)
# A date followed by a time of day: "2024-05-01T12:00", "2024-05-01 12:00:03".
# Plain dates such as CF units "days since 1970-01-01" are not ignored.
DATETIME_VALUE = re.compile(r"\d{4}-\d{2}-\d{2}[T ]\d{2}:\d{2}")


def _is_timestamp_attr(name: str, value) -> bool:
    if IGNORED_ATTR_NAME.search(name):
        return True
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    if isinstance(value, str):
        return bool(DATETIME_VALUE.search(value))
    if isinstance(value, np.ndarray) and value.dtype.kind in "OSU":
        return any(_is_timestamp_attr("", v) for v in value.ravel())
    return False


def _normalise(value, file: h5py.File):
    """Turn a dataset or attribute value into something comparable across files."""
    if isinstance(value, h5py.Reference):
        return ("ref", file[value].name if value else None)
    if isinstance(value, np.ndarray):
        if value.dtype.names:  # compound, e.g. HDF5 REFERENCE_LIST (ref, index)
            return (
                "compound",
                value.shape,
                [(f, _normalise(value[f], file)) for f in value.dtype.names],
            )
        if value.dtype.kind == "O" or h5py.check_ref_dtype(value.dtype):
            return (
                "objarray",
                value.shape,
                [_normalise(v, file) for v in value.ravel()],
            )
        # Raw bytes: bit-for-bit, NaN == NaN only if the payload is the same.
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, np.generic):
        return ("scalar", value.dtype.str, value.tobytes())
    return ("value", value)


def _objects(file: h5py.File) -> dict[str, h5py.HLObject]:
    objects = {"/": file}

    def collect(name, obj):
        objects["/" + name] = obj  # returning non-None would stop visititems

    file.visititems(collect)
    return objects


def _kind(obj) -> str:
    if isinstance(obj, h5py.Dataset):
        return "dataset"
    if isinstance(obj, h5py.Group):
        return "group"
    return type(obj).__name__


def compare(path_a: str, path_b: str, *, values_only: bool = False) -> list[str]:
    problems: list[str] = []
    n_datasets = 0
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        objs_a, objs_b = _objects(fa), _objects(fb)
        for name in sorted(set(objs_a) ^ set(objs_b)):
            where = path_a if name in objs_a else path_b
            if values_only and name in objs_b:
                print(f"compare_results: added {name} in {path_b}")
                continue
            problems.append(f"{name}: only in {where}")
        for name in sorted(set(objs_a) & set(objs_b)):
            a, b = objs_a[name], objs_b[name]
            if _kind(a) != _kind(b):
                problems.append(f"{name}: {_kind(a)} vs {_kind(b)}")
                continue
            if isinstance(a, h5py.Dataset):
                n_datasets += 1
                if a.dtype != b.dtype:
                    problems.append(f"{name}: dtype {a.dtype} vs {b.dtype}")
                elif a.shape != b.shape:
                    problems.append(f"{name}: shape {a.shape} vs {b.shape}")
                elif a.shape is not None and _normalise(a[()], fa) != _normalise(
                    b[()], fb
                ):
                    problems.append(f"{name}: values differ")
            if values_only:
                continue
            keys_a = {k for k in a.attrs if not _is_timestamp_attr(k, a.attrs[k])}
            keys_b = {k for k in b.attrs if not _is_timestamp_attr(k, b.attrs[k])}
            for key in sorted(keys_a ^ keys_b):
                problems.append(f"{name}: attribute {key!r} only in one file")
            for key in sorted(keys_a & keys_b):
                if _normalise(a.attrs[key], fa) != _normalise(b.attrs[key], fb):
                    problems.append(f"{name}: attribute {key!r} differs")
    if not problems:
        print(
            f"compare_results: {n_datasets} datasets identical ({path_a} == {path_b})"
        )
    return problems


def compare_trees(a: Path, b: Path, *, values_only: bool) -> list[str]:
    """Every data file of folder ``a`` against the same path in ``b``."""
    problems: list[str] = []
    for path in sorted(a.rglob("*")):
        rel = path.relative_to(a)
        other = b / rel
        if path.suffix not in (".nc", ".h5", ".csv"):
            continue
        if not other.exists():
            problems.append(f"{rel}: missing in {b}")
        elif path.suffix == ".csv":
            if path.read_bytes() != other.read_bytes():
                problems.append(f"{rel}: CSV differs")
        else:
            found = compare(str(path), str(other), values_only=values_only)
            problems += [f"{rel}{p}" for p in found]
    return problems


def main(argv: list[str]) -> int:
    values_only = "--values-only" in argv
    args = [a for a in argv[1:] if a != "--values-only"]
    if len(args) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    a, b = Path(args[0]), Path(args[1])
    try:
        if a.is_dir():
            problems = compare_trees(a, b, values_only=values_only)
        else:
            problems = compare(str(a), str(b), values_only=values_only)
    except OSError as err:
        print(f"compare_results: cannot read: {err}", file=sys.stderr)
        return 2
    for problem in problems:
        print(f"compare_results: DIFF {problem}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
