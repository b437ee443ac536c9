"""Stable sets as exact polygons, their areas, and the largest tolerable delay.

The D-subdivision curves of :mod:`delaystab.boundary` (the line :math:`x = R(0)`
and the :math:`\\omega > 0` branch) together with the window's edges cut a gain
window into faces. Inside a face no root crosses the imaginary axis, so the number
of right-half-plane roots is constant there and one evaluation at an interior point
classifies the whole face. The evaluation is the argument-principle count of
:func:`delaystab.characteristic.count_roots_right_of`, which uses the exact
characteristic function and no Galerkin matrix: it is immune to the spurious
Galerkin eigenvalues that appear at large gains (small :math:`\\tau_e`). The stable
set is the union of the faces with no root in :math:`\\mathrm{Re}\\,\\lambda \\ge 0`.

The polygon arrangement (noding of the curves, faces, union) is done by shapely
(GEOS). Areas converge like :math:`h^2` in the sampling step; the curves are
sampled to a chord tolerance and once more with every segment bisected in
:math:`\\omega`, and the difference gives the error estimate and a Richardson
correction.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon, box
from shapely.ops import polylabel

from .boundary import (
    BoundaryCurves,
    GainAxes,
    branch_points,
    dsubdivision,
    exoskeleton_scale,
    line_position,
)
from .characteristic import count_roots_right_of
from .dde import LinearDDE
from .models import BodyConstants, assisted_model
from .stability import rightmost

__all__ = [
    "WINDOWS",
    "StableRegion",
    "TauEMaxResult",
    "exoskeleton_model",
    "exoskeleton_region",
    "grid_area",
    "stable_region",
    "tau_e_max",
]

#: Names of the gain windows: the first quadrant (both gains >= 0, the paper's
#: Fig. 7) or the whole plane.
WINDOWS = ("first-quadrant", "plane")

#: Chord tolerance of the passes that locate the stable set before the fine ones.
COARSE_CHORD_TOL = 1e-4

#: Lower end of the τ_e scan of :func:`tau_e_max` (s); see there for why.
TAU_SCAN_MIN = 1e-3


# ------------------------------------------------------------------ results
@dataclass(frozen=True, eq=False)
class StableRegion:
    """The stable set in a plane of two gains of one delay term.

    Attributes
    ----------
    polygons : shapely Polygon or MultiPolygon
        The stable set within the window, in user units (empty polygon if none).
    area : float
        Its area in user units squared (for the exoskeleton gains
        N²·m²·s/rad²); 0.0 when empty. Richardson-corrected polygon area.
    error_estimate : float
        Estimated absolute error of ``area``: a third of the change of the polygon
        area when every boundary segment is bisected (the polygon error is
        :math:`O(h^2)`), so it also bounds the error of the uncorrected polygon.
    empty : bool
        No stable face in the window.
    bbox : (xmin, xmax, ymin, ymax)
        Bounding box of the stable set; for an empty set, the window that was
        searched (a sensible default to chart).
    curves : BoundaryCurves
        The boundary curves (user units) as sampled for the final frame.
    window : str
        ``"first-quadrant"``, ``"plane"`` or ``"clip"``.
    frame : (xmin, xmax, ymin, ymax)
        The finite box in which faces were formed and classified.
    faces : int
        Number of faces of the arrangement in ``frame``.
    stable_faces : int
        Number of them that are stable.
    unstable_roots : tuple of int
        Right-half-plane root count of every face (-1: undetermined, then decided
        by the polished rightmost root).
    """

    polygons: Polygon | MultiPolygon
    area: float
    error_estimate: float
    empty: bool
    bbox: tuple[float, float, float, float]
    curves: BoundaryCurves
    window: str
    frame: tuple[float, float, float, float]
    faces: int
    stable_faces: int
    unstable_roots: tuple[int, ...] = field(default=())

    @property
    def relative_error(self) -> float:
        """``error_estimate / area`` (0 for an empty set)."""
        return self.error_estimate / self.area if self.area > 0 else 0.0

    @property
    def boundary(self):
        """Edges of the stable set that are not window edges (shapely geometry)."""
        if self.empty:
            return shapely.geometry.MultiLineString()
        edge = self.polygons.boundary
        if self.window == "plane":
            return edge
        x0, x1, y0, y1 = self.frame
        ring = box(x0, y0, x1, y1).exterior
        tol = 1e-9 * max(x1 - x0, y1 - y0)
        return edge.difference(ring.buffer(tol))


@dataclass(frozen=True)
class TauEMaxResult:
    """Largest tolerable exoskeleton delay and all stabilizable delay intervals.

    Attributes
    ----------
    tau_e_max : float or None
        End of the stabilizable interval that starts at :math:`\\tau_e \\to 0`
        (s); ``None`` when the first-quadrant stable set is non-empty on the whole
        scanned range up to ``tau_range[1]``.
    intervals : list of (float, float)
        Every interval of :math:`\\tau_e` in the scanned range on which the
        first-quadrant stable set is non-empty; the first starts at 0.0 (see
        :func:`tau_e_max`). Ends are bisected to ``tol``.
    tol : float
        Bisection tolerance (s).
    tau_range : (float, float)
        The range considered; the scan starts at ``tau_range[0]``.
    scan : tuple of (float, bool)
        The scan points and whether the set was non-empty there.
    """

    tau_e_max: float | None
    intervals: list[tuple[float, float]]
    tol: float
    tau_range: tuple[float, float]
    scan: tuple[tuple[float, bool], ...] = ()


# ------------------------------------------------------------------ helpers
def _with_gains(dde: LinearDDE, term: int, x, y) -> LinearDDE:
    """A batch: ``dde`` with :math:`(P_j, D_j)` set to each ``(x, y)``."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    shape = x.shape
    P = np.broadcast_to(dde.P, (*shape, dde.n_delays)).copy()
    D = np.broadcast_to(dde.D, (*shape, dde.n_delays)).copy()
    A = np.broadcast_to(dde.A, (*shape, dde.n_delays))
    P[..., term] = x
    D[..., term] = y
    c0 = np.broadcast_to(dde.c0, shape)
    c1 = np.broadcast_to(dde.c1, shape)
    return LinearDDE(c0, c1, dde.delays, P, D, A)


