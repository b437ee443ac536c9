r"""A quick certificate that the first-quadrant stable set of one term is empty.

The stable set in the gain plane of a delay term is a union of faces of the
arrangement of its boundary curve, the branch
:math:`(x, y)(\omega) = (\mathrm{Re}\,G, \mathrm{Im}\,G/\omega)` with
:math:`G = R(i\omega)e^{i\omega\tau}`, and of the line :math:`x = R(0)`
(:mod:`~delaystab.geometry.dsubdivision`). The region code looks for it in a
first frame built from the branch's first half turn
(:func:`~delaystab.geometry.regions.frame_from_branch`). Where the branch never
enters that frame, the frame's part on the stable side of the line is a single
face, and one root count decides it: if that count is positive, the stable set is
empty (the verdict :func:`~delaystab.geometry.regions.coarse_region` reaches, for
far less work). Everything else is left undecided, for the region code.

:math:`R(i\omega)` does not depend on the term's delay, so it is sampled once; the
root count at a fixed *anchor* gain point is carried from delay to delay by its
crossing delays and directions (:mod:`~delaystab.geometry.crossings`), so most
delays need no root count at all.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..model.dde import LinearDDE
from ..model.system import DelaySystem
from ..spectrum.characteristic import characteristic, characteristic_derivative
from .arrangement import count_unstable
from .axes import GainAxes
from .crossings import SEPARATION, CrossingSampler, PlaneCrossingSampler
from .planecurve import plane_at_zero
from .regions import first_turn, frame_from_branch, system_frame

__all__ = ["QuadrantCheck", "SystemQuadrantCheck"]

#: Phase step of the branch samples (rad per sample of ωτ).
PHASE_STEP = 0.02

#: Margin around the frame (fraction of its size) that the branch must keep off.
MARGIN = 0.05


class QuadrantCheck:
    """Whether the first-quadrant stable set of a term is certainly empty.

    Parameters
    ----------
    base : LinearDDE
        One equation; the term's own delay and gains are ignored.
    term : int
        The delay term whose gains span the plane.
    axes : GainAxes
        Map to the user's gains; the quadrant is theirs.
    tau_max : float
        Largest delay of the term that will be asked about (s).
    model_at : callable
        ``tau -> (dde, term, axes)``: the equation at that delay, for root counts.
    sampler : CrossingSampler, optional
        Crossing delays of the term (made from ``base`` if not given).
    """

    def __init__(
        self,
        base: LinearDDE,
        term: int,
        axes: GainAxes,
        tau_max: float,
        model_at: Callable[[float], tuple[LinearDDE, int, GainAxes]],
        sampler: CrossingSampler | None = None,
    ) -> None:
        self.term = base.check_term(term)
        self.base = base.with_term(self.term, 0.0, 0.0)
        self.axes = axes
        self.model_at = model_at
        self.sampler = sampler or CrossingSampler(base, self.term, tau_max)
        others = [t for k, t in enumerate(base.delays) if k != self.term]
        self.step = PHASE_STEP / max([*others, tau_max])
        zero = np.asarray(0j)
        self.R0 = float(characteristic(self.base, zero).real)
        self.dR0 = float(characteristic_derivative(self.base, zero).real)
        self.right = self.axes.scale[0] > 0  # the stable side of the line
        self._w = np.zeros(0)
        self._R = np.zeros(0, complex)
        self.anchors: list[_Anchor] = []

    def _samples(self, wmax: float) -> tuple[np.ndarray, np.ndarray]:
        n = math.ceil(wmax / self.step)
        if n > self._w.size:
            n = max(n, (3 * self._w.size) // 2)
            w = self.step * np.arange(self._w.size + 1, n + 1)
            self._R = np.concatenate([self._R, self._response(w)])
            self._w = np.concatenate([self._w, w])
        return self._w[:n], self._R[:n]

    def _response(self, w: np.ndarray) -> np.ndarray:
        """:math:`R(i\\omega)` of the crossing equation."""
        return characteristic(self.base, 1j * w)

    def _branch(self, tau: float, wmax: float):
        w, R = self._samples(wmax)
        G = R * np.exp(1j * w * tau)
        x = np.concatenate([[self.R0], G.real])
        y = np.concatenate([[self.dR0 + tau * self.R0], G.imag / w])
        return np.concatenate([[0.0], w]), x, y

    def frame(self, tau: float) -> tuple[float, float, float, float]:
        """The region code's first frame at this delay (user units)."""
        w1 = first_turn(tau, self.base, self.term)
        w, x, y = self._branch(tau, w1)
        keep = w <= w1
        return frame_from_branch(
            x[keep], y[keep], self.R0, tau, self.axes, "first-quadrant"
        )

    def empty(self, tau: float) -> bool:
        """True when the first-quadrant stable set at ``tau`` is certainly empty;
        False when this check cannot tell (build the region)."""
        x0, x1, y0, y1 = self.frame(tau)
        mx, my = MARGIN * (x1 - x0), MARGIN * (y1 - y0)
        box = (x0 - mx, x1 + mx, y0 - my, y1 + my)
        corners_u = np.array([box[0], box[1], box[0], box[1]])
        corners_v = np.array([box[2], box[2], box[3], box[3]])
        P, D = self.axes.to_model(corners_u, corners_v)
        wmax = self.sampler.omega_bound(np.abs(P), np.abs(D))
        _, x, y = self._branch(tau, wmax)
        u, v = self.axes.to_user(x, y)
        if _enters(u, v, box):
            return False
        lx = float(self.axes.to_user(self.R0, 0.0)[0])
        if self.right:
            a, b = max(x0, lx), x1
        else:
            a, b = x0, min(x1, lx)
        if not b > a:  # the frame lies where a real root is positive
            return True
        count = self._count(tau, (a, b, y0, y1))
        return count is not None and count > 0

    def _count(self, tau: float, face: tuple[float, float, float, float]):
        """The root count of the face ``(u0, u1, v0, v1)`` at ``tau``: carried by
        an anchor inside it, or counted at its centre (a new anchor)."""
        u0, u1, v0, v1 = face
        du, dv = 0.01 * (u1 - u0), 0.01 * (v1 - v0)
        for anchor in self.anchors:
            inside = u0 + du < anchor.u < u1 - du and v0 + dv < anchor.v < v1 - dv
            if inside:
                c = anchor.count_at(tau)
                if c is not None:
                    return c
        u, v = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
        dde, term, axes = self.model_at(tau)
        c = int(np.asarray(count_unstable(dde, term, axes, u, v)).reshape(-1)[0])
        if c < 0:
            return None
        P, D = self.axes.to_model(np.array([u]), np.array([v]))
        cr = self.sampler.crossings(P, D)
        self.anchors.append(_Anchor(u, v, tau, c, cr.delay, cr.direction))
        return c


