"""The affine structure of the characteristic function in the exoskeleton gains.

With the exoskeleton term's coefficients :math:`(x, y) = (P_e, D_e)` free
(:func:`~delaystab.geometry.regions.exoskeleton_model`; user gains
:math:`K_{pe} = J(x - o_x)`, :math:`K_{de} = J(y - o_y)`),

.. math::

    \\Delta(\\lambda; x, y) = R(\\lambda) - (x + y\\lambda)\\,e^{-\\lambda\\tau_e},
    \\qquad G(\\lambda) = R(\\lambda)\\,e^{\\lambda\\tau_e},

so :math:`\\lambda` is a root exactly where the line :math:`x + y\\lambda` meets
:math:`G(\\lambda)`. For real :math:`\\lambda` this makes the multiple real roots
explicit: a double root at :math:`\\lambda` needs :math:`y = G'(\\lambda)`,
:math:`x = G(\\lambda) - \\lambda G'(\\lambda)`, and a triple root in addition
:math:`G''(\\lambda) = 0`.

The design code sees a gain plane only through :class:`DesignPlane`: :math:`G`,
:math:`\\Delta^{(n)}`, the verified spectral abscissa, the rightmost roots and the
certificate at given gains. Two implementations:

* :class:`ExoPlane`, the scalar eq. 27 (closed forms, compiled kernels);
* :class:`SystemPlane`, any :class:`~delaystab.model.system.DelaySystem` with a PD
  gain plane, :math:`\\det\\Delta = R + (g_1 + g_2\\lambda)q_1 e^{-\\lambda\\tau_p}`
  (:mod:`~delaystab.geometry.planecurve`). Its characteristic function is the
  *reduced* one,

  .. math::

      \\tilde\\Delta(\\lambda) = -\\frac{\\det\\Delta(\\lambda)}{q_1(\\lambda)}
          = \\tilde R(\\lambda) - (g_1 + g_2\\lambda)e^{-\\lambda\\tau_p},
      \\qquad \\tilde R = -\\frac{R}{q_1},\\quad G = \\tilde R\\,e^{\\lambda\\tau_p}
      = F,

  of the scalar form with :math:`(x, y) = (g_1, g_2)`: where :math:`q_1 \\ne 0` it
  has the roots of :math:`\\det\\Delta` with their multiplicities. For the scalar
  equation as a system (:meth:`~delaystab.model.system.DelaySystem.from_linear_dde`,
  :math:`q_1 = 1`) :math:`\\tilde\\Delta` is the scalar :math:`\\Delta`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property
from math import comb, factorial

import numpy as np
from scipy.optimize import brentq

from ..geometry.axes import GainAxes, exoskeleton_scale
from ..geometry.planecurve import check_pd_plane
from ..geometry.regions import exoskeleton_model
from ..model.dde import LinearDDE
from ..model.models import BodyConstants
from ..model.system import DelaySystem
from ..spectrum.characteristic import kernel_arrays
from ..spectrum.charpoly import count_galerkin_right
from ..spectrum.rightmost import rightmost
from ..spectrum.system import rightmost_system
from .kernels import active_equations, delta_derivatives, real_pair_trace, solve_active
from .results import Verification
from .verify import certify, certify_system, verified_abscissa, verified_system

__all__ = [
    "CAUCHY_POINTS",
    "CAUCHY_RADIUS",
    "DesignPlane",
    "ExoPlane",
    "SystemPlane",
    "derivatives",
    "exo_plane",
    "scan_roots",
    "system_plane",
    "taylor",
]


def derivatives(dde: LinearDDE, lam, order: int) -> np.ndarray:
    """:math:`\\Delta^{(n)}(\\lambda)` for :math:`n = 0..` ``order``, ``lam`` of any
    shape, result of shape ``(order + 1,) + lam.shape``, by
    :func:`.kernels.delta_derivatives` (the closed form is in
    :func:`delaystab.design.reference.derivatives`, its numpy form)."""
    return _compiled(_one_equation(dde), np.asarray(lam, dtype=complex), order)


def _one_equation(dde: LinearDDE) -> tuple:
    """``(c0, c1, P, D, A, delays)`` of a one-equation ``dde`` for the kernels."""
    c0, c1, P, D, A, taus = kernel_arrays(dde)
    return float(c0[0]), float(c1[0]), P[0], D[0], A[0], taus


def _compiled(arrays: tuple, lam: np.ndarray, order: int) -> np.ndarray:
    """:func:`.kernels.delta_derivatives` at ``lam`` of any shape."""
    flat = np.ascontiguousarray(lam.reshape(-1))
    out = delta_derivatives(*arrays, flat, int(order))
    return out.reshape((order + 1, *lam.shape))


class DesignPlane(ABC):
    """A gain plane as the design code sees it (see module doc).

    Attributes (of every implementation)
    ------------------------------------
    axes : GainAxes
        Coefficients :math:`(x, y)` ↔ user gains :math:`(K_{pe}, K_{de})`.
    tau : float
        The plane delay in s.
    residual_scale : float
        Size of the characteristic function's values relative to the scalar
        eq. 27 in 1/s² (1 there): the absolute residual limits of the exact
        solves (1e-10) are multiplied by it.
    """

    axes: GainAxes
    tau: float
    residual_scale: float = 1.0

    @abstractmethod
    def G(self, lam, order: int = 0) -> np.ndarray:
        """:math:`G^{(n)}(\\lambda)`, :math:`n = 0..` ``order`` (shape
        ``(order + 1,) + lam.shape``)."""

    @abstractmethod
    def derivatives(self, Kpe, Kde, lam, order: int) -> np.ndarray:
        """:math:`\\Delta^{(n)}(\\lambda)` at user gains, :math:`n = 0..` ``order``."""

    @abstractmethod
    def model(self, Kpe, Kde):
        """The model at user gains (broadcast): a LinearDDE or a DelaySystem."""

    @abstractmethod
    def abscissa(self, Kpe, Kde, modes: int) -> np.ndarray:
        """Verified spectral abscissa at user gains (+inf where a flagged point
        is not confirmed by the root count)."""

    @abstractmethod
    def roots(self, Kpe, Kde, modes: int) -> np.ndarray:
        """The 6 rightmost roots (of 8 candidates) at one gain point."""

    @abstractmethod
    def certify(
        self, Kpe: float, Kde: float, alpha: float, modes: int
    ) -> tuple[float, Verification]:
        """α to report at one point and its argument-principle check."""

    @abstractmethod
    def equations(self, kpe, kde, sigma, omegas, real: int, pairs) -> np.ndarray:
        """Residuals of an active set: Re Δ⁽ⁿ⁾(σ) for n < ``real``, then Re and
        Im Δ⁽ⁿ⁾(σ + iω_j) for n < p_j."""

    @abstractmethod
    def real_pair_trace(self, sigmas, omega: float, maxiter: int):
        """The real + pair tie at each σ of ``sigmas`` by continuation in ω:
        ``(count, omegas, x, y)`` as :func:`.kernels.real_pair_trace`."""

    def worse(self, modes: int):
        """A cheap score growing where α > t (see
        :func:`~delaystab.design.optimum.pattern_searches`), or ``None``."""
        return None

    def solve_active(self, z0, sigma, nw, real, pairs, free, maxiter):
        """A fast Newton solve of an active set: ``(z, residual)``; the default
        solves nothing (residual inf: the caller's hybrid method solves it)."""
        return np.asarray(z0, float), float("inf")

    def accepts(self, residual: float) -> bool:
        """Whether a closed-form multiple real root (from a sign change of
        :math:`G^{(n)}`) is a root: always for an entire :math:`G`."""
        return True

    def line_through(self, lam: float) -> tuple[float, float]:
        """User gains with a double real root at ``lam``: the tangent of G."""
        g = self.G(lam, 1).real
        x, y = g[0] - lam * g[1], g[1]
        u, v = self.axes.to_user(x, y)
        return float(u), float(v)


@dataclass(frozen=True, eq=False)
class ExoPlane(DesignPlane):
    """One assisted model with its exoskeleton gains free (see module doc).

    Attributes
    ----------
    dde : LinearDDE
        The equation with exoskeleton gains 0 (reflex offset kept when merged).
    term : int
        Index of the exoskeleton's delay term.
    axes : GainAxes
        Coefficients ↔ :math:`(K_{pe}, K_{de})`.
    rest : LinearDDE
        The equation without the term's P and D: its Δ is :math:`R`.
    tau : float
        :math:`\\tau_e` in s.
    """

    dde: LinearDDE
    term: int
    axes: GainAxes
    rest: LinearDDE
    tau: float

    @cached_property
    def rest_arrays(self) -> tuple:
        """``rest`` as the compiled kernels take it: ``(c0, c1, P, D, A, delays)``."""
        return _one_equation(self.rest)

    def _R(self, lam: np.ndarray, order: int) -> np.ndarray:
        """:math:`R^{(n)}(\\lambda)`, n = 0..``order`` (compiled)."""
        return _compiled(self.rest_arrays, lam, order)

    def model(self, Kpe, Kde) -> LinearDDE:
        """The equations at user gains (broadcast)."""
        x, y = self.axes.to_model(Kpe, Kde)
        return self.dde.with_term(self.term, x, y)

    def G(self, lam, order: int = 0) -> np.ndarray:
        """:math:`G^{(n)}(\\lambda)`, :math:`n = 0..` ``order`` (shape
        ``(order + 1,) + lam.shape``)."""
        lam = np.asarray(lam, dtype=complex)
        return _times_exp(self._R(lam, order), lam, self.tau, order)

    def derivatives(self, Kpe, Kde, lam, order: int) -> np.ndarray:
        """:math:`\\Delta^{(n)}(\\lambda)` at user gains, :math:`n = 0..` ``order``:
        :math:`R^{(n)} - [(x + y\\lambda)(-\tau)^n + n y (-\tau)^{n-1}]
        e^{-\\lambda\tau}` (no :class:`LinearDDE` built: cheap inside solvers)."""
        lam = np.asarray(lam, dtype=complex)
        return _minus_exo(self, Kpe, Kde, self._R(lam, order), lam, order)

    def abscissa(self, Kpe, Kde, modes: int) -> np.ndarray:
        return verified_abscissa(self.model(Kpe, Kde), modes)

    def roots(self, Kpe, Kde, modes: int) -> np.ndarray:
        r = rightmost(self.model(Kpe, Kde), modes, k=6, candidates=8)
        return np.asarray(r.roots)

    def certify(self, Kpe, Kde, alpha, modes):
        return certify(self.model(Kpe, Kde), alpha, modes)

    def worse(self, modes: int):
        def score(u, v, t):
            # Galerkin eigenvalues clearly right of t: more than at the search's
            # centre (where any are spurious: its α is t) means α > t, unless a
            # spurious one crossed the line in between
            margin = _EXCLUDE_MARGIN * (1.0 + np.abs(t))
            # (-1 where undetermined: such a point is evaluated)
            return count_galerkin_right(self.model(u, v), modes, t + margin)

        return score

    def equations(self, kpe, kde, sigma, omegas, real, pairs) -> np.ndarray:
        """:func:`.kernels.active_equations` (the reference is
        :func:`delaystab.design.reference.equations`)."""
        x, y = (float(v) for v in self.axes.to_model(kpe, kde))
        return active_equations(
            *self.rest_arrays,
            self.tau,
            x,
            y,
            float(sigma),
            np.asarray(omegas, dtype=float),
            int(real),
            np.asarray(pairs, dtype=np.int64),
        )

    def solve_active(self, z0, sigma, nw, real, pairs, free, maxiter):
        """The compiled Newton iteration with the analytic Jacobian
        (:func:`.kernels.solve_active`)."""
        return solve_active(
            *self.rest_arrays,
            self.tau,
            *(float(v) for v in self.axes.scale),
            *(float(v) for v in self.axes.offset),
            z0,
            sigma,
            nw,
            real,
            np.asarray(pairs, dtype=np.int64),
            np.asarray(free, dtype=np.int64),
            maxiter,
        )

    def real_pair_trace(self, sigmas, omega, maxiter):
        """:func:`.kernels.real_pair_trace` (compiled)."""
        return real_pair_trace(*self.rest_arrays, self.tau, sigmas, omega, maxiter)


#: A stencil point is skipped when a Galerkin eigenvalue lies right of the best
#: value t + this · (1 + |t|): beyond the Galerkin error of the rightmost root.
_EXCLUDE_MARGIN = 1e-6


def _times_exp(R: np.ndarray, lam: np.ndarray, tau: float, order: int) -> np.ndarray:
    """:math:`(R e^{\\lambda\\tau})^{(n)} = \\sum_i \\binom{n}{i} R^{(i)}
    \\tau^{n-i} e^{\\lambda\\tau}` from ``R[i]`` = :math:`R^{(i)}`."""
    e = np.exp(lam * tau)
    return np.array(
        [
            sum(comb(n, i) * R[i] * tau ** (n - i) for i in range(n + 1)) * e
            for n in range(order + 1)
        ]
    )


def _minus_exo(plane, Kpe, Kde, R, lam, order: int) -> np.ndarray:
    """:math:`R^{(n)} - [(x + y\\lambda)(-\\tau)^n + n y(-\\tau)^{n-1}]
    e^{-\\lambda\\tau}`."""
    x, y = (float(v) for v in plane.axes.to_model(Kpe, Kde))
    e = np.exp(-lam * plane.tau)
    t = -plane.tau
    exo = [
        ((x + y * lam) * t**n + (n * y * t ** (n - 1) if n else 0.0)) * e
        for n in range(order + 1)
    ]
    return R - np.array(exo)


#: Points of the trapezoidal rule on the circle of :func:`taylor`.
CAUCHY_POINTS = 32
#: Radius of that circle in 1/s, times 1 / max(1, τ_max) (see :func:`taylor`).
CAUCHY_RADIUS = 0.5


def taylor(f, lam, order: int, radius: float, points: int = CAUCHY_POINTS):
    r"""Derivatives :math:`f^{(n)}(\lambda)`, n = 0..``order``, of an entire
    function by Cauchy's integral on the circle :math:`|z - \lambda| = r`, by FFT.

    .. math::

        f^{(n)}(\lambda) \approx \frac{n!}{r^n}\,\frac{1}{M}\sum_{k=0}^{M-1}
        f(\lambda + r\omega^k)\,\omega^{-kn},\qquad \omega = e^{2\pi i/M},

    the trapezoidal rule, exact up to the aliased Taylor coefficients
    :math:`a_{n+jM}r^{jM}` (j ≥ 1) and the rounding
    :math:`\approx n!\,\varepsilon\max_{|z-\lambda|=r}|f|/r^n`. ``f`` maps an
    array of λ to a tuple of arrays of its shape; the result is a tuple of arrays
    of shape ``(order + 1,) + lam.shape``.
    """
    lam = np.asarray(lam, dtype=complex)
    z = radius * np.exp(2j * np.pi * np.arange(points) / points)
    n = np.arange(order + 1)
    factor = np.array([float(factorial(k)) for k in n]) / radius**n
    out = []
    for vals in f(lam[..., None] + z):
        c = np.fft.fft(vals, axis=-1)[..., : order + 1] / points
        out.append(np.moveaxis(c * factor, -1, 0))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class SystemPlane(DesignPlane):
    """A :class:`~delaystab.model.system.DelaySystem` with a PD gain plane, its
    gains free (see module doc: the reduced :math:`\\tilde\\Delta`, :math:`G = F`).

    Attributes
    ----------
    system : DelaySystem
        One system, plane gains 0.
    axes : GainAxes
        Plane gains :math:`(g_1, g_2)` ↔ user gains (the built-in models' plane
        gains are :math:`(K_{pe}, K_{de})`: scale 1).
    tau : float
        The plane delay :math:`\\tau_p` in s.
    radius : float
        Radius of the Cauchy circle of :func:`taylor` (1/s).
    residual_scale : float
        :math:`|\\tilde R(\\lambda)|/(1 + |\\lambda|^2)` at a few probes on the
        imaginary axis (median): the size of Δ̃ relative to the scalar's 1/s².
    """

    system: DelaySystem
    axes: GainAxes
    tau: float
    radius: float
    residual_scale: float

    def _parts(self, lam):
        R, q1, _ = self.system.plane_functions(lam)
        return R, q1

    def reduced(self, lam, order: int) -> np.ndarray:
        """:math:`\\tilde R^{(n)}`, n = 0..``order``, from :math:`R^{(k)}` and
        :math:`q_1^{(k)}` (:func:`taylor`; both entire) by Leibniz's rule on
        :math:`q_1\\tilde R = -R`:
        :math:`\\tilde R^{(n)} = -[R^{(n)} + \\sum_{i<n}\\binom{n}{i}
        q_1^{(n-i)}\\tilde R^{(i)}]/q_1`."""
        lam = np.asarray(lam, dtype=complex)
        R, q = taylor(self._parts, lam, order, self.radius)
        out = []
        with np.errstate(divide="ignore", invalid="ignore"):
            for n in range(order + 1):
                acc = R[n] + sum(comb(n, i) * q[n - i] * out[i] for i in range(n))
                out.append(-acc / q[0])
        return np.array(out)

    def model(self, Kpe, Kde) -> DelaySystem:
        """The systems at user gains (broadcast)."""
        x, y = self.axes.to_model(Kpe, Kde)
        return self.system.with_gains(x, y)

    def G(self, lam, order: int = 0) -> np.ndarray:
        """:math:`G^{(n)} = F^{(n)}`, :math:`F = \\tilde R e^{\\lambda\\tau_p}`."""
        lam = np.asarray(lam, dtype=complex)
        return _times_exp(self.reduced(lam, order), lam, self.tau, order)

    def derivatives(self, Kpe, Kde, lam, order: int) -> np.ndarray:
        """:math:`\\tilde\\Delta^{(n)}(\\lambda)` at user gains: as the scalar's
        with :math:`\\tilde R` for R."""
        lam = np.asarray(lam, dtype=complex)
        return _minus_exo(self, Kpe, Kde, self.reduced(lam, order), lam, order)

    def det_derivatives(self, Kpe, Kde, lam, order: int) -> np.ndarray:
        """:math:`(\\det\\Delta)^{(n)}(\\lambda)` at user gains (:func:`taylor`)."""
        sys = self.model(Kpe, Kde)
        (d,) = taylor(lambda z: (sys.det(z),), lam, order, self.radius)
        return d

    def abscissa(self, Kpe, Kde, modes: int) -> np.ndarray:
        return verified_system(self.model(Kpe, Kde), modes)

    def roots(self, Kpe, Kde, modes: int) -> np.ndarray:
        r = rightmost_system(self.model(Kpe, Kde), modes, k=6, candidates=8)
        return np.asarray(r.roots)

    def certify(self, Kpe, Kde, alpha, modes):
        return certify_system(self.model(Kpe, Kde), alpha, modes)

    def equations(self, kpe, kde, sigma, omegas, real, pairs) -> np.ndarray:
        """The numpy form (as :func:`delaystab.design.reference.equations`)."""
        out = []
        if real:
            out += list(self.derivatives(kpe, kde, sigma, real - 1).real)
        for w, p in zip(omegas, pairs, strict=True):
            d = self.derivatives(kpe, kde, sigma + 1j * w, p - 1)
            out += [*d.real, *d.imag]
        return np.array(out, dtype=float)

    def real_pair_trace(self, sigmas, omega, maxiter):
        """The algorithm of :func:`.kernels.real_pair_trace` in numpy (one σ
        after the other: each Newton solve starts from the previous ω)."""
        sigmas = np.asarray(sigmas, float)
        n = sigmas.size
        omegas, xs, ys = (np.full(n, np.nan) for _ in range(3))
        w = float(omega)
        with np.errstate(all="ignore"):
            for j, sg in enumerate(sigmas):
                g0 = float(self.G(complex(sg))[0].real)
                done = False
                for _ in range(maxiter):
                    g = self.G(complex(sg, w), 1)
                    f, fp = float(g[0].real) - g0, -float(g[1].imag)
                    if not (np.isfinite(f) and np.isfinite(fp)) or fp == 0.0:
                        return j, omegas, xs, ys
                    step = f / fp
                    w -= step
                    if w <= 0.0:
                        return j, omegas, xs, ys
                    if abs(step) <= 1e-12 * (1.0 + w):
                        done = True
                        break
                if not done:
                    return j, omegas, xs, ys
                y = float(self.G(complex(sg, w))[0].imag) / w
                omegas[j], ys[j], xs[j] = w, y, g0 - y * sg
        return n, omegas, xs, ys

    def accepts(self, residual: float) -> bool:
        """A sign change of :math:`G^{(n)}` may be a pole of F (a zero of
        :math:`q_1`): a root only with residual ≤ 1e-6 · ``residual_scale``."""
        return bool(np.isfinite(residual) and residual <= 1e-6 * self.residual_scale)


#: Probes of :attr:`SystemPlane.residual_scale` (1/s, on the imaginary axis).
_SCALE_PROBES = np.array([1j, 3j, 10j, 30j])


def system_plane(system: DelaySystem, axes: GainAxes | None = None) -> SystemPlane:
    """The :class:`SystemPlane` of one system with a PD plane (refused otherwise,
    :func:`~delaystab.geometry.planecurve.check_pd_plane`)."""
    if system.shape != ():
        raise ValueError(
            f"system: the design takes one system, got batch shape {system.shape}"
        )
    base = check_pd_plane(system)
    if axes is None:
        user = exoskeleton_scale()
        axes = GainAxes((1.0, 1.0), names=user.names, units=user.units)
    radius = CAUCHY_RADIUS / max(1.0, base.tau_max)
    R, q1, _ = base.plane_functions(_SCALE_PROBES)
    with np.errstate(divide="ignore", invalid="ignore"):
        size = np.abs(R / q1) / (1.0 + np.abs(_SCALE_PROBES) ** 2)
    size = size[np.isfinite(size) & (size > 0)]
    scale = float(np.median(size)) if size.size else 1.0
    return SystemPlane(base, axes, float(base.plane.tau), radius, scale)


def exo_plane(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    constants: BodyConstants | None = None,
) -> ExoPlane:
    """The :class:`ExoPlane` of the assisted model (eq. 27)."""
    dde, term, axes = exoskeleton_model(Kpb_bar, Kdb_bar, tau_b, tau_e, constants)
    rest = dde.with_term(term, 0.0, 0.0)
    return ExoPlane(dde, term, axes, rest, float(dde.delays[term]))


def scan_roots(f, lo: float, hi: float, n: int) -> list[float]:
    """Every sign change of the real function ``f`` (vectorized) on ``n`` samples
    of [lo, hi], refined by Brent's method."""
    x = np.linspace(lo, hi, n)
    v = f(x)
    out = []
    for i in np.flatnonzero(np.sign(v[1:]) * np.sign(v[:-1]) < 0):
        out.append(float(brentq(f, x[i], x[i + 1], xtol=1e-15, rtol=1e-15)))
    out += [float(x[i]) for i in np.flatnonzero(v == 0)]
    return out
