"""Batched fixed-step simulation of any retarded linear delay system.

.. math::

    x'(t) = E^{-1}\\Bigl(A_0 x(t) + \\sum_k A_k x(t-\\tau_k)
        - b\\,(g_1 c_1 + g_2 c_2)^\\mathsf{T} x(t-\\tau_p)\\Bigr),

a :class:`~delaystab.model.system.DelaySystem` without neutral terms, one
trajectory per system of its batch. The method is that of :mod:`.simulate` for
the scalar model, in vector form: the classical Runge–Kutta method on the grid
of :func:`.steps.delay_grid` (the delays :math:`\\tau_k` whole numbers of the
coarse step, the plane delay :math:`\\tau_p` of the fine step of the start-up
phase), the delayed states read from a ring buffer of the step values of
:math:`x` and of the right and left limits of :math:`x'`, by cubic Hermite
interpolation at step midpoints (and at fractions of a step for :math:`\\tau_p`
off the coarse grid). The delayed forcing :math:`\\sum_k F_k x(t-\\tau_k)` of the
stage times c = 0, 1/2, 1 depends only on the past; its value at c = 1 is reused
as the next step's c = 0, except at the steps where a delayed time leaves the
history (there it may jump, after a push, and the old value gives the left limit
of :math:`x'`). For the scalar eq. 27 in the form of
:meth:`DelaySystem.from_linear_dde
<delaystab.model.system.DelaySystem.from_linear_dde>` every operation is the
scalar simulator's in the same order except the products of the feedback
matrices, so the two agree to rounding (tested).

History: :math:`x(t) = x_h` for :math:`t < 0` and :math:`x(0) = x_h + \\Delta x`
(``push``; the held lean has :math:`\\Delta x = 0`). What is recorded is the
output :math:`y = c_y^\\mathsf{T} x` (``theta``), its rate
:math:`c_y^\\mathsf{T} x'` (``omega``, the right limit), an optional command
:math:`v^\\mathsf{T} x(t-\\tau_k)` (``u``; NaN without one) and the plane signal
:math:`(g_1 c_1 + g_2 c_2)^\\mathsf{T} x(t-\\tau_p)` (``torque``: the exoskeleton
torque of the built-in models, N·m). A trajectory whose :math:`|y|` exceeds
``theta_fall`` is frozen there, as in :func:`.simulate.simulate`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..model.system import DelaySystem
from .history import _Delay
from .simulate import Simulation, _Recorder
from .steps import StepGrid, delay_grid

__all__ = [
    "OUTPUTS",
    "Start",
    "file_start",
    "model_start",
    "simulate_linear",
    "system_grid",
]


def system_grid(system: DelaySystem, max_step: float, *outputs) -> StepGrid:
    """The step grid of :func:`simulate_linear`: the delays :math:`\\tau_k` on the
    coarse grid, the plane delay on the fine one (:func:`.steps.delay_grid`); a
    system whose only delay is the plane's has it on the coarse grid."""
    primary = list(system.delays)
    tau_p = None
    if system.plane is not None and system.plane.tau > 0:
        tau_p = system.plane.tau
    if not primary and tau_p is not None:
        primary, tau_p = [tau_p], None
    return delay_grid(primary, tau_p, max_step, *outputs)


def _per_trajectory(a: np.ndarray, shape: tuple[int, ...], tail: int) -> np.ndarray:
    """``a`` of shape ``shape + tail`` as ``(b,) + tail``, or one shared copy
    ``tail`` when every trajectory has the same value."""
    flat = np.ascontiguousarray(a).reshape((-1, *a.shape[len(shape) :]))
    if flat.shape[0] <= 1 or np.all(flat == flat[:1]):
        return np.ascontiguousarray(flat[0])
    return flat


