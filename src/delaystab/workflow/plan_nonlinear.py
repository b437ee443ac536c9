"""Spec builders of the nonlinear model's jobs (sway, recovery maps), for :class:`Plan`.

A mixin of :class:`~delaystab.workflow.plan.Plan`: it uses the plan's
``config``, ``panels``, ``constants``, ``modes``, ``pair`` and the attributes
``nonlinear`` (the config section) and ``basin_panels`` (Fig. 5 chart by gain
set) that the plan sets.
"""

from __future__ import annotations

import math
from typing import Any

from .specs import (
    NonlinearSettings,
    RecoveryAggregateSpec,
    RecoveryChunkSpec,
    SwaySpec,
)

__all__ = ["NonlinearSpecs"]


def _limit(value: float | None) -> float:
    """A configured torque limit in N·m; ``None`` (no limit) is ``inf``."""
    return math.inf if value is None else float(value)


class NonlinearSpecs:
    """The nonlinear jobs' specs and chunk counts."""

    config: Any
    panels: Any
    nonlinear: Any
    basin_panels: dict[str, str]

    @property
    def basin_points(self) -> int:
        """Points of one recovery map: torque limits × resolution²."""
        b = self.nonlinear["basin"]
        return len(b["torque_limits"]) * int(b["resolution"]) ** 2

    @property
    def basin_chunks(self) -> int:
        """Jobs per recovery map."""
        size = int(self.nonlinear["basin"]["chunk_size"])
        return math.ceil(self.basin_points / size) if self.basin_panels else 0

    def nonlinear_settings(self) -> NonlinearSettings:
        n = self.nonlinear
        return NonlinearSettings(
            velocity_model=str(n["velocity_model"]),
            gravity=str(n["gravity"]),
            max_step=float(n["max_step"]),
            theta_fall=float(n["theta_fall"]),
            window=float(n["window"]),
            decision_margin=float(n["decision_margin"]),
        )

    def sway_spec(self, figure: str) -> SwaySpec:
        s = self.nonlinear["sway"]
        panels = tuple(
            (
                name,
                p["gains"],
                self.pair(p["gains"]),
                float(p["tau_b"]),
                float(p["tau_e"]),
            )
            for name, p in self.panels.items()
            if name[:4] == figure
        )
        return SwaySpec(
            figure=figure,
            panels=panels,
            constants=self.constants,
            modes=self.modes,
            settings=self.nonlinear_settings(),
            theta0=float(s["theta0"]),
            t_end=float(s["t_end"]),
            dt_out=float(s["dt_out"]),
            torque_limit=_limit(s["torque_limit"]),
            gain_resolution=int(s["gain_resolution"]),
        )

    def _basin_common(self) -> dict[str, Any]:
        b = self.nonlinear["basin"]
        return {
            "resolution": int(b["resolution"]),
            "torque_limits": tuple(_limit(x) for x in b["torque_limits"]),
            "constants": self.constants,
            "settings": self.nonlinear_settings(),
            "horizon": float(self.nonlinear["horizon"]),
            "scan_points": int(b["scan_points"]),
            "tol": float(b["tol"]),
            "refine": int(b["refine"]),
            "reference_lean": float(b["reference_lean"]),
        }

    def recovery_chunk_spec(self, gains: str, chunk: str | int) -> RecoveryChunkSpec:
        k = int(chunk)
        p = self.panels[self.basin_panels[gains]]
        size = int(self.nonlinear["basin"]["chunk_size"])
        return RecoveryChunkSpec(
            gains=gains,
            pair=self.pair(gains),
            tau_b=float(p["tau_b"]),
            tau_e=float(p["tau_e"]),
            chunk=k,
            start=k * size,
            stop=min((k + 1) * size, self.basin_points),
            modes=self.modes,
            step_check_points=int(self.nonlinear["basin"]["step_check_points"]),
            **self._basin_common(),
        )

    def recovery_aggregate_spec(self) -> RecoveryAggregateSpec:
        panels = tuple(
            (
                g,
                self.pair(g),
                float(self.panels[c]["tau_b"]),
                float(self.panels[c]["tau_e"]),
            )
            for g, c in self.basin_panels.items()
        )
        return RecoveryAggregateSpec(panels=panels, **self._basin_common())
