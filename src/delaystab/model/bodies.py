"""Built-in linear models as :class:`~delaystab.model.system.DelaySystem`.

Each model has a table of named parameters with units, defaults and allowed ranges
(:data:`MODELS`); :func:`build_model` checks them and assembles the system. The
exoskeleton is the gain plane of every model: gains :math:`(K_{pe}, K_{de})`
(N·m/rad, N·m·s/rad) on the ankle angle and its rate, delayed by :math:`\\tau_e`.

* ``paper`` (eq. 27 of Sharafi & Uchida 2023), x = (θ, ω); with ``J_exo`` the
  inertia is :math:`J + J_{exo}`; with ``tau_d > 0`` the exoskeleton torque
  :math:`T_e` is a state with :math:`\\tau_d T_e' = -T_e + K_{pe}\\theta(t-\\tau_e)
  + K_{de}\\omega(t-\\tau_e)`:

  .. math:: J\\ddot\\theta = mg\\ell\\,\\theta - S[\\bar K_{pb}\\theta
            + \\bar K_{db}\\dot\\theta](t-\\tau_b) - T_e.

* ``activation``, x = (θ, ω, T_m): a first-order lag :math:`\\tau_a` between the
  delayed command and the muscle torque,

  .. math:: \\tau_a T_m' = -T_m + S[\\bar K_{pb}\\theta + \\bar K_{db}\\dot\\theta]
            (t-\\tau_b),\\quad J\\ddot\\theta = mg\\ell\\,\\theta - T_m
            - [K_{pe}\\theta + K_{de}\\dot\\theta](t-\\tau_e);

  :math:`\\tau_a = 0` is eq. 27.
* ``double-pendulum``, x = (θ1, θ2, θ̇1, θ̇2), absolute angles of legs and
  head-arms-trunk, joint angles :math:`\\varphi = C\\theta`:

  .. math:: M\\ddot\\theta - G\\theta + C^\\mathsf{T}[K_P\\varphi
            + K_D\\dot\\varphi](t-\\tau_b) + C^\\mathsf{T}e_1[K_{pe}\\varphi_a
            + K_{de}\\dot\\varphi_a](t-\\tau_e) = 0.

Constants of the paper: m = 60 kg, ℓ = 1 m, J = 60 kg·m², g = 9.81 m/s²,
S = 313.60 N·m. Segment parameters of the double pendulum from body mass and
height follow Winter (2009), Table 4.1 (``docs/model.md``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .models import BodyConstants
from .system import DelaySystem, GainPlane

__all__ = [
    "MODELS",
    "Parameter",
    "build_model",
    "double_pendulum_matrices",
    "model_parameters",
    "segments_from_body",
]

GRAVITY = 9.81


@dataclass(frozen=True)
class Parameter:
    """One named model parameter.

    Attributes
    ----------
    name : str
        The name used by the API, the CLI (``--param NAME=VALUE``) and the config.
    unit : str
        Its unit.
    default : float, tuple or None
        Default value (``None``: derived from other parameters).
    lo, hi : float
        Allowed range of the value (of every entry, for a matrix).
    shape : tuple of int
        ``()`` for a number, ``(2, 2)`` for a matrix.
    doc : str
        What it is.
    """

    name: str
    unit: str
    default: object
    lo: float
    hi: float
    shape: tuple[int, ...] = ()
    doc: str = ""

    def check(self, value: object) -> float | np.ndarray:
        """``value`` checked against shape and range; a clear error naming it."""
        where = f"model parameter '{self.name}'"
        if isinstance(value, bool):
            raise ValueError(f"{where}: got {value!r}; must be a number")
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: got {value!r}; must be numbers") from None
        if arr.shape != self.shape:
            what = "a number" if not self.shape else f"a {self.shape} matrix"
            raise ValueError(f"{where}: got shape {arr.shape}; must be {what}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{where}: got {value!r}; must be finite")
        if np.any(arr < self.lo):
            raise ValueError(f"{where}: got {value!r}; must be >= {self.lo:g}")
        if np.any(arr > self.hi):
            raise ValueError(f"{where}: got {value!r}; must be <= {self.hi:g}")
        return float(arr) if not self.shape else arr


_REFLEX = (
    Parameter("tau_b", "s", 0.2, 1e-3, 2.0, doc="reflex delay"),
    Parameter("Kpb", "1/rad", 2.13, -100.0, 100.0, doc="activation gain K̄_pb"),
    Parameter("Kdb", "s/rad", 0.69, -100.0, 100.0, doc="activation gain K̄_db"),
)

#: Default reflex gains of the double pendulum (joint order ankle, hip): coupled
#: (full) matrices, stable at tau_b = 0.1 s (a local search over K_D at this K_P;
#: "Built-in models" in docs/model.md). No decentralized (diagonal, non-negative)
#: pair stable at 0.1 s was found.
DOUBLE_PENDULUM_KP = ((834.4, 154.3), (160.0, 137.8))
DOUBLE_PENDULUM_KD = ((140.0, 31.0), (42.0, 26.0))

_GAIN = 1e5

#: The parameters of every built-in model.
MODELS: dict[str, tuple[Parameter, ...]] = {
    "paper": (
        *_REFLEX,
        Parameter("J_exo", "kg m^2", 0.0, 0.0, 1e3, doc="exoskeleton inertia"),
        Parameter(
            "tau_d", "s", 0.0, 0.0, 1.0, doc="exoskeleton torque lag (bandwidth)"
        ),
    ),
    "activation": (
        *_REFLEX,
        Parameter("tau_a", "s", 0.04, 0.0, 1.0, doc="muscle activation lag"),
    ),
    "double-pendulum": (
        Parameter("tau_b", "s", 0.1, 1e-3, 2.0, doc="reflex delay"),
        Parameter(
            "K_P",
            "N m/rad",
            DOUBLE_PENDULUM_KP,
            -_GAIN,
            _GAIN,
            (2, 2),
            "joint stiffness gains (ankle, hip)",
        ),
        Parameter(
            "K_D",
            "N m s/rad",
            DOUBLE_PENDULUM_KD,
            -_GAIN,
            _GAIN,
            (2, 2),
            "joint damping gains (ankle, hip)",
        ),
        Parameter("body_mass", "kg", 60.0, 1.0, 500.0, doc="body mass m_b"),
        Parameter("height", "m", 1.75, 0.3, 3.0, doc="body height H"),
        Parameter("m1", "kg", None, 1e-3, 500.0, doc="legs mass"),
        Parameter("c1", "m", None, 1e-3, 3.0, doc="legs COM above the ankle"),
        Parameter("I1", "kg m^2", None, 0.0, 1e3, doc="legs inertia about COM"),
        Parameter("L1", "m", None, 1e-3, 3.0, doc="ankle to hip"),
        Parameter("m2", "kg", None, 1e-3, 500.0, doc="HAT mass"),
        Parameter("c2", "m", None, 1e-3, 3.0, doc="HAT COM above the hip"),
        Parameter("I2", "kg m^2", None, 0.0, 1e3, doc="HAT inertia about COM"),
    ),
}


def _resolve(name: str, params: Mapping[str, object] | None) -> dict[str, object]:
    if name not in MODELS:
        raise ValueError(f"model: got {name!r}; must be one of {sorted(MODELS)}")
    table = {p.name: p for p in MODELS[name]}
    params = dict(params or {})
    unknown = sorted(set(params) - set(table))
    if unknown:
        raise ValueError(
            f"model parameter '{unknown[0]}': not a parameter of model {name!r} "
            f"(its parameters: {', '.join(table)})"
        )
    out: dict[str, object] = {}
    for p in table.values():
        value = params.get(p.name, p.default)
        out[p.name] = None if value is None else p.check(value)
    return out


def model_parameters(name: str, params: Mapping[str, object] | None = None) -> dict:
    """The checked parameters of model ``name`` with defaults filled in."""
    return _resolve(name, params)


# ------------------------------------------------------------- segments
#: Winter (2009), Table 4.1: mass fraction (each), COM from the proximal end and
#: radius of gyration about the COM, both per segment length.
WINTER = {
    "thigh": (0.100, 0.433, 0.323),
    "shank": (0.0465, 0.433, 0.302),
    "hat": (0.678, 0.626, 0.496),
}
#: Landmark heights as fractions of body height (Winter 2009, Fig. 4.1).
LANDMARKS = {"ankle": 0.039, "knee": 0.285, "hip": 0.530, "shoulder": 0.818}


def segments_from_body(body_mass: float, height: float) -> dict[str, float]:
    """Legs and HAT from body mass and height (Winter 2009, Table 4.1, Fig. 4.1).

    Legs: two shanks (knee → malleolus, COM 0.433 of the length below the knee) and
    two thighs (greater trochanter → knee, COM 0.433 below the hip), combined by
    the parallel-axis theorem:

    .. math:: m_1 = \\sum m_i,\\quad c_1 = \\sum m_i h_i / m_1,\\quad
              I_1 = \\sum m_i[(\\rho_i L_i)^2 + (h_i - c_1)^2].

    HAT: COM 0.626 of its length above the hip, radius of gyration 0.496.
    """
    H, mb = height, body_mass
    f = LANDMARKS
    Ls = (f["knee"] - f["ankle"]) * H
    Lt = (f["hip"] - f["knee"]) * H
    Lh = (f["shoulder"] - f["hip"]) * H
    shank, thigh = WINTER["shank"], WINTER["thigh"]
    parts = [  # (mass, COM height above the ankle, radius of gyration)
        (2 * shank[0] * mb, Ls * (1 - shank[1]), shank[2] * Ls),
        (2 * thigh[0] * mb, Ls + Lt * (1 - thigh[1]), thigh[2] * Lt),
    ]
    m1 = sum(m for m, _, _ in parts)
    c1 = sum(m * h for m, h, _ in parts) / m1
    I1 = sum(m * (r**2 + (h - c1) ** 2) for m, h, r in parts)
    m2 = WINTER["hat"][0] * mb
    return {
        "m1": m1,
        "c1": c1,
        "I1": I1,
        "L1": Ls + Lt,
        "m2": m2,
        "c2": WINTER["hat"][1] * Lh,
        "I2": m2 * (WINTER["hat"][2] * Lh) ** 2,
    }


def double_pendulum_matrices(p: Mapping[str, float]) -> tuple[np.ndarray, ...]:
    """:math:`M`, :math:`G` and :math:`C` of the two-segment body (module doc)."""
    m1, c1, I1, L1 = p["m1"], p["c1"], p["I1"], p["L1"]
    m2, c2, I2 = p["m2"], p["c2"], p["I2"]
    M = np.array(
        [[I1 + m1 * c1**2 + m2 * L1**2, m2 * L1 * c2], [m2 * L1 * c2, I2 + m2 * c2**2]]
    )
    G = GRAVITY * np.diag([m1 * c1 + m2 * L1, m2 * c2])
    C = np.array([[1.0, 0.0], [-1.0, 1.0]])
    return M, G, C


# --------------------------------------------------------------- models
def build_model(
    name: str,
    params: Mapping[str, object] | None = None,
    *,
    tau_e: float | None = None,
    gains=(0.0, 0.0),
) -> DelaySystem:
    """The built-in model ``name`` as a :class:`DelaySystem`.

    Parameters
    ----------
    name : {"paper", "activation", "double-pendulum"}
    params : mapping, optional
        Named parameters (:data:`MODELS`); missing ones take their defaults.
    tau_e : float, optional
        Exoskeleton delay in s (``>= 0``); ``None``: no exoskeleton plane (the
        gains must then be zero).
    gains : pair of array_like
        Exoskeleton gains :math:`(K_{pe}, K_{de})`, broadcast to the batch.
    """
    p = _resolve(name, params)
    if tau_e is None:
        if np.any(gains[0]) or np.any(gains[1]):
            raise ValueError("gains: exoskeleton gains given without tau_e")
    elif not (np.isfinite(tau_e) and tau_e >= 0):
        raise ValueError(f"tau_e: got {tau_e!r}; must be >= 0 (s)")
    if name == "double-pendulum":
        return _double_pendulum(p, tau_e, gains)
    body = BodyConstants()
    J = body.inertia + (p["J_exo"] if name == "paper" else 0.0)
    E = body.mass * body.gravity * body.length / J
    S = body.torque_scale
    lag = p["tau_d"] if name == "paper" else p["tau_a"]
    if lag == 0:  # eq. 27
        A0 = [[0.0, 1.0], [E, 0.0]]
        A = [[[0.0, 0.0], [-S * p["Kpb"] / J, -S * p["Kdb"] / J]]]
        b, c1, c2 = (0.0, 1.0 / J), (1.0, 0.0), (0.0, 1.0)
    elif name == "paper":  # x = (theta, omega, T_e)
        A0 = [[0.0, 1.0, 0.0], [E, 0.0, -1.0 / J], [0.0, 0.0, -1.0 / lag]]
        A = [[[0.0] * 3, [-S * p["Kpb"] / J, -S * p["Kdb"] / J, 0.0], [0.0] * 3]]
        b, c1, c2 = (0.0, 0.0, -1.0 / lag), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    else:  # activation, x = (theta, omega, T_m)
        A0 = [[0.0, 1.0, 0.0], [E, 0.0, -1.0 / J], [0.0, 0.0, -1.0 / lag]]
        A = [[[0.0] * 3, [0.0] * 3, [S * p["Kpb"] / lag, S * p["Kdb"] / lag, 0.0]]]
        b, c1, c2 = (0.0, 1.0 / J, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    return _assemble(A0, p["tau_b"], A, tau_e, (b, c1, c2), gains)


def _assemble(A0, tau_b, A, tau_e, vectors, gains) -> DelaySystem:
    plane = None if tau_e is None else GainPlane(tau_e, *vectors)
    if tau_e is None:
        gains = (0.0, 0.0)
    return DelaySystem(
        np.asarray(A0), (tau_b,), np.asarray(A), plane=plane, gains=gains
    )


def _double_pendulum(p: dict, tau_e, gains) -> DelaySystem:
    seg = segments_from_body(p["body_mass"], p["height"])
    for key in seg:
        if p[key] is not None:
            seg[key] = p[key]
    M, G, C = double_pendulum_matrices(seg)
    Minv = np.linalg.inv(M)
    Z = np.zeros((2, 2))
    A0 = np.block([[Z, np.eye(2)], [Minv @ G, Z]])
    KP = Minv @ C.T @ p["K_P"] @ C
    KD = Minv @ C.T @ p["K_D"] @ C
    A = np.block([[Z, Z], [-KP, -KD]])[None]
    b = np.concatenate([[0.0, 0.0], Minv @ C.T @ np.array([1.0, 0.0])])
    vectors = (b, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0))
    return _assemble(A0, p["tau_b"], A, tau_e, vectors, gains)
