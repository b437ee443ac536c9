"""Maps of stationary sway under noise on any linear model of a study.

The sway study of :mod:`delaystab.study.sway_stats` on the
:class:`~delaystab.model.system.DelaySystem` of a model study
(:func:`~delaystab.study.models.combination_system`): for every panel (gain set,
:math:`\\tau_b`, :math:`\\tau_e`) the output :math:`y = c_y^\\mathsf{T}x` driven by
the noise :math:`E x' = \\dots + b_n n(t)` through the closed-loop transfer
function

.. math:: H(s) = (o_0 + o_1 s + o_2 s^2)\\,
          c_y^\\mathsf{T}\\Delta(s; K_{pe}, K_{de})^{-1} b_n\\,
          \\frac{1}{1 + \\tau_n s}

(:class:`~delaystab.stochastic.transfer.SystemTransfer`), over the window of the
panel's chart (the padded bounding box of the exact first-quadrant stable set,
:func:`~delaystab.geometry.regions.stable_region`, as
:func:`~delaystab.study.model_chart.model_panel`), one batch of systems per map.
The channels (:func:`study_channels`): a torque noise at the ankle and the
outputs of :func:`~delaystab.stochastic.transfer.model_channels` for a built-in
model (as ``sway-stats --model``); ``noise.b`` (default ``plane.b``) and
``output.c`` of a model file. Points not verified stable are NaN (the gate of
:func:`~delaystab.stochastic.sway.stationary_sway`); the gains of fastest decay
come from :func:`~delaystab.design.optimum.optimal_gains_system`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from ..design.optimum import optimal_gains_system
from ..geometry.regions import stable_region
from ..model.modelfile import read_model_file
from ..model.system import DelaySystem
from ..spectrum.system import rightmost_system
from ..stochastic.sway import SwayResult, stationary_sway
from ..stochastic.transfer import ModelChannels, model_channels
from .models import FILE_MODEL, ModelSpec, combination_system, model_attrs, plane_axes
from .sway_outputs import sway_outputs
from .sway_stats import SwayStatsPanel, SwayStatsSettings, panel_maps, panels_dataset

__all__ = ["model_sway_stats_dataset", "study_channels", "system_panel_maps"]


def study_channels(model: ModelSpec, output: str) -> ModelChannels:
    """Noise input :math:`b_n`, output :math:`c_y` and output polynomial of the
    study's model for ``sway_stats.output`` = ``output`` (module doc).

    Raises
    ------
    ValueError
        Naming ``sway_stats.output`` where the model does not define ``output``
        (:func:`~delaystab.study.sway_outputs.sway_outputs`).
    """
    allowed = sway_outputs(model)
    if output not in allowed:
        what = model.file if model.name == FILE_MODEL else model.name
        raise ValueError(
            f"sway_stats.output: got {output!r}; model {what} defines "
            f"{', '.join(allowed)} (docs/sway.md)"
        )
    if model.name == FILE_MODEL:
        mf = read_model_file(model.file)
        if mf.noise_b is None:
            raise ValueError(
                f"model.file {model.file!r}: has neither noise.b nor plane.b; the "
                "noise input is undefined"
            )
        return ModelChannels(mf.noise_b, mf.output_c, (1.0, 0.0, 0.0))
    return model_channels(model.name, model.params, output)


def _sway(system: DelaySystem, ch: ModelChannels, s: SwayStatsSettings) -> SwayResult:
    return stationary_sway(
        system,
        noise_b=ch.noise_b,
        output_c=ch.output_c,
        output=ch.output,
        noise_tau=s.noise_tau,
        intensity=s.intensity,
        band=s.band,
        modes=s.modes,
    )


def system_panel_maps(
    system: DelaySystem,
    channels: ModelChannels,
    s: SwayStatsSettings,
    window: tuple[float, float, float, float] | None = None,
) -> dict[str, Any]:
    """The maps of one panel (:func:`~delaystab.study.sway_stats.panel_maps`) of
    one system with a PD plane (plane gains 0: the unassisted model).

    Every map and every zoom grid is one batch ``system.with_gains(Kpe, Kde)``
    through :func:`~delaystab.stochastic.sway.stationary_sway` (``s.modes``
    collocation intervals). ``window``: as
    :func:`~delaystab.study.sway_stats.panel_maps` (default the chart's).
    """
    if system.shape != ():
        raise ValueError(f"system: one system, got batch shape {system.shape}")
    region = stable_region(system, None, window="first-quadrant", axes=plane_axes())

    def sway(Kpe=None, Kde=None):
        return _sway(
            system if Kpe is None else system.with_gains(Kpe, Kde), channels, s
        )

    def fastest(kpe, kde, start):
        return optimal_gains_system(
            system,
            grid=s.resolution,
            rounds=s.design_rounds,
            starts=s.design_starts,
            start_map=(kpe, kde, start),
            region=region,
            nodes=s.modes,
        )

    def alpha_at(Kpe, Kde):
        res = rightmost_system(system.with_gains(Kpe, Kde), s.modes)
        return float(res.spectral_abscissa)

    return panel_maps(region, s.resolution, sway, fastest, alpha_at, window)


def model_sway_stats_dataset(
    model: ModelSpec,
    reflex: Mapping[str, Mapping[str, Any]],
    panels: Sequence[SwayStatsPanel],
    settings: SwayStatsSettings,
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """``sway_stats.nc`` of a model study: the variables and layout of
    :func:`~delaystab.study.sway_stats.sway_stats_dataset`, the model in the
    attributes (``model``, ``model_parameters`` or ``model_file``, ``reflex_gains``
    by gain set, ``noise_b``, ``output_c``).

    Parameters
    ----------
    model : ModelSpec
    reflex : mapping
        Gain set name -> its model parameters, for every gain set of ``panels``.
    panels, settings, config
        As :func:`~delaystab.study.sway_stats.sway_stats_dataset` (``pair`` of a
        panel is recorded only; NaN for gain sets without one).
    """
    channels = study_channels(model, settings.output)
    data = [
        system_panel_maps(
            combination_system(model, reflex[p.gains], p.tau_b, p.tau_e),
            channels,
            settings,
        )
        for p in panels
    ]
    sets = {
        g: {k: np.asarray(v).tolist() for k, v in dict(r).items()}
        for g, r in sorted(reflex.items())
    }
    description = {
        **model_attrs(model),
        "reflex_gains": json.dumps(sets, sort_keys=True),
        "noise_b": np.asarray(channels.noise_b, float),
        "output_c": np.asarray(channels.output_c, float),
        "output_polynomial": np.asarray(channels.output, float),
        "title": "Stationary sway under noise over the plane gains of a linear "
        "delay model",
    }
    return panels_dataset(panels, data, settings, config, description)
