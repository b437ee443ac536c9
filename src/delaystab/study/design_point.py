"""The design of one area-map combination: its optimum and margins there.

:func:`combination_design` is what an area-map job computes per combination, from
the margin map it already has; :mod:`.design` stacks the results of every chunk.
Kept apart from :mod:`.design` so that an area-map job imports no file format.
"""

from __future__ import annotations

import numpy as np

from ..design.margins import margins, margins_system
from ..design.optimum import optimal_gains, optimal_gains_system
from ..design.results import Margins, Optimum
from ..model.models import BodyConstants
from ..model.system import DelaySystem
from ..spectrum.system import DEFAULT_NODES
from ..store.chunks import DesignRecord
from .settings import DesignSettings

__all__ = ["DesignSettings", "combination_design", "combination_design_system"]


def _nan(v: float | None) -> float:
    return float("nan") if v is None else float(v)


def combination_design(
    Kpb_bar: float,
    Kdb_bar: float,
    tau_b: float,
    tau_e: float,
    margin_map: tuple[np.ndarray, np.ndarray, np.ndarray],
    *,
    settings: DesignSettings,
    constants: BodyConstants,
    modes: int,
) -> DesignRecord:
    """The design outputs of one combination (:class:`~delaystab.store.chunks.
    DesignRecord`).

    ``margin_map`` is the area map's (K_pe axis, K_de axis, verified α); points
    outside the first quadrant are ignored. Margins are NaN where the optimum is
    not stable (no stabilizing first-quadrant gains).
    """
    kpe, kde, alpha = margin_map
    inside = (np.asarray(kpe)[:, None] >= 0) & (np.asarray(kde)[None, :] >= 0)
    o = optimal_gains(
        Kpb_bar,
        Kdb_bar,
        tau_b,
        tau_e,
        window="first-quadrant",
        constants=constants,
        modes=modes,
        grid=len(kpe),
        rounds=settings.rounds,
        starts=settings.starts,
        start_map=(kpe, kde, np.where(inside, alpha, np.inf)),
    )
    m = None
    if o.stable:
        m = margins(
            Kpb_bar,
            Kdb_bar,
            tau_b,
            tau_e,
            o.Kpe,
            o.Kde,
            tau_max=settings.tau_max,
            gain_max=settings.gain_max,
            constants=constants,
        )
    return _record(o, m)


def combination_design_system(
    system: DelaySystem,
    start_map: tuple[np.ndarray, np.ndarray, np.ndarray],
    *,
    settings: DesignSettings,
    nodes: int = DEFAULT_NODES,
) -> DesignRecord:
    """:func:`combination_design` of one vector system with a PD gain plane (its
    plane delay is τ_e): :func:`~delaystab.design.optimum.optimal_gains_system`
    from the map ``start_map`` = (K_pe axis, K_de axis, verified α) and, where
    the optimum is stable, :func:`~delaystab.design.margins.margins_system`
    there. The same record; a τ_b margin that is not defined (several non-plane
    delays) is NaN, like the margins of an unstable optimum."""
    kpe, kde, alpha = start_map
    inside = (np.asarray(kpe)[:, None] >= 0) & (np.asarray(kde)[None, :] >= 0)
    o = optimal_gains_system(
        system,
        window="first-quadrant",
        grid=len(kpe),
        rounds=settings.rounds,
        starts=settings.starts,
        start_map=(kpe, kde, np.where(inside, alpha, np.inf)),
        nodes=nodes,
    )
    m = None
    if o.stable:
        m = margins_system(
            system, o.Kpe, o.Kde, tau_max=settings.tau_max, gain_max=settings.gain_max
        )
    return _record(o, m)


def _record(o: Optimum, m: Margins | None) -> DesignRecord:
    """The record of an optimum and its margins (NaN where ``m`` is ``None``)."""
    names = ("tau_e", "tau_b", "gain")
    ends = {f"{n}_{e}": float("nan") for n in names for e in ("lower", "upper")}
    if m is not None:
        for n in names:
            iv = getattr(m, n)
            ends[f"{n}_lower"], ends[f"{n}_upper"] = _nan(iv.lower), _nan(iv.upper)
    return DesignRecord(
        Kpe_opt=o.Kpe,
        Kde_opt=o.Kde,
        alpha_opt=o.spectral_abscissa,
        kind=o.kind,
        verified=np.int8(o.verified),
        verified_margin=_nan(o.verification.margin),
        equations_residual=o.equations_residual,
        **ends,
    )
