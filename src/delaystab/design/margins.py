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

:func:`margins_system` does the same for a vector system with a PD gain plane
(:class:`~delaystab.design.structure.SystemPlane`): the plane delay and the gain
factor through the reduced :math:`\\tilde\\Delta = \\tilde R - (g_1 + g_2\\lambda)
e^{-\\lambda\\tau_p}` exactly as above (R replaced by :math:`\\tilde R =
-R/q_1`); the reflex delay τ_b, the system's one non-plane delay, through the
pencil :math:`\\det\\Delta(i\\omega) = \\det(M_0(i\\omega) - z M_1(i\\omega))`,
:math:`z = e^{-i\\omega\\tau_b}`, :math:`M_1 = A_b + \\lambda B_b` the terms of
delay τ_b (:func:`reflex_crossings`). The frequency range is the root bound
:func:`~delaystab.spectrum.planemap.plane_root_bound` at Re λ = 0, which holds for
every value of the delays.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..model.models import BodyConstants, assisted_model
from ..model.system import DelaySystem
from ..spectrum import system as vector
from ..spectrum.planemap import plane_root_bound
from ..spectrum.rootcount import count_roots_right_of
from .results import Interval, Margins
from .structure import scan_roots, system_plane

__all__ = [
    "delay_crossings",
    "gain_crossings",
    "margins",
    "margins_system",
    "reflex_crossings",
]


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
    *,
    omega_max: float | None = None,
) -> np.ndarray:
    """Every delay in (0, ``tau_max``] at which a root of
    :math:`R(\\lambda) - (P + D\\lambda)e^{-\\lambda\\tau}` is on the imaginary
    axis (sorted). ``bounds`` = (b0, b1) with
    :math:`|R(i\\omega)| \\ge \\omega^2 - b_1\\omega - b_0`; ``tau_other`` the
    largest delay inside R (sets the sampling); ``omega_max``, if given, a
    frequency beyond which no crossing lies (instead of ``bounds``)."""
    if P == 0.0 and D == 0.0:  # no delayed term: its delay changes nothing
        return np.zeros(0)
    b0, b1 = bounds
    wmax = _omega_max(b0 + abs(P), b1 + abs(D)) if omega_max is None else omega_max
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
    *,
    omega_max: float | None = None,
) -> np.ndarray:
    """Every factor k in [0, ``k_max``] at which a root of
    :math:`D_0(\\lambda) - k(P + D\\lambda)e^{-\\lambda\\tau}` is on the axis
    (``omega_max`` as in :func:`delay_crossings`)."""
    if P == 0.0 and D == 0.0:  # no exoskeleton: nothing to scale
        return np.zeros(0)
    b0, b1 = bounds
    if omega_max is None:
        wmax = _omega_max(b0 + k_max * abs(P), b1 + k_max * abs(D))
    else:
        wmax = omega_max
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


def _split_reflex(system: DelaySystem) -> tuple[float, int | None, int | None] | str:
    """``(τ_b, index in delays, index in neutral)`` of the one non-plane delay, or
    why the τ_b margin is not defined."""
    taus = sorted(set(system.delays) | set(system.neutral))
    if len(taus) != 1:
        return (
            f"the system has {len(taus)} distinct non-plane delays "
            f"({', '.join(f'{t:g}' for t in taus) or 'none'} s); the tau_b margin "
            "needs exactly one (the reflex delay)"
        )
    t = taus[0]
    k = system.delays.index(t) if t in system.delays else None
    j = system.neutral.index(t) if t in system.neutral else None
    return t, k, j


