"""Typed per-rule specs: exactly what each job depends on, and nothing more.

Every rule gets one frozen dataclass. Snakemake sees it as plain data
(:func:`to_params`: a dict of numbers, strings and lists, whose ``repr`` its
``params`` rerun trigger compares), and the job's task turns it back into the
dataclass (:func:`from_params`). Because a spec holds only what its job depends on,
a config edit reruns only the jobs it concerns: ``figures.dpi`` only the figures, a
gain set only its chunks, its charts, the aggregate and the figures that show it.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from ..model.models import BodyConstants
from ..study.health import HealthTolerances
from ..study.modelspec import ModelSpec
from ..study.settings import DesignSettings

__all__ = [
    "AggregateSpec",
    "AreaMapChunkSpec",
    "ConvergenceSpec",
    "DesignAggregateSpec",
    "FigureSpec",
    "ModelAggregateSpec",
    "ModelChunkSpec",
    "ModelPanelChartSpec",
    "ModelSwayStatsSpec",
    "ModelTauEMaxSpec",
    "NonlinearSettings",
    "PanelChartSpec",
    "PendulumChartSpec",
    "RecoveryAggregateSpec",
    "RecoveryChunkSpec",
    "ReflexChartSpec",
    "SwaySpec",
    "SwayStatsSpec",
    "TauEMaxSpec",
    "from_params",
    "to_params",
]

Pair = tuple[float, float]
Window = tuple[float, float, float, float]
S = TypeVar("S")


@dataclass(frozen=True)
class AreaMapChunkSpec:
    """One area-map job: one gain set, a chunk of (τ_b, τ_e) combinations."""

    gains: str
    pair: Pair
    chunk: int
    combos: tuple[Pair, ...]
    modes: int
    resolution: int
    window: str
    health_modes_offset: int
    constants: BodyConstants
    #: the design settings; all zero when the design is off, so that
    #: its other keys do not rerun the jobs then
    design: DesignSettings


@dataclass(frozen=True)
class DesignAggregateSpec:
    """The design aggregate: the study's axes, gain sets and searched ranges."""

    gains: tuple[tuple[str, Pair], ...]
    tau_b: tuple[float, ...]
    tau_e: tuple[float, ...]
    modes: int
    design: DesignSettings


@dataclass(frozen=True)
class AggregateSpec:
    """The aggregate: the study's axes, gain sets and health tolerances."""

    gains: tuple[tuple[str, Pair], ...]
    tau_b: tuple[float, ...]
    tau_e: tuple[float, ...]
    resolution: int
    modes: int
    health: HealthTolerances


@dataclass(frozen=True)
class PendulumChartSpec:
    """Chart ``fig2``: the PDA pendulum (Sec. II-A)."""

    name: str
    resolution: int
    modes: int
    Kab: float
    tau: float
    window: Window


@dataclass(frozen=True)
class ReflexChartSpec:
    """Chart ``fig3b``: the unassisted reflex model (eq. 23)."""

    name: str
    resolution: int
    modes: int
    constants: BodyConstants
    tau_b: float
    window: Window
    points: tuple[tuple[str, Pair], ...]


@dataclass(frozen=True)
class PanelChartSpec:
    """A chart of Figs. 4–5: the assisted model (eq. 27) for one gain set."""

    name: str
    resolution: int
    modes: int
    constants: BodyConstants
    gains: str
    pair: Pair
    tau_b: float
    tau_e: float


ChartSpec = PendulumChartSpec | ReflexChartSpec | PanelChartSpec


@dataclass(frozen=True)
class TauEMaxSpec:
    """τ_e* against τ_b for one gain set."""

    gains: str
    pair: Pair
    tau_b: tuple[float, ...]
    scan_points: int
    constants: BodyConstants


@dataclass(frozen=True)
class ConvergenceSpec:
    """Fig. 3(a): |Δ(λ_N)| for N in ``modes`` of the reflex model at ``pair``."""

    pair: Pair
    tau_b: float
    constants: BodyConstants
    modes: tuple[int, ...]


@dataclass(frozen=True)
class NonlinearSettings:
    """The ``nonlinear`` keys every time-domain job uses (the horizon is not one:
    the sway runs for its own ``t_end``)."""

    velocity_model: str
    gravity: str
    max_step: float
    theta_fall: float
    window: float
    decision_margin: float


@dataclass(frozen=True)
class SwaySpec:
    """The sway after a lean at the settings of every panel of Fig. 4 or 5.

    ``panels``: (chart name, gain set, pair, τ_b, τ_e) per panel.
    """

    figure: str
    panels: tuple[tuple[str, str, Pair, float, float], ...]
    constants: BodyConstants
    modes: int
    settings: NonlinearSettings
    theta0: float
    t_end: float
    dt_out: float
    torque_limit: float
    gain_resolution: int


