"""Delay margins and gain margins of a stable gain point, from the exact boundary.

Write the characteristic function of the assisted model (eq. 27) as
:math:`\\Delta(\\lambda) = R(\\lambda) - (P + D\\lambda)e^{-\\lambda\\tau}` for the
term whose delay (or gain) changes.

* **Delay margin.** A root crosses the imaginary axis at :math:`\\pm i\\omega` for
  the delay τ exactly where :math:`R(i\\omega) = (P + iD\\omega)e^{-i\\omega\\tau}`:
  the moduli give the crossing frequencies,
  :math:`|R(i\\omega)| = |P + iD\\omega|` (independent of τ), and the phase every
  crossing delay, :math:`\\tau_k = (\\theta + 2\\pi k)/\\omega` with
  :math:`\\theta = \\arg[(P + iD\\omega)/R(i\\omega)] \\in [0, 2\\pi)`. From a
  stable point no root can come from the right, so the nearest crossing delays
  below and above the current one bound the stability interval.
* **Gain margin.** With the exoskeleton gains scaled by k,
  :math:`\\Delta_0(\\lambda) = k(P + D\\lambda)e^{-\\lambda\\tau_e}` on the axis
  needs :math:`k(\\omega) = \\Delta_0(i\\omega)e^{i\\omega\\tau_e}/(P + iD\\omega)`
  real (:math:`\\Delta_0` the model without exoskeleton); ω = 0 gives
  :math:`k = \\Delta_0(0)/P`. The nearest crossing factors below and above 1
  bound the stable factors.

Frequencies are bracketed on a sampled range that provably holds every crossing
(:math:`|R(i\\omega)| \\ge \\omega^2 - b_1\\omega - b_0`) and refined by Brent's
method; nothing is scanned in the delay or the gain itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..model.models import BodyConstants, assisted_model
from ..spectrum.rootcount import count_roots_right_of
from .results import Interval, Margins
from .structure import scan_roots

__all__ = ["delay_crossings", "gain_crossings", "margins"]


def _omega_max(b0: float, b1: float) -> float:
    """The positive root of ω² - b1 ω - b0: no crossing lies beyond it."""
    return 0.5 * (b1 + math.sqrt(b1 * b1 + 4.0 * b0)) * 1.05 + 1.0


def _samples(omega_max: float, tau: float) -> int:
    """Enough samples to resolve the phase of a delay τ (0.05 rad per step)."""
    return int(max(2000, math.ceil(omega_max * tau / 0.05)))


def delay_crossings(
    R: Callable[[np.ndarray], np.ndarray],
    P: float,
    D: float,
    bounds: tuple[float, float],
    tau_other: float,
    tau_max: float,
) -> np.ndarray:
    """Every delay in (0, ``tau_max``] at which a root of
    :math:`R(\\lambda) - (P + D\\lambda)e^{-\\lambda\\tau}` is on the imaginary
    axis (sorted). ``bounds`` = (b0, b1) with
    :math:`|R(i\\omega)| \\ge \\omega^2 - b_1\\omega - b_0`; ``tau_other`` the
    largest delay inside R (sets the sampling)."""
    if P == 0.0 and D == 0.0:  # no delayed term: its delay changes nothing
        return np.zeros(0)
    b0, b1 = bounds
    wmax = _omega_max(b0 + abs(P), b1 + abs(D))
    n = _samples(wmax, max(tau_other, 1e-3))

    def h(w):
        return np.abs(R(1j * np.asarray(w))) ** 2 - (P * P + (D * np.asarray(w)) ** 2)

    taus = []
    for w in scan_roots(h, 1e-9, wmax, n):
        if w <= 1e-9:
            continue
        theta = np.angle((P + 1j * D * w) / R(np.asarray(1j * w))) % (2.0 * np.pi)
        k = np.arange(0, int((tau_max * w - theta) / (2.0 * np.pi)) + 1)
        taus.extend(((theta + 2.0 * np.pi * k) / w).tolist())
    taus = np.array(sorted(t for t in taus if 0.0 < t <= tau_max))
    return taus


def gain_crossings(
    D0: Callable[[np.ndarray], np.ndarray],
    P: float,
    D: float,
    tau: float,
    bounds: tuple[float, float],
    tau_other: float,
    k_max: float,
) -> np.ndarray:
    """Every factor k in [0, ``k_max``] at which a root of
    :math:`D_0(\\lambda) - k(P + D\\lambda)e^{-\\lambda\\tau}` is on the axis."""
    if P == 0.0 and D == 0.0:  # no exoskeleton: nothing to scale
        return np.zeros(0)
    b0, b1 = bounds
    wmax = _omega_max(b0 + k_max * abs(P), b1 + k_max * abs(D))
    n = _samples(wmax, max(tau_other, tau))

    def ratio(w):
        w = np.asarray(w, float)
        return D0(1j * w) * np.exp(1j * w * tau) * np.conj(P + 1j * D * w)

    ks = []
    if P != 0.0:
        ks.append(float(D0(np.asarray(0j)).real) / P)
    for w in scan_roots(lambda w: ratio(w).imag, 1e-9, wmax, n):
        if w > 1e-9:
            ks.append(float(ratio(w).real) / (P * P + (D * w) ** 2))
    return np.array(sorted(k for k in ks if 0.0 <= k <= k_max))


def _around(values: np.ndarray, current: float) -> Interval:
    below = values[values < current]
    above = values[values > current]
    return Interval(
        float(below.max()) if below.size else None,
        float(above.min()) if above.size else None,
    )


def margins(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    Kpe: float,
    Kde: float,
    *,
    tau_max: float,
    gain_max: float,
    constants: BodyConstants | None = None,
) -> Margins:
    """τ_e, τ_b and gain margins of a stable point of the assisted model (eq. 27).

    Raises
    ------
    ValueError
        If the point is not stable (argument-principle count of roots in the
        closed right half plane, with a margin of 1e-9 s⁻¹) or the delays are
        outside (0, ``tau_max``].
    """
    c = constants or BodyConstants()
    for name, t in (("tau_b", tau_b), ("tau_e", tau_e)):
        if not 0.0 < t <= tau_max:
            raise ValueError(f"{name} must be in (0, {tau_max:g}] s, got {t!r}")
    dde = assisted_model(Kpb_bar, Kdb_bar, tau_b, Kpe, Kde, tau_e, c)
    n = int(count_roots_right_of(dde.shifted(-1e-9)))
    if n != 0:
        what = "undetermined (a root on the axis)" if n < 0 else f"{n} root(s)"
        raise ValueError(
            f"the point (K_pe, K_de) = ({Kpe:g}, {Kde:g}) at tau_b = {tau_b:g} s, "
            f"tau_e = {tau_e:g} s is not stable: {what} in Re λ >= 0"
        )
    J, E = c.inertia, c.E
    pb, db = c.torque_scale / J * Kpb_bar, c.torque_scale / J * Kdb_bar
    pe, de = Kpe / J, Kde / J

    def reflex(lam):
        return -(lam**2) + E - (pb + db * lam) * np.exp(-lam * tau_b)

    def exo_fixed(lam):
        return -(lam**2) + E - (pe + de * lam) * np.exp(-lam * tau_e)

    te = delay_crossings(reflex, pe, de, (E + abs(pb), abs(db)), tau_b, tau_max)
    tb = delay_crossings(exo_fixed, pb, db, (E + abs(pe), abs(de)), tau_e, tau_max)
    ks = gain_crossings(reflex, pe, de, tau_e, (E + abs(pb), abs(db)), tau_b, gain_max)
    return Margins(
        _around(te, tau_e), _around(tb, tau_b), _around(ks, 1.0), tau_max, gain_max
    )
