"""Gain planes: closed-form boundaries, exact stable sets, τ_e*, grid areas.

* :mod:`.axes`: the map between a delay term's coefficients and physical gains;
* :mod:`.dsubdivision`: the closed-form stability boundary (D-subdivision);
* :mod:`.arrangement`, :mod:`.regions`: the stable set as exact polygons, its area;
* :mod:`.tau_e_max`: the largest tolerable exoskeleton delay (of eq. 27, and the
  plane delay of any vector model with a PD plane);
* :mod:`.grid_area`: the area of a level set of a grid (the cross-check);
* :mod:`.outline`: polylines and boxes of a region.

Built on :mod:`delaystab.spectrum` (root counts, rightmost roots); knows nothing
about files or workflows.
"""

from .axes import GainAxes, exoskeleton_scale, pendulum_scale, reflex_scale
from .dsubdivision import BoundaryCurves, dsubdivision
from .grid_area import grid_area
from .regions import (
    WINDOWS,
    StableRegion,
    exoskeleton_model,
    exoskeleton_region,
    stable_region,
)
from .tau_e_max import TauEMaxResult, plane_tau_max, tau_e_max

__all__ = [
    "WINDOWS",
    "BoundaryCurves",
    "GainAxes",
    "StableRegion",
    "TauEMaxResult",
    "dsubdivision",
    "exoskeleton_model",
    "exoskeleton_region",
    "exoskeleton_scale",
    "grid_area",
    "pendulum_scale",
    "plane_tau_max",
    "reflex_scale",
    "stable_region",
    "tau_e_max",
]