def _apply(F: np.ndarray, y: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``out = F y`` for each trajectory (F shared (n, n) or per trajectory)."""
    if F.ndim == 2:
        return np.matmul(y, F.T, out=out)
    return np.einsum("bij,bj->bi", F, y, out=out)


class _Terms:
    """The system's matrices divided by E, per trajectory where they differ."""

    def __init__(self, system: DelaySystem, command) -> None:
        shape = system.shape
        E = system.E
        n = system.n

        def solve(M: np.ndarray) -> np.ndarray:
            return np.linalg.solve(E, M) if not np.array_equal(E, np.eye(n)) else M

        A0 = np.asarray(system.A0, dtype=float)
        plane = system.plane
        self.plane = plane is not None and plane.tau > 0
        if plane is not None and not self.plane:  # an undelayed plane joins A0
            A0 = A0 - system.plane_matrix()
        self.F0 = _per_trajectory(solve(A0), shape, 2)
        self.delays = list(system.delays)
        self.F = [
            _per_trajectory(solve(np.asarray(system.A[..., k, :, :])), shape, 2)
            for k in range(len(self.delays))
        ]
        self.size = system.size
        self.taus = list(self.delays)
        if plane is not None:
            self.u_p = -np.linalg.solve(E, plane.b)  # x' gets u_p * signal
            self.C = np.stack([plane.c1, plane.c2])  # (2, n)
            g = np.stack([system.g1, system.g2], axis=-1).reshape(-1, 2)
            self.g = np.ascontiguousarray(np.broadcast_to(g, (self.size, 2)))
            if self.plane:
                self.taus.append(plane.tau)
        else:
            self.g = None
        self.zero_plane_tau = plane is not None and not self.plane
        self.command = None
        if command is not None:
            k, v = command
            if not 0 <= k < len(self.delays):
                raise ValueError(
                    f"command: delay index {k} out of range for "
                    f"{len(self.delays)} delay(s)"
                )
            v = np.asarray(v, dtype=float)
            if v.shape[-1:] != (n,):
                raise ValueError(f"command: vector of shape {v.shape}; must be ({n},)")
            self.command = (k, np.ascontiguousarray(np.broadcast_to(v, (self.size, n))))

    def keep(self, mask: np.ndarray) -> None:
        if self.F0.ndim == 3:
            self.F0 = self.F0[mask]
        self.F = [F[mask] if F.ndim == 3 else F for F in self.F]
        if self.g is not None:
            self.g = self.g[mask]
        if self.command is not None:
            self.command = (self.command[0], self.command[1][mask])

    def signal(self, z: np.ndarray) -> np.ndarray:
        """:math:`(g_1 c_1 + g_2 c_2)^\\mathsf{T} z` per trajectory."""
        s = z @ self.C.T
        return s[:, 0] * self.g[:, 0] + s[:, 1] * self.g[:, 1]


class _Batch:
    """State, ring buffer and the fields :class:`.simulate._Recorder` reads."""

    def __init__(self, x_hist, x0, c_y, depth: int) -> None:
        b, n = x0.shape
        self.idx = np.arange(b)
        self.hist = x_hist
        self.x = x0.copy()
        self.c = c_y
        self.th = self.x @ c_y
        self.om = np.zeros(b)
        self.alive = np.ones(b)
        self.max_abs = np.zeros(b)
        self.peak = np.zeros(b)
        self.prev_abs = np.full(b, np.inf)
        self.prev_th, self.prev_om = self.th, self.om
        self.win = np.zeros(b)
        self.ring = np.zeros((3, depth, b, n))  # x, x' right limit, x' left limit

    @property
    def size(self) -> int:
        return self.idx.size

    def store(self, n: int, dx: np.ndarray) -> None:
        r = n % self.ring.shape[1]
        self.ring[0, r] = self.x
        self.ring[1, r] = dx
        self.ring[2, r] = dx

    def coarsen(self, ratio: int, n: int, depth: int) -> None:
        """As :meth:`.history.Batch.coarsen`."""
        k = n // ratio
        old, fine = self.ring, self.ring.shape[1]
        self.ring = np.zeros((3, depth, *old.shape[2:]))
        for i in range(max(0, k - depth + 1), k):
            self.ring[:, i % depth] = old[:, (ratio * i) % fine]

    def keep(self, mask: np.ndarray) -> None:
        for name in ("idx", "hist", "x", "th", "om", "alive", "max_abs", "peak",
                     "prev_abs", "prev_th", "prev_om", "win"):  # fmt: skip
            setattr(self, name, getattr(self, name)[mask])
        self.ring = np.ascontiguousarray(self.ring[:, :, mask])


class _Inputs:
    """The delayed forcing and the recorded signals at the stage times of a step.

    ``force[c]`` is :math:`\\sum_k F_k x(t_n + ch - \\tau_k)` (with the plane),
    ``u[c]`` the command, ``te[c]`` the plane signal, c = 0, 1/2, 1 (rows 0, 1, 2).
    """

    def __init__(self, terms: _Terms, h: float, size: int, n: int) -> None:
        self.terms, self.h, self.n = terms, h, n
        self.reads = [_Delay(t, h) for t in terms.taus]
        self.jump_steps = {d.m for d in self.reads if d.on_grid}
        self.resize(size)

    @property
    def depth(self) -> int:
        return max((d.reach for d in self.reads), default=0) + 2

    def resize(self, size: int) -> None:
        n = self.n
        self.force = np.zeros((3, size, n))
        self.u = np.full((3, size), np.nan)
        self.te = np.zeros((3, size))
        self.z, self.tmp, self.prod = np.empty((3, size, n))
        self.valid: int | None = None
        self.left: np.ndarray | None = None

    def compute(self, bt: _Batch, n: int) -> None:
        jumps = n in self.jump_steps
        follows = self.valid is not None and self.valid == n - 1
        reuse = follows and not jumps
        self.left = self.force[2].copy() if follows and jumps else None
        if reuse:
            self.force[0] = self.force[2]
            self.u[0] = self.u[2]
            self.te[0] = self.te[2]
        rows = (1, 2) if reuse else (0, 1, 2)
        t = self.terms
        n_delays = len(t.F)
        for r in rows:
            self.force[r] = 0.0
            for i, d in enumerate(self.reads):
                z = self._read(bt, n, d, r)
                if i < n_delays:
                    self.force[r] += _apply(t.F[i], z, self.prod)
                    if t.command is not None and t.command[0] == i:
                        self.u[r] = np.einsum("bi,bi->b", z, t.command[1])
                else:  # the plane
                    s = t.signal(z)
                    self.te[r] = s
                    self.force[r] += s[:, None] * t.u_p
        self.valid = n

    def _read(self, bt: _Batch, n: int, d: _Delay, r: int) -> np.ndarray:
        """:math:`x(t_n + c_r h - \\tau)`: history, a stored step, a Hermite value."""
        j = n + (d.offsets[r] if not d.on_grid else -d.m)
        if j < 0:  # inside the history, up to its left limit at t = 0
            return bt.hist
        ring, depth = bt.ring, bt.ring.shape[1]
        r0, r1 = j % depth, (j + 1) % depth
        z, tmp = self.z, self.tmp
        if not d.on_grid:
            w = d.weights[r]
            np.multiply(ring[0, r0], w[0], out=z)
            for row, k, wk in ((1, r0, w[1]), (0, r1, w[2]), (2, r1, w[3])):
                np.multiply(ring[row, k], wk, out=tmp)
                z += tmp
            return z
        if r == 1:  # the midpoint, as hermite_mid
            np.add(ring[0, r0], ring[0, r1], out=z)
            z *= 0.5
            np.subtract(ring[1, r0], ring[2, r1], out=tmp)
            tmp *= 0.125 * self.h
            z += tmp
            return z
        return ring[0, r0 if r == 0 else r1]


class _RK4:
    """The classical Runge–Kutta step on the batch (as :class:`.simulate._RK4`)."""

    def __init__(self, terms: _Terms, h: float, size: int, n: int) -> None:
        self.terms, self.h, self.n = terms, h, n
        self.resize(size)

    def resize(self, size: int) -> None:
        self.k = np.empty((4, size, self.n))
        self.y, self.acc = np.empty((2, size, self.n))

    def slope(self, x: np.ndarray, force: np.ndarray, out: np.ndarray) -> np.ndarray:
        _apply(self.terms.F0, x, out)
        out += force
        return out

    def first(self, bt: _Batch, n: int, inputs: _Inputs) -> None:
        """:math:`k_1 = x'(t_n^+)` into the ring (and the left limit at a jump)."""
        self.slope(bt.x, inputs.force[0], self.k[0])
        bt.store(n, self.k[0])
        if inputs.left is not None:
            self.slope(bt.x, inputs.left, bt.ring[2, n % bt.ring.shape[1]])

    def step(self, bt: _Batch, inputs: _Inputs) -> None:
        h, half = self.h, 0.5 * self.h
        x, k, y = bt.x, self.k, self.y
        for s, (c, row) in enumerate(((half, 1), (half, 1), (h, 2))):
            np.multiply(k[s], c, out=y)
            y += x
            self.slope(y, inputs.force[row], k[s + 1])
        acc = self.acc
        np.add(k[1], k[2], out=acc)
        acc *= 2.0
        acc += k[0]
        acc += k[3]
        acc *= ((h / 6.0) * bt.alive)[:, None]
        bt.x = x + acc


def _state(name: str, value, n: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape[-1:] != (n,):
        raise ValueError(f"{name}: shape {a.shape}; must end in ({n},) (n states)")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def simulate_linear(
    system: DelaySystem,
    history,
    push=None,
    *,
    output: Sequence[float],
    t_end: float,
    max_step: float,
    dt_out: float | None = None,
    theta_fall: float = math.inf,
    window: float = 2.0,
    tail: tuple[float, float] | None = None,
    command: tuple[int, object] | None = None,
) -> Simulation:
    """Simulate every system of a batch from a held state (module doc).

    Parameters
    ----------
    system : DelaySystem
        Retarded (no neutral term); its batch shape, broadcast with the leading
        axes of ``history`` and ``push``, is the shape of the result.
    history : array_like, (..., n)
        The held state :math:`x_h = x(t < 0)`.
    push : array_like, (..., n), optional
        The jump :math:`x(0) - x_h` (default none).
    output : array_like, (n,)
        :math:`c_y`: the recorded output :math:`y = c_y^\\mathsf{T}x` (``theta``)
        and its rate (``omega``).
    t_end, max_step, dt_out, theta_fall, window, tail
        As :func:`.simulate.simulate` (``theta_fall`` applies to :math:`|y|`).
    command : (int, array_like), optional
        ``(k, v)``: record :math:`v^\\mathsf{T}x(t - \\tau_k)` as ``u``.

    Returns
    -------
    Simulation
        ``theta``, ``omega``: :math:`y`, :math:`y'`; ``u`` the command (NaN
        without one); ``torque`` the plane signal (0 without a plane).
    """
    if not isinstance(system, DelaySystem):
        raise TypeError(f"system: must be a DelaySystem, got {type(system).__name__}")
    if system.is_neutral:
        raise ValueError(
            "system: neutral (a term B x'(t - sigma)); the time-domain solver "
            "takes retarded systems only"
        )
    for name, v in (("t_end", t_end), ("window", window)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be positive and finite, got {v!r}")
    if not theta_fall > 0:
        raise ValueError(f"theta_fall must be > 0, got {theta_fall!r}")
    n = system.n
    c_y = np.asarray(output, dtype=float)
    if c_y.shape != (n,) or not np.all(np.isfinite(c_y)):
        raise ValueError(f"output: must be {n} finite numbers, got {output!r}")
    xh = _state("history", history, n)
    dx = np.zeros(n) if push is None else _state("push", push, n)
    shape = np.broadcast_shapes(system.shape, xh.shape[:-1], dx.shape[:-1])
    if shape != system.shape:  # one system per trajectory
        index = np.arange(system.size).reshape(system.shape)
        index = np.broadcast_to(index, shape).ravel()
        system = system.reshape(system.size)[index].reshape(shape)
    b = math.prod(shape)
    xh = np.ascontiguousarray(np.broadcast_to(xh, (*shape, n)).reshape(b, n))
    x0 = xh + np.broadcast_to(dx, (*shape, n)).reshape(b, n)
    terms = _Terms(system, command)
    grid = system_grid(system, max_step, dt_out, None if tail is None else tail[1])
    n_steps = math.ceil(t_end / grid.coarse - 1e-9)
    rec = _Recorder(shape, grid.coarse, n_steps, dt_out, window, tail, 1.0)
    phases = grid.phases(n_steps)
    bt: _Batch | None = None
    tau_max = max(terms.taus, default=0.0)
    for i, (h, first, last) in enumerate(phases):
        inputs = _Inputs(terms, h, b if bt is None else bt.size, n)
        if bt is None:
            depth = inputs.depth
            if tau_max > 0:
                depth = max(depth, grid.fine_depth_of(tau_max))
            bt = _Batch(xh, x0, c_y, depth)
        else:
            bt.coarsen(grid.ratio, first * grid.ratio, inputs.depth)
        final = i == len(phases) - 1
        _run_phase(terms, bt, inputs, rec, h, (first, last), theta_fall, final, n)
    rec.retire(bt, np.ones(bt.size, bool))
    return rec.result(n_steps, phases[0][0])


def _run_phase(terms, bt: _Batch, inputs, rec, h, steps, fall, final, n) -> None:
    rk = _RK4(terms, h, bt.size, n)
    first, last = steps
    for i in range(first, last + (1 if final else 0)):
        inputs.compute(bt, i)
        rk.first(bt, i, inputs)
        bt.th = bt.x @ bt.c
        bt.om = rk.k[0] @ bt.c
        te = inputs.te[0]
        if terms.zero_plane_tau:
            te = terms.signal(bt.x)
        rec.observe(bt, i * h, inputs.u[0], te, fall)
        if i == last:
            break
        rk.step(bt, inputs)
        if i % 256 == 255 and bt.size and bt.alive.mean() < 0.75:
            rec.retire(bt, bt.alive == 0)
            mask = bt.alive > 0
            bt.keep(mask)
            terms.keep(mask)
            inputs.resize(bt.size)
            rk.resize(bt.size)


# ------------------------------------------------------------ the held lean
#: Outputs of :func:`model_start`: the ankle angle (θ; θ1 of the double pendulum)
#: or the lean of the centre of mass, :math:`x_{com}/h_{com}` (rad).
OUTPUTS = ("theta", "com-lean")


@dataclass(frozen=True, eq=False)
class Start:
    """The start of a linear run: held state, push, output and command.

    Attributes
    ----------
    history : ndarray, (*batch, n)
        The held state :math:`x_h`.
    push : ndarray, (n,)
        :math:`x(0) - x_h`.
    output : ndarray, (n,)
        :math:`c_y`.
    command : (int, ndarray) or None
        The recorded command (:func:`simulate_linear`).
    lean : float
        The held output :math:`c_y^\\mathsf{T}x_h` (the reference of
        :func:`.recovery.classify`), rad.
    """

    history: np.ndarray
    push: np.ndarray
    output: np.ndarray
    command: tuple[int, np.ndarray] | None
    lean: float


def _rest(system: DelaySystem, x: np.ndarray, held: Sequence[int]) -> np.ndarray:
    """``x`` with the states not in ``held`` at rest under the held history:
    their rows of :math:`(A_0 + \\sum_k A_k - b(g_1c_1 + g_2c_2)^\\mathsf{T})x = 0`
    (a lag state at the value its delayed input holds it at)."""
    n = system.n
    free = [i for i in range(n) if i not in held]
    if not free:
        return x
    M = system.A0 + np.sum(system.A, axis=-3) - system.plane_matrix()
    f, h = np.array(free), np.array(list(held))
    rhs = -(M[..., f[:, None], h] @ x[h])
    out = np.array(np.broadcast_to(x, (*system.shape, n)))
    out[..., f] = np.linalg.solve(M[..., f[:, None], f], rhs[..., None])[..., 0]
    return out


def model_start(
    name: str,
    params,
    system: DelaySystem,
    theta0: float,
    omega0: float = 0.0,
    output: str = "theta",
) -> Start:
    """The held lean :math:`\\theta_0` and push :math:`\\omega_0` of a built-in model.

    ``paper``, ``activation``: :math:`x_h = (\\theta_0, 0)`, a lag state (the
    exoskeleton torque :math:`T_e` of ``tau_d > 0``, the muscle torque
    :math:`T_m`) at the value the held history holds it at (:math:`K_{pe}\\theta_0`,
    :math:`S\\bar K_{pb}\\theta_0`); the push adds :math:`\\omega_0` to ω; the
    command is the reflex activation :math:`\\bar K_{pb}\\theta + \\bar K_{db}
    \\omega` at :math:`t - \\tau_b`. ``double-pendulum``: the body leans as one,
    :math:`\\theta_1 = \\theta_2 = \\theta_0` (hip angle 0), the push
    :math:`\\dot\\theta_1 = \\dot\\theta_2 = \\omega_0`, no command. The output
    ``theta`` is θ (θ1), ``com-lean`` the lean of the centre of mass (θ for the
    single segment; :math:`((m_1c_1 + m_2L_1)\\theta_1 + m_2c_2\\theta_2) /
    (m_1c_1 + m_2(L_1 + c_2))`, which is :math:`\\theta_0` for the held lean).
    """
    from ..model.bodies import model_parameters, segments_from_body

    if output not in OUTPUTS:
        raise ValueError(f"output: got {output!r}; must be one of {OUTPUTS}")
    p = model_parameters(name, params)
    n = system.n
    x = np.zeros(n)
    push = np.zeros(n)
    c = np.eye(n)[0]
    command = None
    if name == "double-pendulum":
        x[:2] = theta0
        push[2:] = omega0
        held = range(4)
        if output == "com-lean":
            seg = segments_from_body(p["body_mass"], p["height"])
            seg.update({k: p[k] for k in seg if p[k] is not None})
            m1, c1, L1, m2, c2 = (seg[k] for k in ("m1", "c1", "L1", "m2", "c2"))
            c = np.array([m1 * c1 + m2 * L1, m2 * c2, 0.0, 0.0])
            c /= m1 * c1 + m2 * (L1 + c2)
    else:
        x[0] = theta0
        push[1] = omega0
        held = (0, 1)
        v = np.zeros(n)
        v[:2] = p["Kpb"], p["Kdb"]
        command = (0, v)
    return Start(_rest(system, x, held), push, c, command, float(theta0))


def file_start(
    system: DelaySystem, output_c, theta0: float | None = None, x0=None
) -> Start:
    """The held state of a model file: ``x0`` (n numbers), or the least-norm
    state with output :math:`\\theta_0`, :math:`x_h = \\theta_0 c_y/|c_y|^2`;
    no push, no command."""
    c = np.asarray(output_c, dtype=float)
    if x0 is None:
        if theta0 is None:
            raise ValueError("theta0 or x0: the held state needs one of them")
        x = float(theta0) * c / float(c @ c)
    else:
        x = np.asarray(x0, dtype=float)
        if x.shape != (system.n,) or not np.all(np.isfinite(x)):
            raise ValueError(
                f"x0: got {x0!r}; must be {system.n} finite numbers (the held state)"
            )
    return Start(x, np.zeros(system.n), c, None, float(c @ x))
