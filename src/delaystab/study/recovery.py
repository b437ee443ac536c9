"""Recovery-basin maps over the exoskeleton gains of a Fig. 5 panel, in chunks.

The map of a panel (gain set, τ_b, τ_e) is a ``resolution`` × ``resolution`` grid
over the window of the panel's stability chart (the first-quadrant stable set of
eq. 27, padded as in Figs. 4–5), times the configured torque limits. Its points
are flattened in (torque limit, K_pe, K_de) order and cut into chunks of
``chunk_size``; :func:`recovery_chunk` computes one chunk (basins of
:func:`delaystab.timedomain.recovery_basin`, the linear verdict of every point,
and a step-halving check of a sample), :func:`aggregate_recovery` assembles the
chunks into ``recovery.nc`` (dims ``gains``, ``torque_limit``, ``Kpe``, ``Kde``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from ..geometry.outline import padded_window
from ..geometry.regions import exoskeleton_region
from ..model.models import BodyConstants, assisted_model
from ..spectrum.rightmost import missed_roots, rightmost
from ..store.provenance import provenance_attrs
from ..store.registry import attrs
from ..timedomain.basin import BASIN_STATUS, DECIDED, recovery_basin
from ..timedomain.model import Gains, NonlinearModel
from ..timedomain.recovery import RECOVERS, UNDECIDED, Criteria, classify
from ..timedomain.simulate import simulate
from .sway import OUTCOME_FLAGS, ModelOptions

__all__ = [
    "RECOVERY_HEADER",
    "BasinSettings",
    "aggregate_recovery",
    "basin_axes",
    "chunk_range",
    "recovery_chunk",
    "recovery_rows",
]

#: Variables of a chunk file (dim ``point``) and of ``recovery.nc``.
FIELDS = (
    "basin",
    "basin_lower",
    "basin_status",
    "outcome_at_fall_angle",
    "outcome_at_lean",
    "cycle_amplitude",
    "cycle_period",
)
STATUS_FLAGS = {
    "flag_values": np.arange(len(BASIN_STATUS), dtype=np.int8),
    "flag_meanings": " ".join(s.replace("-", "_") for s in BASIN_STATUS),
}


@dataclass(frozen=True)
class BasinSettings:
    """How the basins are searched (``nonlinear.basin`` and the shared keys)."""

    scan_points: int
    tol: float
    refine: int
    reference_lean: float
    max_step: float
    step_check_points: int


def basin_axes(
    pair: Sequence[float],
    tau_b: float,
    tau_e: float,
    resolution: int,
    constants: BodyConstants,
) -> tuple[np.ndarray, np.ndarray]:
    """K_pe and K_de axes of a panel's map: the chart window of Figs. 4–5."""
    region = exoskeleton_region(pair[0], pair[1], tau_b, tau_e, constants=constants)
    x0, x1, y0, y1 = padded_window(region.bbox)
    return np.linspace(x0, x1, resolution), np.linspace(y0, y1, resolution)


def chunk_range(k: int, chunk_size: int, total: int) -> tuple[int, int]:
    """Flat point indices [start, stop) of chunk ``k``."""
    return k * chunk_size, min((k + 1) * chunk_size, total)


def _points(pair, tau_b, tau_e, resolution, limits, constants, start, stop):
    kpe, kde = basin_axes(pair, tau_b, tau_e, resolution, constants)
    lim = np.asarray(limits, float)
    L, X, Y = np.meshgrid(lim, kpe, kde, indexing="ij")
    sl = slice(start, stop)
    return L.ravel()[sl], X.ravel()[sl], Y.ravel()[sl]


def linear_abscissa(pair, tau_b, tau_e, kpe, kde, constants, modes) -> np.ndarray:
    """Spectral abscissa of eq. 27 at every point (NaN where not verified).

    A point whose rightmost Galerkin eigenvalue was spurious is kept only if the
    argument-principle count confirms the reported root as the rightmost.
    """
    dde = assisted_model(pair[0], pair[1], tau_b, kpe, kde, tau_e, constants)
    res = rightmost(dde, modes)
    missed = missed_roots(dde, res)
    return np.where(missed == 0, res.spectral_abscissa, np.nan)


