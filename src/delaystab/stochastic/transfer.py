"""Closed-loop transfer functions from noise to an output: the seam of the sway code.

The measures and the quadrature (:mod:`.measures`, :mod:`.quadrature`) see a model
only through a *transfer function evaluator*: an object with a batch ``shape``, the
batch's rightmost characteristic roots ``poles`` (for node placement), the
high-frequency ``decay`` r (:math:`|H(i\\omega)| \\sim \\omega^{-r}`), a call giving
:math:`H(i\\omega)` on an array of :math:`\\omega`, and ``subset`` to take part of
the batch (:class:`TransferFunction`). :class:`ScalarTransfer` builds the evaluator
from a scalar :class:`~delaystab.model.LinearDDE`, :class:`SystemTransfer` from a
vector :class:`~delaystab.model.system.DelaySystem` (any linear model).

With noise entering the scalar equation as :math:`+\\,b\\,n(t)`,

.. math::

    \\ddot\\theta = c_0\\theta + c_1\\dot\\theta - \\sum_k [P_k\\theta
        + D_k\\dot\\theta](t-\\tau_k) + b\\,n(t)
    \\quad\\Longrightarrow\\quad
    \\Delta(s)\\,\\Theta(s) = -b\\,N(s),
    \\qquad H_\\theta(s) = -\\frac{b}{\\Delta(s)},

with :math:`\\Delta` the characteristic function of
:func:`delaystab.spectrum.characteristic.characteristic`. The outputs are
:math:`y = (o_0 + o_1 s + o_2 s^2)\\,\\theta`: θ itself, the centre of mass
:math:`\\ell\\theta`, and the centre of pressure of the single inverted pendulum
:math:`\\ell\\theta - (J/(mg))\\ddot\\theta`. Coloured noise is white noise through
a first-order low-pass, :math:`N(s) = W(s)/(1 + \\tau_n s)`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..model.dde import LinearDDE
from ..model.models import BodyConstants
from ..model.system import DelaySystem
from ..spectrum.characteristic import characteristic

__all__ = [
    "OUTPUTS",
    "OUTPUT_UNITS",
    "ModelChannels",
    "ScalarTransfer",
    "SystemTransfer",
    "TransferFunction",
    "model_channels",
    "output_polynomial",
]

#: The outputs of the scalar models: ankle angle, centre of mass, centre of pressure.
OUTPUTS = ("theta", "com", "cop")

#: Evaluations from which :meth:`ScalarTransfer.power` runs compiled (below it,
#: numpy: a single point does not pay numba's import).
COMPILED_FROM = 4096

#: Units of each output and of its rate.
OUTPUT_UNITS = {
    "theta": ("rad", "rad/s"),
    "com": ("m", "m/s"),
    "cop": ("m", "m/s"),
}


class TransferFunction(Protocol):
    """What the sway measures need of a model: :math:`H(i\\omega)` on a batch.

    Attributes
    ----------
    shape : tuple of int
        Batch shape (one transfer function per gain point).
    poles : complex ndarray, ``shape + (k,)``
        The rightmost characteristic roots (NaN where unknown); they place the
        quadrature nodes.
    decay : int
        :math:`r` with :math:`|H(i\\omega)| \\sim C\\,\\omega^{-r}` as
        :math:`\\omega \\to \\infty`: the variance is finite for :math:`r \\ge 1`,
        the rate's variance for :math:`r \\ge 2`.
    """

    shape: tuple[int, ...]
    poles: np.ndarray
    decay: int

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        """:math:`H(i\\omega)` for ``omega`` of shape ``shape + T`` (rad/s)."""
        ...

    def power(self, omega: np.ndarray) -> np.ndarray:
        """:math:`|H(i\\omega)|^2` for ``omega`` of shape ``shape + T``."""
        ...

    def subset(self, index: np.ndarray) -> TransferFunction:
        """The evaluator of the flat batch entries ``index`` (a 1-d batch)."""
        ...


def output_polynomial(
    output: str, constants: BodyConstants | None = None
) -> tuple[float, float, float]:
    """:math:`(o_0, o_1, o_2)` of :math:`y = (o_0 + o_1 s + o_2 s^2)\\theta`.

    ``theta``: (1, 0, 0); ``com``: (ℓ, 0, 0) (m); ``cop``:
    :math:`(\\ell, 0, -J/(mg))`, the ankle torque over :math:`mg` (Winter 2009).
    """
    c = constants or BodyConstants()
    if output == "theta":
        return (1.0, 0.0, 0.0)
    if output == "com":
        return (c.length, 0.0, 0.0)
    if output == "cop":
        return (c.length, 0.0, -c.inertia / (c.mass * c.gravity))
    raise ValueError(f"output must be one of {OUTPUTS}, got {output!r}")


def _checked_channel(noise_tau: float, output) -> tuple[float, float, float]:
    """The noise time constant and output coefficients of either transfer
    function, each refused with its range; the output as a tuple of floats."""
    if not (np.isfinite(noise_tau) and noise_tau >= 0):
        raise ValueError(f"noise_tau must be >= 0 s and finite, got {noise_tau!r}")
    out = tuple(float(o) for o in output)
    if len(out) != 3 or not any(out):
        raise ValueError(f"output must be 3 coefficients, not all 0, got {out!r}")
    return out


@dataclass(frozen=True, eq=False)
class ScalarTransfer:
    """:math:`H(s) = (o_0 + o_1 s + o_2 s^2)\\,\\dfrac{-b}{\\Delta(s)}\\,
    \\dfrac{1}{1 + \\tau_n s}` of a retarded scalar :class:`LinearDDE` batch.

    Parameters
    ----------
    dde : LinearDDE
        A batch of retarded equations (every :math:`A_k = 0`).
    poles : complex ndarray, ``dde.shape + (k,)``
        Their rightmost roots (from :func:`delaystab.spectrum.rightmost.rightmost`).
    noise_gain : float
        :math:`b`: the noise enters as :math:`+b\\,n(t)` (a torque at the ankle:
        :math:`b = 1/J`).
    output : tuple of float
        :math:`(o_0, o_1, o_2)` (:func:`output_polynomial`).
    noise_tau : float
        Time constant :math:`\\tau_n` of the noise low-pass in s (0: white noise).
    """

    dde: LinearDDE
    poles: np.ndarray
    noise_gain: float
    output: tuple[float, float, float] = (1.0, 0.0, 0.0)
    noise_tau: float = 0.0

    def __post_init__(self) -> None:
        if np.any(self.dde.A != 0):
            raise ValueError(
                "model: the sway quadrature needs a retarded equation (every A_k = 0);"
                " a neutral one has no decaying spectrum"
            )
        poles = np.asarray(self.poles, complex)
        if poles.shape[: len(self.dde.shape)] != self.dde.shape:
            raise ValueError(
                f"poles must have the batch shape {self.dde.shape} + (k,), "
                f"got {poles.shape}"
            )
        object.__setattr__(self, "poles", poles)
        if not (np.isfinite(self.noise_gain) and self.noise_gain != 0):
            raise ValueError(
                f"noise_gain must be finite and nonzero, got {self.noise_gain!r}"
            )
        object.__setattr__(
            self, "output", _checked_channel(self.noise_tau, self.output)
        )

    @property
    def shape(self) -> tuple[int, ...]:
        return self.dde.shape

    @property
    def decay(self) -> int:
        degree = max(i for i, o in enumerate(self.output) if o != 0)
        return 2 - degree + (1 if self.noise_tau > 0 else 0)

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        s = 1j * np.asarray(omega, float)
        o0, o1, o2 = self.output
        h = -self.noise_gain * (o0 + (o1 + o2 * s) * s) / characteristic(self.dde, s)
        if self.noise_tau > 0:
            h = h / (1.0 + self.noise_tau * s)
        return h

    def power(self, omega: np.ndarray) -> np.ndarray:
        """:math:`|H(i\\omega)|^2` in real arithmetic (the quadrature's integrand).

        With :math:`(P + i\\omega D)e^{-i\\omega\\tau} = P\\cos\\omega\\tau
        + D\\omega\\sin\\omega\\tau + i(D\\omega\\cos\\omega\\tau
        - P\\sin\\omega\\tau)`,

        .. math::

            \\mathrm{Re}\\,\\Delta(i\\omega) = c_0 + \\omega^2 - \\sum_k
                (P_k\\cos\\omega\\tau_k + D_k\\omega\\sin\\omega\\tau_k),\\quad
            \\mathrm{Im}\\,\\Delta(i\\omega) = c_1\\omega - \\sum_k
                (D_k\\omega\\cos\\omega\\tau_k - P_k\\sin\\omega\\tau_k).
        """
        w = np.asarray(omega, float)
        if w.ndim == 2 and len(self.shape) == 1 and w.size >= COMPILED_FROM:
            return self._power_compiled(w)
        extra = w.ndim - len(self.shape)
        tail = (...,) + (None,) * extra
        w2 = w * w
        re = self.dde.c0[tail] + w2
        im = self.dde.c1[tail] * w
        for k, tau in enumerate(self.dde.delays):
            p = self.dde.P[..., k][tail]
            d = self.dde.D[..., k][tail]
            cos, sin = np.cos(w * tau), np.sin(w * tau)
            dw = d * w
            re = re - (p * cos + dw * sin)
            im = im - (dw * cos - p * sin)
        o0, o1, o2 = self.output
        num = (o0 - o2 * w2) ** 2 + (o1 * w) ** 2
        out = self.noise_gain**2 * num / (re * re + im * im)
        if self.noise_tau > 0:
            out = out / (1.0 + (self.noise_tau * w) ** 2)
        return out

    def _power_compiled(self, w: np.ndarray) -> np.ndarray:
        """:meth:`power` of a 1-d batch on ``(n, m)`` frequencies, compiled."""
        from .kernels import power_kernel

        out = np.empty(w.shape)
        power_kernel()(
            np.ascontiguousarray(self.dde.c0, float),
            np.ascontiguousarray(self.dde.c1, float),
            np.ascontiguousarray(self.dde.P, float),
            np.ascontiguousarray(self.dde.D, float),
            np.asarray(self.dde.delays, float),
            np.asarray(self.output, float),
            float(self.noise_gain),
            float(self.noise_tau),
            np.ascontiguousarray(w),
            out,
        )
        return out

    def subset(self, index: np.ndarray) -> ScalarTransfer:
        flat = self.dde.ravel()
        k = self.poles.shape[-1]
        return ScalarTransfer(
            flat[index],
            self.poles.reshape(-1, k)[index],
            self.noise_gain,
            self.output,
            self.noise_tau,
        )


#: Largest decay order :class:`SystemTransfer` derives from the matrices.
MAX_DECAY = 3
#: Bytes of Δ(iω) matrices one block of :meth:`SystemTransfer.__call__` holds.
BLOCK_BYTES = 32 * 2**20


def _nonzero(value: np.ndarray, scale: float) -> bool:
    return bool(np.any(np.abs(value) > 1e-12 * max(scale, 1e-300)))


@dataclass(frozen=True, eq=False)
class SystemTransfer:
    """:math:`H(s) = (o_0 + o_1 s + o_2 s^2)\\,c_y^\\mathsf{T}\\Delta(s)^{-1}b_n\\,
    \\dfrac{1}{1 + \\tau_n s}` of a retarded
    :class:`~delaystab.model.system.DelaySystem` batch.

    With the noise entering as :math:`E x' = \\dots + b_n\\,n(t)` and the output
    :math:`y = c_y^\\mathsf{T}x`, :math:`\\Delta(s)X(s) = b_n N(s)` (``Δ`` of
    :meth:`~delaystab.model.system.DelaySystem.matrix`, gain plane included).
    :math:`(o_0, o_1, o_2)` applies a polynomial in :math:`s` to the output (the
    centre of pressure :math:`\\ell\\theta - (J/(mg))\\ddot\\theta`); the rate
    :math:`\\dot y` is :math:`i\\omega H`. One batched :func:`numpy.linalg.solve`
    over batch × ω gives :math:`\\Delta(i\\omega)^{-1}b_n`, in blocks of at most
    :data:`BLOCK_BYTES` of matrices.

    ``decay`` r (:math:`|H(i\\omega)| \\sim \\omega^{-r}`) follows from the
    expansion :math:`\\Delta(s)^{-1} = E^{-1}/s + E^{-1}M(s)E^{-1}/s^2 + O(s^{-3})`,
    :math:`M(s) = A_0 + \\sum_k A_k e^{-s\\tau_k} - K e^{-s\\tau_p}`: r = 1 if
    :math:`c_y^\\mathsf{T}E^{-1}b_n \\ne 0`, else 2 if
    :math:`c_y^\\mathsf{T}E^{-1}ME^{-1}b_n \\ne 0` for some
    :math:`M \\in \\{A_0, A_k, K\\}` and some system of the batch, else
    :data:`MAX_DECAY` (a cap: higher orders are not examined, so an output that
    decays faster is treated as decaying like :math:`\\omega^{-3}`, which only
    affects which rate integrals are declared band-limited); then minus the degree
    of the output polynomial, plus 1 with coloured noise (:math:`\\tau_n > 0`).

    Parameters
    ----------
    system : DelaySystem
        A batch of retarded systems (no neutral term).
    noise_b : array_like, (n,)
        :math:`b_n`.
    output_c : array_like, (n,)
        :math:`c_y`.
    poles : complex ndarray, ``system.shape + (k,)``
        Rightmost roots (:func:`delaystab.spectrum.system.rightmost_system`).
    output : tuple of float
        :math:`(o_0, o_1, o_2)` (default :math:`y = c_y^\\mathsf{T}x`).
    noise_tau : float
        Noise low-pass time constant :math:`\\tau_n` in s (0: white).
    """

    system: DelaySystem
    noise_b: np.ndarray
    output_c: np.ndarray
    poles: np.ndarray
    output: tuple[float, float, float] = (1.0, 0.0, 0.0)
    noise_tau: float = 0.0

    def __post_init__(self) -> None:
        sysm = self.system
        if sysm.is_neutral:
            raise ValueError(
                "model: the sway quadrature needs a retarded system (no neutral "
                "term B); a neutral one has no decaying spectrum"
            )
        n = sysm.n
        for name, v in (("noise.b", self.noise_b), ("output.c", self.output_c)):
            arr = np.asarray(v, float)
            if arr.shape != (n,) or not np.isfinite(arr).all():
                raise ValueError(
                    f"{name}: must be {n} finite numbers (n = {n} states), got {v!r}"
                )
            if not np.any(arr):
                raise ValueError(f"{name}: is zero; the sway would be zero")
            object.__setattr__(
                self, "noise_b" if name == "noise.b" else "output_c", arr
            )
        poles = np.asarray(self.poles, complex)
        if poles.shape[: len(sysm.shape)] != sysm.shape:
            raise ValueError(
                f"poles must have the batch shape {sysm.shape} + (k,), "
                f"got {poles.shape}"
            )
        object.__setattr__(self, "poles", poles)
        object.__setattr__(
            self, "output", _checked_channel(self.noise_tau, self.output)
        )

    @property
    def shape(self) -> tuple[int, ...]:
        return self.system.shape

    @property
    def decay(self) -> int:
        return (
            self.output_decay()
            - max(i for i, o in enumerate(self.output) if o != 0)
            + (1 if self.noise_tau > 0 else 0)
        )

    def output_decay(self) -> int:
        """r of :math:`c_y^\\mathsf{T}\\Delta(i\\omega)^{-1}b_n` alone (class doc)."""
        s = self.system
        eb = np.linalg.solve(s.E, self.noise_b)
        ec = np.linalg.solve(s.E.T, self.output_c)
        if _nonzero(
            self.output_c @ eb, np.linalg.norm(self.output_c) * np.linalg.norm(eb)
        ):
            return 1
        mats = [s.A0, s.plane_matrix()]
        if s.delays:
            mats.append(s.A)
        scale = np.linalg.norm(ec) * np.linalg.norm(eb)
        for m in mats:
            coef = np.einsum("i,...ij,j->...", ec, m, eb)
            if _nonzero(
                coef, scale * max(float(np.max(np.abs(m), initial=0.0)), 1e-300)
            ):
                return 2
        return MAX_DECAY

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        w = np.asarray(omega, float)
        shape = w.shape
        size = self.system.size
        flat_w = w.reshape(size, -1)
        flat = self.system.ravel()
        n = self.system.n
        per_row = max(flat_w.shape[1], 1) * n * n * 16
        rows = max(1, BLOCK_BYTES // per_row)
        out = np.empty(flat_w.shape, complex)
        for i in range(0, size, rows):
            lam = 1j * flat_w[i : i + rows]
            M = flat[i : i + rows].matrix(lam)
            x = np.linalg.solve(
                M, np.broadcast_to(self.noise_b, M.shape[:-1])[..., None]
            )
            out[i : i + rows] = x[..., 0] @ self.output_c
        s = 1j * flat_w
        o0, o1, o2 = self.output
        h = out * (o0 + (o1 + o2 * s) * s)
        if self.noise_tau > 0:
            h = h / (1.0 + self.noise_tau * s)
        return h.reshape(shape)

    def power(self, omega: np.ndarray) -> np.ndarray:
        """:math:`|H(i\\omega)|^2` for ``omega`` of shape ``shape + T``."""
        h = self(omega)
        return h.real**2 + h.imag**2

    def subset(self, index: np.ndarray) -> SystemTransfer:
        k = self.poles.shape[-1]
        return SystemTransfer(
            self.system.ravel()[index],
            self.noise_b,
            self.output_c,
            self.poles.reshape(-1, k)[index],
            self.output,
            self.noise_tau,
        )


@dataclass(frozen=True)
class ModelChannels:
    """Noise input and output of a built-in model: :math:`b_n`, :math:`c_y` and
    the polynomial :math:`(o_0, o_1, o_2)` of :class:`SystemTransfer`."""

    noise_b: np.ndarray
    output_c: np.ndarray
    output: tuple[float, float, float]


def model_channels(
    name: str, params: dict | None = None, output: str = "theta"
) -> ModelChannels:
    """The torque noise at the ankle and the output ``output`` of a built-in model.

    Noise: a torque at the ankle, the exoskeleton plane's input :math:`b`
    (:math:`b_n = e_\\omega/J` for ``paper``, with :math:`J` including
    :math:`J_{exo}`, and ``activation``; for ``paper`` with :math:`\\tau_d > 0`
    the torque enters the velocity directly, not through the actuator lag;
    :math:`M^{-1}C^\\mathsf{T}e_1` in the velocity rows of ``double-pendulum``).

    Outputs of ``paper`` and ``activation`` (:math:`x_1 = \\theta`):
    ``theta``; ``com`` :math:`\\ell\\theta`; ``cop`` :math:`\\ell\\theta -
    (J/(mg))\\ddot\\theta` (the ankle torque over :math:`mg`). Of
    ``double-pendulum`` (absolute angles θ1 of the legs, θ2 of the trunk):
    ``theta`` θ1 (the ankle angle); ``com`` the horizontal centre of mass,
    linearized,

    .. math:: x_{com} = \\frac{(m_1c_1 + m_2L_1)\\theta_1 + m_2c_2\\theta_2}
              {m_1 + m_2};

    ``cop`` is refused there (it needs the accelerations of both segments).
    Raises ``ValueError`` naming ``--output`` where an output is not defined.
    """
    from ..model.bodies import MODELS, model_parameters, segments_from_body

    if output not in OUTPUTS:
        raise ValueError(f"--output: must be one of {OUTPUTS}, got {output!r}")
    if name not in MODELS:
        raise ValueError(f"model: got {name!r}; must be one of {sorted(MODELS)}")
    p = model_parameters(name, params)
    if name == "double-pendulum":
        seg = segments_from_body(p["body_mass"], p["height"])
        for key in seg:
            if p[key] is not None:
                seg[key] = p[key]
        from ..model.bodies import double_pendulum_matrices

        M, _, C = double_pendulum_matrices(seg)
        b = np.concatenate([[0.0, 0.0], np.linalg.solve(M, C.T @ [1.0, 0.0])])
        if output == "cop":
            raise ValueError(
                "--output cop: not defined for the double-pendulum model here (the "
                "centre of pressure needs both segments' accelerations); use "
                "--output theta or com"
            )
        if output == "com":
            total = seg["m1"] + seg["m2"]
            c = np.array(
                [
                    (seg["m1"] * seg["c1"] + seg["m2"] * seg["L1"]) / total,
                    seg["m2"] * seg["c2"] / total,
                    0.0,
                    0.0,
                ]
            )
            return ModelChannels(b, c, (1.0, 0.0, 0.0))
        return ModelChannels(b, np.eye(4)[0], (1.0, 0.0, 0.0))
    body = BodyConstants()
    J = body.inertia + (p["J_exo"] if name == "paper" else 0.0)
    lag = p["tau_d"] if name == "paper" else p["tau_a"]
    n = 2 if lag == 0 else 3
    b = np.zeros(n)
    b[1] = 1.0 / J
    constants = BodyConstants(
        body.mass, body.length, J, body.gravity, body.torque_scale
    )
    return ModelChannels(b, np.eye(n)[0], output_polynomial(output, constants))
