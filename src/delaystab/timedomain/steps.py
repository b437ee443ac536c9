"""The step grid of the integrator and the delayed history on it.

The integrator takes fixed steps :math:`h` such that every delay (and the output
step) is an integer multiple of :math:`h`: the breaking points of the solution
(:math:`t = i\\tau_b + j\\tau_e`, where the discontinuity of the initial history
propagates) then fall on step boundaries, and a delayed argument at a stage of
the classical Runge–Kutta method is either a grid value or a step midpoint.
Midpoints come from the cubic Hermite interpolant of the stored values and
derivatives (:func:`hermite_mid`), which is exact for cubics, so its error
(:math:`h^4/384 \\cdot \\max|y^{(4)}|`) matches the fourth order of the method.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["commensurate_step", "hermite_mid"]

#: Tolerance on "an integer multiple": |v/h - round(v/h)| <= this.
MULTIPLE_TOL = 1e-6


def commensurate_step(
    values: Sequence[float], max_step: float, *, max_refine: int = 1000
) -> float:
    """The largest :math:`h \\le` ``max_step`` that divides every one of ``values``.

    Candidates are :math:`h = v_0 / n` for :math:`n = \\lceil v_0/h_{max}\\rceil,
    \\dots`; the first :math:`h` with every :math:`v_i/h` within
    :data:`MULTIPLE_TOL` of an integer is returned.

    Parameters
    ----------
    values : sequence of float
        Positive durations in s (the delays, the output step).
    max_step : float
        Largest step allowed, s.
    max_refine : int
        Give up below ``max_step / max_refine``.

    Raises
    ------
    ValueError
        If no such step of at least ``max_step / max_refine`` exists (the values are
        not commensurate on a usable grid), naming the values.
    """
    vals = np.asarray([float(v) for v in values])
    if vals.size == 0 or not np.all(np.isfinite(vals) & (vals > 0)):
        raise ValueError(f"durations must be positive and finite, got {list(values)}")
    if not (math.isfinite(max_step) and max_step > 0):
        raise ValueError(f"max_step must be positive and finite, got {max_step!r}")
    n0 = max(1, math.ceil(vals[0] / max_step - 1e-9))
    n = np.arange(n0, max(n0 + 1, math.ceil(vals[0] * max_refine / max_step)) + 1)
    h = vals[0] / n
    ratio = vals[:, None] / h[None, :]
    ok = np.all(np.abs(ratio - np.round(ratio)) <= MULTIPLE_TOL, axis=0)
    if not np.any(ok):
        raise ValueError(
            f"no common step in [{max_step / max_refine:.3g}, {max_step:.3g}] s "
            f"divides the delays and output step {[float(v) for v in vals]} s; "
            "give them on a coarser grid (e.g. whole milliseconds)"
        )
    return float(h[np.argmax(ok)])


def hermite_mid(y0, d0, y1, d1, h: float):
    """Cubic Hermite interpolant at the midpoint of a step of length ``h``.

    .. math:: y(t + h/2) \\approx \\frac{y_0 + y_1}{2} + \\frac{h}{8}(y_0' - y_1')
    """
    return 0.5 * (y0 + y1) + (0.125 * h) * (d0 - d1)
