"""Compiled form of :meth:`ScalarTransfer.power <delaystab.stochastic.transfer.
ScalarTransfer.power>` for large batches (numba, imported on first use).

The same formula as the numpy form, one (point, frequency) at a time without
temporaries; a test checks that both agree.
"""

from __future__ import annotations

from functools import cache

__all__ = ["power_kernel"]


@cache
def power_kernel():
    """The compiled kernel ``(c0, c1, P, D, delays, out_poly, gain, tau_n, omega,
    out)``: ``out[i, j]`` = :math:`|H(i\\omega_{ij})|^2` of equation ``i``."""
    import math

    from numba import njit

    @njit(cache=True)
    def power(c0, c1, P, D, delays, poly, gain, tau_n, omega, out):  # pragma: no cover
        n, m = omega.shape
        K = delays.shape[0]
        g2 = gain * gain
        o0, o1, o2 = poly[0], poly[1], poly[2]
        for i in range(n):
            for j in range(m):
                w = omega[i, j]
                w2 = w * w
                re = c0[i] + w2
                im = c1[i] * w
                for k in range(K):
                    x = w * delays[k]
                    cs = math.cos(x)
                    sn = math.sin(x)
                    dw = D[i, k] * w
                    re -= P[i, k] * cs + dw * sn
                    im -= dw * cs - P[i, k] * sn
                a = o0 - o2 * w2
                b = o1 * w
                v = g2 * (a * a + b * b) / (re * re + im * im)
                if tau_n > 0:
                    t = tau_n * w
                    v /= 1.0 + t * t
                out[i, j] = v

    return power
