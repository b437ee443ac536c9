"""Stable sets as exact polygons and their areas.

The D-subdivision curves of :mod:`~delaystab.geometry.dsubdivision` (the line
:math:`x = R(0)` and the :math:`\\omega > 0` branch) together with the window's
edges cut a gain window into faces, each classified by an argument-principle count
(:mod:`~delaystab.geometry.arrangement`): the count uses the exact characteristic
function and no Galerkin matrix, so it is immune to the spurious Galerkin
eigenvalues that appear at large gains (small :math:`\\tau_e`). The stable set is the
union of the faces with no root in :math:`\\mathrm{Re}\\,\\lambda \\ge 0`.

The polygon arrangement (noding of the curves, faces, union) is done by shapely
(GEOS). Areas converge like :math:`h^2` in the sampling step; the curves are
sampled to a chord tolerance and once more with every segment bisected in
:math:`\\omega`, and the difference gives the error estimate and a Richardson
correction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.linalg import matrix_balance
from shapely.geometry import MultiPolygon, Polygon, box

from ..model.dde import LinearDDE
from ..model.models import BodyConstants, assisted_model
from ..model.system import DelaySystem
from .arrangement import Pass, run_pass
from .axes import WINDOWS, GainAxes, exoskeleton_scale
from .dsubdivision import BoundaryCurves, branch_points, line_position
from .planecurve import limit_coupling

__all__ = [
    "WINDOWS",
    "StableRegion",
    "coarse_region",
    "exoskeleton_model",
    "exoskeleton_region",
    "stable_region",
    "system_frame",
]


#: Chord tolerance of the passes that locate the stable set before the fine ones.
COARSE_CHORD_TOL = 1e-4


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


def _initial_frame(dde, term, axes, kind, clip) -> tuple[float, float, float, float]:
    """A first frame that holds the stable set: the extent of the curve's first
    half turn (and of the frequencies of the other terms), or the clip box."""
    if clip is not None:
        return tuple(float(c) for c in clip)
    if isinstance(dde, DelaySystem):
        return system_frame(dde, axes, kind)
    tau = dde.delays[term]
    w1 = first_turn(tau, dde, term)
    w = np.linspace(0.0, w1, 2001)
    x, y = branch_points(dde, term, w)
    return frame_from_branch(x, y, line_position(dde, term), tau, axes, kind)


def system_frame(system: DelaySystem, axes, kind):
    """:func:`_initial_frame` for the PD plane of a vector system.

    The gains scaled by :math:`s = 1/\\kappa` (the high-frequency gain of the
    plane, :math:`q_1/R \\approx \\kappa/\\lambda^2`,
    :func:`~delaystab.geometry.planecurve.limit_coupling`; else
    :math:`1/|q_1(0)|`) play the role of the scalar coefficients (for eq. 27 both
    are :math:`1/J`), and the stable side of the line is where
    :math:`\\det\\Delta(0)` has the sign of :math:`\\det E`. The branch is taken
    up to :math:`\\max(\\pi/\\tau_p, \\sqrt{m})`, :math:`m` the sum of the
    spectral norms of :math:`E^{-1}A_0, E^{-1}A_k` after a diagonal balancing.
    """
    tau = system.plane.tau
    _, q1, _ = system.with_gains(0.0, 0.0).plane_functions(np.asarray(0j))
    q0 = float(np.real(q1))
    if q0 == 0:
        raise ValueError("plane: q1(0) = 0, the real-root line is not finite")
    kappa = limit_coupling(system)
    s = 1.0 / kappa if kappa > 0 else 1.0 / abs(q0)
    mats = [np.linalg.solve(system.E, a) for a in (system.A0, *system.A)]
    # the norms after the diagonal similarity that balances the matrices (the
    # roots do not change; a badly scaled state, e.g. a torque next to angles,
    # would inflate them by orders of magnitude)
    _, (d, _) = matrix_balance(sum(np.abs(a) for a in mats), permute=False,
                               separate=True)  # fmt: skip
    b = sum(float(np.linalg.norm(a * d[None, :] / d[:, None], 2)) for a in mats)
    w1 = max(math.pi / max(tau, 1e-3), math.sqrt(b))
    w = np.linspace(0.0, w1, 2001)
    x, y = branch_points(system, None, w)
    right = q0 * float(np.linalg.det(system.E)) > 0
    return frame_from_branch(
        x, y, line_position(system, None), tau, axes, kind, right=right, scale=s
    )


def first_turn(tau: float, dde: LinearDDE, term: int) -> float:
    """The frequency up to which :func:`_initial_frame` takes the branch's extent:
    its first half turn, and at least the frequencies of the other terms."""
    a = float(np.sum(np.abs(dde.A)))
    others = [k for k in range(dde.n_delays) if k != term]
    b0 = abs(float(dde.c0)) + float(np.sum(np.abs(dde.P[..., others])))
    b1 = abs(float(dde.c1)) + float(np.sum(np.abs(dde.D[..., others])))
    q = max(1.0 - a, 1e-3)
    return max(math.pi / tau, math.sqrt(b0 / q) + b1 / q)


def frame_from_branch(x, y, line_x, tau, axes, kind, *, right=None, scale=1.0):
    """The frame of :func:`_initial_frame` from the branch's points ``(x, y)``
    (coefficient units) over its first half turn and the line ``x = line_x``
    (``right``: the stable side is the larger user x; ``scale``: coefficient units
    per unit of the delayed-PD estimate below, for a vector system's plane)."""
    u, v = axes.to_user(x, y)
    lx = float(axes.to_user(line_x, 0.0)[0])
    # A stable point has Delta(0) = R(0) - x < 0 (else a real root > 0): it lies on
    # the side of the line x = R(0) where x is larger.
    if right is None:
        right = axes.scale[0] > 0
    keep = u >= lx if right else u <= lx
    u = np.append(u[keep], lx)
    v = v[keep] if keep.any() else v
    x0, x1, y0, y1 = float(u.min()), float(u.max()), float(v.min()), float(v.max())
    if kind == "first-quadrant":
        # at least the extent of the pure delayed-PD region of this term
        # (x up to ~0.55/tau^2, y up to ~pi/(2 tau) in coefficient units)
        su, sv = axes.to_user(scale * 0.6 / tau**2, scale * math.pi / (2.0 * tau))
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
        p = run_pass(dde, term, axes, frame, chord_tol)
        touch = _touching(p.stable, kind)
        if not any(touch):
            return p, frame
        frame = _expand(frame, touch)
    raise RuntimeError(
        f"the stable set still reaches the frame's edge after {max_expand} "
        f"expansions (frame {frame}): it may be unbounded"
    )


def coarse_region(
    dde: LinearDDE, term: int, axes: GainAxes, window: str = "first-quadrant"
):
    """The stable set at the coarse chord tolerance only (user units; an empty
    polygon when there is none): a quick look for witnesses and for emptiness at a
    glance. Its faces are classified like :func:`stable_region`'s, its edges are
    :data:`COARSE_CHORD_TOL` of the frame from the exact curves."""
    if window not in WINDOWS:
        raise ValueError(f"window must be one of {WINDOWS}, got {window!r}")
    coarse, _ = _find_frame(dde, term, axes, window, None, COARSE_CHORD_TOL)
    return coarse.norm.to_user_geom(coarse.stable)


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
    dde : LinearDDE or DelaySystem
        One equation; its own :math:`P_j, D_j` are ignored. Or one vector system
        with a PD gain plane (its gains are ignored; faces are classified by the
        argument principle on :math:`\\det\\Delta`).
    term : int or None
        Index of the delay term whose gains vary (``None`` for a system).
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
    kind, axes, clip = _check_region_args(dde, scale, window, clip, axes, rtol)
    tol = chord_tol if chord_tol is not None else min(1e-3, math.sqrt(rtol) / 500.0)
    coarse, frame = _find_frame(dde, term, axes, kind, clip, COARSE_CHORD_TOL)
    if coarse.stable.is_empty:
        return _region(coarse, None, 0.0, 0.0, kind, frame)
    stable_user = coarse.norm.to_user_geom(coarse.stable)
    if kind != "clip":
        frame = _tight_frame(stable_user, frame, kind)
    final, area, err, frame = _refine(
        dde, term, axes, kind, frame, tol, rtol, max_refine
    )
    poly = final.norm.to_user_geom(final.stable)
    if poly.is_empty:
        area, err = 0.0, 0.0
    return _region(final, poly, area, err, kind, frame)


def _check_region_args(dde, scale, window, clip, axes, rtol):
    """Validated (window kind, axes, clip box) of :func:`stable_region`."""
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
    if isinstance(dde, DelaySystem):
        if dde.plane is None:
            raise ValueError("plane: the system has no gain plane")
        if float(dde.essential_abscissa()) >= 0:
            raise ValueError(
                "the neutral system's essential spectrum reaches Re >= 0: it is "
                "unstable for all plane gains"
            )
        return kind, axes, clip
    a = float(np.sum(np.abs(dde.A)))
    if a >= 1:
        raise ValueError(
            f"sum |A_k| = {a:.6g} >= 1: the neutral equation is unstable for all gains"
        )
    return kind, axes, clip


def _refine(dde, term, axes, kind, frame, tol, rtol, max_refine):
    """Fine passes at chord tolerance ``tol`` (divided by 16 per round) until the
    Richardson error estimate meets ``rtol``; the last pass, area, error, frame.

    A fine pass whose stable set reaches an open frame edge (which the coarse
    passes ruled out) widens the frame by half and is repeated.
    """
    p2 = None
    for _ in range(max_refine + 1):
        p1 = run_pass(dde, term, axes, frame, tol)
        touch = _touching(p1.stable, kind)
        if any(touch):
            frame = _expand(frame, touch, 0.5)
            continue
        p2 = run_pass(dde, term, axes, frame, tol, p1.curves.refined(dde))
        a1, a2 = p1.area, p2.area
        err = abs(a2 - a1) / 3.0
        area = a2 + (a2 - a1) / 3.0
        if err <= rtol * area or p2.stable.is_empty:
            break
        tol /= 16.0
    if p2 is None:  # every round widened the frame: keep the last one as it is
        p1 = run_pass(dde, term, axes, frame, tol)
        p2 = run_pass(dde, term, axes, frame, tol, p1.curves.refined(dde))
        a1, a2 = p1.area, p2.area
        err, area = abs(a2 - a1) / 3.0, a2 + (a2 - a1) / 3.0
    return p2, area, err, frame


def _region(final: Pass, poly, area, err, kind, frame) -> StableRegion:
    """The :class:`StableRegion` of a final pass (``poly`` None: the empty set)."""
    if poly is None:
        poly = Polygon()
    empty = poly.is_empty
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
