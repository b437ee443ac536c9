"""Crash-safe writing: every result file appears complete or not at all."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import signal
import socket
import tempfile
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .integrity import with_checksums

if TYPE_CHECKING:  # only a type here: writing CSV or HDF5 needs no xarray
    import xarray as xr

__all__ = [
    "atomic_path",
    "current_umask",
    "exit_on_sigterm",
    "write_csv",
    "write_netcdf",
]


#: Temporaries of another host are removed once they are this old (s): a writer
#: there cannot be asked whether it is alive.
FOREIGN_TMP_AGE = 24 * 3600.0


def current_umask() -> int:
    """The process's file-creation mask, read without changing it when possible."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:  # pragma: no cover - not Linux
        pass
    mask = os.umask(0o022)  # pragma: no cover - fallback, not thread-safe
    os.umask(mask)  # pragma: no cover
    return mask  # pragma: no cover


def _owner_is_gone(tmp: Path) -> bool:
    """Whether the writer of temporary ``tmp`` is gone (so the file is stale).

    A temporary is named ``.{target}.{host}.{pid}.{random}.tmp``. On this host it
    is stale when its process no longer exists; a temporary of another host (a
    shared file system) only when it is older than :data:`FOREIGN_TMP_AGE`.
    """
    parts = tmp.name.split(".")
    host, pid = (parts[-4], parts[-3]) if len(parts) >= 5 else ("", "")
    if host == _HOST and pid.isdigit():
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:
            return True
        except PermissionError:  # pragma: no cover - alive, another user's
            return False
        return False
    try:
        return time.time() - tmp.stat().st_mtime > FOREIGN_TMP_AGE
    except FileNotFoundError:
        return False


_HOST = socket.gethostname().replace(".", "_") or "host"


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it into place on success.

    The temporary file lives in the target's folder (same file system, so the final
    :func:`os.replace` is atomic). On any exception it is removed and ``path`` is
    left as it was: a reader sees either the complete old file, the complete new
    one, or none. Before the rename the file gets the mode that the user's umask
    gives a new file (``0666 & ~umask``), not the private mode of a temporary.
    Temporaries left by a killed earlier writer of the same target are removed
    first; a live writer's temporary (another process writing the same target) is
    left alone.
    """
    target = Path(path)
    if not target.name:
        raise ValueError(f"cannot write to {str(path)!r}: not a file name")
    if target.is_dir():
        raise IsADirectoryError(f"cannot write to {target}: it is a directory")
    target.parent.mkdir(parents=True, exist_ok=True)
    for stale in target.parent.glob(f".{target.name}.*.tmp"):
        if _owner_is_gone(stale):
            with contextlib.suppress(FileNotFoundError):
                stale.unlink()
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.{_HOST}.{os.getpid()}.",
        suffix=".tmp",
        dir=target.parent,
    )
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        with open(tmp_path, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp_path, 0o666 & ~current_umask())
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


@contextlib.contextmanager
def exit_on_sigterm() -> Iterator[None]:
    """Turn SIGTERM into :class:`SystemExit` for the block (main thread only).

    Python's default SIGTERM handling ends the process without unwinding, so an
    :func:`atomic_path` block would leave its hidden temporary behind. Snakemake
    stops jobs with SIGTERM; with this, every ``finally`` and cleanup runs.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def write_netcdf(ds: xr.Dataset, path) -> None:
    """Write a dataset as NetCDF-4 (h5netcdf), atomically, every variable with a
    checksum (:func:`~delaystab.store.integrity.with_checksums`)."""
    with atomic_path(path) as tmp:
        with_checksums(ds).to_netcdf(tmp, engine="h5netcdf")


def write_csv(path, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    """Write a CSV table atomically."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(buf.getvalue())
