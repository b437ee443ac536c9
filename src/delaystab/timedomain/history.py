"""The batch being integrated: its state, its recent past and the delayed inputs.

The past is a ring buffer of the last :math:`\\tau_{max}/h + 2` step values of
:math:`\\theta`, :math:`\\omega` and :math:`\\dot\\omega` (right limit
:math:`\\dot\\omega(t_n^+)` and left limit :math:`\\dot\\omega(t_n^-)`: they differ
where a delayed input jumps, at :math:`t = \\tau_b, \\tau_e` after a push). The
delayed inputs of a step are read at its stage times :math:`c = 0, 1/2, 1`:
grid values, and at the midpoint the cubic Hermite interpolant of
:func:`~delaystab.timedomain.steps.hermite_mid`. A delayed time in
:math:`(-h, 0]` read inside a step that ends at most at the delay reads the
initial history :math:`\\theta = \\theta_0`, :math:`\\omega = 0` (its left limit
at 0).
"""

from __future__ import annotations

import math

import numpy as np

from .model import Gains, NonlinearModel
from .steps import MULTIPLE_TOL

__all__ = ["Batch", "DelayedInputs"]

#: Rows of the ring buffer.
THETA, OMEGA, ACC_RIGHT, ACC_LEFT = range(4)


_PREV = ("prev_abs", "prev_th", "prev_om")


class Batch:
    """The active trajectories: parameters, state, ring buffer, running maxima.

    The exoskeleton gains and torque limits are stored divided by :math:`J`, so
    that the delayed input is :math:`T_e/J` directly. Trajectories are dropped with
    :meth:`keep` once many have fallen; ``idx`` maps them to the original batch.
    """

    FIELDS = ("idx", "kpb", "kdb", "kpe", "kde", "limit", "theta0", "th", "om")

    def __init__(
        self, gains: Gains, theta0, omega0, depth: int, inertia: float
    ) -> None:
        b = gains.size
        self.idx = np.arange(b)
        self.kpb, self.kdb = gains.Kpb_bar.ravel(), gains.Kdb_bar.ravel()
        self.kpe = gains.Kpe.ravel() / inertia
        self.kde = gains.Kde.ravel() / inertia
        self.limit = gains.torque_limit.ravel() / inertia
        self.theta0 = np.array(theta0, dtype=float).ravel()
        self.th = self.theta0.copy()
        self.om = np.array(omega0, dtype=float).ravel()
        self.alive = np.ones(b)  # 1.0 integrating, 0.0 frozen after a fall
        self.max_abs = np.zeros(b)
        self.peak = np.zeros(b)  # largest |theta| where it does not decrease
        self.prev_abs = np.full(b, np.inf)
        self.prev_th, self.prev_om = self.th, self.om  # the last observed state
        self.win = np.zeros(b)
        self.ring = np.zeros((4, depth, b))

    @property
    def size(self) -> int:
        return self.idx.size

    def store(self, n: int, acc) -> None:
        """Step ``n``'s θ, ω and ω̇ (both limits equal) into the ring."""
        r = n % self.ring.shape[1]
        ring = self.ring
        ring[THETA, r], ring[OMEGA, r] = self.th, self.om
        ring[ACC_RIGHT, r] = acc
        ring[ACC_LEFT, r] = acc

    def left_acc(self, n: int) -> np.ndarray:
        """The row of :math:`\\dot\\omega(t_n^-)` (to overwrite at a jump)."""
        return self.ring[ACC_LEFT, n % self.ring.shape[1]]

    def coarsen(self, ratio: int, n: int, depth: int) -> None:
        """Switch the ring to a step ``ratio`` times longer at fine step ``n``.

        Coarse step i is fine step ``ratio * i``; the coarse ring gets the
        ``depth - 1`` coarse steps before the current one, n / ratio.
        """
        k = n // ratio
        old, fine = self.ring, self.ring.shape[1]
        self.ring = np.zeros((old.shape[0], depth, old.shape[2]))
        for i in range(max(0, k - depth + 1), k):
            self.ring[:, i % depth] = old[:, (ratio * i) % fine]

    def keep(self, mask: np.ndarray) -> None:
        """Keep only the trajectories where ``mask`` is true."""
        for name in (*self.FIELDS, "alive", "max_abs", "peak", "win", *_PREV):
            setattr(self, name, getattr(self, name)[mask])
        self.ring = np.ascontiguousarray(self.ring[:, :, mask])


class _Delay:
    """Where a delay of ``tau`` lands on a grid of step ``h``.

    :math:`\\tau/h = m + \\varphi`. On the grid (:math:`\\varphi = 0`) the stage
    times c = 0, 1 read stored steps and c = 1/2 a midpoint; off the grid each
    stage reads the step interval ``offsets[c]`` back at the fraction
    ``fractions[c]``, weighted by the cubic Hermite basis (:attr:`weights`).
    """

    def __init__(self, tau: float, h: float) -> None:
        q = tau / h
        m = round(q)
        self.on_grid = abs(q - m) <= MULTIPLE_TOL
        if self.on_grid:
            self.m, self.phi = m, 0.0
        else:
            self.m, self.phi = math.floor(q), q - math.floor(q)
        self.offsets, self.weights = [], []
        for c in (0.0, 0.5, 1.0):
            x = c - self.phi
            k = math.floor(x)
            s = x - k
            self.offsets.append(k - self.m)  # interval [n + offset, n + offset + 1]
            self.weights.append(
                (
                    (1 + 2 * s) * (1 - s) ** 2,
                    s * (1 - s) ** 2 * h,
                    s * s * (3 - 2 * s),
                    s * s * (s - 1) * h,
                )
            )

    @property
    def reach(self) -> int:
        """How many steps back the oldest value it reads lies."""
        return self.m + (0 if self.on_grid else 1)


