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
:math:`G''(\\lambda) = 0`. This module evaluates :math:`\\Delta^{(n)}` and
:math:`G^{(n)}` in closed form and solves those conditions.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from math import comb

import numpy as np
from scipy.optimize import brentq

from ..geometry.axes import GainAxes
from ..geometry.regions import exoskeleton_model
from ..model.dde import LinearDDE
from ..model.models import BodyConstants
from ..spectrum.characteristic import kernel_arrays
from .kernels import delta_derivatives

__all__ = [
    "ExoPlane",
    "derivatives",
    "exo_plane",
    "scan_roots",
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


@dataclass(frozen=True, eq=False)
class ExoPlane:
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
        R = self._R(lam, order)
        e = np.exp(lam * self.tau)
        return np.array(
            [
                sum(comb(n, i) * R[i] * self.tau ** (n - i) for i in range(n + 1)) * e
                for n in range(order + 1)
            ]
        )

    def derivatives(self, Kpe, Kde, lam, order: int) -> np.ndarray:
        """:math:`\\Delta^{(n)}(\\lambda)` at user gains, :math:`n = 0..` ``order``:
        :math:`R^{(n)} - [(x + y\\lambda)(-\tau)^n + n y (-\tau)^{n-1}]
        e^{-\\lambda\tau}` (no :class:`LinearDDE` built: cheap inside solvers)."""
        x, y = (float(v) for v in self.axes.to_model(Kpe, Kde))
        lam = np.asarray(lam, dtype=complex)
        R = self._R(lam, order)
        e = np.exp(-lam * self.tau)
        t = -self.tau
        exo = [
            ((x + y * lam) * t**n + (n * y * t ** (n - 1) if n else 0.0)) * e
            for n in range(order + 1)
        ]
        return R - np.array(exo)

    def line_through(self, lam: float) -> tuple[float, float]:
        """User gains with a double real root at ``lam``: the tangent of G."""
        g = self.G(lam, 1).real
        x, y = g[0] - lam * g[1], g[1]
        u, v = self.axes.to_user(x, y)
        return float(u), float(v)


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