def recovery_chunk(
    gains: str,
    pair: Sequence[float],
    tau_b: float,
    tau_e: float,
    *,
    chunk: int,
    start: int,
    stop: int,
    resolution: int,
    torque_limits: Sequence[float],
    constants: BodyConstants,
    options: ModelOptions,
    criteria: Criteria,
    settings: BasinSettings,
    modes: int,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """Basins of the points [start, stop) of a panel's map (dim ``point``)."""
    lim, kpe, kde = _points(
        pair, tau_b, tau_e, resolution, torque_limits, constants, start, stop
    )
    model = NonlinearModel(
        tau_b, tau_e, options.velocity_model, options.gravity, constants=constants
    )
    g = Gains(pair[0], pair[1], kpe, kde, lim)
    s = settings
    r = recovery_basin(
        model,
        g,
        criteria,
        scan_points=s.scan_points,
        tol=s.tol,
        refine=s.refine,
        max_step=s.max_step,
        extra_leans=(s.reference_lean,),
    )
    values = {
        "basin": r.basin,
        "basin_lower": r.basin_lower,
        "basin_status": r.status,
        "outcome_at_fall_angle": r.outcome_at(criteria.theta_fall),
        "outcome_at_lean": r.outcome_at(s.reference_lean),
        "cycle_amplitude": r.cycle.amplitude,
        "cycle_period": r.cycle.period,
    }
    checked, changed = step_check(model, g, r, criteria, s)
    alpha = linear_abscissa(pair, tau_b, tau_e, kpe, kde, constants, modes)
    data = {name: ("point", values[name], _attrs(name)) for name in FIELDS}
    data["spectral_abscissa"] = ("point", alpha, attrs("spectral_abscissa"))
    return xr.Dataset(
        data,
        coords={
            "point": ("point", np.arange(start, stop), attrs("point")),
            "torque_limit": ("point", lim, attrs("torque_limit")),
            "Kpe": ("point", kpe, attrs("Kpe")),
            "Kde": ("point", kde, attrs("Kde")),
        },
        attrs={
            "gains": gains,
            "chunk": int(chunk),
            "step": r.step,
            "step_check_points": checked,
            "step_check_changed": changed,
            **provenance_attrs(modes=modes, config=config, what=f"recovery {gains}"),
        },
    )


def _attrs(name: str) -> dict[str, Any]:
    if name.startswith("outcome"):
        return attrs(name, **OUTCOME_FLAGS)
    if name == "basin_status":
        return attrs(name, **STATUS_FLAGS)
    return attrs(name)


def step_check(model, gains: Gains, r, criteria: Criteria, s: BasinSettings):
    """Recheck a sample of decided basins with half the step.

    At up to ``step_check_points`` points with a bracketed basin [lo, hi]
    (hi - lo <= tol), the leans one ``tol`` outside it are simulated again with
    step h/2: lo - tol must still recover and hi + tol must still not, i.e. the
    basin moves by less than ``tol`` beyond its bracket. (The bracket's own ends
    may swap outcomes when the boundary moves by much less than ``tol``.) Returns
    (points checked, points where the basin moved more).
    """
    flat = gains.ravel()
    lo, hi = r.basin_lower.ravel(), r.basin_upper.ravel()
    inside = np.flatnonzero(
        (r.status.ravel() == DECIDED)
        & (lo > s.tol)
        & (hi + s.tol <= criteria.theta_fall)
    )
    if not inside.size or s.step_check_points == 0:
        return 0, 0
    n = min(s.step_check_points, inside.size)
    pick = inside[np.linspace(0, inside.size - 1, n).astype(int)]
    leans = np.stack([lo[pick] - s.tol, hi[pick] + s.tol], axis=1)
    sim = simulate(
        model,
        flat[pick, None],
        leans,
        t_end=criteria.horizon,
        max_step=0.5 * r.step,
        theta_fall=criteria.stop_angle,
        window=criteria.window,
    )
    out = classify(sim, leans, criteria)
    ok = (out[:, 0] == RECOVERS) & ~np.isin(out[:, 1], (RECOVERS, UNDECIDED))
    return int(pick.size), int(np.sum(~ok))


#: Header of ``results/tables/recovery.csv``.
RECOVERY_HEADER = (
    "gains",
    "tau_b_s",
    "tau_e_s",
    "torque_limit_Nm",
    "points",
    "linearly_stable",
    "stable_recover_at_lean",
    "unstable_recover_at_lean",
    "reference_lean_rad",
    "median_basin_stable_rad",
    "full_basin_stable",
    "undecided",
    "non_monotone",
    "limit_cycles",
    "max_cycle_amplitude_rad",
)


def aggregate_recovery(
    chunks: Mapping[str, Sequence[str]],
    panels: Sequence[tuple[str, Sequence[float], float, float]],
    *,
    torque_limits: Sequence[float],
    resolution: int,
    constants: BodyConstants,
    attributes: Mapping[str, Any],
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """``recovery.nc`` from the chunk files of every panel.

    ``panels`` is (gains, pair, τ_b, τ_e) per panel; dims ``gains``,
    ``torque_limit``, ``Kpe``, ``Kde`` (index dims: each panel has its own
    window, in the auxiliary coordinates ``Kpe_grid``/``Kde_grid`` over
    (``gains``, ``Kpe``/``Kde``)).
    """
    nl, n = len(torque_limits), resolution
    shape = (len(panels), nl, n, n)
    out = {name: np.full(shape, np.nan) for name in FIELDS}
    alpha = np.full((len(panels), n, n), np.nan)
    axes, steps, checked, changed = [], [], 0, 0
    for g, (gains, pair, tb, te) in enumerate(panels):
        axes.append(basin_axes(pair, tb, te, n, constants))
        for path in chunks[gains]:
            with xr.open_dataset(path, engine="h5netcdf") as ds:
                idx = ds.point.values
                for name in FIELDS:
                    out[name][g].reshape(-1)[idx] = ds[name].values
                a = alpha[g].reshape(-1)
                a[idx % (n * n)] = ds.spectral_abscissa.values
                steps.append(float(ds.attrs["step"]))
                checked += int(ds.attrs["step_check_points"])
                changed += int(ds.attrs["step_check_changed"])
    return _recovery_dataset(
        out, alpha, panels, axes, torque_limits, attributes, checked, changed, config
    )


def _recovery_dataset(
    out, alpha, panels, axes, limits, attributes, checked, changed, config
) -> xr.Dataset:
    dims = ("gains", "torque_limit", "Kpe", "Kde")
    data = {}
    for name in FIELDS:
        v = out[name]
        if name.startswith("outcome") or name == "basin_status":
            v = np.where(np.isnan(v), -1, v).astype(np.int8)
        data[name] = (dims, v, _attrs(name))
    data["spectral_abscissa"] = (
        ("gains", "Kpe", "Kde"),
        alpha,
        attrs("spectral_abscissa", comment="eq. 27; NaN where not verified"),
    )
    names = [p[0] for p in panels]
    return xr.Dataset(
        data,
        coords={
            "gains": ("gains", names, attrs("gains")),
            "torque_limit": (
                "torque_limit",
                np.asarray(limits, float),
                attrs("torque_limit"),
            ),
            "Kpe_grid": (
                ("gains", "Kpe"),
                np.stack([a[0] for a in axes]),
                attrs("Kpe_grid"),
            ),
            "Kde_grid": (
                ("gains", "Kde"),
                np.stack([a[1] for a in axes]),
                attrs("Kde_grid"),
            ),
            "Kpb_bar": ("gains", [p[1][0] for p in panels], attrs("Kpb_bar")),
            "Kdb_bar": ("gains", [p[1][1] for p in panels], attrs("Kdb_bar")),
            "tau_b": ("gains", [p[2] for p in panels], attrs("tau_b")),
            "tau_e": ("gains", [p[3] for p in panels], attrs("tau_e")),
        },
        attrs={
            "title": "Recovery basins of the nonlinear balance model over the "
            "exoskeleton gains of the Fig. 5 panels",
            "Conventions": "CF-1.10",
            **attributes,
            "step_check_points": checked,
            "step_check_changed": changed,
            **provenance_attrs(config=config, what="aggregate_recovery"),
        },
    )


def recovery_rows(ds: xr.Dataset) -> list[list[Any]]:
    """One row of :data:`RECOVERY_HEADER` per (panel, torque limit)."""
    lean = float(ds.attrs["reference_lean"])
    fall = float(ds.attrs["theta_fall"])
    rows = []
    for g, gains in enumerate(ds.gains.values):
        a = ds.spectral_abscissa.values[g]
        stable, unstable = a < 0, a > 0
        for j, lim in enumerate(ds.torque_limit.values):
            basin = ds.basin.values[g, j]
            rec = ds.outcome_at_lean.values[g, j] == RECOVERS
            status = ds.basin_status.values[g, j]
            amp = ds.cycle_amplitude.values[g, j]
            rows.append(
                [
                    str(gains),
                    float(ds.tau_b.values[g]),
                    float(ds.tau_e.values[g]),
                    "none" if math.isinf(lim) else float(lim),
                    int(a.size),
                    int(stable.sum()),
                    int((rec & stable).sum()),
                    int((rec & unstable).sum()),
                    lean,
                    _median(basin[stable]),
                    int((basin[stable] >= fall).sum()),
                    int((status == 2).sum()),
                    int((status == 1).sum()),
                    int(np.isfinite(amp).sum()),
                    float(np.nanmax(amp)) if np.isfinite(amp).any() else "",
                ]
            )
    return rows


def _median(x: np.ndarray):
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else ""
