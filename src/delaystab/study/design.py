"""The design products of the parameter study: per combination, its optimum.

For every (gains, τ_b, τ_e) of the area map the area-map job computes, from the
margin map it already has (:func:`combination_design`), the first-quadrant gains
of smallest spectral abscissa (:func:`delaystab.design.optimal_gains`), the kind
of optimum and its certificate, and the τ_e, τ_b and gain margins there
(:func:`delaystab.design.margins`). :func:`design_dataset` stacks them from the
chunk files into ``results/design.nc`` and :func:`design_rows` gives the rows of
``results/tables/design.csv``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..store.chunks import DESIGN, DESIGN_NUMERIC, read_chunk
from ..store.provenance import provenance_attrs
from ..store.registry import attrs
from .settings import DesignSettings

__all__ = [
    "DESIGN_HEADER",
    "DesignSettings",
    "combination_design",  # noqa: F822 (loaded on first use, see __getattr__)
    "design_dataset",
    "design_rows",
]


def __getattr__(name: str) -> Any:
    # the per-combination design lives in .design_point (it imports the numerics,
    # which aggregating the chunk files does not need); re-exported here
    if name == "combination_design":
        from .design_point import combination_design

        return combination_design
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


_DIMS = ("gains", "tau_b", "tau_e")


def design_dataset(
    chunk_files: Mapping[str, Sequence[str | Path]],
    gains: Mapping[str, Sequence[float]],
    tau_b: np.ndarray,
    tau_e: np.ndarray,
    *,
    settings: DesignSettings,
    config: Mapping[str, Any] | None = None,
    modes: int,
) -> xr.Dataset:
    """The design fields of every chunk file over (gains, tau_b, tau_e)."""
    names = list(gains)
    tb, te = np.asarray(tau_b, float), np.asarray(tau_e, float)
    shape = (len(names), tb.size, te.size)
    data = {k: np.full(shape, np.nan) for k in DESIGN_NUMERIC}
    kind = np.full(shape, "", dtype=object)
    filled = np.zeros(shape, bool)
    for g, name in enumerate(names):
        for path in chunk_files[name]:
            chunk = read_chunk(path, fields=("tau_b", "tau_e", *DESIGN))
            if not all(k in chunk for k in DESIGN):
                raise ValueError(f"{path} holds no design fields (design disabled?)")
            ib = np.array([int(np.argmin(np.abs(tb - v))) for v in chunk["tau_b"]])
            ie = np.array([int(np.argmin(np.abs(te - v))) for v in chunk["tau_e"]])
            for k, arr in data.items():
                arr[g, ib, ie] = chunk[k]
            kind[g, ib, ie] = chunk["kind"]
            filled[g, ib, ie] = True
    if not filled.all():
        raise ValueError("some combinations are in no chunk file")
    variables = {k: (_DIMS, v, attrs(k)) for k, v in data.items()}
    variables["verified"] = (_DIMS, data["verified"].astype(np.int8), attrs("verified"))
    variables["kind"] = (_DIMS, kind, attrs("kind"))
    variables["tau_e_extra"] = (
        _DIMS,
        data["tau_e_upper"] - te[None, None, :],
        attrs("tau_e_extra"),
    )
    coords = {
        "gains": ("gains", np.array(names, dtype=object), attrs("gains")),
        "tau_b": ("tau_b", tb, attrs("tau_b")),
        "tau_e": ("tau_e", te, attrs("tau_e")),
        "Kpb": ("gains", np.array([gains[n][0] for n in names]), attrs("Kpb_bar")),
        "Kdb": ("gains", np.array([gains[n][1] for n in names]), attrs("Kdb_bar")),
    }
    return xr.Dataset(
        variables,
        coords=coords,
        attrs={
            "title": "Exoskeleton design: first-quadrant gains of smallest spectral "
            "abscissa and their delay and gain margins",
            "Conventions": "CF-1.10",
            "window": "first-quadrant",
            "tau_max": float(settings.tau_max),
            "gain_max": float(settings.gain_max),
            **provenance_attrs(modes=modes, config=config, what="aggregate design"),
        },
    )


#: Header of ``results/tables/design.csv``.
DESIGN_HEADER = (
    "gains",
    "Kpb_bar",
    "Kdb_bar",
    "tau_b_s",
    "tau_e_s",
    "Kpe_opt_Nm_per_rad",
    "Kde_opt_Nms_per_rad",
    "alpha_opt_per_s",
    "kind",
    "verified",
    "tau_e_lower_s",
    "tau_e_upper_s",
    "tau_b_lower_s",
    "tau_b_upper_s",
    "gain_lower",
    "gain_upper",
)


def _cell(v: float) -> str:
    return "" if np.isnan(v) else repr(float(v))


def design_rows(ds: xr.Dataset) -> list[list[Any]]:
    """One row per (gains, τ_b, τ_e) (:data:`DESIGN_HEADER`); empty cells: NaN
    (for margins: stable over the whole searched range, or no stable optimum)."""
    rows = []
    values = {k: ds[k].values for k in DESIGN_NUMERIC}
    kpb, kdb = ds.Kpb.values, ds.Kdb.values
    for g, name in enumerate(ds.gains.values):
        for i, tb in enumerate(ds.tau_b.values):
            for j, te in enumerate(ds.tau_e.values):
                v = {k: float(a[g, i, j]) for k, a in values.items()}
                rows.append(
                    [
                        name,
                        float(kpb[g]),
                        float(kdb[g]),
                        float(tb),
                        float(te),
                        repr(v["Kpe_opt"]),
                        repr(v["Kde_opt"]),
                        repr(v["alpha_opt"]),
                        str(ds.kind.values[g, i, j]),
                        int(v["verified"]),
                        *(
                            _cell(v[f"{n}_{e}"])
                            for n in ("tau_e", "tau_b", "gain")
                            for e in ("lower", "upper")
                        ),
                    ]
                )
    return rows
