"""The stability gate: sway measures where a model is verified stable, else NaN.

An unstable model has no stationary sway. Every point of a batch gets the
project's rightmost root (:func:`delaystab.spectrum.rightmost.rightmost`) and an
independent count of the roots right of the imaginary axis by the argument
principle (:func:`delaystab.spectrum.rootcount.count_roots_right_of`) where the
engine says stable; the measures are computed only where both say stable (status
``stable``). The status is ``unstable`` where the engine found an exact root right
of the axis (residual :math:`|\\Delta| <` :data:`RESIDUAL`: a proof) or the count
finds one; anywhere else (the count is undetermined) ``unverified``.
``full_check`` replaces the count by :func:`delaystab.spectrum.rightmost.verify`
(it also counts the roots right of the reported one, as the ``rightmost`` command
does).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE
from ..spectrum.galerkin import DEFAULT_MODES
from ..spectrum.rightmost import rightmost, verify
from ..spectrum.rootcount import count_roots_right_of
from .measures import MEASURES, SwayMeasures, band_limited, check_band, sway_measures
from .transfer import ScalarTransfer

__all__ = ["POLES", "STATUS", "SwayResult", "stationary_sway"]

#: Status codes of a point (index = code).
STATUS = ("stable", "unstable", "unverified")
#: How many rightmost roots place the quadrature nodes.
POLES = 3
#: |Δ(λ)| below which a polished root right of the axis proves instability.
RESIDUAL = 1e-6


@dataclass(frozen=True, eq=False)
class SwayResult:
    """Measures over a batch with the stability status of every point.

    Attributes
    ----------
    measures : SwayMeasures
        Values and error estimates; NaN where the status is not ``stable``.
    status : int8 ndarray
        Index into :data:`STATUS`.
    spectral_abscissa : float ndarray
        Re of the rightmost root (1/s).
    """

    measures: SwayMeasures
    status: np.ndarray
    spectral_abscissa: np.ndarray


def stationary_sway(
    dde: LinearDDE,
    *,
    noise_gain: float,
    output: tuple[float, float, float] = (1.0, 0.0, 0.0),
    noise_tau: float = 0.0,
    intensity: float = 1.0,
    band=(0.15, 5.0),
    modes: int = DEFAULT_MODES,
    method: str = "fast",
    full_check: bool = False,
) -> SwayResult:
    """The sway measures of every verified-stable equation of ``dde``.

    Parameters
    ----------
    dde : LinearDDE
        A batch of retarded scalar equations.
    noise_gain, output, noise_tau
        As :class:`~delaystab.stochastic.transfer.ScalarTransfer`.
    intensity, band
        As :func:`~delaystab.stochastic.measures.sway_measures`.
    modes, method
        Of the rightmost-root engine.
    full_check : bool
        Verify with :func:`~delaystab.spectrum.rightmost.verify` (slower).
    """
    res = rightmost(dde, modes, k=POLES, method=method)
    engine_stable = np.asarray(res.stable)
    if full_check:
        check = verify(dde, res)
        verified = np.asarray(check.verified)
        status = np.where(verified, np.where(engine_stable, 0, 1), 2)
    else:
        # stable needs the count (no root right of the axis); unstable is proved
        # by the exact root the engine found there (|Δ| small, Re λ > 0)
        status = np.full(dde.shape, 2, np.int8)
        found = (
            ~engine_stable
            & (np.asarray(res.root.real) > 0)
            & np.isfinite(res.residual)
            & (np.asarray(res.residual) < RESIDUAL)
        )
        status[found] = 1
        check = engine_stable & ~found
        if np.any(check):
            sub = dde[check] if dde.shape else dde
            count = np.asarray(count_roots_right_of(sub, 0.0))
            status[check] = np.where(count == 0, 0, np.where(count > 0, 1, 2))
    status = np.asarray(status, np.int8).reshape(dde.shape)
    values = {m: np.full(dde.shape, np.nan) for m in MEASURES}
    errors = {m: np.full(dde.shape, np.nan) for m in MEASURES}
    ok = status == 0
    f_band = check_band(band)
    if not (np.isfinite(intensity) and intensity > 0):
        raise ValueError(f"noise intensity must be > 0 and finite, got {intensity!r}")
    whole = ScalarTransfer(dde, res.roots, noise_gain, output, noise_tau)
    limited = band_limited(whole.decay)
    if np.any(ok):
        flat = np.flatnonzero(ok.ravel())
        tf = whole.subset(flat)
        m = sway_measures(tf, intensity=intensity, band=band)
        for name in MEASURES:
            values[name].reshape(-1)[flat] = m.values[name]
            errors[name].reshape(-1)[flat] = m.errors[name]
    return SwayResult(
        SwayMeasures(values, errors, f_band, limited),
        status,
        np.asarray(res.spectral_abscissa),
    )
