"""Maps of stationary sway under noise over the exoskeleton gains of each panel.

For every panel (gain set, τ_b, τ_e) the assisted model (eq. 27) is driven by a
torque noise at the ankle; over a grid of (K_pe, K_de) on the window of the
panel's chart (the padded bounding box of the first-quadrant stable set, as
:func:`delaystab.study.charts.exoskeleton_panel`) the measures of
:mod:`delaystab.stochastic` are computed where the model is verified stable, NaN
elsewhere. The unassisted sway (reflex loop alone) is the reference of the
sway-reduction ratio. The panel's exact stable set (closed-form D-subdivision,
:func:`delaystab.geometry.regions.exoskeleton_region`) is stored for the figure,
and the grid point of least RMS sway is set beside the design's gains of fastest
decay (:func:`delaystab.design.optimum.optimal_gains`) in :func:`sway_rows`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from ..design.optimum import optimal_gains
from ..geometry.outline import padded_window, region_outline
from ..geometry.regions import exoskeleton_region
from ..model.models import BodyConstants, assisted_model
from ..spectrum.rightmost import rightmost
from ..stochastic.sway import STATUS, stationary_sway
from ..stochastic.transfer import OUTPUT_UNITS, output_polynomial
from ..store.provenance import provenance_attrs
from ..store.registry import attrs, axis_attrs

__all__ = [
    "SWAY_HEADER",
    "SwayStatsPanel",
    "SwayStatsSettings",
    "panel_maps",
    "panels_dataset",
    "sway_rows",
    "sway_stats_dataset",
]

#: Columns of ``tables/sway.csv`` (units of the theta output: rad; com and cop: m).
SWAY_HEADER = (
    "panel",
    "gains",
    "tau_b_s",
    "tau_e_s",
    "output",
    "unassisted_rms",
    "least_rms_Kpe_Nm_per_rad",
    "least_rms_Kde_Nms_per_rad",
    "least_rms",
    "least_rms_on_window_edge",
    "fastest_decay_Kpe_Nm_per_rad",
    "fastest_decay_Kde_Nms_per_rad",
    "fastest_decay_alpha_per_s",
    "rms_at_fastest_decay",
    "rms_at_fastest_over_least_rms",
    "alpha_at_least_rms_per_s",
)

#: Measures mapped over each panel's gains.
MAPPED = ("rms", "velocity_rms", "mean_distance", "mean_velocity")


@dataclass(frozen=True)
class SwayStatsPanel:
    """A panel: its name, gain set, reflex gains and delays (s)."""

    name: str
    gains: str
    pair: tuple[float, float]
    tau_b: float
    tau_e: float


@dataclass(frozen=True)
class SwayStatsSettings:
    """What every panel shares (the ``sway_stats`` keys, the model, the design).

    Attributes
    ----------
    constants : BodyConstants
    modes : int
        Galerkin order of the rightmost-root engine.
    resolution : int
        Points per gain axis.
    intensity, noise_tau : float
        :math:`\\sigma^2` (N²·m²·s) and the low-pass time constant (s, 0: white).
    output : str
        ``theta``, ``com`` or ``cop``.
    band : (float, float)
        Analysis band (Hz).
    design_rounds, design_starts : int
        Of the pattern searches of :func:`~delaystab.design.optimum.optimal_gains`.
    """

    constants: BodyConstants
    modes: int
    resolution: int
    intensity: float
    noise_tau: float
    output: str
    band: tuple[float, float]
    design_rounds: int
    design_starts: int


def _sway(dde, s: SwayStatsSettings):
    return stationary_sway(
        dde,
        noise_gain=1.0 / s.constants.inertia,
        output=output_polynomial(s.output, s.constants),
        noise_tau=s.noise_tau,
        intensity=s.intensity,
        band=s.band,
        modes=s.modes,
    )


def _panel(p: SwayStatsPanel, s: SwayStatsSettings) -> dict[str, Any]:
    c = s.constants
    region = exoskeleton_region(p.pair[0], p.pair[1], p.tau_b, p.tau_e, constants=c)

    def sway(Kpe=None, Kde=None):
        if Kpe is None:
            return _sway(assisted_model(*p.pair, p.tau_b, constants=c), s)
        return _sway(assisted_model(*p.pair, p.tau_b, Kpe, Kde, p.tau_e, c), s)

    def fastest(kpe, kde, start):
        return optimal_gains(
            p.pair[0],
            p.pair[1],
            p.tau_b,
            p.tau_e,
            constants=c,
            modes=s.modes,
            grid=s.resolution,
            rounds=s.design_rounds,
            starts=s.design_starts,
            start_map=(kpe, kde, start),
            region=region,
        )

    def alpha_at(Kpe, Kde):
        dde = assisted_model(*p.pair, p.tau_b, Kpe, Kde, p.tau_e, c)
        return float(rightmost(dde, s.modes).spectral_abscissa)

    return panel_maps(region, s.resolution, sway, fastest, alpha_at)


def panel_maps(
    region, resolution: int, sway, fastest, alpha_at, window=None
) -> dict[str, Any]:
    """The maps of one panel, for any model (the model enters by callables).

    Parameters
    ----------
    region : StableRegion
        The panel's exact first-quadrant stable set: the map's window is its
        padded bounding box, its outline is stored.
    resolution : int
        Points per gain axis.
    sway : callable
        ``sway(Kpe, Kde)``: the :class:`~delaystab.stochastic.sway.SwayResult`
        of the model at gain arrays (one batch); ``sway()`` of the unassisted
        model (plane gains 0).
    fastest : callable
        ``fastest(kpe, kde, alpha)``: the design's
        :class:`~delaystab.design.results.Optimum` from the start map
        (α of the map, 10⁶ where not stable), or None.
    alpha_at : callable
        ``alpha_at(Kpe, Kde)``: the spectral abscissa at one point (1/s).
    window : (float, float, float, float), optional
        (K_pe min, max, K_de min, max) of the map instead of the chart's window.
    """
    x0, x1, y0, y1 = padded_window(region.bbox) if window is None else window
    kpe = np.linspace(x0, x1, resolution)
    kde = np.linspace(y0, y1, resolution)
    X, Y = np.meshgrid(kpe, kde, indexing="ij")
    res = sway(X, Y)
    ref = sway()
    alpha = np.where(res.status == 1, np.inf, res.spectral_abscissa)
    out = {k: res.measures.values[k] for k in MAPPED}
    out.update(
        Kpe=kpe,
        Kde=kde,
        status=res.status,
        spectral_abscissa=res.spectral_abscissa,
        rms_error=res.measures.errors["rms"],
        unassisted_rms=float(ref.measures.values["rms"]),
        unassisted_mean_velocity=float(ref.measures.values["mean_velocity"]),
        unassisted_status=int(ref.status),
        band_limited=res.measures.band_limited,
        outline=region_outline(region),
    )
    out["least"] = _least_rms(sway, out["rms"], kpe, kde)
    least = out["least"]
    out["alpha_at_least_rms"] = (
        alpha_at(least[0], least[1]) if np.isfinite(least[2]) else math.nan
    )
    # the design: the gains of fastest decay, from this map as starting map
    best = None
    if np.any(np.isfinite(alpha)) and not region.empty:
        best = fastest(kpe, kde, np.where(np.isfinite(alpha), alpha, 1e6))
    if best is not None:
        at = sway(np.asarray(best.Kpe, float), np.asarray(best.Kde, float))
        out["fastest"] = (
            best.Kpe,
            best.Kde,
            best.spectral_abscissa,
            float(at.measures.values["rms"]),
        )
    else:
        out["fastest"] = (math.nan,) * 4
    return out


#: Zoom rounds and points per axis of the refinement of the least-RMS point.
ZOOM_ROUNDS, ZOOM_POINTS = 3, 11


def _least_rms(sway, rms, kpe, kde):
    """(K_pe, K_de, RMS, on the window's edge) of least RMS sway.

    From the map's minimum, :data:`ZOOM_ROUNDS` grids of :data:`ZOOM_POINTS`²
    points, each over ±1 cell of the previous one (clipped to the window), every
    grid one vectorized batch (``sway(Kpe, Kde)`` of :func:`panel_maps`). NaN
    where no point of the map is stable.
    """
    if not np.any(np.isfinite(rms)):
        return (math.nan, math.nan, math.nan, 0)
    a, b = np.unravel_index(int(np.nanargmin(rms)), rms.shape)
    x, y, best = float(kpe[a]), float(kde[b]), float(rms[a, b])
    dx, dy = kpe[1] - kpe[0], kde[1] - kde[0]
    lo, hi = (kpe[0], kde[0]), (kpe[-1], kde[-1])
    for _ in range(ZOOM_ROUNDS):
        xs = np.clip(np.linspace(x - dx, x + dx, ZOOM_POINTS), lo[0], hi[0])
        ys = np.clip(np.linspace(y - dy, y + dy, ZOOM_POINTS), lo[1], hi[1])
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        zoom = sway(X, Y).measures.values["rms"]
        if np.any(np.isfinite(zoom)) and np.nanmin(zoom) < best:
            i, j = np.unravel_index(int(np.nanargmin(zoom)), zoom.shape)
            x, y, best = float(X[i, j]), float(Y[i, j]), float(zoom[i, j])
        dx, dy = 2 * dx / (ZOOM_POINTS - 1), 2 * dy / (ZOOM_POINTS - 1)
    edge = int(x in (lo[0], hi[0]) or y in (lo[1], hi[1]))
    return (x, y, best, edge)


def _pad(curves: Sequence[np.ndarray]) -> np.ndarray:
    n = max([len(c) for c in curves] + [1])
    out = np.full((len(curves), n, 2), np.nan)
    for i, c in enumerate(curves):
        out[i, : len(c)] = c
    return out


def sway_stats_dataset(
    panels: Sequence[SwayStatsPanel],
    settings: SwayStatsSettings,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """``sway_stats.nc``: the maps of every panel.

    Dims ``panel``, ``i_Kpe``, ``i_Kde`` (each panel has its own window: the gains
    are the 2-d coordinates ``Kpe(panel, i_Kpe)``, ``Kde(panel, i_Kde)``) and
    ``boundary_point``. Variables: ``rms``, ``velocity_rms``, ``mean_distance``,
    ``mean_velocity``, ``rms_error``, ``spectral_abscissa``, ``status``,
    ``reduction_ratio`` (RMS over the unassisted RMS; NaN where either is
    undefined) over the maps; ``unassisted_rms``, ``unassisted_mean_velocity``,
    the least-RMS gains with ``alpha_at_least_rms`` (the spectral abscissa there)
    and the design's fastest-decay gains per panel; ``boundary_x``,
    ``boundary_y``: the exact outline of each panel's stable set.
    """
    return panels_dataset(
        panels, [_panel(p, settings) for p in panels], settings, config
    )


def panels_dataset(
    panels: Sequence[SwayStatsPanel],
    data: Sequence[Mapping[str, Any]],
    settings: SwayStatsSettings,
    config: Mapping[str, Any] | None = None,
    description: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """The dataset of :func:`sway_stats_dataset` from the panels' maps
    (:func:`panel_maps`); ``description`` (the model) overrides or adds
    attributes."""
    y_unit = OUTPUT_UNITS[settings.output][0]
    unit = {
        "rms": y_unit,
        "mean_distance": y_unit,
        "rms_error": y_unit,
        "unassisted_rms": y_unit,
        "velocity_rms": f"{y_unit} s-1",
        "mean_velocity": f"{y_unit} s-1",
        "unassisted_mean_velocity": f"{y_unit} s-1",
    }

    def stack(key):
        return np.stack([d[key] for d in data])

    maps = ("panel", "i_Kpe", "i_Kde")
    variables: dict[str, Any] = {}
    for k in (*MAPPED, "rms_error"):
        variables[k] = (maps, stack(k), attrs(k, units=unit[k]))
    variables["spectral_abscissa"] = (
        maps,
        stack("spectral_abscissa"),
        attrs("spectral_abscissa"),
    )
    flags = {
        "flag_values": np.arange(len(STATUS), dtype=np.int8),
        "flag_meanings": " ".join(STATUS),
    }
    variables["status"] = (
        maps,
        stack("status").astype(np.int8),
        attrs("status", **flags),
    )
    ref_rms = np.array([d["unassisted_rms"] for d in data])
    ref_vel = np.array([d["unassisted_mean_velocity"] for d in data])
    variables["reduction_ratio"] = (
        maps,
        stack("rms") / ref_rms[:, None, None],
        attrs("reduction_ratio"),
    )
    variables["unassisted_rms"] = (
        "panel",
        ref_rms,
        attrs("unassisted_rms", units=unit["unassisted_rms"]),
    )
    variables["unassisted_mean_velocity"] = (
        "panel",
        ref_vel,
        attrs("unassisted_mean_velocity", units=unit["unassisted_mean_velocity"]),
    )
    variables["unassisted_status"] = (
        "panel",
        np.array([d["unassisted_status"] for d in data], np.int8),
        attrs("status", **flags),
    )
    fastest = np.array([d["fastest"] for d in data], float).reshape(len(data), 4)
    for i, (k, name) in enumerate(
        (("Kpe", "fastest_decay_Kpe"), ("Kde", "fastest_decay_Kde"))
    ):
        variables[name] = (
            "panel",
            fastest[:, i],
            attrs(k, long_name=f"design: {attrs(k)['long_name']} of fastest decay"),
        )
    variables["fastest_decay_alpha"] = (
        "panel",
        fastest[:, 2],
        attrs(
            "spectral_abscissa",
            long_name="design: smallest spectral abscissa (fastest decay)",
        ),
    )
    variables["rms_at_fastest_decay"] = (
        "panel",
        fastest[:, 3],
        attrs("rms", units=y_unit, long_name="RMS sway at the gains of fastest decay"),
    )
    least = np.array([d["least"] for d in data], float).reshape(len(data), 4)
    for i, (k, name) in enumerate((("Kpe", "least_rms_Kpe"), ("Kde", "least_rms_Kde"))):
        variables[name] = (
            "panel",
            least[:, i],
            attrs(k, long_name=f"{attrs(k)['long_name']} of least RMS sway"),
        )
    variables["least_rms"] = (
        "panel",
        least[:, 2],
        attrs("rms", units=y_unit, long_name="least RMS sway over the panel's gains"),
    )
    variables["alpha_at_least_rms"] = (
        "panel",
        np.array([d["alpha_at_least_rms"] for d in data], float),
        attrs(
            "spectral_abscissa",
            long_name="spectral abscissa at the gains of least RMS sway",
        ),
    )
    variables["least_rms_on_edge"] = (
        "panel",
        least[:, 3].astype(np.int8),
        attrs("least_rms_on_edge"),
    )
    outline = _pad([d["outline"] for d in data])
    for k, axis in enumerate(("Kpe", "Kde")):
        variables[f"boundary_{'xy'[k]}"] = (
            ("panel", "boundary_point"),
            outline[..., k],
            axis_attrs("boundary", axis),
        )
    coords = {
        "panel": ("panel", [p.name for p in panels], attrs("panel")),
        "gains": ("panel", [p.gains for p in panels], attrs("gains")),
        "Kpb_bar": ("panel", [p.pair[0] for p in panels], attrs("Kpb_bar")),
        "Kdb_bar": ("panel", [p.pair[1] for p in panels], attrs("Kdb_bar")),
        "tau_b": ("panel", [p.tau_b for p in panels], attrs("tau_b")),
        "tau_e": ("panel", [p.tau_e for p in panels], attrs("tau_e")),
        "Kpe": (("panel", "i_Kpe"), stack("Kpe"), attrs("Kpe")),
        "Kde": (("panel", "i_Kde"), stack("Kde"), attrs("Kde")),
    }
    limited = data[0]["band_limited"] if data else ()
    s = settings
    return xr.Dataset(
        variables,
        coords=coords,
        attrs={
            "title": "Stationary sway under torque noise over the exoskeleton gains",
            "model": "assisted (Sharafi & Uchida 2023, eq. 27) + torque noise n/J",
            "output": s.output,
            "noise_intensity": s.intensity,
            "noise_intensity_units": "N2 m2 s",
            "noise_tau": s.noise_tau,
            "band_hz": list(s.band),
            "band_limited": " ".join(limited) or "none",
            "band_limited_note": (
                f"{', '.join(limited)} integrated over [0, {s.band[1]:g}] Hz: the "
                "integral over all frequencies diverges"
            )
            if limited
            else "every measure over all frequencies",
            "resolution": s.resolution,
            "Conventions": "CF-1.10",
            **dict(description or {}),
            **provenance_attrs(modes=s.modes, config=config, what="sway_stats"),
        },
    )


def sway_rows(ds: xr.Dataset) -> list[list[Any]]:
    """One row of ``tables/sway.csv`` per panel (:data:`SWAY_HEADER`).

    The least RMS sway is the refined minimum of the map (:func:`_least_rms`); on
    the window's edge it may continue outside (flagged). α there is the
    dataset's ``alpha_at_least_rms`` (recomputed with the rightmost-root engine
    of eq. 27 for a dataset without it).
    """
    rows = []
    modes = int(ds.attrs["galerkin_modes"])
    for i, name in enumerate(ds.panel.values):
        fast = [float(ds[k].values[i]) for k in (
            "fastest_decay_Kpe", "fastest_decay_Kde", "fastest_decay_alpha",
            "rms_at_fastest_decay")]  # fmt: skip
        least = [float(ds[k].values[i]) for k in ("least_rms_Kpe", "least_rms_Kde",
                                                   "least_rms")]  # fmt: skip
        edge = int(ds.least_rms_on_edge.values[i])
        alpha = math.nan
        if "alpha_at_least_rms" in ds:
            alpha = float(ds.alpha_at_least_rms.values[i])
        elif np.isfinite(least[2]):
            dde = assisted_model(
                float(ds.Kpb_bar[i]), float(ds.Kdb_bar[i]), float(ds.tau_b[i]),
                least[0], least[1], float(ds.tau_e[i]),
            )  # fmt: skip
            alpha = float(rightmost(dde, modes).spectral_abscissa)
        ratio = fast[3] / least[2] if np.isfinite(least[2]) else math.nan
        rows.append(
            [
                str(name),
                str(ds.gains.values[i]),
                float(ds.tau_b.values[i]),
                float(ds.tau_e.values[i]),
                str(ds.attrs["output"]),
                float(ds.unassisted_rms.values[i]),
                *least,
                edge,
                *fast,
                ratio,
                alpha,
            ]
        )
    return rows
