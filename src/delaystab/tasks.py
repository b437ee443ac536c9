"""One function per workflow rule: what the thin scripts in ``scripts/`` call.

Each takes the rule's ``params.spec`` (plain dicts and lists from the config) and
its output paths, computes through the package, and writes every output
atomically (a killed job leaves no half-written file).
"""

from __future__ import annotations

import csv
import io
import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .charts import root_variables, write_netcdf
from .models import BodyConstants
from .provenance import atomic_path, provenance_attrs

__all__ = [
    "run_aggregate",
    "run_area_map_chunk",
    "run_chart",
    "run_convergence",
    "run_table1",
    "run_table_tau_e_max",
    "run_tau_e_max",
]

log = logging.getLogger("delaystab")


def _constants(spec: Mapping[str, Any]) -> BodyConstants:
    return BodyConstants(**{k: float(v) for k, v in spec.get("constants", {}).items()})


def write_csv(path, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    """Write a CSV table atomically."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(buf.getvalue())


# --------------------------------------------------------------- area map
def run_area_map_chunk(spec: Mapping[str, Any], out, *, threads: int = 1) -> None:
    """Rule ``area_map_chunk``: compute one chunk and write its HDF5 file."""
    from .study import chunk_attrs, compute_chunk, write_chunk

    t0 = time.perf_counter()
    combos = [tuple(c) for c in spec["combos"]]
    log.info(
        "gain set %s %s, chunk %s: %d combinations, N = %d, %d x %d maps, %d threads",
        spec["gains"],
        spec["pair"],
        spec["chunk"],
        len(combos),
        spec["modes"],
        spec["resolution"],
        spec["resolution"],
        threads,
    )
    results = compute_chunk(
        spec["pair"][0],
        spec["pair"][1],
        combos,
        threads=threads,
        modes=int(spec["modes"]),
        resolution=int(spec["resolution"]),
        window=spec["window"],
        constants=_constants(spec),
        health_modes_offset=int(spec["health_modes_offset"]),
    )
    for r in results:
        log.info(
            "tau_b=%.5f tau_e=%.5f area=%.6g (grid %.6g) residual=%.1e "
            "N-vs-N+k=%.1e flagged=%d",
            r.tau_b,
            r.tau_e,
            r.area,
            r.area_grid,
            r.max_residual,
            r.mode_disagreement,
            r.flagged_points,
        )
    attrs = chunk_attrs(
        spec["gains"],
        spec["pair"],
        spec["chunk"],
        modes=int(spec["modes"]),
        resolution=int(spec["resolution"]),
        window=spec["window"],
        config=dict(spec),
    )
    write_chunk(out, results, attrs)
    log.info("wrote %s in %.1f s", out, time.perf_counter() - t0)


def run_aggregate(
    spec: Mapping[str, Any],
    chunks: Mapping[str, Sequence[str]],
    out_nc,
    out_csv,
    out_health=None,
) -> xr.Dataset:
    """Rule ``aggregate_areas``: ``areas.nc``, the areas table, the health table.

    Combinations whose numbers exceed a health tolerance are logged and printed as
    warnings, flagged in the ``health`` variable, and listed in ``out_health``.
    """
    from .study import HealthTolerances, aggregate

    tol = HealthTolerances(**{k: float(v) for k, v in spec.get("health", {}).items()})
    ds = aggregate(
        chunks,
        spec["gains"],
        np.asarray(spec["tau_b"]),
        np.asarray(spec["tau_e"]),
        tolerances=tol,
        resolution=int(spec["resolution"]),
        config=spec.get("config"),
        modes=int(spec["modes"]),
    )
    bad = np.argwhere(ds.health.values != 0)
    for g, i, j in bad:
        msg = (
            f"WARNING numerical health: gains={ds.gains.values[g]} "
            f"tau_b={ds.tau_b.values[i]:.6g} tau_e={ds.tau_e.values[j]:.6g} exceeds "
            f"tolerances (mask {int(ds.health.values[g, i, j])}: "
            f"{ds.health.attrs['flag_meanings']})"
        )
        log.warning(msg)
        print(msg, flush=True)
    if bad.size:
        print(
            f"WARNING: {len(bad)} combination(s) exceed numerical-health tolerances;"
            f" see the 'health' variable of {out_nc}",
            flush=True,
        )
    write_netcdf(ds, out_nc)
    rows = []
    for g, name in enumerate(ds.gains.values):
        for i, tb in enumerate(ds.tau_b.values):
            for j, te in enumerate(ds.tau_e.values):
                rows.append(
                    [
                        name,
                        float(ds.Kpb[g]),
                        float(ds.Kdb[g]),
                        float(tb),
                        float(te),
                        repr(float(ds.area[g, i, j])),
                        repr(float(ds.area_grid[g, i, j])),
                        repr(float(ds.area_error[g, i, j])),
                        int(ds.empty[g, i, j]),
                        int(ds.health[g, i, j]),
                    ]
                )
    write_csv(
        out_csv,
        [
            "gains",
            "Kpb_bar",
            "Kdb_bar",
            "tau_b_s",
            "tau_e_s",
            "area_N2m2s_per_rad2",
            "area_grid_N2m2s_per_rad2",
            "area_error_N2m2s_per_rad2",
            "empty",
            "health",
        ],
        rows,
    )
    if out_health is not None:
        meanings = ds.health.attrs["flag_meanings"].split()
        hrows = []
        for g, i, j in bad:
            mask = int(ds.health.values[g, i, j])
            hrows.append(
                [
                    ds.gains.values[g],
                    float(ds.tau_b.values[i]),
                    float(ds.tau_e.values[j]),
                    mask,
                    " ".join(m for b, m in enumerate(meanings) if mask & (1 << b)),
                    repr(float(ds.max_residual.values[g, i, j])),
                    repr(float(ds.mode_disagreement.values[g, i, j])),
                    int(ds.flagged_points.values[g, i, j]),
                    int(ds.unverified_points.values[g, i, j]),
                ]
            )
        write_csv(
            out_health,
            [
                "gains",
                "tau_b_s",
                "tau_e_s",
                "health_mask",
                "exceeded",
                "max_residual",
                "mode_disagreement",
                "flagged_points",
                "unverified_points",
            ],
            hrows,
        )
    return ds


# ------------------------------------------------------------------ charts
def chart_dataset(spec: Mapping[str, Any]) -> xr.Dataset:
    """Margin map and closed-form boundary of one chart of Figs. 2-5."""
    from .boundary import exoskeleton_scale, pendulum_scale, reflex_scale
    from .models import assisted_model, pendulum_pda, reflex_model
    from .regions import exoskeleton_region, stable_region
    from .stability import rightmost
    from .study import boundary_polyline, padded_window, region_outline

    name = spec["chart"]
    n = int(spec["resolution"])
    modes = int(spec["modes"])
    c = _constants(spec)
    attrs: dict[str, Any] = {"chart": name}
    if name == "fig2":
        f = spec["fig2"]
        kab, tau = float(f.get("Kab", 54.0)), float(f.get("tau", 0.2))
        win = (*f.get("Kpb", [0, 3600]), *f.get("Kdb", [0, 700]))
        axes = pendulum_scale()
        region = stable_region(pendulum_pda(0.0, 0.0, kab, tau), 0, axes=axes, clip=win)

        def model(X, Y):
            return pendulum_pda(X, Y, kab, tau)

        longs = ("pendulum proportional gain K_pb", "pendulum derivative gain K_db")
        attrs.update(model="PDA inverted pendulum (Sec. II-A)", Kab=kab, tau=tau)
    elif name == "fig3b":
        f = spec["fig3b"]
        tau_b = float(f.get("tau_b", 0.2))
        win = (*f.get("Kpb", [0, 4]), *f.get("Kdb", [0, 2]))
        axes = reflex_scale(c)
        region = stable_region(reflex_model(0.0, 0.0, tau_b, c), 0, axes=axes, clip=win)

        def model(X, Y):
            return reflex_model(X, Y, tau_b, c)

        longs = ("reflex activation gain Kpb_bar", "reflex activation gain Kdb_bar")
        points = {k: spec["reflex_gains"][k] for k in f.get("points", [])}
        attrs.update(
            model="unassisted biomechanical model (eq. 23)",
            tau_b=tau_b,
            points=repr(points),
        )
    else:
        p = spec["panel"]
        pair = spec["reflex_gains"][p["gains"]]
        tau_b, tau_e = float(p["tau_b"]), float(p["tau_e"])
        axes = exoskeleton_scale(c)
        region = exoskeleton_region(pair[0], pair[1], tau_b, tau_e, constants=c)
        win = padded_window(region.bbox)

        def model(X, Y):
            return assisted_model(pair[0], pair[1], tau_b, X, Y, tau_e, c)

        longs = (
            "exoskeleton proportional gain K_pe",
            "exoskeleton derivative gain K_de",
        )
        attrs.update(
            model="exoskeleton-assisted model (eq. 27)",
            gains=p["gains"],
            Kpb_bar=float(pair[0]),
            Kdb_bar=float(pair[1]),
            tau_b=tau_b,
            tau_e=tau_e,
        )
    dims, units = axes.names, axes.units
    x, y = np.linspace(win[0], win[1], n), np.linspace(win[2], win[3], n)
    dde = model(*np.meshgrid(x, y, indexing="ij"))
    res = rightmost(dde, modes)
    poly = region_outline(region)
    curves = boundary_polyline(region)
    ds = xr.Dataset(
        {
            **root_variables(res, dims),
            "boundary_x": (
                "boundary_point",
                poly[:, 0],
                {
                    "long_name": f"closed-form boundary of the stable set, {dims[0]}",
                    "units": units[0],
                },
            ),
            "boundary_y": (
                "boundary_point",
                poly[:, 1],
                {
                    "long_name": f"closed-form boundary of the stable set, {dims[1]}",
                    "units": units[1],
                },
            ),
            "dsubdivision_x": (
                "curve_point",
                curves[:, 0],
                {"long_name": f"D-subdivision curves, {dims[0]}", "units": units[0]},
            ),
            "dsubdivision_y": (
                "curve_point",
                curves[:, 1],
                {"long_name": f"D-subdivision curves, {dims[1]}", "units": units[1]},
            ),
        },
        coords={
            dims[0]: (dims[0], x, {"long_name": longs[0], "units": units[0]}),
            dims[1]: (dims[1], y, {"long_name": longs[1], "units": units[1]}),
        },
        attrs={
            **attrs,
            "stable_area": float(region.area),
            "stable_area_error": float(region.error_estimate),
            "stable_set_empty": int(region.empty),
            **provenance_attrs(modes=modes, config=dict(spec), what=f"chart {name}"),
        },
    )
    return ds


def run_chart(spec: Mapping[str, Any], out) -> None:
    """Rule ``chart``."""
    t0 = time.perf_counter()
    ds = chart_dataset(spec)
    write_netcdf(ds, out)
    log.info(
        "chart %s: %d points, stable area %.6g, %.1f s",
        spec["chart"],
        ds.spectral_abscissa.size,
        ds.attrs["stable_area"],
        time.perf_counter() - t0,
    )


# --------------------------------------------------------------- tau_e_max
def run_tau_e_max(spec: Mapping[str, Any], out) -> None:
    """Rule ``tau_e_max``: τ_e* and the stabilizable intervals against τ_b."""
    from .regions import tau_e_max

    c = _constants(spec)
    tbs = np.asarray(spec["tau_b"], float)
    star = np.full(tbs.size, np.nan)
    unbounded = np.zeros(tbs.size, dtype=np.int8)
    intervals = []
    for i, tb in enumerate(tbs):
        r = tau_e_max(
            spec["pair"][0],
            spec["pair"][1],
            float(tb),
            constants=c,
            scan_points=int(spec.get("scan_points", 200)),
        )
        if r.tau_e_max is None:
            unbounded[i] = 1
        else:
            star[i] = r.tau_e_max
        intervals.append(";".join(f"{a:.6f}-{b:.6f}" for a, b in r.intervals))
        log.info(
            "%s tau_b=%.5f: tau_e*=%s intervals=%s",
            spec["gains"],
            tb,
            r.tau_e_max,
            r.intervals,
        )
    ds = xr.Dataset(
        {
            "tau_e_max": (
                "tau_b",
                star,
                {
                    "long_name": "largest tolerable exoskeleton delay tau_e* (NaN: "
                    "stabilizable on all of the scanned range)",
                    "units": "s",
                },
            ),
            "unbounded": (
                "tau_b",
                unbounded,
                {
                    "long_name": "stable set non-empty for every scanned tau_e (1)",
                    "units": "1",
                },
            ),
            "intervals": (
                "tau_b",
                np.array(intervals, dtype=object),
                {
                    "long_name": "stabilizable tau_e intervals 'start-end;...'",
                    "units": "s",
                },
            ),
        },
        coords={
            "tau_b": ("tau_b", tbs, {"long_name": "reflex delay tau_b", "units": "s"})
        },
        attrs={
            "gains": spec["gains"],
            "Kpb_bar": float(spec["pair"][0]),
            "Kdb_bar": float(spec["pair"][1]),
            **provenance_attrs(config=dict(spec), what="tau_e_max"),
        },
    )
    write_netcdf(ds, out)


def run_table_tau_e_max(files: Sequence[str], out) -> None:
    """Rule ``table_tau_e_max``: one CSV row per (gain set, τ_b)."""
    rows = []
    for path in files:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            for i, tb in enumerate(ds.tau_b.values):
                t = float(ds.tau_e_max[i])
                rows.append(
                    [
                        ds.attrs["gains"],
                        ds.attrs["Kpb_bar"],
                        ds.attrs["Kdb_bar"],
                        float(tb),
                        "" if np.isnan(t) else repr(t),
                        int(ds.unbounded[i]),
                        str(ds.intervals.values[i]),
                    ]
                )
    write_csv(
        out,
        [
            "gains",
            "Kpb_bar",
            "Kdb_bar",
            "tau_b_s",
            "tau_e_max_s",
            "unbounded",
            "intervals_s",
        ],
        rows,
    )


# ------------------------------------------------------------------ tables
def run_table1(out) -> None:
    """Rule ``table_1``."""
    from .tables import table1

    rows = table1()
    keys = ["Kpb", "Kdb", "modes", "real", "imag", "paper_real", "paper_imag"]
    write_csv(
        out,
        [
            "Kpb_Nm_per_rad",
            "Kdb_Nms_per_rad",
            "modes",
            "real_per_s",
            "imag_rad_per_s",
            "paper_real_per_s",
            "paper_imag_rad_per_s",
        ],
        [[r[k] for k in keys] for r in rows],
    )


def run_convergence(spec: Mapping[str, Any], out) -> None:
    """Rule ``table_convergence``: Fig. 3(a), |Δ(λ_N)| for N = 2..20 at P0."""
    from .convergence import galerkin_error
    from .models import reflex_model

    pair = spec["reflex_gains"].get("P0", [2.13, 0.69])
    tau_b = float(spec.get("fig3b", {}).get("tau_b", 0.2))
    modes = list(range(2, 21))
    err = galerkin_error(reflex_model(pair[0], pair[1], tau_b, _constants(spec)), modes)
    write_csv(
        out,
        ["modes", "abs_D_lambda_N"],
        [[n, repr(float(e))] for n, e in zip(modes, err, strict=True)],
    )
