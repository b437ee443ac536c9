"""τ_e* against the reflex delay for one gain set, as a dataset and table rows."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from ..geometry.tau_e_max import (
    TAU_SCAN_MIN,
    TauEMaxResult,
    plane_tau_max,
    tau_e_max,
)
from ..model.models import BodyConstants
from ..store.provenance import provenance_attrs
from ..store.registry import attrs
from .models import ModelSpec, combination_system, model_attrs

__all__ = [
    "TAU_E_MAX_HEADER",
    "model_tau_e_max_dataset",
    "tau_e_max_dataset",
    "tau_e_max_rows",
]


def tau_e_max_dataset(
    gains: str,
    pair: Sequence[float],
    tau_b: Sequence[float],
    *,
    scan_points: int,
    constants: BodyConstants,
    config: Mapping[str, Any] | None = None,
    log=None,
) -> xr.Dataset:
    """τ_e* and the stabilizable τ_e intervals at every τ_b of one gain set.

    ``tau_e_max`` is NaN (and ``unbounded`` 1) where the first-quadrant stable set
    is non-empty on the whole scanned range; ``intervals`` is ``"start-end;..."``.
    ``certified`` is 1 where every interval is covered by gain points proven
    stable and every end by an empty stable set
    (:attr:`~delaystab.geometry.tau_e_max.TauEMaxResult.certified`);
    ``witness_Kpe``, ``witness_Kde`` are the gains proven stable nearest to τ_e*
    (NaN: none). ``log``, if given, is called with each τ_b's result.
    """
    tbs = np.asarray(tau_b, float)
    results = []
    for tb in tbs:
        r = tau_e_max(
            pair[0], pair[1], float(tb), constants=constants, scan_points=scan_points
        )
        results.append(r)
        if log is not None:
            log(float(tb), r)
    return _dataset(gains, pair, tbs, results, config, {})


def model_tau_e_max_dataset(
    model: ModelSpec,
    reflex: Mapping[str, Any],
    gains: str,
    pair: Sequence[float],
    tau_b: Sequence[float],
    *,
    scan_points: int,
    config: Mapping[str, Any] | None = None,
    log=None,
) -> xr.Dataset:
    """:func:`tau_e_max_dataset` on any model with a PD plane: the largest
    tolerable plane delay :math:`\\tau_p^*` at every :math:`\\tau_b`,

    .. math::

        \\tau_p^*(\\tau_b) = \\sup\\{\\tau : \\text{the first-quadrant stable
            set of } (K_{pe}, K_{de}) \\text{ is non-empty for every }
            \\tau_p \\in (0, \\tau]\\},

    by the certified witness walk of
    :func:`~delaystab.geometry.tau_e_max.plane_tau_max` on the system of
    :func:`~delaystab.study.models.combination_system` (model, gain set,
    :math:`\\tau_b`; its plane delay is replaced by the search), over the same
    scanned range and tolerance as the scalar path (1 ms to 1 s, 1e-5 s).

    The dataset has the layout and variables of :func:`tau_e_max_dataset`
    (``pair`` NaN for a gain set without :math:`(\\bar K_{pb}, \\bar K_{db})`)
    and the model in its attributes
    (:func:`~delaystab.study.modelspec.model_attrs`). The witnesses are plane
    gains :math:`(g_1, g_2)`: :math:`(K_{pe}, K_{de})` in N·m/rad and N·m·s/rad
    for the built-in models, a model file's own units for a file.
    """
    tbs = np.asarray(tau_b, float)
    results = []
    for tb in tbs:
        system = combination_system(model, reflex, float(tb), TAU_SCAN_MIN)
        r = plane_tau_max(
            system,
            window="first-quadrant",
            tau_range=(TAU_SCAN_MIN, 1.0),
            tol=1e-5,
            scan_points=scan_points,
        )
        results.append(r)
        if log is not None:
            log(float(tb), r)
    return _dataset(gains, pair, tbs, results, config, model_attrs(model, reflex))


def _dataset(
    gains: str,
    pair: Sequence[float],
    tbs: np.ndarray,
    results: Sequence[TauEMaxResult],
    config: Mapping[str, Any] | None,
    extra: Mapping[str, Any],
) -> xr.Dataset:
    """The τ_e* dataset of one gain set from one result per τ_b."""
    star = np.full(tbs.size, np.nan)
    unbounded = np.zeros(tbs.size, dtype=np.int8)
    certified = np.zeros(tbs.size, dtype=np.int8)
    witness = np.full((tbs.size, 2), np.nan)
    intervals = []
    for i, r in enumerate(results):
        if r.tau_e_max is None:
            unbounded[i] = 1
        else:
            star[i] = r.tau_e_max
        certified[i] = int(r.certified)
        if r.witness is not None:
            witness[i] = r.witness
        intervals.append(";".join(f"{a:.6f}-{b:.6f}" for a, b in r.intervals))
    return xr.Dataset(
        {
            "tau_e_max": ("tau_b", star, attrs("tau_e_max")),
            "unbounded": ("tau_b", unbounded, attrs("unbounded")),
            "certified": ("tau_b", certified, attrs("tau_e_max_certified")),
            "witness_Kpe": ("tau_b", witness[:, 0], attrs("witness_Kpe")),
            "witness_Kde": ("tau_b", witness[:, 1], attrs("witness_Kde")),
            "intervals": (
                "tau_b",
                np.array(intervals, dtype=object),
                attrs("intervals"),
            ),
        },
        coords={"tau_b": ("tau_b", tbs, attrs("tau_b"))},
        attrs={
            "gains": gains,
            "Kpb_bar": float(pair[0]),
            "Kdb_bar": float(pair[1]),
            **provenance_attrs(config=config, what="tau_e_max"),
            **extra,
        },
    )


#: Header of ``results/tables/tau_e_max.csv``.
TAU_E_MAX_HEADER = (
    "gains",
    "Kpb_bar",
    "Kdb_bar",
    "tau_b_s",
    "tau_e_max_s",
    "unbounded",
    "intervals_s",
    "certified",
)


def tau_e_max_rows(ds: xr.Dataset) -> list[list[Any]]:
    """Table rows (:data:`TAU_E_MAX_HEADER`), one per τ_b of a dataset."""
    rows = []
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
                int(ds.certified[i]) if "certified" in ds else "",
            ]
        )
    return rows