def count_unstable(dde: LinearDDE, term: int, axes: GainAxes, u, v) -> np.ndarray:
    """Right-half-plane root counts at user gains ``(u, v)`` (argument principle).

    Returns -1 where the count cannot be determined (a root on the axis).
    """
    x, y = axes.to_model(u, v)
    return count_roots_right_of(_with_gains(dde, term, x, y), 0.0)


class _Normalizer:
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


def _faces(curves: BoundaryCurves, norm: _Normalizer) -> list[Polygon]:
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
    norm: _Normalizer,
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
            r = rightmost(_with_gains(dde, term, x, y))
            c = 0 if bool(r.stable) and not bool(r.flagged) else 1
        counts[i] = c
    return counts


@dataclass
class _Pass:
    curves: BoundaryCurves
    faces: list
    counts: np.ndarray
    stable: Polygon | MultiPolygon  # unit coordinates
    norm: _Normalizer

    @property
    def area_unit(self) -> float:
        return float(self.stable.area)

    @property
    def area(self) -> float:
        return self.area_unit * self.norm.wx * self.norm.wy


def _run_pass(dde, term, axes, frame, chord_tol, curves=None) -> _Pass:
    norm = _Normalizer(frame)
    if curves is None:
        curves = dsubdivision(dde, term, frame, axes=axes, chord_tol=chord_tol)
    faces = _faces(curves, norm)
    counts = _classify(dde, term, axes, faces, norm)
    good = [f for f, c in zip(faces, counts, strict=True) if c == 0]
    stable = shapely.unary_union(good) if good else Polygon()
    return _Pass(curves, faces, counts, stable, norm)


