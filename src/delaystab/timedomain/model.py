"""The nonlinear balance model of Sharafi & Uchida (2023), eqs. 17–22, assisted.

.. math::

    J\\dot\\omega(t) = G(\\theta(t))
        - u(t)\\bigl[T_\\theta^P(\\theta)T_\\omega^P(\\omega)
                    - T_\\theta^D(\\theta)T_\\omega^D(\\omega)\\bigr](t)
        - T_e(t), \\qquad \\omega = \\dot\\theta,

with the activation of eq. 18 bounded as the paper states (:math:`|u| \\le 1`)

.. math:: u(t) = \\mathrm{clip}\\bigl(\\bar K_{pb}\\theta(t-\\tau_b)
          + \\bar K_{db}\\omega(t-\\tau_b), -1, 1\\bigr),

the torque–angle fits of eqs. 20a, b (:data:`PLANTAR_FIT`, :data:`DORSI_FIT`), the
torque–velocity factors of eq. 22 (default) or eq. 21 as printed (``"ashby"``),
gravity :math:`G = mg\\ell\\,\\theta` (eq. 19) or :math:`mg\\ell\\sin\\theta`, and an
exoskeleton :math:`T_e(t) = \\mathrm{sat}_L(K_{pe}\\theta(t-\\tau_e) + K_{de}\\omega(t-
\\tau_e))` with an optional torque limit :math:`L` (default none, the paper's ideal
exoskeleton). With ``linear=True`` every nonlinearity is off and the equation is
exactly eq. 27 (:func:`delaystab.model.assisted_model`). Details and sources:
``docs/nonlinear.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.dde import LinearDDE
from ..model.models import BodyConstants, assisted_model

__all__ = [
    "ASHBY_HIGH",
    "ASHBY_LOW",
    "ASHBY_SLOW",
    "DORSI_FIT",
    "GRAVITY_MODELS",
    "PLANTAR_FIT",
    "VELOCITY_MODELS",
    "VELOCITY_SLOPE",
    "Gains",
    "NonlinearModel",
    "velocity_factors",
]

#: Eq. 20a: :math:`T_\\theta^P(\\theta) = a_2\\theta^2 + a_1\\theta + a_0` (N·m, θ in
#: rad), fitted for :math:`|\\theta| \\le 0.14` rad; (a2, a1, a0).
PLANTAR_FIT = (-1100.60, 28.25, 404.72)
#: Eq. 20b: :math:`T_\\theta^D(\\theta)`, same form and range.
DORSI_FIT = (-191.30, -107.97, 91.12)
#: Eqs. 21, 22: slope of the torque–velocity factor, 1/(rad/s).
VELOCITY_SLOPE = 0.095
#: Eq. 21: :math:`T_\\omega^P = 0` above this angular velocity (rad/s).
ASHBY_HIGH = 16.0
#: Eq. 21: :math:`T_\\omega^P = 1.5` below this angular velocity (rad/s).
ASHBY_LOW = -5.7
#: Eq. 21: the value of :math:`T_\\omega^P` below :data:`ASHBY_LOW`.
ASHBY_SLOW = 1.5

#: ``velocity_model`` values: eq. 22 (default) or eq. 21 as printed.
VELOCITY_MODELS = ("linear", "ashby")
#: ``gravity`` values: :math:`mg\\ell\\theta` (eq. 19) or :math:`mg\\ell\\sin\\theta`.
GRAVITY_MODELS = ("linear", "sin")


def _poly(coef: tuple[float, float, float], theta: np.ndarray) -> np.ndarray:
    a2, a1, a0 = coef
    return (a2 * theta + a1) * theta + a0


def velocity_factors(omega: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray]:
    """:math:`(T_\\omega^P(\\omega), T_\\omega^D(\\omega))` of eq. 22 or eq. 21.

    ``"linear"`` (eq. 22): :math:`1 \\pm 0.095\\,\\omega`. ``"ashby"``: eq. 21 as
    printed for :math:`T_\\omega^P` (0 above 16 rad/s, 1.5 below −5.7 rad/s, so
    discontinuous at both) and its mirror image :math:`T_\\omega^D(\\omega) =
    T_\\omega^P(-\\omega)`.
    """
    w = np.asarray(omega, dtype=float)
    if model == "linear":
        return 1.0 + VELOCITY_SLOPE * w, 1.0 - VELOCITY_SLOPE * w

    def ashby(x):
        mid = 1.0 + VELOCITY_SLOPE * x
        return np.where(x > ASHBY_HIGH, 0.0, np.where(x < ASHBY_LOW, ASHBY_SLOW, mid))

    if model == "ashby":
        return ashby(w), ashby(-w)
    raise ValueError(f"velocity_model must be one of {VELOCITY_MODELS}, got {model!r}")


@dataclass(frozen=True)
class NonlinearModel:
    """The nonlinear model's delays and options (gains are a :class:`Gains` batch).

    Parameters
    ----------
    tau_b : float
        Reflex delay in s (> 0).
    tau_e : float or None
        Exoskeleton delay in s (> 0); ``None``: no exoskeleton.
    velocity_model : {"linear", "ashby"}
        Torque–velocity factors: eq. 22 (default) or eq. 21 as printed.
    gravity : {"linear", "sin"}
        Gravitational torque :math:`mg\\ell\\theta` (eq. 19, default) or
        :math:`mg\\ell\\sin\\theta`.
    linear : bool
        Switch every nonlinearity off: no clip of ``u``, no torque limit, the
        muscle bracket replaced by its value at θ = ω = 0 (``torque_scale``),
        linear gravity. The equation is then exactly eq. 27; the options above must
        keep their defaults.
    constants : BodyConstants
        m, ℓ, J, g and the torque scale. ``torque_scale`` must equal
        :math:`T_\\theta^P(0) - T_\\theta^D(0)` = 313.60 N·m of eqs. 20 (to 1e-9
        relative) so that the linear flag is the linearization of this model.
    """

    tau_b: float
    tau_e: float | None = None
    velocity_model: str = "linear"
    gravity: str = "linear"
    linear: bool = False
    constants: BodyConstants = field(default_factory=BodyConstants)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.tau_b) and self.tau_b > 0):
            raise ValueError(f"tau_b must be positive and finite, got {self.tau_b!r}")
        if self.tau_e is not None and not (np.isfinite(self.tau_e) and self.tau_e > 0):
            raise ValueError(f"tau_e must be positive and finite, got {self.tau_e!r}")
        if self.velocity_model not in VELOCITY_MODELS:
            raise ValueError(
                f"velocity_model must be one of {VELOCITY_MODELS}, "
                f"got {self.velocity_model!r}"
            )
        if self.gravity not in GRAVITY_MODELS:
            raise ValueError(
                f"gravity must be one of {GRAVITY_MODELS}, got {self.gravity!r}"
            )
        if self.linear and (self.velocity_model, self.gravity) != ("linear", "linear"):
            raise ValueError(
                "linear=True switches every nonlinearity off: velocity_model and "
                "gravity must be 'linear'"
            )
        upright = PLANTAR_FIT[2] - DORSI_FIT[2]
        scale = self.constants.torque_scale
        if abs(scale - upright) > 1e-9 * upright:
            raise ValueError(
                f"constants.torque_scale must be T_theta^P(0) - T_theta^D(0) = "
                f"{upright:.2f} N m of eqs. 20 for the nonlinear model, got {scale!r}"
            )

    @property
    def delays(self) -> tuple[float, ...]:
        """The delays the right-hand side looks back by (τ_b, and τ_e if any)."""
        return (self.tau_b,) if self.tau_e is None else (self.tau_b, self.tau_e)

    @property
    def mgl(self) -> float:
        """:math:`mg\\ell` in N·m/rad."""
        c = self.constants
        return c.mass * c.gravity * c.length

    def activation(self, s: np.ndarray) -> np.ndarray:
        """:math:`u` from the delayed reflex signal :math:`s = \\bar K_{pb}\\theta +
        \\bar K_{db}\\omega` (clipped to [−1, 1] unless ``linear``)."""
        return s if self.linear else np.clip(s, -1.0, 1.0)

    def exo_torque(self, s: np.ndarray, limit: np.ndarray) -> np.ndarray:
        """:math:`T_e` from the delayed signal :math:`K_{pe}\\theta + K_{de}\\omega`
        (N·m), saturated at ``±limit`` unless ``linear``."""
        return s if self.linear else np.clip(s, -limit, limit)

    def bracket(self, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """:math:`T_\\theta^P T_\\omega^P - T_\\theta^D T_\\omega^D` in N·m (eq. 19)."""
        if self.linear:
            return np.full(np.shape(theta), self.constants.torque_scale)
        tp, td = _poly(PLANTAR_FIT, theta), _poly(DORSI_FIT, theta)
        wp, wd = velocity_factors(omega, self.velocity_model)
        return tp * wp - td * wd

    def acceleration(self, theta, omega, u, torque) -> np.ndarray:
        """:math:`\\dot\\omega` in rad/s² from the state, the activation and
        :math:`T_e`."""
        c = self.constants
        g = self.mgl * (np.sin(theta) if self.gravity == "sin" else theta)
        return (g - u * self.bracket(theta, omega) - torque) / c.inertia

    def linearized(self, gains: Gains) -> LinearDDE:
        """Eq. 27 at every gain point of ``gains`` (the ``linear=True`` equation)."""
        tau_e = self.tau_e
        return assisted_model(
            gains.Kpb_bar,
            gains.Kdb_bar,
            self.tau_b,
            gains.Kpe,
            gains.Kde,
            tau_e,
            self.constants,
        )


@dataclass(frozen=True, eq=False)
class Gains:
    """A batch of gain points: reflex and exoskeleton gains and torque limits.

    All are broadcast to one batch shape (:attr:`shape`).

    Parameters
    ----------
    Kpb_bar, Kdb_bar : array_like
        Activation gains of eq. 18 (1/rad, s/rad).
    Kpe, Kde : array_like
        Exoskeleton gains (N·m/rad, N·m·s/rad); 0 without exoskeleton.
    torque_limit : array_like
        Exoskeleton torque limit in N·m (> 0; ``inf``: none, the default).
    """

    Kpb_bar: np.ndarray
    Kdb_bar: np.ndarray
    Kpe: np.ndarray
    Kde: np.ndarray
    torque_limit: np.ndarray

    def __init__(self, Kpb_bar, Kdb_bar, Kpe=0.0, Kde=0.0, torque_limit=np.inf):
        names = ("Kpb_bar", "Kdb_bar", "Kpe", "Kde", "torque_limit")
        values = [np.asarray(v, dtype=float) for v in (Kpb_bar, Kdb_bar, Kpe, Kde)]
        for name, v in zip(names, values, strict=False):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{name} must be finite")
        limit = np.asarray(torque_limit, dtype=float)
        if np.any(np.isnan(limit)) or np.any(limit <= 0):
            raise ValueError("torque_limit must be > 0 (inf: no limit)")
        arrays = np.broadcast_arrays(*values, limit)
        for name, v in zip(names, arrays, strict=True):
            object.__setattr__(self, name, v)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.Kpb_bar.shape

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=int))

    def ravel(self) -> Gains:
        """The batch flattened to one axis."""
        return Gains(*(getattr(self, n).ravel() for n in _FIELDS))

    def __getitem__(self, index) -> Gains:
        return Gains(*(getattr(self, n)[index] for n in _FIELDS))

    def broadcast_to(self, shape: tuple[int, ...]) -> Gains:
        """The batch broadcast to ``shape``."""
        return Gains(*(np.broadcast_to(getattr(self, n), shape) for n in _FIELDS))


_FIELDS = ("Kpb_bar", "Kdb_bar", "Kpe", "Kde", "torque_limit")
