"""Provenance attributes: where a result file came from."""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import subprocess
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

from .._version import __version__

__all__ = ["config_hash", "git_commit", "provenance_attrs"]


@lru_cache(maxsize=1)
def git_commit() -> str:
    """The commit of the checkout this package is imported from, or ``"unknown"``.

    Read once per process (every result file of a job gets the same value).
    """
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
