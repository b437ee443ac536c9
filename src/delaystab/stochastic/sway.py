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
does). A vector :class:`~delaystab.model.system.DelaySystem` goes through the same
rule with its own engine (:func:`delaystab.spectrum.system.rightmost_system`), the
argument-principle count on :math:`\\det\\Delta` and the relative residual
(:func:`delaystab.spectrum.system.relative_residual`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE
from ..model.system import DelaySystem
from ..spectrum.galerkin import DEFAULT_MODES
from ..spectrum.rightmost import rightmost, verify
from ..spectrum.rootcount import count_roots_right_of
from ..spectrum.system import count_roots_right_of as count_system
from ..spectrum.system import relative_residual, rightmost_system, verify_system
from .measures import MEASURES, SwayMeasures, band_limited, check_band, sway_measures
from .transfer import ScalarTransfer, SystemTransfer

__all__ = [
    "POLES",
    "STATUS",
    "SwayResult",
    "stationary_sway",
    "stationary_sway_system",
]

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
    dde: LinearDDE | DelaySystem,
    *,
    noise_gain: float | None = None,
    output: tuple[float, float, float] = (1.0, 0.0, 0.0),
    noise_tau: float = 0.0,
    intensity: float = 1.0,
    band=(0.15, 5.0),
    modes: int = DEFAULT_MODES,
    method: str = "fast",
    full_check: bool = False,
    noise_b=None,
    output_c=None,
) -> SwayResult:
    """The sway measures of every verified-stable model of a batch.

    Parameters
    ----------
    dde : LinearDDE or DelaySystem
        A batch of retarded scalar equations, or of retarded vector systems
        (:func:`stationary_sway_system`).
    noise_gain, output, noise_tau
        As :class:`~delaystab.stochastic.transfer.ScalarTransfer` (``noise_gain``
        for a scalar equation only).
    intensity, band
        As :func:`~delaystab.stochastic.measures.sway_measures`.
    modes, method
        Of the rightmost-root engine (``modes``: collocation nodes N of a vector
        system; ``method`` only for a scalar equation).
    full_check : bool
        Verify with :func:`~delaystab.spectrum.rightmost.verify` (vector:
        :func:`~delaystab.spectrum.system.verify_system`; slower).
    noise_b, output_c : array_like, (n,)
        :math:`b_n` and :math:`c_y` of a vector system
        (:class:`~delaystab.stochastic.transfer.SystemTransfer`).
    """
    f_band = check_band(band)
    if not (np.isfinite(intensity) and intensity > 0):
        raise ValueError(f"noise intensity must be > 0 and finite, got {intensity!r}")
    if isinstance(dde, DelaySystem):
        if noise_b is None or output_c is None:
            raise ValueError("noise_b, output_c: a vector system needs both")
        if dde.is_neutral:
            raise ValueError(
                "model: the sway quadrature needs a retarded system (no neutral "
                "term B); a neutral one has no decaying spectrum"
            )
        res = rightmost_system(dde, modes, k=POLES)
        whole = SystemTransfer(dde, noise_b, output_c, res.roots, output, noise_tau)
        status = _status(
            dde,
            res,
            relative_residual(dde, np.nan_to_num(res.root)),
            (lambda: verify_system(dde, res).verified) if full_check else None,
            lambda sub: count_system(sub, 0.0),
        )
    else:
        if noise_gain is None:
            raise ValueError("noise_gain: a scalar equation needs it")
        res = rightmost(dde, modes, k=POLES, method=method)
        whole = ScalarTransfer(dde, res.roots, noise_gain, output, noise_tau)
        status = _status(
            dde,
            res,
            np.asarray(res.residual),
            (lambda: verify(dde, res).verified) if full_check else None,
            lambda sub: count_roots_right_of(sub, 0.0),
        )
    values = {m: np.full(dde.shape, np.nan) for m in MEASURES}
    errors = {m: np.full(dde.shape, np.nan) for m in MEASURES}
    ok = status == 0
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


def stationary_sway_system(
    system: DelaySystem, noise_b, output_c, **options
) -> SwayResult:
    """:func:`stationary_sway` of a batch of vector systems.

    The output :math:`y = c_y^\\mathsf{T}x` (``output_c``) driven through
    :math:`E x' = \\dots + b_n n(t)` (``noise_b``); ``options`` as
    :func:`stationary_sway`.
    """
    return stationary_sway(system, noise_b=noise_b, output_c=output_c, **options)


def _status(model, res, residual, full, count) -> np.ndarray:
    """The status of every point (:data:`STATUS`), one rule for every model.

    ``full`` (or None) gives the verification flags of the full check; ``count``
    counts the roots right of the axis of a sub-batch. Without the full check,
    stable needs the count (no root right of the axis); unstable is proved by the
    exact root the engine found there (``residual`` < :data:`RESIDUAL`, Re λ > 0)
    or by a positive count.
    """
    engine_stable = np.asarray(res.stable)
    if full is not None:
        verified = np.asarray(full())
        status = np.where(verified, np.where(engine_stable, 0, 1), 2)
    else:
        status = np.full(model.shape, 2, np.int8)
        found = (
            ~engine_stable
            & (np.asarray(res.root.real) > 0)
            & np.isfinite(residual)
            & (np.asarray(residual) < RESIDUAL)
        )
        status[found] = 1
        check = engine_stable & ~found
        if np.any(check):
            sub = model[check] if model.shape else model
            n = np.asarray(count(sub))
            status[check] = np.where(n == 0, 0, np.where(n > 0, 1, 2))
    return np.asarray(status, np.int8).reshape(model.shape)
