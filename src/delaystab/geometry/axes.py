"""Gain axes: the affine map between a delay term's coefficients and user gains.

A gain plane is the plane of the coefficients :math:`(P_j, D_j)` of one delay term
of a :class:`~delaystab.model.LinearDDE`; users think in physical gains, e.g. the
exoskeleton's :math:`K_{pe} = J P`, :math:`K_{de} = J D`. A :class:`GainAxes` holds
that map and the axes' names; units come from the metadata registry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.models import BodyConstants, PendulumParameters
from ..store.registry import VARIABLES

#: Names of the gain windows: the first quadrant (both gains >= 0, the paper's
#: Fig. 7) or the whole plane.
WINDOWS = ("first-quadrant", "plane")

__all__ = [
    "WINDOWS",
    "GainAxes",
    "exoskeleton_scale",
    "pendulum_scale",
    "reflex_scale",
]


def _units(names: tuple[str, str]) -> tuple[str, str]:
    return (VARIABLES[names[0]].units, VARIABLES[names[1]].units)


@dataclass(frozen=True)
class GainAxes:
    """Affine map between DDE coefficients :math:`(P_j, D_j)` and user gains.

    ``user = scale * (coefficient - offset)`` per axis.

    Attributes
    ----------
    scale : (float, float)
        Factors :math:`(s_x, s_y)`, e.g. :math:`(J, J)` for the exoskeleton gains.
    offset : (float, float)
        Coefficients already present in the term that are not part of the user's
        gains (non-zero only when two physical terms share one delay).
    names : (str, str)
        Axis names, for datasets and messages.
    units : (str, str)
        Axis units (UDUNITS-style strings).
    """

    scale: tuple[float, float] = (1.0, 1.0)
    offset: tuple[float, float] = (0.0, 0.0)
    names: tuple[str, str] = ("P", "D")
    units: tuple[str, str] = ("s-2", "s-1")

    def __post_init__(self) -> None:
        for s in self.scale:
            if not (np.isfinite(s) and s != 0):
                raise ValueError(f"scale factors must be finite and non-zero: {s!r}")
        for o in self.offset:
            if not np.isfinite(o):
                raise ValueError(f"offsets must be finite: {o!r}")

    def to_user(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """User gains from coefficients :math:`(P_j, D_j)`."""
        return (
            self.scale[0] * (np.asarray(x, float) - self.offset[0]),
            self.scale[1] * (np.asarray(y, float) - self.offset[1]),
        )

    def to_model(self, u, v) -> tuple[np.ndarray, np.ndarray]:
        """Coefficients :math:`(P_j, D_j)` from user gains."""
        return (
            np.asarray(u, float) / self.scale[0] + self.offset[0],
            np.asarray(v, float) / self.scale[1] + self.offset[1],
        )

    def window_to_model(self, window) -> tuple[float, float, float, float]:
        """A user-unit box ``(xmin, xmax, ymin, ymax)`` in coefficient units."""
        x0, x1, y0, y1 = (float(w) for w in window)
        a, b = self.to_model(np.array([x0, x1]), np.array([y0, y1]))
        return (min(a), max(a), min(b), max(b))


def exoskeleton_scale(constants: BodyConstants | None = None) -> GainAxes:
    """Exoskeleton gains of eq. 27: :math:`K_{pe} = J P`, :math:`K_{de} = J D`."""
    c = constants or BodyConstants()
    names = ("Kpe", "Kde")
    return GainAxes((c.inertia, c.inertia), names=names, units=_units(names))


def reflex_scale(constants: BodyConstants | None = None) -> GainAxes:
    """Reflex activation gains of eq. 23: :math:`\\bar K_{pb} = J P / T` etc."""
    c = constants or BodyConstants()
    s = c.inertia / c.torque_scale
    names = ("Kpb_bar", "Kdb_bar")
    return GainAxes((s, s), names=names, units=_units(names))


def pendulum_scale(params: PendulumParameters | None = None) -> GainAxes:
    """PDA pendulum gains (Fig. 2): :math:`K_{pb} = J P`, :math:`K_{db} = J D`."""
    p = params or PendulumParameters()
    names = ("Kpb", "Kdb")
    return GainAxes((p.inertia, p.inertia), names=names, units=_units(names))
