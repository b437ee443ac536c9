"""Closed-form stability boundaries in a plane of two gains (D-subdivision).

Pick one delay term :math:`j` of a :class:`~delaystab.model.LinearDDE` and treat its
position and velocity coefficients :math:`(x, y) = (P_j, D_j)` as the free gains;
everything else is fixed. The characteristic function splits as

.. math::

    \\Delta(\\lambda; x, y) = R(\\lambda) - (x + y\\lambda)\\,e^{-\\lambda\\tau_j},

where :math:`R` is :math:`\\Delta` with :math:`P_j = D_j = 0` (it keeps
:math:`A_j`). A root crosses the imaginary axis exactly where
:math:`\\Delta(i\\omega) = 0` for some :math:`\\omega \\ge 0`. This is linear in
:math:`(x, y)`, so every frequency gives one boundary point in closed form:

* :math:`\\omega = 0` (a real root through the origin): the vertical line
  :math:`x = R(0)`, any :math:`y`;
* :math:`\\omega > 0` (a conjugate pair crossing at :math:`\\pm i\\omega`):

  .. math::

      x + i\\omega y = R(i\\omega)\\,e^{i\\omega\\tau_j}
      \\;\\Longrightarrow\\;
      x(\\omega) = \\mathrm{Re}\\,G(\\omega), \\quad
      y(\\omega) = \\mathrm{Im}\\,G(\\omega)/\\omega, \\quad
      G = R(i\\omega)e^{i\\omega\\tau_j},

  with the limit :math:`(x, y) \\to (R(0), R'(0) + \\tau_j R(0))` as
  :math:`\\omega \\to 0^+`: the branch starts on the line.

Crossing the line changes the number of right-half-plane roots by one, crossing the
curve by two. For large :math:`\\omega`, :math:`|G| = |R(i\\omega)| \\sim
\\omega^2(1 - \\sum_k |A_k|)`, so the curve spirals outwards and a finite frequency
bounds every visit to a bounded window (:func:`omega_bound`).

The same curves for the gain plane of any vector system
(:class:`~delaystab.model.system.DelaySystem` with a PD plane, ``term=None``):
:mod:`~delaystab.geometry.planecurve` gives its points, line and frequency bound,
and every function here takes such a system in place of ``(dde, term)``.

Gains are reported in *user units* :math:`u = s\\,(c - o)` with a scale
:math:`s` and an offset :math:`o` per axis (for the exoskeleton term
:math:`K_{pe} = J P`, :math:`K_{de} = J D`; for the reflex term
:math:`\\bar K_{pb} = J P / T`); see :mod:`~delaystab.geometry.axes`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE
from ..model.system import DelaySystem
from ..spectrum.characteristic import characteristic, characteristic_derivative
from .axes import GainAxes
from .planecurve import plane_branch_points, plane_line_position, plane_omega_bound

__all__ = [
    "BoundaryCurves",
    "branch_points",
    "dsubdivision",
    "line_position",
    "omega_bound",
    "remainder",
]

#: Default chord tolerance: largest distance (in units of the window's width and
#: height) between the curve and its polyline, at the midpoint of each segment.
DEFAULT_CHORD_TOL = 2e-6


# ------------------------------------------------------------------- the math
def _single(dde: LinearDDE) -> LinearDDE:
    if dde.shape != ():
        raise ValueError(
            f"the boundary is computed for one equation, got batch shape {dde.shape}"
        )
    return dde


def _without_gains(dde: LinearDDE, term: int) -> LinearDDE:
    """The equation with :math:`P_j = D_j = 0` (its :math:`\\Delta` is :math:`R`)."""
    return dde.with_term(term, 0.0, 0.0)


def remainder(dde: LinearDDE, term: int, lam) -> np.ndarray:
    """:math:`R(\\lambda)`: the characteristic function without :math:`P_j, D_j`."""
    dde = _single(dde)
    term = dde.check_term(term)
    return characteristic(_without_gains(dde, term), np.asarray(lam, complex))


def branch_points(dde: LinearDDE, term: int, omega) -> tuple[np.ndarray, np.ndarray]:
    """Boundary points :math:`(x(\\omega), y(\\omega))` in coefficient units.

    Parameters
    ----------
    dde : LinearDDE
        One equation; its own :math:`P_j, D_j` are ignored.
    term : int
        Index of the delay term whose :math:`(P_j, D_j)` are the free gains.
    omega : array_like
        Frequencies :math:`\\omega \\ge 0` in rad/s; :math:`\\omega = 0` returns
        the branch's limit point on the line :math:`x = R(0)`.

    Returns
    -------
    x, y : ndarray
        :math:`x = \\mathrm{Re}\\,G`, :math:`y = \\mathrm{Im}\\,G / \\omega` with
        :math:`G = R(i\\omega)e^{i\\omega\\tau_j}`.
    """
    if isinstance(dde, DelaySystem):
        return plane_branch_points(dde, omega)
    dde = _single(dde)
    term = dde.check_term(term)
    w = np.asarray(omega, float)
    if np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError("omega must be finite and >= 0")
    base = _without_gains(dde, term)
    tau = dde.delays[term]
    G = characteristic(base, 1j * w) * np.exp(1j * w * tau)
    x = G.real
    zero = w == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.where(zero, 0.0, G.imag / np.where(zero, 1.0, w))
    if np.any(zero):
        R0 = float(characteristic(base, np.asarray(0j)).real)
        dR0 = float(characteristic_derivative(base, np.asarray(0j)).real)
        y = np.where(zero, dR0 + tau * R0, y)
    return x, y


def line_position(dde: LinearDDE, term: int) -> float:
    """:math:`x = R(0)`: where a real root crosses :math:`\\lambda = 0`."""
    if isinstance(dde, DelaySystem):
        return plane_line_position(dde)
    return float(remainder(dde, term, 0j).real)


def omega_bound(
    dde: LinearDDE, term: int, window_model: tuple[float, float, float, float]
) -> float:
    """A frequency beyond which the branch never enters a bounded window.

    On :math:`\\lambda = i\\omega`,

    .. math::

        |R(i\\omega)| \\ge (1 - a)\\,\\omega^2 - b_1\\omega - b_0, \\quad
        a = \\sum_k |A_k|, \\;
        b_1 = |c_1| + \\sum_{k \\ne j} |D_k|, \\;
        b_0 = |c_0| + \\sum_{k \\ne j} |P_k|,

    while a boundary point inside the window :math:`|x| \\le X, |y| \\le Y` has
    :math:`|R(i\\omega)| = |x + i\\omega y| \\le X + \\omega Y`. Both hold only for
    :math:`(1-a)\\omega^2 - (b_1 + Y)\\omega - (b_0 + X) \\le 0`, i.e. for
    :math:`\\omega` below the positive root of that quadratic, which is returned.

    Parameters
    ----------
    dde : LinearDDE
        One equation.
    term : int
        The free term.
    window_model : (xmin, xmax, ymin, ymax)
        The window in coefficient units.

    Raises
    ------
    ValueError
        If :math:`a \\ge 1` (a neutral equation whose essential spectrum is not in
        the left half plane: no gains stabilize it and the curve need not spiral).
    """
    if isinstance(dde, DelaySystem):
        return plane_omega_bound(dde, window_model)
    dde = _single(dde)
    term = dde.check_term(term)
    a = float(np.sum(np.abs(dde.A)))
    if a >= 1:
        raise ValueError(
            f"sum |A_k| = {a:.6g} >= 1: the neutral equation cannot be stable for any "
            "gains and its boundary does not close"
        )
    others = [k for k in range(dde.n_delays) if k != term]
    b0 = abs(float(dde.c0)) + float(np.sum(np.abs(dde.P[..., others])))
    b1 = abs(float(dde.c1)) + float(np.sum(np.abs(dde.D[..., others])))
    x0, x1, y0, y1 = window_model
    X = max(abs(x0), abs(x1))
    Y = max(abs(y0), abs(y1))
    q = 1.0 - a
    B = b1 + Y
    C = b0 + X
    return float((B + np.sqrt(B * B + 4.0 * q * C)) / (2.0 * q))


# --------------------------------------------------------------- the curves
@dataclass(frozen=True, eq=False)
class BoundaryCurves:
    """D-subdivision curves of one gain plane, in user units.

    Attributes
    ----------
    line_x : float
        The :math:`\\omega = 0` line :math:`x = R(0)` (user units): a real root
        crosses zero there.
    branches : tuple of ndarray (n, 2)
        The :math:`\\omega > 0` curve, as the pieces that meet the window (each
        keeps one sample outside the window at both ends so that clipping is exact);
        the whole sampled curve when there is no window.
    omegas : tuple of ndarray (n,)
        The frequencies (rad/s) of the points of each branch: the crossing roots
        are :math:`\\pm i\\omega`.
    axes : GainAxes
        Units: ``user = scale * (coefficient - offset)``.
    term : int or None
        The delay term whose gains vary (``None``: the plane of a system).
    tau : float
        That term's delay in s.
    window : (xmin, xmax, ymin, ymax) or None
        The window the curves were sampled for (user units).
    omega_max : float
        The sampled frequency range is :math:`[0, \\omega_{max}]`; beyond it the
        curve provably stays outside the window (:func:`omega_bound`).
    chord_tol : float
        Midpoint chord tolerance used, relative to the window's width/height.
    """

    line_x: float
    branches: tuple[np.ndarray, ...]
    omegas: tuple[np.ndarray, ...]
    axes: GainAxes
    term: int | None
    tau: float
    window: tuple[float, float, float, float] | None
    omega_max: float
    chord_tol: float

    @property
    def n_points(self) -> int:
        return int(sum(len(b) for b in self.branches))

    def line_segment(self, window=None) -> np.ndarray:
        """The :math:`\\omega = 0` line across ``window`` (default: own), (2, 2)."""
        win = self.window if window is None else window
        if win is None:
            raise ValueError("the line is unbounded: give a window")
        return np.array([[self.line_x, win[2]], [self.line_x, win[3]]])

    def refined(self, dde: LinearDDE | DelaySystem) -> BoundaryCurves:
        """The same curves with the midpoint (in ω) of every segment inserted."""
        branches, omegas = [], []
        for w in self.omegas:
            mid = 0.5 * (w[1:] + w[:-1])
            ww = np.empty(2 * len(w) - 1)
            ww[0::2] = w
            ww[1::2] = mid
            x, y = branch_points(dde, self.term, ww)
            u, v = self.axes.to_user(x, y)
            if ww[0] == 0.0:
                u[0] = self.line_x
            branches.append(np.column_stack([u, v]))
            omegas.append(ww)
        return BoundaryCurves(
            self.line_x,
            tuple(branches),
            tuple(omegas),
            self.axes,
            self.term,
            self.tau,
            self.window,
            self.omega_max,
            self.chord_tol / 4.0,
        )


def _pilot_step(dde: LinearDDE, omega_max: float) -> float:
    """Pilot frequency step: resolves the phase of every delay and of R."""
    tau = dde.tau_max if isinstance(dde, DelaySystem) else max(dde.delays)
    step = 0.05 / tau
    return min(step, omega_max / 64.0)


def dsubdivision(
    dde: LinearDDE,
    term: int,
    window=None,
    *,
    axes: GainAxes | None = None,
    chord_tol: float = DEFAULT_CHORD_TOL,
    omega_max: float | None = None,
    margin: float = 0.05,
    max_points: int = 400_000,
) -> BoundaryCurves:
    """D-subdivision curves for the gains :math:`(P_j, D_j)` of one delay term.

    The :math:`\\omega > 0` curve is sampled on :math:`[0, \\omega_{max}]` by
    adaptive bisection in :math:`\\omega`: starting from a pilot grid (step
    :math:`0.05/\\tau_{max}`, which resolves every delayed phase), a segment is split
    while its midpoint lies farther than ``chord_tol`` from the chord, distances
    measured in units of the window's width and height. Far outside the window only
    the pilot resolution is kept (split only while the chord error exceeds the
    ``margin`` around the window, so no excursion into the window is missed).

    Parameters
    ----------
    dde : LinearDDE or DelaySystem
        One equation; its own :math:`P_j, D_j` are ignored (replaced by the gains).
        Or one system with a PD gain plane (its gains are ignored).
    term : int or None
        Index of the delay term (into ``dde.delays``) whose gains vary; ignored for
        a system.
    window : (xmin, xmax, ymin, ymax), optional
        Gain window in user units. With a window, :math:`\\omega_{max}` defaults to
        :func:`omega_bound` (the curve never re-enters beyond it) and only the
        pieces that meet the window are returned. Without one, ``omega_max``
        defaults to :math:`2\\pi/\\tau_j` (the first turn of the spiral) and the
        sampling scale is the curve's own extent.
    axes : GainAxes, optional
        User units (default: the coefficients themselves).
    chord_tol : float
        Midpoint chord tolerance relative to the window size.
    omega_max : float, optional
        Override the frequency range.
    margin : float
        Relative margin around the window inside which full resolution is kept.
    max_points : int
        Safety limit on the number of samples.

    Returns
    -------
    BoundaryCurves
    """
    dde = _single(dde)
    if isinstance(dde, DelaySystem):
        if dde.plane is None:
            raise ValueError("plane: the system has no gain plane")
        term, tau = None, dde.plane.tau
    else:
        term = dde.check_term(term)
        tau = dde.delays[term]
    axes = axes or GainAxes()
    if not (np.isfinite(chord_tol) and chord_tol > 0):
        raise ValueError(f"chord_tol must be positive, got {chord_tol!r}")
    if window is not None:
        window = tuple(float(w) for w in window)
        if len(window) != 4 or not (window[0] < window[1] and window[2] < window[3]):
            raise ValueError(f"window must be (xmin, xmax, ymin, ymax), got {window}")
        wm = axes.window_to_model(window)
        if omega_max is None:
            omega_max = omega_bound(dde, term, wm)
    elif omega_max is None:
        omega_max = 2.0 * np.pi / tau
    omega_max = float(omega_max)
    if not (np.isfinite(omega_max) and omega_max > 0):
        raise ValueError(f"omega_max must be positive, got {omega_max!r}")

    w, u, v, pu, pv = _adaptive_samples(
        dde, term, axes, window, omega_max, chord_tol, margin, max_points
    )
    lx = float(axes.to_user(line_position(dde, term), 0.0)[0])
    if w[0] == 0.0:
        u[0] = lx  # the branch starts exactly on the line (same value, no rounding)
    if window is None:
        pieces = [np.arange(w.size)]
    else:
        pieces = _pieces_meeting(pu, pv, margin)
    branches = tuple(np.column_stack([u[p], v[p]]) for p in pieces)
    omegas = tuple(w[p] for p in pieces)
    return BoundaryCurves(
        lx, branches, omegas, axes, term, tau, window, omega_max, float(chord_tol)
    )


def _adaptive_samples(
    dde, term, axes, window, omega_max, chord_tol, margin, max_points
):
    """Frequencies and curve points (user and window-normalized units), bisected in
    ω until every segment meets the chord tolerance (see :func:`dsubdivision`)."""
    n0 = int(np.ceil(omega_max / _pilot_step(dde, omega_max)))
    w = np.linspace(0.0, omega_max, n0 + 1)
    x, y = branch_points(dde, term, w)
    u, v = axes.to_user(x, y)
    if window is None:
        box = (u.min(), u.max(), v.min(), v.max())
        box = (box[0], box[1] + (box[1] == box[0]), box[2], box[3] + (box[3] == box[2]))
    else:
        box = window
    sx = 1.0 / (box[1] - box[0])
    sy = 1.0 / (box[3] - box[2])
    # normalized coordinates: the window is [0, 1]^2
    pu = (u - box[0]) * sx
    pv = (v - box[2]) * sy

    def inside(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return (a > -margin) & (a < 1 + margin) & (b > -margin) & (b < 1 + margin)

    while True:
        wm_ = 0.5 * (w[1:] + w[:-1])
        xm, ym = branch_points(dde, term, wm_)
        um, vm = axes.to_user(xm, ym)
        mu = (um - box[0]) * sx
        mv = (vm - box[2]) * sy
        dev = np.hypot(mu - 0.5 * (pu[1:] + pu[:-1]), mv - 0.5 * (pv[1:] + pv[:-1]))
        near = inside(pu[1:], pv[1:]) | inside(pu[:-1], pv[:-1]) | inside(mu, mv)
        split = np.where(near, dev > chord_tol, dev > margin / 4.0)
        if not split.any():
            break
        if w.size + int(split.sum()) > max_points:
            raise RuntimeError(
                f"boundary sampling needs more than max_points={max_points} samples "
                f"(chord_tol={chord_tol:g}); loosen chord_tol or shrink the window"
            )
        idx = np.flatnonzero(split)
        w = np.insert(w, idx + 1, wm_[idx])
        pu = np.insert(pu, idx + 1, mu[idx])
        pv = np.insert(pv, idx + 1, mv[idx])
        u = np.insert(u, idx + 1, um[idx])
        v = np.insert(v, idx + 1, vm[idx])
    return w, u, v, pu, pv


def _pieces_meeting(pu: np.ndarray, pv: np.ndarray, margin: float) -> list:
    """Index runs of the polyline whose segments come near the unit window.

    A segment is kept when its bounding box meets the window expanded by
    ``margin``; each run gets its outside neighbours so that clipping to the window
    is exact.
    """
    lo_u = np.minimum(pu[1:], pu[:-1])
    hi_u = np.maximum(pu[1:], pu[:-1])
    lo_v = np.minimum(pv[1:], pv[:-1])
    hi_v = np.maximum(pv[1:], pv[:-1])
    keep = (
        (hi_u > -margin) & (lo_u < 1 + margin) & (hi_v > -margin) & (lo_v < 1 + margin)
    )
    if not keep.any():
        return []
    # runs of kept segments [s, e] -> point indices s .. e + 1
    k = keep.astype(np.int8)
    d = np.diff(np.concatenate([[0], k, [0]]))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return [np.arange(s, e + 2) for s, e in zip(starts, ends, strict=True)]
