"""The arrangement of a gain plane: faces cut by the boundary, each classified.

The D-subdivision curves (:mod:`~delaystab.geometry.dsubdivision`) and a frame's
edges cut the frame into faces. No root crosses the imaginary axis inside a face,
so one argument-principle count (:mod:`~delaystab.spectrum.rootcount`, on the exact
characteristic function, no Galerkin matrix) at an interior point classifies the
whole face. A *pass* is one such arrangement at one sampling of the curves; the
union of its stable faces is the stable set at that resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.ops import polylabel

from ..model.dde import LinearDDE
from ..model.system import DelaySystem
from ..spectrum.rightmost import rightmost
from ..spectrum.rootcount import MAX_COUNT_SAMPLES, count_roots_right_of
from ..spectrum.system import count_roots_right_of as count_system_roots
from ..spectrum.system import rightmost_system
from .axes import GainAxes
from .dsubdivision import BoundaryCurves, dsubdivision

__all__ = ["Normalizer", "Pass", "count_unstable", "run_pass"]


def count_unstable(dde: LinearDDE, term: int, axes: GainAxes, u, v) -> np.ndarray:
    """Right-half-plane root counts at user gains ``(u, v)`` (argument principle).

    Returns -1 where the count cannot be determined (a root on the axis). A
    classification that would need more than
    :data:`~delaystab.spectrum.rootcount.MAX_COUNT_SAMPLES` samples of Δ is refused
    with :class:`~delaystab.spectrum.rootcount.WorkLimitError`.
    """
    x, y = axes.to_model(u, v)
    if isinstance(dde, DelaySystem):  # the plane of a vector system: det Delta
        return count_system_roots(dde.with_gains(x, y), 0.0)
    return count_roots_right_of(
        dde.with_term(term, x, y), 0.0, max_samples=MAX_COUNT_SAMPLES
    )


class Normalizer:
    """Affine map of a frame (user units) onto the unit square."""

    def __init__(self, frame):
        self.frame = tuple(float(f) for f in frame)
        x0, x1, y0, y1 = self.frame
        self.x0, self.y0 = x0, y0
        self.wx, self.wy = x1 - x0, y1 - y0

    def to_unit(self, pts: np.ndarray) -> np.ndarray:
        return np.column_stack(
            [(pts[:, 0] - self.x0) / self.wx, (pts[:, 1] - self.y0) / self.wy]
        )

    def to_user_geom(self, geom):
        return shapely.affinity.affine_transform(
            geom, [self.wx, 0.0, 0.0, self.wy, self.x0, self.y0]
        )

    def point_to_user(self, px, py):
        return self.x0 + self.wx * np.asarray(px), self.y0 + self.wy * np.asarray(py)


def _faces(curves: BoundaryCurves, norm: Normalizer) -> list[Polygon]:
    """Faces of the arrangement of the curves and the frame, in unit coordinates."""
    lines = [LineString([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)])]
    lx = (curves.line_x - norm.x0) / norm.wx
    for b, w in zip(curves.branches, curves.omegas, strict=True):
        if len(b) < 2:
            continue
        pts = norm.to_unit(b)
        if w[0] == 0.0:
            # The branch leaves the line at omega = 0: put its first vertex on the
            # line bit for bit and let the first segment cross it (a dangle that
            # polygonize drops), so that the noding closes the faces there.
            pts[0, 0] = lx
            pts = np.vstack(
                [[lx - 1e-9 * np.sign(pts[1, 0] - lx or 1.0), pts[0, 1]], pts]
            )
        ls = shapely.clip_by_rect(LineString(pts), 0.0, 0.0, 1.0, 1.0)
        if not ls.is_empty:
            lines.append(ls)
    if 0.0 < lx < 1.0:
        lines.append(LineString([(lx, 0.0), (lx, 1.0)]))
    noded = shapely.unary_union(lines)
    polys = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    return [p for p in polys if p.area > 0]


def _interior_points(faces: list[Polygon]) -> np.ndarray:
    pts = shapely.point_on_surface(faces)
    return np.column_stack([shapely.get_x(pts), shapely.get_y(pts)])


def _classify(
    dde: LinearDDE,
    term: int,
    axes: GainAxes,
    faces: list[Polygon],
    norm: Normalizer,
) -> np.ndarray:
    """Right-half-plane root count of each face (argument principle).

    Where the count is undetermined at the surface point (a root within rounding
    of the axis), the face's pole of inaccessibility is tried, and as a last resort
    the polished rightmost root (0 if stable and not flagged, else 1).
    """
    if not faces:
        return np.zeros(0, int)
    p = _interior_points(faces)
    u, v = norm.point_to_user(p[:, 0], p[:, 1])
    counts = np.asarray(count_unstable(dde, term, axes, u, v)).reshape(-1)
    for i in np.flatnonzero(counts < 0):
        f = faces[i]
        q = polylabel(f, tolerance=1e-3 * math.sqrt(f.area))
        uu, vv = norm.point_to_user(q.x, q.y)
        c = int(np.asarray(count_unstable(dde, term, axes, uu, vv)).reshape(-1)[0])
        if c < 0:
            x, y = axes.to_model(uu, vv)
            if isinstance(dde, DelaySystem):
                r = rightmost_system(dde.with_gains(x, y))
            else:
                r = rightmost(dde.with_term(term, x, y))
            c = 0 if bool(r.stable) and not bool(r.flagged) else 1
        counts[i] = c
    return counts


@dataclass
class Pass:
    curves: BoundaryCurves
    faces: list
    counts: np.ndarray
    stable: Polygon | MultiPolygon  # unit coordinates
    norm: Normalizer

    @property
    def area_unit(self) -> float:
        return float(self.stable.area)

    @property
    def area(self) -> float:
        return self.area_unit * self.norm.wx * self.norm.wy


def run_pass(dde, term, axes, frame, chord_tol, curves=None) -> Pass:
    norm = Normalizer(frame)
    if curves is None:
        curves = dsubdivision(dde, term, frame, axes=axes, chord_tol=chord_tol)
    faces = _faces(curves, norm)
    counts = _classify(dde, term, axes, faces, norm)
    good = [f for f, c in zip(faces, counts, strict=True) if c == 0]
    stable = shapely.unary_union(good) if good else Polygon()
    return Pass(curves, faces, counts, stable, norm)
