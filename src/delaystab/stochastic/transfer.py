"""Closed-loop transfer functions from noise to an output: the seam of the sway code.

The measures and the quadrature (:mod:`.measures`, :mod:`.quadrature`) see a model
only through a *transfer function evaluator*: an object with a batch ``shape``, the
batch's rightmost characteristic roots ``poles`` (for node placement), the
high-frequency ``decay`` r (:math:`|H(i\\omega)| \\sim \\omega^{-r}`), a call giving
:math:`H(i\\omega)` on an array of :math:`\\omega`, and ``subset`` to take part of
the batch (:class:`TransferFunction`). :class:`ScalarTransfer` is the one adapter
today: it builds the evaluator from a scalar :class:`~delaystab.model.LinearDDE`.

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
from ..spectrum.characteristic import characteristic

__all__ = [
    "OUTPUTS",
    "OUTPUT_UNITS",
    "ScalarTransfer",
    "TransferFunction",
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
        if not (np.isfinite(self.noise_tau) and self.noise_tau >= 0):
            raise ValueError(
                f"noise_tau must be >= 0 s and finite, got {self.noise_tau!r}"
            )
        out = tuple(float(o) for o in self.output)
        if len(out) != 3 or not any(out):
            raise ValueError(f"output must be 3 coefficients, not all 0, got {out!r}")
        object.__setattr__(self, "output", out)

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
