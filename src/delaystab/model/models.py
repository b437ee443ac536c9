"""The paper's three balance models as instances of :class:`~delaystab.model.LinearDDE`.

All feedback is restoring (negative). With :math:`J` the inertia about the ankle:

* **Inverted pendulum with PDA feedback** (Sec. II-A, eq. 1; Table I, Fig. 2)

  .. math:: \\ddot\\theta = \\frac{mg\\ell - k_t}{J}\\theta - \\frac{b_t}{J}\\dot\\theta
            - \\frac{1}{J}\\bigl[K_{pb}\\theta + K_{db}\\dot\\theta
            + K_{ab}\\ddot\\theta\\bigr](t-\\tau).

* **Biomechanical reflex model** (eq. 23) with activation gains
  :math:`\\bar K_{pb}, \\bar K_{db}` of eq. 18 and torque scale
  :math:`T = T_\\theta^P(0) - T_\\theta^D(0) = 313.60` N·m

  .. math:: \\ddot\\theta = E\\theta - \\frac{T}{J}\\bigl[\\bar K_{pb}\\theta
            + \\bar K_{db}\\dot\\theta\\bigr](t-\\tau_b), \\qquad E = mg\\ell/J.

* **Exoskeleton-assisted model** (eq. 27): the reflex model plus
  :math:`-\\frac{1}{J}[K_{pe}\\theta + K_{de}\\dot\\theta](t-\\tau_e)`.

Parameters not printed in the paper (the pendulum's passive stiffness and damping)
are the values that reproduce all 24 printed numbers of Table I; the derivation of
every parameter and sign convention is in ``docs/model.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dde import LinearDDE

__all__ = [
    "BodyConstants",
    "PendulumParameters",
    "assisted_model",
    "pendulum_pda",
    "reflex_model",
]


def _positive(name: str, value: float) -> None:
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")


@dataclass(frozen=True)
class BodyConstants:
    """Physical constants of the biomechanical models (eqs. 19–27).

    Parameters
    ----------
    mass : float
        Body mass :math:`m` in kg.
    length : float
        Distance :math:`\\ell` from ankle to centre of mass in m.
    inertia : float
        Moment of inertia :math:`J` about the ankle in kg·m².
    gravity : float
        :math:`g` in m/s².
    torque_scale : float
        :math:`T_\\theta^P(0) - T_\\theta^D(0)` in N·m (eqs. 20, 22): the torque per
        unit activation at the upright posture.
    """

    mass: float = 60.0
    length: float = 1.0
    inertia: float = 60.0
    gravity: float = 9.81
    torque_scale: float = 313.60

    def __post_init__(self) -> None:
        for name in ("mass", "length", "inertia", "gravity", "torque_scale"):
            _positive(name, getattr(self, name))

    @property
    def E(self) -> float:
        """Gravitational stiffness :math:`E = mg\\ell/J` in 1/s²."""
        return self.mass * self.gravity * self.length / self.inertia


@dataclass(frozen=True)
class PendulumParameters:
    """Inverted pendulum of Sec. II-A (Table I and Fig. 2).

    Parameters
    ----------
    mass, length, inertia, gravity : float
        As in :class:`BodyConstants`.
    stiffness : float
        Passive ankle stiffness :math:`k_t` in N·m/rad. The default gives
        :math:`(k_t - mg\\ell)/J = -2.2` s⁻² (``docs/model.md``).
    damping : float
        Passive ankle damping :math:`b_t` in N·m·s/rad (``docs/model.md``: 4).
    """

    mass: float = 60.0
    length: float = 1.0
    inertia: float = 60.0
    gravity: float = 9.81
    stiffness: float = 60.0 * 9.81 * 1.0 - 2.2 * 60.0
    damping: float = 4.0

    def __post_init__(self) -> None:
        for name in ("mass", "length", "inertia", "gravity"):
            _positive(name, getattr(self, name))
        for name in ("stiffness", "damping"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite")


def pendulum_pda(
    Kpb, Kdb, Kab, tau: float, params: PendulumParameters | None = None
) -> LinearDDE:
    """Inverted pendulum with delayed PDA feedback (eq. 1, signs of ``docs/model.md``).

    Parameters
    ----------
    Kpb, Kdb, Kab : array_like
        Proportional (N·m/rad), derivative (N·m·s/rad) and acceleration
        (N·m·s²/rad) gains; broadcast to the batch shape.
    tau : float
        Feedback delay in s.
    params : PendulumParameters, optional
        Passive parameters; defaults reproduce Table I.
    """
    p = params or PendulumParameters()
    J = p.inertia
    c0 = (p.mass * p.gravity * p.length - p.stiffness) / J
    c1 = -p.damping / J
    Kpb, Kdb, Kab = np.broadcast_arrays(
        *(np.asarray(x, float) for x in (Kpb, Kdb, Kab))
    )
    return LinearDDE(
        c0,
        c1,
        (tau,),
        P=(Kpb / J)[..., None],
        D=(Kdb / J)[..., None],
        A=(Kab / J)[..., None],
    )


def reflex_model(
    Kpb_bar, Kdb_bar, tau_b: float, constants: BodyConstants | None = None
) -> LinearDDE:
    """Unassisted biomechanical model (eq. 23).

    Parameters
    ----------
    Kpb_bar, Kdb_bar : array_like
        Activation gains :math:`\\bar K_{pb}` (1/rad) and :math:`\\bar K_{db}` (s/rad).
    tau_b : float
        Reflex delay in s.
    constants : BodyConstants, optional
    """
    return assisted_model(Kpb_bar, Kdb_bar, tau_b, 0.0, 0.0, None, constants)


def assisted_model(
    Kpb_bar,
    Kdb_bar,
    tau_b: float,
    Kpe=0.0,
    Kde=0.0,
    tau_e: float | None = None,
    constants: BodyConstants | None = None,
) -> LinearDDE:
    """Exoskeleton-assisted biomechanical model (eq. 27).

    .. math:: \\ddot\\theta = E\\theta - \\frac{T}{J}[\\bar K_{pb}\\theta
              + \\bar K_{db}\\dot\\theta](t-\\tau_b)
              - \\frac{1}{J}[K_{pe}\\theta + K_{de}\\dot\\theta](t-\\tau_e)

    Parameters
    ----------
    Kpb_bar, Kdb_bar : array_like
        Reflex activation gains.
    tau_b : float
        Reflex delay in s (> 0).
    Kpe, Kde : array_like
        Exoskeleton gains in N·m/rad and N·m·s/rad.
    tau_e : float or None
        Exoskeleton delay in s (≥ 0). ``None`` means no exoskeleton (gains must then
        be zero). ``tau_e == tau_b`` merges both into one delay term; ``tau_e == 0``
        moves the exoskeleton into the undelayed coefficients.
    constants : BodyConstants, optional
    """
    c = constants or BodyConstants()
    J = c.inertia
    arrs = np.broadcast_arrays(
        *(np.asarray(x, float) for x in (Kpb_bar, Kdb_bar, Kpe, Kde))
    )
    kpb, kdb, kpe, kde = (
        c.torque_scale / J * arrs[0],
        c.torque_scale / J * arrs[1],
        arrs[2] / J,
        arrs[3] / J,
    )
    _positive("tau_b", tau_b)
    if tau_e is None:
        if np.any(kpe != 0) or np.any(kde != 0):
            raise ValueError("exoskeleton gains given without tau_e")
        return LinearDDE(c.E, 0.0, (tau_b,), P=kpb[..., None], D=kdb[..., None])
    if not (np.isfinite(tau_e) and tau_e >= 0):
        raise ValueError(f"tau_e must be non-negative and finite, got {tau_e!r}")
    if tau_e == 0:
        return LinearDDE(c.E - kpe, -kde, (tau_b,), P=kpb[..., None], D=kdb[..., None])
    if tau_e == tau_b:
        return LinearDDE(
            c.E, 0.0, (tau_b,), P=(kpb + kpe)[..., None], D=(kdb + kde)[..., None]
        )
    return LinearDDE(
        c.E,
        0.0,
        (tau_b, tau_e),
        P=np.stack([kpb, kpe], axis=-1),
        D=np.stack([kdb, kde], axis=-1),
    )
