"""Batched fixed-step simulation of the nonlinear model (:mod:`.model`).

Classical fourth-order Runge–Kutta on the grid of :func:`.steps.commensurate_step`
(every delay a whole number of steps), the delayed arguments read from a ring
buffer of the last :math:`\\tau_{max}/h + 2` step values and derivatives and
interpolated at step midpoints by cubic Hermite interpolation
(:func:`.steps.hermite_mid`). One Python loop runs over the time steps; every
operation inside it acts on the whole batch (thousands of trajectories). Why this
method, its order and what the kinks of the right-hand side do to it:
``docs/nonlinear.md``.

Initial history: :math:`\\theta(t) = \\theta_0`, :math:`\\omega(t) = 0` for
:math:`t < 0`, and :math:`\\omega(0) = \\omega_0` (0: a held lean; with
:math:`\\theta_0 = 0`: a push). A delayed argument in :math:`(-h, 0)` reads the
history, one at :math:`t = 0` reads the left limit inside the step that ends
there and the right limit after it, so the jump of a push lands exactly on a step
boundary.

A trajectory whose :math:`|\\theta|` exceeds ``theta_fall`` is frozen from the step
where it does (its fall time is recorded; outputs after it are NaN): the model
outside the fitted range of eqs. 20 is an extrapolation that can blow up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .history import Batch, DelayedInputs
from .kernel import RightHandSide
from .model import Gains, NonlinearModel
from .steps import StepGrid, crossing, step_grid

__all__ = ["Simulation", "StepGrid", "simulate", "step_grid"]


@dataclass(frozen=True, eq=False)
class Simulation:
    """The result of :func:`simulate` for a batch of shape ``shape``.

    Attributes
    ----------
    step : float
        Integration step :math:`h` in s (after the start-up phase).
    start_step : float
        Step of the start-up phase (:func:`step_grid`), s.
    t_end : float
        Time of the last step (``n_steps * step``), s.
    time : ndarray or None
        Output times (``dt_out`` grid), s.
    theta, omega, u, torque : ndarray or None
        Lean (rad), angular velocity (rad/s), activation (1) and exoskeleton torque
        :math:`T_e` (N·m) at the output times, ``shape + (len(time),)``; NaN after
        a fall.
    max_abs_theta : ndarray
        Largest :math:`|\\theta|` over the step values (until a fall), rad.
    peak : ndarray
        Largest :math:`|\\theta|` over the steps where :math:`|\\theta|` does not
        decrease (the local maxima for :math:`t > 0`, and the last value if it is
        rising): unlike ``max_abs_theta`` it leaves out a held lean that the
        trajectory moves away from, rad.
    fall_time : ndarray
        First time :math:`|\\theta|` exceeds ``theta_fall`` (linear interpolation
        between steps), NaN where it does not.
    window_amplitude : ndarray
        Largest :math:`|\\theta|` over the step values in the last ``window`` s
        (NaN after a fall), rad.
    tail_time, tail_theta : ndarray or None
        θ sampled every ``tail[1]`` s over the last ``tail[0]`` s (for limit
        cycles), ``shape + (len(tail_time),)``.
    """

    step: float
    start_step: float
    t_end: float
    time: np.ndarray | None
    theta: np.ndarray | None
    omega: np.ndarray | None
    u: np.ndarray | None
    torque: np.ndarray | None
    max_abs_theta: np.ndarray
    peak: np.ndarray
    fall_time: np.ndarray
    window_amplitude: np.ndarray
    tail_time: np.ndarray | None
    tail_theta: np.ndarray | None

    @property
    def fell(self) -> np.ndarray:
        return np.isfinite(self.fall_time)


def _broadcast(gains: Gains, theta0, omega0):
    th0 = np.asarray(theta0, dtype=float)
    om0 = np.asarray(omega0, dtype=float)
    for name, v in (("theta0", th0), ("omega0", om0)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be finite")
    shape = np.broadcast_shapes(gains.shape, th0.shape, om0.shape)
    return (
        shape,
        gains.broadcast_to(shape),
        np.broadcast_to(th0, shape),
        np.broadcast_to(om0, shape),
    )


def _check(model: NonlinearModel, gains: Gains, t_end, window, theta_fall) -> None:
    if model.linear and np.any(np.isfinite(gains.torque_limit)):
        raise ValueError("linear=True switches the torque limit off: leave it at inf")
    if model.tau_e is None and (np.any(gains.Kpe != 0) or np.any(gains.Kde != 0)):
        raise ValueError("exoskeleton gains given without tau_e")
    for name, v in (("t_end", t_end), ("window", window)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be positive and finite, got {v!r}")
    if not theta_fall > 0:
        raise ValueError(f"theta_fall must be > 0, got {theta_fall!r}")


def simulate(
    model: NonlinearModel,
    gains: Gains,
    theta0,
    omega0=0.0,
    *,
    t_end: float,
    max_step: float,
    dt_out: float | None = None,
    theta_fall: float = math.inf,
    window: float = 2.0,
    tail: tuple[float, float] | None = None,
) -> Simulation:
    """Simulate a batch of trajectories of the nonlinear model.

    Parameters
    ----------
    model : NonlinearModel
        Delays and options.
    gains : Gains
        Gain points; broadcast with ``theta0`` and ``omega0`` to the batch shape.
    theta0 : array_like
        Held lean :math:`\\theta(t \\le 0)` in rad.
    omega0 : array_like
        Angular velocity at :math:`t = 0` in rad/s (a push; the history has ω = 0).
    t_end : float
        Simulated time in s (rounded up to whole steps).
    max_step : float
        Largest integration step in s; the step is the largest one below it on
        which every delay and ``dt_out`` fall (:func:`.steps.commensurate_step`).
    dt_out : float, optional
        Output step in s; ``None`` records no time series (summaries only).
    theta_fall : float
        A trajectory whose :math:`|\\theta|` exceeds this (rad) is frozen there.
    window : float
        Length in s of the final window of ``window_amplitude``.
    tail : (float, float), optional
        ``(length, dt)``: record θ every ``dt`` s over the last ``length`` s.
    """
    _check(model, gains, t_end, window, theta_fall)
    shape, gains, th0, om0 = _broadcast(gains, theta0, omega0)
    grid = step_grid(model, max_step, dt_out, None if tail is None else tail[1])
    n_steps = math.ceil(t_end / grid.coarse - 1e-9)
    rec = _Recorder(
        shape, grid.coarse, n_steps, dt_out, window, tail, model.constants.inertia
    )
    phases = grid.phases(n_steps)
    bt: Batch | None = None
    for i, (h, first, last) in enumerate(phases):
        inputs = DelayedInputs(model, h, gains.size if bt is None else bt.size)
        if bt is None:
            depth = max(inputs.depth, grid.fine_depth(model))
            bt = Batch(gains, th0, om0, depth, model.constants.inertia)
        else:
            bt.coarsen(grid.ratio, first * grid.ratio, inputs.depth)
        final = i == len(phases) - 1
        _run_phase(model, bt, inputs, rec, h, (first, last), theta_fall, final)
    rec.retire(bt, np.ones(bt.size, bool))
    return rec.result(n_steps, phases[0][0])


def _run_phase(model, bt: Batch, inputs, rec, h: float, steps, fall, final) -> None:
    """Steps ``steps = (first, last)`` of length ``h`` (indices on its grid)."""
    rk = _RK4(model, h, bt.size)
    first, last = steps
    for n in range(first, last):
        inputs.compute(bt, n)
        rec.observe(bt, n * h, inputs.u[0], inputs.te[0], fall)
        rk.step(bt, n, inputs)
        if n % 256 == 255 and bt.size and bt.alive.mean() < 0.75:
            rec.retire(bt, bt.alive == 0)
            bt.keep(bt.alive > 0)
            inputs.resize(bt.size)
            rk.resize(bt.size)
    if final:  # the state at the end
        inputs.compute(bt, last)
        rec.observe(bt, last * h, inputs.u[0], inputs.te[0], fall)


class _RK4:
    """The classical Runge–Kutta step on the batch, with preallocated stages."""

    def __init__(self, model: NonlinearModel, h: float, size: int) -> None:
        self.h = h
        self.f = RightHandSide(model, size)
        self.resize(size)

    def resize(self, size: int) -> None:
        self.f.resize(size)
        self.a = np.empty((4, size))  # stage accelerations
        self.w = np.empty((3, size))  # stage velocities 2..4
        self.x, self.acc = np.empty((2, size))

    def step(self, bt: Batch, n: int, inputs: DelayedInputs) -> None:
        """Advance every trajectory by h; store θ_n, ω_n, ω̇_n in the ring.

        Stages: :math:`k_1` at :math:`(\\theta, \\omega)`; :math:`k_2, k_3` at
        :math:`t + h/2` from :math:`(\\theta + \\tfrac h2\\omega_{s-1},
        \\omega + \\tfrac h2 \\dot\\omega_{s-1})`; :math:`k_4` at :math:`t + h`.
        """
        h, half = self.h, 0.5 * self.h
        th, om, a, w, x = bt.th, bt.om, self.a, self.w, self.x
        u, te, f = inputs.u, inputs.te, self.f
        f(th, om, u[0], te[0], a[0])
        bt.store(n, a[0])
        if inputs.left is not None:  # a delayed input jumps at t_n
            f(th, om, *inputs.left, bt.left_acc(n))
        for s, (c, row) in enumerate(((half, 1), (half, 1), (h, 2))):
            np.multiply(om if s == 0 else w[s - 1], c, out=x)
            x += th
            np.multiply(a[s], c, out=w[s])
            w[s] += om
            f(x, w[s], u[row], te[row], a[s + 1])
        sixth = (h / 6.0) * bt.alive
        acc = self.acc
        np.add(w[0], w[1], out=acc)
        acc *= 2.0
        acc += om
        acc += w[2]
        acc *= sixth
        bt.th = th + acc
        np.add(a[1], a[2], out=acc)
        acc *= 2.0
        acc += a[0]
        acc += a[3]
        acc *= sixth
        bt.om = om + acc


class _Recorder:
    """Outputs and summaries in the batch's original order.

    Outputs, the final window and the tail live on the coarse grid (step ``h``);
    :meth:`observe` is called at every step of either phase with its time.
    """

    def __init__(
        self, shape, h: float, n_steps: int, dt_out, window, tail, inertia: float
    ) -> None:
        self.shape, self.h, self.n_steps = shape, h, n_steps
        self.inertia = inertia  # the recorded T_e is T_e / inertia
        b = int(np.prod(shape, dtype=int))
        self.max_abs = np.zeros(b)
        self.peak = np.zeros(b)
        self.fall = np.full(b, np.nan)
        self.win = np.zeros(b)
        self.t_prev = 0.0
        self.win_start = n_steps - math.floor(window / h + 1e-9)
        self.out_every = None if dt_out is None else round(dt_out / h)
        n_out = 0 if dt_out is None else n_steps // self.out_every + 1
        self.series = np.full((4, n_out, b), np.nan)
        self.tail_every = None if tail is None else round(tail[1] / h)
        if tail is None:
            self.tail_start, self.tail = n_steps + 1, np.zeros((0, b))
        else:
            k = min(math.floor(tail[0] / tail[1] + 1e-9), n_steps // self.tail_every)
            self.tail_start = n_steps - k * self.tail_every
            self.tail = np.full((k + 1, b), np.nan)

    def observe(self, bt: Batch, t: float, u, te, theta_fall: float) -> None:
        """The state at time ``t`` with its inputs u and T_e/J."""
        a = np.abs(bt.th)
        np.maximum(bt.max_abs, a, out=bt.max_abs)
        new = (a > theta_fall) & (bt.alive > 0)
        if np.any(new):
            dt = t - self.t_prev
            frac = crossing(
                bt.prev_th[new],
                bt.prev_om[new] * dt,
                bt.th[new],
                bt.om[new] * dt,
                theta_fall,
            )
            self.fall[bt.idx[new]] = self.t_prev + frac * dt
            bt.alive[new] = 0.0
        rising = a >= bt.prev_abs
        np.maximum(bt.peak, a * rising, out=bt.peak)
        bt.prev_abs = a
        bt.prev_th, bt.prev_om = bt.th, bt.om
        self.t_prev = t
        q = t / self.h
        n = round(q)
        if abs(q - n) > 1e-6:  # a start-up step between coarse steps
            return
        if n >= self.win_start:
            np.maximum(bt.win, a, out=bt.win)
        if self.out_every and n % self.out_every == 0:
            k = n // self.out_every
            for i, val in enumerate((bt.th, bt.om, u, te)):
                self.series[i, k, bt.idx] = val
            self.series[3, k, bt.idx] *= self.inertia  # T_e in N m
        if n >= self.tail_start and (n - self.tail_start) % self.tail_every == 0:
            self.tail[(n - self.tail_start) // self.tail_every, bt.idx] = bt.th

    def retire(self, bt: Batch, mask: np.ndarray) -> None:
        """Hand over the running maxima of the trajectories in ``mask``."""
        idx = bt.idx[mask]
        self.max_abs[idx] = bt.max_abs[mask]
        self.peak[idx] = bt.peak[mask]
        self.win[idx] = bt.win[mask]

    def result(self, n_steps: int, fine: float) -> Simulation:
        shape, h = self.shape, self.h
        fell = np.isfinite(self.fall)
        self.win[fell] = np.nan

        def series(a, times):
            a = np.where(times[:, None] > self.fall[None, :], np.nan, a)
            return np.moveaxis(a, 0, -1).reshape((*shape, a.shape[0]))

        time = theta = omega = u = torque = None
        if self.out_every:
            time = np.arange(self.series.shape[1]) * (self.out_every * h)
            theta, omega, u, torque = (series(s, time) for s in self.series)
        tail_time = tail_theta = None
        if self.tail_every:
            k = np.arange(len(self.tail))
            tail_time = (self.tail_start + self.tail_every * k) * h
            tail_theta = series(self.tail, tail_time)
        return Simulation(
            step=h,
            start_step=fine,
            t_end=n_steps * h,
            time=time,
            theta=theta,
            omega=omega,
            u=u,
            torque=torque,
            max_abs_theta=self.max_abs.reshape(shape),
            peak=self.peak.reshape(shape),
            fall_time=self.fall.reshape(shape),
            window_amplitude=self.win.reshape(shape),
            tail_time=tail_time,
            tail_theta=tail_theta,
        )
