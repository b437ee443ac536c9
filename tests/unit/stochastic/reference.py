"""Slow but independent references for the sway quadrature.

:func:`variance_reference` integrates :math:`\\omega^p|H(i\\omega)|^2` with
QUADPACK's adaptive rules (:func:`scipy.integrate.quad`), evaluating :math:`H` as
:math:`-b/\\Delta(i\\omega)` through the complex characteristic function (not the
real-arithmetic :meth:`ScalarTransfer.power` of the code under test);
:func:`quantile_reference` finds f50/f95 by a dense trapezoid cumulative sum.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.integrate import IntegrationWarning, quad

from delaystab.spectrum.characteristic import characteristic


def h2_complex(dde, noise_gain, output, noise_tau, omega):
    s = 1j * np.asarray(omega, float)
    o0, o1, o2 = output
    h = -noise_gain * (o0 + o1 * s + o2 * s * s) / characteristic(dde, s)
    h = h / (1 + noise_tau * s)
    return np.abs(h) ** 2


def integral_reference(dde, noise_gain, power, *, output=(1, 0, 0), noise_tau=0.0,
                       lo=0.0, hi=math.inf, peaks=()):  # fmt: skip
    """:math:`\\int_{lo}^{hi} \\omega^p |H|^2 d\\omega` by adaptive quadrature."""

    def f(w):
        return float(h2_complex(dde, noise_gain, output, noise_tau, w)) * w**power

    top = hi if math.isfinite(hi) else 400.0
    pts = sorted(p for p in peaks if lo < p < top)
    total = quad(f, lo, top, points=pts or None, limit=2000, epsabs=0,
                 epsrel=1e-11)[0]  # fmt: skip
    if not math.isfinite(hi):
        # the tail is a small part: an absolute tolerance relative to the rest
        # (QUADPACK may warn of roundoff in the oscillating tail: at 1e-13 of the
        # total that is below every tolerance the tests use)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IntegrationWarning)
            total += quad(f, top, math.inf, limit=5000, epsabs=1e-13 * total)[0]
    return total


def quantile_reference(dde, noise_gain, band_hz, q, n=400_001):
    """f_q in Hz: a fraction q of the band's power lies below it (trapezoid)."""
    f = np.linspace(*band_hz, n)
    g = h2_complex(dde, noise_gain, (1, 0, 0), 0.0, 2 * math.pi * f)
    cum = np.concatenate([[0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(f))])
    return float(np.interp(q * cum[-1], cum, f))