def reflex_crossings(
    system: DelaySystem, tau_b: float, k, j, omega_max: float, tau_max: float
) -> np.ndarray:
    """Every value in (0, ``tau_max``] of the delay τ_b (``delays[k]`` and
    ``neutral[j]``, either may be ``None``) at which a root of det Δ is on the
    imaginary axis (sorted), all else fixed.

    With :math:`M_1(\\lambda) = A_k + \\lambda B_j` and :math:`M_0 = \\Delta +
    e^{-\\lambda\\tau_b}M_1`, :math:`\\det\\Delta(i\\omega) = p_\\omega(z) =
    \\det(M_0(i\\omega) - zM_1(i\\omega))`, :math:`z = e^{-i\\omega\\tau_b}`, a
    polynomial in z of degree d = rank M_1 (its coefficients by the FFT of
    :math:`p_\\omega` at d + 1 points of the unit circle; its roots
    :math:`z_m(\\omega)` as the eigenvalues of the companion matrices, all ω at
    once). A crossing is an ω > 0 where some :math:`|z_m| = 1`: a zero of
    :math:`\\phi(\\omega) = \\prod_m(|z_m|^2 - 1)` (symmetric in the roots, so
    no branch tracking), bracketed on a grid of (0, ``omega_max``] and refined by
    Brent's method; then :math:`\\tau = (\\theta + 2\\pi l)/\\omega`,
    :math:`\\theta = -\\arg z \\in [0, 2\\pi)`, l = 0, 1, ...
    """
    n = system.n
    t = float(tau_b)

    def m1(lam):
        out = np.zeros((*lam.shape, n, n), complex)
        if k is not None:
            out = out + system.A[..., k, :, :]
        if j is not None:
            out = out + lam[..., None, None] * system.B[..., j, :, :]
        return out

    probe = np.array([0.7 + 1.9j])
    d = int(np.linalg.matrix_rank(m1(probe)[0]))
    if d == 0:
        return np.zeros(0)
    zs = np.exp(2j * np.pi * np.arange(d + 1) / (d + 1))

    def roots(w):
        lam = 1j * np.asarray(w, float)
        M1 = m1(lam)
        M0 = system.matrix(lam) + np.exp(-lam * t)[..., None, None] * M1
        pencil = M0[..., None, :, :] - zs[:, None, None] * M1[..., None, :, :]
        vals = np.linalg.det(pencil)
        # the FFT of p(z_j), z_j = e^{2πij/(d+1)}, is (d + 1) a_m: a_m of z^m
        a = np.fft.fft(vals, axis=-1) / (d + 1)
        with np.errstate(all="ignore"):
            comp = np.zeros((*lam.shape, d, d), complex)
            comp[..., 0, :] = -a[..., d - 1 :: -1][..., :d] / a[..., d : d + 1]
            if d > 1:
                comp[..., np.arange(1, d), np.arange(d - 1)] = 1.0
            bad = ~np.all(np.isfinite(comp), axis=(-2, -1))
            comp[bad] = 0.0
            z = np.linalg.eigvals(comp)
            z[bad] = np.nan
        return z

    def phi(w):
        z = roots(w)
        return np.prod(np.abs(z) ** 2 - 1.0, axis=-1)

    wmax = float(omega_max)
    samples = _samples(wmax, max(system.tau_max, 1e-3))
    taus = []
    for w in scan_roots(phi, 1e-9, wmax, samples):
        if w <= 1e-9:
            continue
        z = roots(np.array([w]))[0]
        z = z[np.nanargmin(np.abs(np.abs(z) - 1.0))]
        theta = (-np.angle(z)) % (2.0 * np.pi)
        ks = np.arange(0, int((tau_max * w - theta) / (2.0 * np.pi)) + 1)
        taus.extend(((theta + 2.0 * np.pi * ks) / w).tolist())
    return np.array(sorted(x for x in taus if 0.0 < x <= tau_max))


def margins_system(
    system: DelaySystem, Kpe: float, Kde: float, *, tau_max: float, gain_max: float
) -> Margins:
    """:func:`margins` of a stable point of any vector system with a PD plane.

    The plane delay is τ_e, the plane gains (user units of
    :func:`~delaystab.design.structure.system_plane`) are ``(Kpe, Kde)``. τ_e and
    gain margins as the scalar's with :math:`\\tilde R = -R/q_1` for R; the τ_b
    margin of the system's one non-plane delay by :func:`reflex_crossings`. With
    several distinct non-plane delays the τ_b margin is not defined: NaN ends and
    the reason in :attr:`Margins.tau_b_undefined`.

    Raises
    ------
    ValueError
        If the point is not stable (count of roots of det Δ right of -1e-9), the
        plane is not a PD plane, or a delay is outside (0, ``tau_max``].
    """
    plane = system_plane(system)
    tau_e = plane.tau
    split = _split_reflex(plane.system)
    delays = [("tau_e (the plane delay)", tau_e)]
    if not isinstance(split, str):
        delays.append(("tau_b", split[0]))
    for name, t in delays:
        if not 0.0 < t <= tau_max:
            raise ValueError(f"{name} must be in (0, {tau_max:g}] s, got {t!r}")
    x, y = (float(v) for v in plane.axes.to_model(Kpe, Kde))
    at = plane.system.with_gains(x, y)
    n = int(vector.count_roots_right_of(at, -1e-9))
    if n != 0:
        what = "undetermined (a root on the axis)" if n < 0 else f"{n} root(s)"
        raise ValueError(
            f"the point (K_pe, K_de) = ({Kpe:g}, {Kde:g}) at tau_e = {tau_e:g} s "
            f"is not stable: {what} in Re λ >= 0"
        )
    others = [*plane.system.delays, *plane.system.neutral]
    tau_other = max(others, default=1e-3)
    k = float(gain_max)
    bound = plane_root_bound(plane.system, [x, k * x], [y, k * y], 0.0)
    wmax = float(np.max(bound)) * 1.05 + 1.0
    if not np.isfinite(wmax):
        raise ValueError(
            "neutral system whose difference operator is not stable at Re λ = 0: "
            "no frequency bound for the margins"
        )

    def reduced(lam):
        R, q1, _ = plane.system.plane_functions(np.asarray(lam, complex))
        return -R / q1

    te = delay_crossings(reduced, x, y, (0.0, 0.0), tau_other, tau_max,
                         omega_max=wmax)  # fmt: skip
    ks = gain_crossings(reduced, x, y, tau_e, (0.0, 0.0), max(tau_other, tau_e), k,
                        omega_max=wmax)  # fmt: skip
    if isinstance(split, str):
        tb, why, tau_b = np.zeros(0), split, float("nan")
        tb_iv = Interval(float("nan"), float("nan"))
    else:
        tau_b = split[0]
        tb = reflex_crossings(at, tau_b, split[1], split[2], wmax, tau_max)
        tb_iv, why = _around(tb, tau_b), ""
    return Margins(_around(te, tau_e), tb_iv, _around(ks, 1.0), tau_max, gain_max,
                   tau_b_undefined=why)  # fmt: skip
