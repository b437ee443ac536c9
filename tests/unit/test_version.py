"""The package reports the version that ``pyproject.toml`` declares."""

from __future__ import annotations

import tomllib
from pathlib import Path

import delaystab


def test_the_version_is_the_checkouts_pyproject_version():
    root = Path(__file__).resolve().parents[2]
    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    assert delaystab.__version__ == project["version"]