class SystemQuadrantCheck(QuadrantCheck):
    """:class:`QuadrantCheck` on the PD plane of one vector system.

    The branch is :math:`\\tilde F(i\\omega)e^{i\\omega\\tau_p}` with
    :math:`\\tilde F = -R/q_1`
    (:class:`~delaystab.geometry.crossings.PlaneCrossingSampler`),
    starting at :math:`(\\tilde F(0), \\tilde F'(0) + \\tau_p\\tilde F(0))`; the
    first frame is the region code's for a system
    (:func:`~delaystab.geometry.regions.system_frame`) and the stable side of the
    line is where :math:`\\det\\Delta(0)` has the sign of :math:`\\det E`.

    Parameters
    ----------
    system : DelaySystem
        One system with a PD plane (its plane delay and gains are ignored).
    axes, tau_max, model_at
        As :class:`QuadrantCheck`.
    sampler : PlaneCrossingSampler
    """

    def __init__(
        self,
        system: DelaySystem,
        axes: GainAxes,
        tau_max: float,
        model_at: Callable[[float], tuple[DelaySystem, None, GainAxes]],
        sampler: PlaneCrossingSampler,
    ) -> None:
        self.term = None
        self.system = system.with_gains(0.0, 0.0).with_plane_tau(0.0)
        self.axes = axes
        self.model_at = model_at
        self.sampler = sampler
        self.step = PHASE_STEP / max([*system.delays, tau_max])
        self.R0, self.dR0 = plane_at_zero(self.system)
        _, q1, _ = self.system.plane_functions(np.asarray(0j))
        self.right = float(np.real(q1)) * float(np.linalg.det(system.E)) > 0
        self._w = np.zeros(0)
        self._R = np.zeros(0, complex)
        self.anchors: list[_Anchor] = []

    def _response(self, w: np.ndarray) -> np.ndarray:
        return self.sampler._response(w)

    def frame(self, tau: float) -> tuple[float, float, float, float]:
        """The region code's first frame at this plane delay (user units)."""
        return system_frame(
            self.system.with_plane_tau(tau), self.axes, "first-quadrant"
        )


class _Anchor:
    """A gain point with its root count at one delay and its crossings."""

    def __init__(self, u, v, tau0, count0, delays, directions) -> None:
        self.u, self.v, self.tau0, self.count0 = float(u), float(v), tau0, count0
        self.delays, self.directions = delays, directions

    def count_at(self, tau: float) -> int | None:
        """The count at ``tau`` (None: a crossing too close, or a tangency)."""
        d = self.delays
        if d.size and np.min(np.abs(d - tau)) <= SEPARATION * max(tau, 1.0):
            return None
        lo, hi = sorted((self.tau0, tau))
        between = (d > lo) & (d < hi)
        s = self.directions[between]
        if np.any(s == 0):
            return None
        change = 2 * int(np.sum(s))
        return self.count0 + (change if tau > self.tau0 else -change)


def _enters(u: np.ndarray, v: np.ndarray, box) -> bool:
    """Whether the polyline (u, v) may come into the box: a segment's bounding
    box, widened by half the segment's length (in units of the box's width and
    height: far more than the curve can bulge from its chord at
    :data:`PHASE_STEP`), overlaps it."""
    x0, x1, y0, y1 = box
    s = (u - x0) / (x1 - x0)
    t = (v - y0) / (y1 - y0)
    pad = 0.5 * np.hypot(np.diff(s), np.diff(t))
    smin = np.minimum(s[:-1], s[1:]) - pad
    smax = np.maximum(s[:-1], s[1:]) + pad
    tmin = np.minimum(t[:-1], t[1:]) - pad
    tmax = np.maximum(t[:-1], t[1:]) + pad
    hit = (smax >= 0.0) & (smin <= 1.0) & (tmax >= 0.0) & (tmin <= 1.0)
    return bool(np.any(hit))
