"""Provenance attributes and crash-safe writing of result files."""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import subprocess
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = ["atomic_path", "config_hash", "git_commit", "provenance_attrs"]


def git_commit() -> str:
    """The commit of the checkout this package is imported from, or ``"unknown"``."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out + ("-dirty" if dirty else "") if out else "unknown"


def config_hash(config: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON form of a configuration mapping."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def provenance_attrs(
    *,
    modes: int | None = None,
    config: Mapping[str, Any] | None = None,
    what: str = "",
    **extra: Any,
) -> dict[str, Any]:
    """Attributes that say where a result came from.

    Returns ``delaystab_version``, ``git_commit``, ``galerkin_modes`` (if given),
    ``config_sha256`` and ``config_json`` (if given), and a CF ``history`` line
    with an ISO-8601 UTC timestamp.
    """
    from . import __version__

    now = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    attrs: dict[str, Any] = {
        "delaystab_version": __version__,
        "git_commit": git_commit(),
    }
    if modes is not None:
        attrs["galerkin_modes"] = int(modes)
    if config is not None:
        attrs["config_sha256"] = config_hash(config)
        attrs["config_json"] = json.dumps(config, sort_keys=True, default=str)
    attrs.update(extra)
    attrs["history"] = f"{now} delaystab {__version__}: {what}".rstrip(": ")
    return attrs


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it into place on success.

    The temporary file lives in the target's folder (same file system, so the final
    :func:`os.replace` is atomic). On any exception it is removed and ``path`` is
    left as it was: a reader sees either the complete old file, the complete new
    one, or none. Temporary files left by a killed earlier writer of the same
    target are removed first.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    # Leftovers of a writer that was killed (SIGKILL skips the cleanup below).
    for stale in target.parent.glob(f".{target.name}.*.tmp"):
        with contextlib.suppress(FileNotFoundError):
            stale.unlink()
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=".tmp", dir=target.parent
    )
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        with open(tmp_path, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise
