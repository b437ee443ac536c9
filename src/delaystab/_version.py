"""The package's version: ``[project] version`` of ``pyproject.toml``.

Read from the source checkout the package is imported from when there is one
(so that a checkout run with ``PYTHONPATH=src`` reports its own version, not that
of another installed copy), else from the installed distribution's metadata;
``0+unknown`` when neither is there.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

__all__ = ["__version__"]


def _checkout_version() -> str | None:
    """``[project] version`` of the ``pyproject.toml`` two levels above this
    package (``src/delaystab`` in a checkout), if it is delaystab's."""
    path = Path(__file__).resolve().parent.parent.parent / "pyproject.toml"
    try:
        project = tomllib.loads(path.read_text(encoding="utf-8")).get("project", {})
    except (OSError, tomllib.TOMLDecodeError):
        return None
    if project.get("name") != "delaystab" or not isinstance(
        project.get("version"), str
    ):
        return None
    return project["version"]


def _version() -> str:
    found = _checkout_version()
    if found is not None:
        return found
    from importlib.metadata import PackageNotFoundError, version  # slow: only here

    try:
        return version("delaystab")
    except PackageNotFoundError:  # pragma: no cover - neither checkout nor install
        return "0+unknown"


__version__ = _version()