class DelayedInputs:
    """u and :math:`T_e/J` at the stage times c = 0, 1/2, 1 of a step.

    Row 2 (c = 1) of step n is row 0 of step n + 1 and is reused, except where a
    delayed time on the grid leaves the initial history (steps :math:`\\tau_b/h`,
    :math:`\\tau_e/h`): there the inputs may jump, and the old row 2 is kept as the
    left limit (:attr:`left`) for :math:`\\dot\\omega(t_n^-)`. A delay off the grid
    (only after the start-up phase of :func:`~delaystab.timedomain.simulate`, where
    the solution is smooth at the breaking points) is read by cubic Hermite
    interpolation at its fraction of a step.
    """

    def __init__(self, model: NonlinearModel, h: float, size: int) -> None:
        self.model, self.h = model, h
        self.reflex = _Delay(model.tau_b, h)
        self.exo = None if model.tau_e is None else _Delay(model.tau_e, h)
        self.jump_steps = {d.m for d in (self.reflex, self.exo) if d and d.on_grid}
        self.resize(size)

    @property
    def depth(self) -> int:
        """Ring-buffer length: the longest reach back, plus two."""
        return max(d.reach for d in (self.reflex, self.exo) if d) + 2

    def resize(self, size: int) -> None:
        self.u = np.zeros((3, size))
        self.te = np.zeros((3, size))
        self.th_mid, self.om_mid, self.tmp = np.empty((3, size))
        self.valid: int | None = None  # the step whose c = 1 inputs are in row 2
        self.left: tuple[np.ndarray, np.ndarray] | None = None

    def compute(self, bt: Batch, n: int) -> None:
        """Rows 0, 1, 2 of :attr:`u` and :attr:`te` for step ``n``."""
        jumps = n in self.jump_steps
        follows = self.valid is not None and self.valid == n - 1
        reuse = follows and not jumps
        self.left = None
        if follows and jumps:
            self.left = (self.u[2].copy(), self.te[2].copy())
        if reuse:
            self.u[0] = self.u[2]
            self.te[0] = self.te[2]
        rows = (1, 2) if reuse else (0, 1, 2)
        self._signal(bt, n, self.reflex, bt.kpb, bt.kdb, self.u, rows)
        if not self.model.linear:
            np.clip(self.u, -1.0, 1.0, out=self.u)
        if self.exo is not None:
            self._signal(bt, n, self.exo, bt.kpe, bt.kde, self.te, rows)
            if not self.model.linear:
                np.minimum(self.te, bt.limit, out=self.te)
                np.maximum(self.te, -bt.limit, out=self.te)
        self.valid = n

    def _signal(self, bt: Batch, n: int, d: _Delay, kp, kd, out, rows) -> None:
        """``out[c] = kp θ(t_n + c h − τ) + kd ω(t_n + c h − τ)`` for the rows."""
        depth = bt.ring.shape[1]
        ring, tmp = bt.ring, self.tmp
        for r in rows:
            j = n + (d.offsets[r] if not d.on_grid else -d.m)
            if j < 0:  # inside the initial history, up to its left limit at t = 0
                np.multiply(kp, bt.theta0, out=out[r])
                continue
            r0, r1 = j % depth, (j + 1) % depth
            if not d.on_grid:
                th, om = self._hermite(ring, r0, r1, d.weights[r])
            elif r == 1:
                th, om = self._mid(ring, r0, r1)
            else:
                k = r0 if r == 0 else r1
                th, om = ring[THETA, k], ring[OMEGA, k]
            np.multiply(kp, th, out=out[r])
            np.multiply(kd, om, out=tmp)
            out[r] += tmp

    def _hermite(self, ring: np.ndarray, r0: int, r1: int, w):
        """θ and ω inside steps r0, r1 by the cubic Hermite weights ``w``."""
        tmp = self.tmp
        for y, d0, d1, out in (
            (THETA, OMEGA, OMEGA, self.th_mid),
            (OMEGA, ACC_RIGHT, ACC_LEFT, self.om_mid),
        ):
            np.multiply(ring[y, r0], w[0], out=out)
            for row, k, wk in ((d0, r0, w[1]), (y, r1, w[2]), (d1, r1, w[3])):
                np.multiply(ring[row, k], wk, out=tmp)
                out += tmp
        return self.th_mid, self.om_mid

    def _mid(self, ring: np.ndarray, r0: int, r1: int):
        """θ and ω at the midpoint of steps r0, r1: cubic Hermite, in place.

        .. math:: y(t + h/2) = (y_0 + y_1)/2 + h\\,(y_0' - y_1')/8,

        with :math:`\\theta' = \\omega` and :math:`\\omega' = \\dot\\omega(t_0^+)`,
        :math:`\\dot\\omega(t_1^-)` (the same as
        :func:`~delaystab.timedomain.steps.hermite_mid`).
        """
        q = 0.125 * self.h
        tmp = self.tmp
        for y, d0, d1, out in (
            (THETA, OMEGA, OMEGA, self.th_mid),
            (OMEGA, ACC_RIGHT, ACC_LEFT, self.om_mid),
        ):
            np.add(ring[y, r0], ring[y, r1], out=out)
            out *= 0.5
            np.subtract(ring[d0, r0], ring[d1, r1], out=tmp)
            tmp *= q
            out += tmp
        return self.th_mid, self.om_mid