def _initial_frame(dde, term, axes, kind, clip) -> tuple[float, float, float, float]:
    """A first frame that holds the stable set: the extent of the curve's first
    half turn (and of the frequencies of the other terms), or the clip box."""
    if clip is not None:
        return tuple(float(c) for c in clip)
    tau = dde.delays[term]
    a = float(np.sum(np.abs(dde.A)))
    others = [k for k in range(dde.n_delays) if k != term]
    b0 = abs(float(dde.c0)) + float(np.sum(np.abs(dde.P[..., others])))
    b1 = abs(float(dde.c1)) + float(np.sum(np.abs(dde.D[..., others])))
    q = max(1.0 - a, 1e-3)
    w_other = math.sqrt(b0 / q) + b1 / q
    w1 = max(math.pi / tau, w_other)
    w = np.linspace(0.0, w1, 2001)
    x, y = branch_points(dde, term, w)
    u, v = axes.to_user(x, y)
    lx = float(axes.to_user(line_position(dde, term), 0.0)[0])
    # A stable point has Delta(0) = R(0) - x < 0 (else a real root > 0): it lies on
    # the side of the line x = R(0) where x is larger.
    right = axes.scale[0] > 0
    keep = u >= lx if right else u <= lx
    u = np.append(u[keep], lx)
    v = v[keep] if keep.any() else v
    x0, x1, y0, y1 = float(u.min()), float(u.max()), float(v.min()), float(v.max())
    if kind == "first-quadrant":
        # at least the extent of the pure delayed-PD region of this term
        # (x up to ~0.55/tau^2, y up to ~pi/(2 tau) in coefficient units)
        su, sv = axes.to_user(0.6 / tau**2, math.pi / (2.0 * tau))
        x1 = max(x1, abs(float(su)))
        y1 = max(y1, abs(float(sv)))
        return (0.0, 1.05 * x1, 0.0, 1.05 * y1)
    dx, dy = 0.05 * (x1 - x0), 0.05 * (y1 - y0)
    dx = dx or 1e-3 * (abs(x0) + 1.0)
    dy = dy or 1e-3 * (abs(y0) + 1.0)
    return (x0 - dx, x1 + dx, y0 - dy, y1 + dy)


def _open_edges(kind: str) -> tuple[bool, bool, bool, bool]:
    """Which frame edges (xmin, xmax, ymin, ymax) are not window edges."""
    if kind == "plane":
        return (True, True, True, True)
    if kind == "first-quadrant":
        return (False, True, False, True)
    return (False, False, False, False)  # an explicit clip box


def _touching(stable, kind, tol=1e-9) -> tuple[bool, bool, bool, bool]:
    if stable.is_empty:
        return (False, False, False, False)
    bx0, by0, bx1, by1 = stable.bounds
    t = (bx0 <= tol, bx1 >= 1 - tol, by0 <= tol, by1 >= 1 - tol)
    return tuple(a and b for a, b in zip(t, _open_edges(kind), strict=True))


def _tight_frame(stable_user, frame, kind, pad=0.05):
    """The stable set's bounding box, padded, clamped to window edges."""
    x0, y0, x1, y1 = stable_user.bounds
    dx, dy = pad * (x1 - x0), pad * (y1 - y0)
    f0, f1, f2, f3 = frame
    is_open = _open_edges(kind)
    return (
        x0 - dx if is_open[0] else f0,
        x1 + dx if is_open[1] else f1,
        y0 - dy if is_open[2] else f2,
        y1 + dy if is_open[3] else f3,
    )


def _expand(frame, touch, factor=1.0):
    x0, x1, y0, y1 = frame
    dx, dy = factor * (x1 - x0), factor * (y1 - y0)
    return (
        x0 - dx if touch[0] else x0,
        x1 + dx if touch[1] else x1,
        y0 - dy if touch[2] else y0,
        y1 + dy if touch[3] else y1,
    )


def _find_frame(dde, term, axes, kind, clip, chord_tol, max_expand=12):
    """Coarse passes: grow the frame until no stable face touches an open edge."""
    frame = _initial_frame(dde, term, axes, kind, clip)
    for _ in range(max_expand):
        p = _run_pass(dde, term, axes, frame, chord_tol)
        touch = _touching(p.stable, kind)
        if not any(touch):
            return p, frame
        frame = _expand(frame, touch)
    raise RuntimeError(
        f"the stable set still reaches the frame's edge after {max_expand} "
        f"expansions (frame {frame}): it may be unbounded"
    )