@dataclass(frozen=True)
class SwayStatsSpec:
    """The sway-statistics job: every panel's map under noise (``sway_stats``).

    ``panels``: (name, gain set, pair, τ_b, τ_e) per panel; ``design_rounds`` and
    ``design_starts`` are the design's searches for the gains of fastest decay.
    """

    panels: tuple[tuple[str, str, Pair, float, float], ...]
    constants: BodyConstants
    modes: int
    resolution: int
    intensity: float
    noise_tau: float
    output: str
    band: Pair
    design_rounds: int
    design_starts: int


@dataclass(frozen=True)
class RecoveryChunkSpec:
    """One recovery-basin job: points [start, stop) of one Fig. 5 panel's map."""

    gains: str
    pair: Pair
    tau_b: float
    tau_e: float
    chunk: int
    start: int
    stop: int
    resolution: int
    torque_limits: tuple[float, ...]
    constants: BodyConstants
    modes: int
    settings: NonlinearSettings
    horizon: float
    scan_points: int
    tol: float
    refine: int
    reference_lean: float
    step_check_points: int


@dataclass(frozen=True)
class RecoveryAggregateSpec:
    """``recovery.nc``: the panels (gains, pair, τ_b, τ_e), axes and settings."""

    panels: tuple[tuple[str, Pair, float, float], ...]
    torque_limits: tuple[float, ...]
    resolution: int
    constants: BodyConstants
    settings: NonlinearSettings
    horizon: float
    scan_points: int
    tol: float
    refine: int
    reference_lean: float


@dataclass(frozen=True)
class FigureSpec:
    """One figure: its maker's name, resolution and settings (not its inputs)."""

    name: str
    dpi: int
    options: Mapping[str, Any] = dataclasses.field(default_factory=dict)


# ----------------------------------------------------- specs of a model study
# A study on another model than the paper's scalar path (the ``model`` config
# section): the scalar spec plus the model and the gain set as model parameters
# (``reflex``, JSON). The default study keeps the scalar specs, field for field.
@dataclass(frozen=True)
class ModelChunkSpec(AreaMapChunkSpec):
    """One area-map job on a model; ``pair`` is NaN for gain sets without
    (K̄pb, K̄db)."""

    model: ModelSpec
    reflex: str


@dataclass(frozen=True)
class ModelAggregateSpec(AggregateSpec):
    """The aggregate of a model study."""

    model: ModelSpec


@dataclass(frozen=True)
class ModelDesignAggregateSpec(DesignAggregateSpec):
    """The design aggregate of a model study."""

    model: ModelSpec


@dataclass(frozen=True)
class ModelPanelChartSpec(PanelChartSpec):
    """A Fig. 4/5-type panel of a model study."""

    model: ModelSpec
    reflex: str


@dataclass(frozen=True)
class ModelTauEMaxSpec(TauEMaxSpec):
    """τ_e* against τ_b for one gain set of a model study; ``pair`` is NaN for
    gain sets without (K̄pb, K̄db), ``constants`` the paper's (unused)."""

    model: ModelSpec
    reflex: str


@dataclass(frozen=True)
class ModelSwayStatsSpec(SwayStatsSpec):
    """The sway-statistics job of a model study: ``reflex`` is (gain set, its
    model parameters as JSON) for every gain set the panels name, sorted by
    name; ``pair`` of a panel is NaN for gain sets without (K̄pb, K̄db)."""

    model: ModelSpec
    reflex: tuple[tuple[str, str], ...]


# ------------------------------------------------------------------- codec
def to_params(spec: Any) -> dict[str, Any]:
    """A spec as plain data (nested dicts and lists) for Snakemake's ``params``."""
    return _jsonable(dataclasses.asdict(spec))


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def from_params(cls: type[S], data: Mapping[str, Any]) -> S:
    """Rebuild spec ``cls`` from :func:`to_params` data (lists back to tuples)."""
    hints = typing.get_type_hints(cls)
    return cls(
        **{f.name: _typed(hints[f.name], data[f.name]) for f in dataclasses.fields(cls)}
    )


def _typed(hint: Any, value: Any) -> Any:
    if dataclasses.is_dataclass(hint):
        return from_params(hint, value)
    origin = typing.get_origin(hint)
    if origin is tuple:
        args = typing.get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_typed(args[0], v) for v in value)
        return tuple(_typed(a, v) for a, v in zip(args, value, strict=True))
    if hint is float:
        return float(value)
    if hint is int:
        return int(value)
    return value
