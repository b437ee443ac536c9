"""Posturography measures of stationary sway from a closed-loop transfer function.

Conventions (Prieto et al. 1996, IEEE Trans. Biomed. Eng. 43(9):956–966; Maurer &
Peterka 2005, J. Neurophysiol. 93:189–200): the noise is Gaussian white,
:math:`E[n(t)n(t+s)] = \\sigma^2\\delta(s)`; the one-sided power spectral density
of the output in Hz is :math:`G(f) = 2\\sigma^2|H(i2\\pi f)|^2`, so

.. math::

    \\sigma_y^2 = \\int_0^\\infty G\\,df = \\frac{\\sigma^2}{\\pi}\\int_0^\\infty
        |H(i\\omega)|^2 d\\omega,\\qquad
    \\sigma_{\\dot y}^2 = \\frac{\\sigma^2}{\\pi}\\int_0^\\infty
        \\omega^2|H(i\\omega)|^2 d\\omega,

mean distance :math:`\\sqrt{2/\\pi}\\,\\sigma_y` and mean velocity
:math:`\\sqrt{2/\\pi}\\,\\sigma_{\\dot y}` (Gaussian), mean frequency
:math:`\\mathrm{MVELO}/(4\\sqrt2\\,\\mathrm{MDIST})`, and on the analysis band
:math:`[f_{lo}, f_{hi}]` with moments :math:`m_k = \\int f^k G\\,df`: f50 and f95
(50 % and 95 % of the band's power below), the centroidal frequency
:math:`\\sqrt{m_2/m_0}` and the frequency dispersion
:math:`\\sqrt{1 - m_1^2/(m_0 m_2)}`.

Where a full-range integral diverges (the centre of pressure under white torque
noise, :math:`|H| \\to` const), the value over :math:`[0, f_{hi}]` is returned
instead and the measure is listed in :attr:`SwayMeasures.band_limited`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .quadrature import (
    LADDER,
    breakpoints,
    panel_integrals,
    quantile_in_band,
    tail_integrals,
    tail_start,
)

__all__ = [
    "BAND_MEASURES",
    "FULL_MEASURES",
    "MEASURES",
    "SwayMeasures",
    "band_limited",
    "check_band",
    "psd",
    "sway_measures",
]

#: Measures over the whole frequency axis (band-limited where that diverges).
FULL_MEASURES = (
    "rms",
    "velocity_rms",
    "mean_distance",
    "mean_velocity",
    "mean_frequency",
)
#: Measures on the analysis band.
BAND_MEASURES = ("f50", "f95", "centroidal_frequency", "frequency_dispersion")
#: All measures, in the order of the command's output.
MEASURES = FULL_MEASURES + BAND_MEASURES

#: Gauss: E|y| = sqrt(2/π) σ_y.
GAUSS_MEAN_ABS = math.sqrt(2.0 / math.pi)
#: Points per vectorized chunk (bounds the memory of the node arrays).
CHUNK = 512


@dataclass(frozen=True, eq=False)
class SwayMeasures:
    """The measures over a batch, each an array of the batch shape.

    Attributes
    ----------
    values : dict of str to ndarray
        :data:`MEASURES` (units: the output's, its rate's, Hz).
    errors : dict of str to ndarray
        The quadrature error estimate of each measure (same units), propagated from
        the panels' :math:`|K_{15} - G_7|`.
    band : tuple of float
        The analysis band in Hz.
    band_limited : tuple of str
        Full-range measures whose integral diverges, given over :math:`[0, f_{hi}]`.
    """

    values: dict[str, np.ndarray]
    errors: dict[str, np.ndarray]
    band: tuple[float, float]
    band_limited: tuple[str, ...]


def check_band(band) -> tuple[float, float]:
    """``band`` as (f_lo, f_hi) in Hz with 0 <= f_lo < f_hi <= 100."""
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise ValueError(f"band must be two frequencies in Hz, got {band!r}") from None
    if not (0 <= lo < hi <= 100):
        raise ValueError(f"band must satisfy 0 <= F_LO < F_HI <= 100 Hz, got {band!r}")
    return lo, hi


def psd(tf, f, intensity: float = 1.0) -> np.ndarray:
    """One-sided PSD :math:`G(f) = 2\\sigma^2|H(i2\\pi f)|^2` (units²/Hz).

    ``f`` (Hz) has the shape ``tf.shape + T``.
    """
    return 2.0 * intensity * tf.power(2.0 * math.pi * np.asarray(f, float))


def band_limited(decay: int) -> tuple[str, ...]:
    """The full-range measures that diverge when :math:`|H| \\sim \\omega^{-r}`,
    ``decay`` = r: the variance needs :math:`2r > 1`, the rate's :math:`2r - 2 > 1`.
    """
    limited: list[str] = []
    if 2 * decay <= 1:
        limited += ["rms", "mean_distance"]
    if 2 * decay - 2 <= 1:
        limited += ["velocity_rms", "mean_velocity"]
    if limited:
        limited.append("mean_frequency")
    return tuple(limited)


def sway_measures(tf, *, intensity: float = 1.0, band=(0.15, 5.0)) -> SwayMeasures:
    """The sway measures of every transfer function of a batch.

    Parameters
    ----------
    tf : TransferFunction
        The evaluator (:class:`~delaystab.stochastic.transfer.ScalarTransfer`);
        every point must be stable (checked by the caller).
    intensity : float
        :math:`\\sigma^2` of the white noise (the input's units squared times s).
    band : (float, float)
        Analysis band in Hz.
    """
    f_lo, f_hi = check_band(band)
    if not (np.isfinite(intensity) and intensity > 0):
        raise ValueError(f"noise intensity must be > 0 and finite, got {intensity!r}")
    n = math.prod(tf.shape)
    parts = [
        _chunk(tf.subset(np.arange(i, min(i + CHUNK, n))), intensity, f_lo, f_hi)
        for i in range(0, n, CHUNK)
    ]
    values = {
        k: np.concatenate([p[0][k] for p in parts]).reshape(tf.shape) for k in MEASURES
    }
    errors = {
        k: np.concatenate([p[1][k] for p in parts]).reshape(tf.shape) for k in MEASURES
    }
    return SwayMeasures(values, errors, (f_lo, f_hi), band_limited(tf.decay))


def _chunk(tf, s2: float, f_lo: float, f_hi: float):
    w_lo, w_hi = 2 * math.pi * f_lo, 2 * math.pi * f_hi
    poles = tf.poles
    omega_c = tail_start(poles, w_hi)
    cuts = np.unique(np.concatenate([LADDER, [w_lo, w_hi]]))
    cuts = cuts[cuts > 0]
    bp = breakpoints(poles, cuts, omega_c)
    panels = panel_integrals(tf, bp, powers=(0, 1, 2))
    tail, tail_err = tail_integrals(tf, omega_c, powers=(0, 1, 2))
    k, e = panels.kronrod, panels.error
    below = panels.hi <= w_hi * (1 + 1e-12)
    in_band = below & (panels.lo >= w_lo * (1 - 1e-12))
    # full range where it converges, else [0, f_hi]
    full = k.sum(axis=1) + tail
    full_err = e.sum(axis=1) + tail_err
    low = np.where(below[..., None], k, 0.0).sum(axis=1)
    low_err = np.where(below[..., None], e, 0.0).sum(axis=1)
    use = np.isfinite(tail)
    integ = np.where(use, full, low)
    ierr = np.where(use, full_err, low_err)
    c = s2 / math.pi
    var, var_e = c * integ[:, 0], c * ierr[:, 0]
    vel, vel_e = c * integ[:, 2], c * ierr[:, 2]
    rms, vrms = np.sqrt(var), np.sqrt(vel)
    rel0, rel2 = var_e / var, vel_e / vel
    vals = {
        "rms": rms,
        "velocity_rms": vrms,
        "mean_distance": GAUSS_MEAN_ABS * rms,
        "mean_velocity": GAUSS_MEAN_ABS * vrms,
        "mean_frequency": vrms / (4 * math.sqrt(2) * rms),
    }
    errs = {
        "rms": 0.5 * rel0 * rms,
        "velocity_rms": 0.5 * rel2 * vrms,
        "mean_distance": 0.5 * rel0 * GAUSS_MEAN_ABS * rms,
        "mean_velocity": 0.5 * rel2 * GAUSS_MEAN_ABS * vrms,
        "mean_frequency": 0.5 * (rel0 + rel2) * vals["mean_frequency"],
    }
    # band moments in Hz: m_k = (σ²/π) ∫ (ω/2π)^k |H|² dω
    bk = np.where(in_band[..., None], k, 0.0).sum(axis=1)
    be = np.where(in_band[..., None], e, 0.0).sum(axis=1)
    scale = np.array([1.0, 1 / (2 * math.pi), 1 / (2 * math.pi) ** 2])
    m, me = c * bk * scale, c * be * scale
    rel = me / m
    cent = np.sqrt(m[:, 2] / m[:, 0])
    rho = np.clip(m[:, 1] ** 2 / (m[:, 0] * m[:, 2]), 0.0, 1.0)
    disp = np.sqrt(1.0 - rho)
    vals["centroidal_frequency"] = cent
    errs["centroidal_frequency"] = 0.5 * (rel[:, 0] + rel[:, 2]) * cent
    vals["frequency_dispersion"] = disp
    with np.errstate(divide="ignore", invalid="ignore"):
        errs["frequency_dispersion"] = np.where(
            disp > 0,
            rho * (2 * rel[:, 1] + rel[:, 0] + rel[:, 2]) / (2 * disp),
            np.sqrt(rho * (2 * rel[:, 1] + rel[:, 0] + rel[:, 2])),
        )
    for name, q in (("f50", 0.5), ("f95", 0.95)):
        wq, h2q, resid = quantile_in_band(tf, panels, in_band, q)
        vals[name] = wq / (2 * math.pi)
        tiny = np.finfo(float).tiny
        errs[name] = (be[:, 0] + resid) / np.maximum(h2q, tiny) / (2 * math.pi)
    return vals, errs