# ------------------------------------------------------------- main entry
def stable_region(
    dde: LinearDDE,
    term: int,
    scale=(1.0, 1.0),
    window: str = "plane",
    clip=None,
    *,
    axes: GainAxes | None = None,
    rtol: float = 1e-6,
    chord_tol: float | None = None,
    max_refine: int = 4,
) -> StableRegion:
    """Exact stable set in the plane of the gains :math:`(P_j, D_j)` of one term.

    Parameters
    ----------
    dde : LinearDDE
        One equation; its own :math:`P_j, D_j` are ignored.
    term : int
        Index of the delay term whose gains vary.
    scale : (float, float)
        User units per coefficient unit (ignored when ``axes`` is given), e.g.
        ``(J, J)`` for :math:`K_{pb} = J P_j` of the pendulum (Fig. 2) or
        ``(J/T, J/T)`` for the reflex activation gains (Fig. 3b).
    window : {"plane", "first-quadrant"}
        Where the stable set is taken; the frame that holds it is found
        automatically (grown until no stable face touches a frame edge that is not
        a window edge).
    clip : (xmin, xmax, ymin, ymax), optional
        An explicit gain box in user units instead of ``window``: the stable set
        clipped to it.
    axes : GainAxes, optional
        Full unit description (scale, offset, names).
    rtol : float
        Target relative error of the area; the sampling is refined (chord tolerance
        divided by 16 per round, at most ``max_refine`` rounds) until
        ``error_estimate <= rtol * area``.
    chord_tol : float, optional
        Starting chord tolerance (relative to the frame); default
        ``sqrt(rtol) / 500``, which meets ``rtol`` in one round for the paper's
        regions.
    max_refine : int
        Limit on refinement rounds.

    Returns
    -------
    StableRegion

    Notes
    -----
    For a neutral equation (:math:`A_k \\ne 0`) stability also needs
    :math:`\\sum_k |A_k| < 1` (the essential spectrum); this does not depend on the
    gains, and with :math:`\\sum_k |A_k| \\ge 1` a :class:`ValueError` is raised.
    """
    if dde.shape != ():
        raise ValueError(f"stable_region takes one equation, got batch {dde.shape}")
    if axes is None:
        axes = GainAxes(tuple(float(s) for s in scale))
    if clip is not None:
        clip = tuple(float(c) for c in clip)
        if len(clip) != 4 or not (clip[0] < clip[1] and clip[2] < clip[3]):
            raise ValueError(f"clip must be (xmin, xmax, ymin, ymax), got {clip}")
        kind = "clip"
    elif window in WINDOWS:
        kind = window
    else:
        raise ValueError(f"window must be one of {WINDOWS}, got {window!r}")
    if not (np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol must be positive, got {rtol!r}")
    a = float(np.sum(np.abs(dde.A)))
    if a >= 1:
        raise ValueError(
            f"sum |A_k| = {a:.6g} >= 1: the neutral equation is unstable for all gains"
        )
    tol = chord_tol if chord_tol is not None else min(1e-3, math.sqrt(rtol) / 500.0)

    coarse, frame = _find_frame(dde, term, axes, kind, clip, COARSE_CHORD_TOL)
    if coarse.stable.is_empty:
        return StableRegion(
            Polygon(),
            0.0,
            0.0,
            True,
            frame,
            coarse.curves,
            kind,
            frame,
            len(coarse.faces),
            0,
            tuple(int(c) for c in coarse.counts),
        )
    stable_user = coarse.norm.to_user_geom(coarse.stable)
    if kind != "clip":
        frame = _tight_frame(stable_user, frame, kind)
    for _ in range(max_refine + 1):
        p1 = _run_pass(dde, term, axes, frame, tol)
        if any(_touching(p1.stable, kind)):  # pragma: no cover - safety net
            frame = _expand(frame, _touching(p1.stable, kind), 0.5)
            continue
        p2 = _run_pass(dde, term, axes, frame, tol, p1.curves.refined(dde))
        a1, a2 = p1.area, p2.area
        err = abs(a2 - a1) / 3.0
        area = a2 + (a2 - a1) / 3.0
        if err <= rtol * area or p2.stable.is_empty:
            break
        tol /= 16.0
    final = p2
    poly = final.norm.to_user_geom(final.stable)
    empty = poly.is_empty
    if empty:
        area, err = 0.0, 0.0
    x0, y0, x1, y1 = (
        poly.bounds if not empty else (frame[0], frame[2], frame[1], frame[3])
    )
    return StableRegion(
        poly,
        float(area),
        float(err),
        bool(empty),
        (x0, x1, y0, y1),
        final.curves,
        kind,
        tuple(float(f) for f in frame),
        len(final.faces),
        int(np.sum(final.counts == 0)),
        tuple(int(c) for c in final.counts),
    )


# -------------------------------------------------------------- exoskeleton
def exoskeleton_model(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    constants: BodyConstants | None = None,
) -> tuple[LinearDDE, int, GainAxes]:
    """The assisted model (eq. 27) with the exoskeleton gains free.

    Returns the equation (exoskeleton gains 0), the index of the exoskeleton's
    delay term, and the map to :math:`(K_{pe}, K_{de})`. When
    :math:`\\tau_e = \\tau_b` both feedbacks share one term and the reflex
    coefficients become the axes' offset.
    """
    c = constants or BodyConstants()
    if not (np.isfinite(tau_e) and tau_e > 0):
        raise ValueError(f"tau_e must be positive and finite, got {tau_e!r}")
    dde = assisted_model(Kpb_bar, Kdb_bar, tau_b, 0.0, 0.0, tau_e, c)
    base = exoskeleton_scale(c)
    if dde.n_delays == 1:  # tau_e == tau_b: one shared term
        off = (float(dde.P[..., 0]), float(dde.D[..., 0]))
        return dde, 0, GainAxes(base.scale, off, base.names, base.units)
    return dde, 1, base


def exoskeleton_region(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    *,
    window: str = "first-quadrant",
    constants: BodyConstants | None = None,
    rtol: float = 1e-6,
) -> StableRegion:
    """Stable set of the assisted model (eq. 27) in the :math:`(K_{pe}, K_{de})` plane.

    Parameters
    ----------
    Kpb_bar, Kdb_bar : float
        Reflex activation gains (eq. 18).
    tau_b, tau_e : float
        Reflex and exoskeleton delays in s (> 0).
    window : {"first-quadrant", "plane"}
        ``"first-quadrant"`` (:math:`K_{pe}, K_{de} \\ge 0`, as the paper's Fig. 7)
        or the whole plane.
    constants : BodyConstants, optional
    rtol : float
        Target relative error of the area.

    Returns
    -------
    StableRegion
        Polygons in N·m/rad × N·m·s/rad; area in N²·m²·s/rad².
    """
    dde, term, axes = exoskeleton_model(Kpb_bar, Kdb_bar, tau_b, tau_e, constants)
    return stable_region(dde, term, window=window, axes=axes, rtol=rtol)


# ------------------------------------------------------------ largest delay
def _quadrant_nonempty(
    Kpb_bar, Kdb_bar, tau_b, tau_e, constants, rtol, witness=None
) -> tuple[bool, tuple[float, float] | None]:
    """Whether the first-quadrant stable set at ``tau_e`` is non-empty.

    A *witness*, a first-quadrant gain point found stable at another delay, is
    tried first: if the argument-principle count finds no unstable root there at
    ``tau_e``, the set is non-empty (a proof, not a guess) and no region is built.
    Otherwise the answer is decided on the stable set in the whole plane (a large,
    well resolved polygon) intersected with the quadrant, rather than on the
    quadrant's own arrangement: near the end of a stabilizable interval the
    quadrant's part is a sliver that the plane polygon resolves to its boundary
    accuracy. Returns the answer and a witness for the next call.
    """
    if witness is not None:
        dde, term, axes = exoskeleton_model(Kpb_bar, Kdb_bar, tau_b, tau_e, constants)
        if count_unstable(dde, term, axes, *witness) == 0:
            return True, witness
    r = exoskeleton_region(
        Kpb_bar, Kdb_bar, tau_b, tau_e, window="plane", constants=constants, rtol=rtol
    )
    if r.empty:
        return False, None
    x0, x1, y0, y1 = r.frame
    if x1 <= 0 or y1 <= 0:
        return False, None
    part = r.polygons.intersection(box(0.0, 0.0, x1 + 1.0, y1 + 1.0))
    if not part.area > 1e-13 * (x1 - x0) * (y1 - y0):
        return False, None
    inner = part.point_on_surface()
    return True, (float(inner.x), float(inner.y))


def tau_e_max(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    *,
    tau_range: tuple[float, float] = (TAU_SCAN_MIN, 1.0),
    tol: float = 1e-5,
    constants: BodyConstants | None = None,
    scan_points: int = 200,
    rtol: float = 1e-6,
) -> TauEMaxResult:
    """Largest tolerable exoskeleton delay and every stabilizable interval.

    :math:`\\tau_e^*` is the end of the stabilizable interval that starts at small
    :math:`\\tau_e`: the supremum of :math:`\\tau` such that the first-quadrant
    stable set (:math:`K_{pe}, K_{de} \\ge 0`) is non-empty for every
    :math:`\\tau_e \\in (0, \\tau]`. The set of stabilizable delays need not be one
    interval, so :math:`\\tau_e` is first scanned on ``scan_points`` uniform points
    of ``tau_range`` and then every change found is bisected to ``tol``.

    Parameters
    ----------
    Kpb_bar, Kdb_bar : float
        Reflex activation gains.
    tau_b : float
        Reflex delay in s.
    tau_range : (float, float)
        Scanned delays in s. The lower end must be positive: the regions grow like
        :math:`1/\\tau_e^2` as :math:`\\tau_e \\to 0`, and the scan starts at a small
        :math:`\\tau_e` (default 1 ms, where the region spans ~10⁷ N·m/rad).
    tol : float
        Bisection tolerance in s.
    constants : BodyConstants, optional
    scan_points : int
        Number of scan points; intervals shorter than the scan step can be missed.
    rtol : float
        Area tolerance of the region computations (sets their boundary accuracy).

    Returns
    -------
    TauEMaxResult

    Notes
    -----
    Why the first interval starts at 0: with :math:`\\lambda = \\mu/\\tau_e`,
    :math:`p = K_{pe}\\tau_e^2/J`, :math:`d = K_{de}\\tau_e/J`, the characteristic
    equation becomes
    :math:`\\mu^2 + (p + d\\mu)e^{-\\mu} = \\tau_e^2[E - (T/J)(\\bar K_{pb} +
    \\bar K_{db}\\mu/\\tau_e)e^{-\\mu\\tau_b/\\tau_e}]`, whose right side vanishes
    uniformly on :math:`\\mathrm{Re}\\,\\mu \\ge 0` as :math:`\\tau_e \\to 0`. The
    limit, a delayed PD loop on a double integrator, is stable for e.g.
    :math:`p = 0.2, d = 0.6`, so for every small enough :math:`\\tau_e` the
    corresponding first-quadrant gains are stabilizing. The scan checks the rest
    from ``tau_range[0]`` on.
    """
    lo, hi = (float(t) for t in tau_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"tau_range must satisfy 0 < start < end, got {tau_range}")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be positive, got {tol!r}")
    if scan_points < 2:
        raise ValueError(f"scan_points must be >= 2, got {scan_points}")

    witness: list[tuple[float, float] | None] = [None]

    def ok(t: float) -> bool:
        found, point = _quadrant_nonempty(
            Kpb_bar, Kdb_bar, tau_b, t, constants, rtol, witness[0]
        )
        if point is not None:
            witness[0] = point
        return found

    taus = np.linspace(lo, hi, int(scan_points))
    flags = [ok(float(t)) for t in taus]

    def bisect(a: float, b: float, fa: bool) -> float:
        while b - a > tol:
            m = 0.5 * (a + b)
            if ok(m) == fa:
                a = m
            else:
                b = m
        return 0.5 * (a + b)

    intervals: list[tuple[float, float]] = []
    start = lo if flags[0] else None
    for i in range(len(taus) - 1):
        if flags[i] != flags[i + 1]:
            edge = bisect(float(taus[i]), float(taus[i + 1]), flags[i])
            if flags[i]:
                intervals.append((start, edge))
            else:
                start = edge
    if flags[-1]:
        intervals.append((start, hi))
    if flags[0]:
        # stabilizable as tau_e -> 0 (see Notes): the first interval starts at 0
        intervals[0] = (0.0, intervals[0][1])
        first_end = None if intervals[0][1] >= hi else intervals[0][1]
    else:
        # Not stabilizable at the scan's start: look for the short first interval
        # by decades below it.
        t = lo / 10.0
        while t >= 1e-7 and not ok(t):
            t /= 10.0
        if t >= 1e-7:
            first_end = bisect(t, lo, True)
            intervals.insert(0, (0.0, first_end))
        else:
            first_end = 0.0
    return TauEMaxResult(
        first_end,
        [(float(a), float(b)) for a, b in intervals],
        float(tol),
        (lo, hi),
        tuple((float(t), bool(f)) for t, f in zip(taus, flags, strict=True)),
    )


# ---------------------------------------------------------------- grid area
def grid_area(x, y, margin, level: float = 0.0) -> float:
    """Area of :math:`\\{(x, y): m(x, y) < \\text{level}\\}` from values on a grid.

    The level set is located by linear interpolation along the cell edges
    (marching squares, via contourpy's filled contours), so the area has sub-cell
    accuracy (:math:`O(h^2)` for a smooth boundary) instead of the :math:`O(h)` of
    counting cells. Regions that reach the grid's edges are closed along them.

    Parameters
    ----------
    x, y : 1-D array
        Strictly increasing grid axes.
    margin : 2-D array, shape (len(x), len(y))
        Values on the grid, e.g. the spectral abscissa; NaN counts as not below the
        level.
    level : float
        The threshold.

    Returns
    -------
    float
        The area in units of x times units of y.
    """
    import contourpy

    x = np.asarray(x, float)
    y = np.asarray(y, float)
    z = np.asarray(margin, float)
    if x.ndim != 1 or y.ndim != 1 or z.shape != (x.size, y.size):
        raise ValueError(
            f"margin must have shape (len(x), len(y)) = ({x.size}, {y.size}), "
            f"got {z.shape}"
        )
    if x.size < 2 or y.size < 2:
        raise ValueError("need at least 2 grid points per axis")
    if np.any(np.diff(x) <= 0) or np.any(np.diff(y) <= 0):
        raise ValueError("x and y must be strictly increasing")
    z = np.where(np.isnan(z), np.inf, z)
    # finite stand-in for +inf so that interpolation stays well defined
    finite = z[np.isfinite(z)]
    big = (abs(level) + (np.abs(finite).max() if finite.size else 1.0)) * 10 + 1
    z = np.clip(z, -big, big)
    gen = contourpy.contour_generator(
        x, y, z.T, fill_type=contourpy.FillType.OuterOffset
    )
    lower = min(float(z.min()), level) - 1.0
    if float(z.min()) >= level:
        return 0.0
    polys, offsets = gen.filled(lower, level)
    total = 0.0
    # shoelace over every ring: outer rings run anticlockwise, holes clockwise
    for pts, offs in zip(polys, offsets, strict=True):
        for a, b in itertools.pairwise(offs):
            rx, ry = pts[a:b, 0], pts[a:b, 1]
            total += 0.5 * float(
                np.dot(rx, np.roll(ry, -1)) - np.dot(np.roll(rx, -1), ry)
            )
    return abs(total)
