"""The most delay-tolerant exoskeleton gains: the witness of τ_e*.

As τ_e grows to τ_e* (:func:`delaystab.geometry.tau_e_max`) the first-quadrant
stable set shrinks to nothing. A gain point inside it just below τ_e* is stable
for the largest exoskeleton delays: it is found from the public result of
``tau_e_max`` (τ_e* and its bisection tolerance) and the exact stable set at a
delay slightly below τ_e*, and its exact τ_e margin (:mod:`.margins`) is the
check: its upper end is τ_e* up to the witness's distance from the vanishing
point.
"""

from __future__ import annotations

from shapely.ops import polylabel

from ..geometry.regions import exoskeleton_region
from ..geometry.tau_e_max import tau_e_max
from ..model.models import BodyConstants
from .margins import margins
from .results import TolerantGains

__all__ = ["most_tolerant_gains"]


def most_tolerant_gains(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    *,
    scan_points: int,
    constants: BodyConstants | None = None,
    tau_max: float = 1.0,
) -> TolerantGains | None:
    """The witness of τ_e* for one wearer, with its exact τ_e⁺.

    Returns ``None`` when the first-quadrant stable set does not vanish in the
    scanned range (τ_e* unbounded there) or vanishes at once.
    """
    r = tau_e_max(Kpb_bar, Kdb_bar, tau_b, constants=constants, scan_points=scan_points)
    if r.tau_e_max is None or r.tau_e_max <= 0.0:
        return None
    at = r.tau_e_max - 2.0 * r.tol
    for _ in range(20):
        region = exoskeleton_region(
            Kpb_bar, Kdb_bar, tau_b, at, window="first-quadrant", constants=constants
        )
        if not region.empty:
            break
        at -= 2.0 * r.tol
    else:
        return None
    polys = getattr(region.polygons, "geoms", [region.polygons])
    biggest = max(polys, key=lambda p: p.area)
    point = polylabel(biggest, tolerance=1e-3 * biggest.length)
    kpe, kde = float(point.x), float(point.y)
    m = margins(
        Kpb_bar,
        Kdb_bar,
        tau_b,
        at,
        kpe,
        kde,
        tau_max=tau_max,
        gain_max=1.0,
        constants=constants,
    )
    return TolerantGains(kpe, kde, float(r.tau_e_max), m.tau_e.upper, float(at))
