"""What every task shares: the package logger and the provenance of a spec."""

from __future__ import annotations

import dataclasses
import logging
from typing import Any

__all__ = ["log", "provenance"]

log = logging.getLogger("delaystab")


def provenance(spec: Any) -> dict[str, Any]:
    """The spec as the ``config`` recorded in a file's provenance attributes."""
    return dataclasses.asdict(spec)
