"""The configured knobs of the study's computations, as plain frozen dataclasses.

They import no numerics, so that the workflow's specs (and every job that reads
them) can hold them without loading what only some rules compute with.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DesignSettings"]


@dataclass(frozen=True)
class DesignSettings:
    """The configured knobs of the design (config section ``design``)."""

    enabled: bool
    starts: int
    rounds: int
    tau_max: float
    gain_max: float
