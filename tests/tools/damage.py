"""Damage a result file the way a disk or a transfer would: one changed byte."""

from __future__ import annotations

from pathlib import Path

import h5py


def data_offset(path: str | Path, name: str) -> int:
    """File offset of the stored data of dataset ``name`` (its first chunk)."""
    with h5py.File(path, "r") as f:
        d = f[name]
        if d.chunks is None:
            return int(d.id.get_offset())
        return int(d.id.get_chunk_info(0).byte_offset)


def flip_data_byte(path: str | Path, name: str, at: int = 0) -> None:
    """Invert byte ``at`` of the stored data of dataset ``name`` (not its header)."""
    offset = data_offset(path, name) + at
    with open(path, "r+b") as fh:
        fh.seek(offset)
        byte = fh.read(1)
        fh.seek(offset)
        fh.write(bytes([byte[0] ^ 0xFF]))


def garble_header(path: str | Path, name: str) -> None:
    """Overwrite four bytes inside the object header of ``name`` (its metadata)."""
    with h5py.File(path, "r") as f:
        header = h5py.h5o.get_info(f[name].id).addr
    data = bytearray(Path(path).read_bytes())
    data[header + 20 : header + 24] = b"\xde\xad\xbe\xef"
    Path(path).write_bytes(bytes(data))
