"""The plan of a workflow run: every job's spec and files, from a validated config.

:class:`Plan` is what ``workflow/rules/common.smk`` asks: which chunks, charts and
figures exist, what each job depends on (its spec), which files it reads and
writes, and the targets of ``rule all``. Wildcards are constrained to exactly the
configured names.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from ..model.models import BodyConstants
from ..model.paper import REFLEX_POINTS
from ..store import layout
from ..study.health import HealthTolerances
from ..study.modelspec import FILE_MODEL, ModelSpec, reflex_pair
from ..study.settings import DesignSettings
from .config import (
    axis_values,
    chunk_combinations,
    scalar_path,
    study_gain_sets,
    study_model,
)
from .plan_nonlinear import NonlinearSpecs
from .specs import (
    AggregateSpec,
    AreaMapChunkSpec,
    ConvergenceSpec,
    DesignAggregateSpec,
    FigureSpec,
    ModelAggregateSpec,
    ModelChunkSpec,
    ModelDesignAggregateSpec,
    ModelPanelChartSpec,
    ModelSwayStatsSpec,
    ModelTauEMaxSpec,
    PanelChartSpec,
    PendulumChartSpec,
    ReflexChartSpec,
    SwayStatsSpec,
    TauEMaxSpec,
)

__all__ = [
    "DESIGN_FIGURES",
    "FIGURES",
    "FIGURE_PRODUCTS",
    "MODEL_PRODUCTS",
    "NONLINEAR_FIGURES",
    "PRODUCTS",
    "SWAY_STATS_FIGURES",
    "FigureJob",
    "Plan",
    "panel_names",
]

#: Folder of the results, relative to the workflow's working directory.
RESULTS = "results"


def panel_names(prefix: str, n: int) -> list[str]:
    """``fig4a``, ..., ``fig4z``, ``fig4aa``, ...: one chart name per panel."""
    names = []
    for i in range(n):
        letters, k = "", i + 1
        while k:
            k, r = divmod(k - 1, 26)
            letters = chr(97 + r) + letters
        names.append(f"{prefix}{letters}")
    return names


@dataclass(frozen=True)
class FigureJob:
    """One figure rule: its name, inputs, outputs, report caption and spec."""

    rule: str
    name: str
    inputs: dict[str, str | list[str]]
    outputs: list[str]
    caption: str
    spec: FigureSpec


#: The figures: (name, rule name, report caption file). Each is made by
#: :data:`delaystab.figures.MAKERS`; its inputs and options come from the plan.
FIGURES = (
    ("fig2", "figure_2", "fig2.rst"),
    ("fig3", "figure_3", "fig3.rst"),
    ("fig4", "figure_4", "fig4.rst"),
    ("fig5", "figure_5", "fig5.rst"),
    ("fig6", "figure_6", "fig6.rst"),
    ("fig7", "figure_7", "fig7.rst"),
    ("tau_e_max", "figure_tau_e_max", "tau_e_max.rst"),
    ("sway4", "figure_sway4", "sway4.rst"),
    ("sway5", "figure_sway5", "sway5.rst"),
    ("recovery", "figure_recovery", "recovery.rst"),
    ("design", "figure_design", "design.rst"),
    ("design_margin", "figure_design_margin", "design_margin.rst"),
    ("sway_stats", "figure_sway_stats", "sway_stats.rst"),
)

#: The products of a study (:meth:`Plan.products`): the area map (chunks,
#: ``areas.nc``, its tables), the Fig. 2 and Fig. 3(b) charts, the Fig. 4/5
#: panels, τ_e*, the design, the nonlinear model, the sway statistics and the
#: paper's tables (Table I, Fig. 3(a) convergence).
PRODUCTS = (
    "area_map",
    "fig2",
    "fig3b",
    "panels",
    "tau_e_max",
    "design",
    "nonlinear",
    "sway_stats",
    "tables",
)

#: What a study on another model than the paper's scalar path plans.
MODEL_PRODUCTS = frozenset({"area_map", "panels", "design", "tau_e_max", "sway_stats"})

#: The product each figure draws.
FIGURE_PRODUCTS = {
    "fig2": "fig2",
    "fig3": "fig3b",
    "fig4": "panels",
    "fig5": "panels",
    "fig6": "area_map",
    "fig7": "area_map",
    "tau_e_max": "tau_e_max",
    "sway4": "nonlinear",
    "sway5": "nonlinear",
    "recovery": "nonlinear",
    "design": "design",
    "design_margin": "design",
    "sway_stats": "sway_stats",
}

#: The figures of the nonlinear model (planned only with ``nonlinear.enabled``).
NONLINEAR_FIGURES = frozenset({"sway4", "sway5", "recovery"})

#: The figures drawn only with the design outputs on (``design.enabled``).
DESIGN_FIGURES = ("design", "design_margin")

#: The figures drawn only with ``sway_stats.enabled``.
SWAY_STATS_FIGURES = ("sway_stats",)


def _results(path: str) -> str:
    return f"{RESULTS}/{path}"


def _pair(value: Sequence[float]) -> tuple[float, float]:
    return (float(value[0]), float(value[1]))


class Plan(NonlinearSpecs):
    """Everything the rules need from a validated configuration."""

    def __init__(self, config: Mapping[str, Any]) -> None:
        self.config = config
        #: The study's model; the paper's scalar path unless the ``model``
        #: section chooses another.
        self.model = study_model(config) if "model" in config else ModelSpec("paper")
        self.scalar = scalar_path(self.model)
        #: Every gain set by name, as model parameters.
        self.gain_sets = study_gain_sets(config, self.model)
        self.nonlinear = config["nonlinear"]
        area = config["area_map"]
        self.tau_b = axis_values("area_map.tau_b", area["tau_b"])
        self.tau_e = axis_values("area_map.tau_e", area["tau_e"])
        self.chunks = chunk_combinations(self.tau_b, self.tau_e, area["chunk_size"])
        self.gains = list(area["gains"])
        products = self.products()
        self.tau_e_max_gains = (
            list(config["tau_e_max"]["gains"]) if "tau_e_max" in products else []
        )
        charts = config["charts"]
        self.panels: dict[str, Mapping[str, Any]] = {}
        for fig in ("fig4", "fig5"):
            names = panel_names(fig, len(charts[fig]))
            self.panels.update(zip(names, charts[fig], strict=True))
        fixed = [c for c in ("fig2", "fig3b") if c in products]
        self.charts = [*fixed, *self.panels]
        on = "nonlinear" in products
        #: Figures with a sway job; Fig. 5 panels with a recovery map, by gain set.
        self.sway_figures = ["fig4", "fig5"] if on else []
        self.basin_panels = {
            self.panels[c]["gains"]: c for c in self.panels if on and c[:4] == "fig5"
        }

    # --------------------------------------------------------------- helpers
    def products(self) -> frozenset[str]:
        """The products this study plans (names of :data:`PRODUCTS`).

        The one place that decides them: the paper's scalar path has every
        product, less those switched off (``design.enabled``,
        ``nonlinear.enabled``, ``sway_stats.enabled``); another model has
        :data:`MODEL_PRODUCTS` (the nonlinear model is the paper's body only;
        the Fig. 3(b) chart is not planned on models in this version).
        """
        out = set(PRODUCTS) if self.scalar else set(MODEL_PRODUCTS)
        if self.tau_e_max_refusal:
            out.discard("tau_e_max")
        for product, section in (
            ("design", "design"),
            ("nonlinear", "nonlinear"),
            ("sway_stats", "sway_stats"),
        ):
            if not self.config[section]["enabled"]:
                out.discard(product)
        return frozenset(out)

    def notes(self) -> list[str]:
        """Lines for the run's start: the products a model study leaves out."""
        if self.scalar:
            return []
        missing = [p for p in PRODUCTS if p not in MODEL_PRODUCTS]
        what = self.model.file or self.model.name
        out = [
            f"NOTE: model {what}: planned {', '.join(sorted(MODEL_PRODUCTS))}; "
            f"not planned on this model: {', '.join(missing)}"
        ]
        if self.tau_e_max_refusal:
            out.append(
                f"NOTE: model {what}: tau_e_max not planned, the plane delay "
                f"search cannot take this model ({self.tau_e_max_refusal})"
            )
        return out

    @cached_property
    def tau_e_max_refusal(self) -> str:
        """Why τ_e* cannot be searched on the study's model file (a neutral
        file, or an output that responds to the plane's input at first order:
        :func:`~delaystab.geometry.tau_e_max.plane_search_refusal`); ``""``
        for the built-in models and a file it can search."""
        if self.model.name != FILE_MODEL:
            return ""
        # imported here: the search's numerics are needed by file studies only
        from ..geometry.tau_e_max import plane_search_refusal
        from ..model.modelfile import read_model_file

        return plane_search_refusal(read_model_file(self.model.file).system)

    def reflex(self, gains: str) -> str:
        """Gain set ``gains`` as model parameters (JSON)."""
        return json.dumps(self.gain_sets[gains], sort_keys=True)

    @cached_property
    def constants(self) -> BodyConstants:
        return BodyConstants(
            **{k: float(v) for k, v in self.config["constants"].items()}
        )

    @property
    def design_enabled(self) -> bool:
        return "design" in self.products()

    def design_settings(self) -> DesignSettings:
        """The design knobs; all zero when the design is off."""
        d = self.config["design"]
        if not self.design_enabled:
            return DesignSettings(False, 0, 0, 0.0, 0.0)
        return DesignSettings(
            True,
            int(d["starts"]),
            int(d["rounds"]),
            float(d["tau_max"]),
            float(d["gain_max"]),
        )

    @property
    def sway_stats_enabled(self) -> bool:
        return "sway_stats" in self.products()

    def sway_stats_panels(
        self,
    ) -> list[tuple[str, str, tuple[float, float], float, float]]:
        """(name, gain set, pair, τ_b, τ_e) of every sway map: the configured
        ``sway_stats.panels`` (named ``sway_a``, ``sway_b``, ...) or, when null,
        every Fig. 4/5 panel (named as its chart)."""
        listed = self.config["sway_stats"]["panels"]
        if listed is None:
            named = list(self.panels.items())
        else:
            named = list(zip(panel_names("sway_", len(listed)), listed, strict=True))
        return [
            (
                name,
                p["gains"],
                self.pair(p["gains"]),
                float(p["tau_b"]),
                float(p["tau_e"]),
            )
            for name, p in named
        ]

    def sway_stats_spec(self) -> SwayStatsSpec:
        """The sway job; on a model study a :class:`ModelSwayStatsSpec` with the
        model and the panels' gain sets as model parameters."""
        s = self.config["sway_stats"]
        d = self.config["design"]
        panels = tuple(self.sway_stats_panels())
        kind, extra = SwayStatsSpec, {}
        if not self.scalar:
            kind = ModelSwayStatsSpec
            names = sorted({p[1] for p in panels})
            extra = {
                "model": self.model,
                "reflex": tuple((g, self.reflex(g)) for g in names),
            }
        return kind(
            **extra,
            panels=panels,
            constants=self.constants,
            modes=self.modes,
            resolution=int(s["resolution"]),
            intensity=float(s["noise"]["intensity"]),
            noise_tau=float(s["noise"]["tau"]),
            output=str(s["output"]),
            band=_pair(s["band"]),
            design_rounds=int(d["rounds"]),
            design_starts=int(d["starts"]),
        )

    @property
    def modes(self) -> int:
        return int(self.config["galerkin"]["modes"])

    def pair(self, gains: str) -> tuple[float, float]:
        """(K̄pb, K̄db) of a gain set; NaN for one without them (matrices, a
        model file's own terms)."""
        return reflex_pair(self.gain_sets.get(gains, {}))

    @staticmethod
    def choice(names: Sequence[str]) -> str:
        """A wildcard constraint that accepts exactly ``names``."""
        return "|".join(re.escape(n) for n in names) or "(?!)"

    def wildcard_constraints(self) -> dict[str, str]:
        chunk_ids = [layout.chunk_id(k) for k in range(len(self.chunks))]
        return {
            "gains": self.choice(sorted(set(self.gains) | set(self.tau_e_max_gains))),
            "chunk": self.choice(chunk_ids),
            "chart": self.choice(self.charts),
            "sway_fig": self.choice(self.sway_figures),
            "basin_gains": self.choice(list(self.basin_panels)),
            "basin_chunk": self.choice(
                [layout.chunk_id(k) for k in range(self.basin_chunks)]
            ),
        }

    # ----------------------------------------------------------------- files
    def chunk_files(self, gains: str) -> list[str]:
        return [_results(layout.chunk_file(gains, k)) for k in range(len(self.chunks))]

    def all_chunk_files(self) -> dict[str, list[str]]:
        return {g: self.chunk_files(g) for g in self.gains}

    def chart_files(self, prefix: str) -> list[str]:
        return [
            _results(layout.chart_file(c)) for c in self.charts if c.startswith(prefix)
        ]

    def tau_e_max_files(self) -> list[str]:
        return [_results(layout.tau_e_max_file(g)) for g in self.tau_e_max_gains]

    def figure_files(self, name: str) -> list[str]:
        formats = self.config["figures"]["formats"]
        return [_results(layout.figure_file(name, ext)) for ext in formats]

    def chunks_holding(
        self, gains: str, combos: Sequence[tuple[int, int]]
    ) -> list[str]:
        """The chunk files of ``gains`` that hold the (i_b, i_e) index pairs."""
        ks = sorted(
            {
                k
                for k, chunk in enumerate(self.chunks)
                for ib_ie in combos
                if ib_ie in chunk
            }
        )
        return [_results(layout.chunk_file(gains, k)) for k in ks]

    # --------------------------------------------------------- nonlinear files
    def sway_file(self, figure: str) -> str:
        return _results(layout.sway_file(figure))

    def recovery_chunk_files(self) -> dict[str, list[str]]:
        return {
            g: [
                _results(layout.recovery_chunk_file(g, k))
                for k in range(self.basin_chunks)
            ]
            for g in self.basin_panels
        }

    # ----------------------------------------------------------------- specs
    def chunk_spec(self, gains: str, chunk: str | int) -> AreaMapChunkSpec:
        k = int(chunk)
        area = self.config["area_map"]
        kind, extra = AreaMapChunkSpec, {}
        if not self.scalar:
            kind = ModelChunkSpec
            extra = {"model": self.model, "reflex": self.reflex(gains)}
        return kind(
            **extra,
            gains=gains,
            pair=self.pair(gains),
            chunk=k,
            combos=tuple(
                (float(self.tau_b[i]), float(self.tau_e[j])) for i, j in self.chunks[k]
            ),
            modes=self.modes,
            resolution=int(area["resolution"]),
            window=str(area["window"]),
            health_modes_offset=int(area["health_modes_offset"]),
            constants=self.constants,
            design=self.design_settings(),
        )

    def design_aggregate_spec(self) -> DesignAggregateSpec:
        kind, extra = DesignAggregateSpec, {}
        if not self.scalar:
            kind, extra = ModelDesignAggregateSpec, {"model": self.model}
        return kind(
            **extra,
            gains=tuple((g, self.pair(g)) for g in self.gains),
            tau_b=tuple(float(t) for t in self.tau_b),
            tau_e=tuple(float(t) for t in self.tau_e),
            modes=self.modes,
            design=self.design_settings(),
        )

    def aggregate_spec(self) -> AggregateSpec:
        h = self.config["health"]
        kind, extra = AggregateSpec, {}
        if not self.scalar:
            kind, extra = ModelAggregateSpec, {"model": self.model}
        return kind(
            **extra,
            gains=tuple((g, self.pair(g)) for g in self.gains),
            tau_b=tuple(float(t) for t in self.tau_b),
            tau_e=tuple(float(t) for t in self.tau_e),
            resolution=int(self.config["area_map"]["resolution"]),
            modes=self.modes,
            health=HealthTolerances(**{k: float(v) for k, v in h.items()}),
        )

    def chart_spec(
        self, name: str
    ) -> PendulumChartSpec | ReflexChartSpec | PanelChartSpec:
        charts = self.config["charts"]
        common = {
            "name": name,
            "resolution": int(charts["resolution"]),
            "modes": self.modes,
        }
        if name == "fig2":
            f = charts["fig2"]
            return PendulumChartSpec(
                **common,
                Kab=float(f["Kab"]),
                tau=float(f["tau"]),
                window=(*_pair(f["Kpb"]), *_pair(f["Kdb"])),
            )
        if name == "fig3b":
            f = charts["fig3b"]
            return ReflexChartSpec(
                **common,
                constants=self.constants,
                tau_b=float(f["tau_b"]),
                window=(*_pair(f["Kpb"]), *_pair(f["Kdb"])),
                points=tuple((p, self.pair(p)) for p in f["points"]),
            )
        p = self.panels[name]
        kind, extra = PanelChartSpec, {}
        if not self.scalar:
            kind = ModelPanelChartSpec
            extra = {"model": self.model, "reflex": self.reflex(p["gains"])}
        return kind(
            **common,
            **extra,
            constants=self.constants,
            gains=p["gains"],
            pair=self.pair(p["gains"]),
            tau_b=float(p["tau_b"]),
            tau_e=float(p["tau_e"]),
        )

    def tau_e_max_spec(self, gains: str) -> TauEMaxSpec:
        t = self.config["tau_e_max"]
        kind, extra = TauEMaxSpec, {}
        if not self.scalar:
            kind = ModelTauEMaxSpec
            extra = {"model": self.model, "reflex": self.reflex(gains)}
        return kind(
            **extra,
            gains=gains,
            pair=self.pair(gains),
            tau_b=tuple(float(x) for x in axis_values("tau_e_max.tau_b", t["tau_b"])),
            scan_points=int(t["scan_points"]),
            constants=self.constants,
        )

    def convergence_spec(self) -> ConvergenceSpec:
        """Fig. 3(a) at P0 (the configured P0 if any, else the paper's)."""
        gains = self.config["reflex_gains"]
        given = gains.get("P0")
        pair = _pair(given) if isinstance(given, list) else REFLEX_POINTS["P0"]
        return ConvergenceSpec(
            pair=pair,
            tau_b=float(self.config["charts"]["fig3b"]["tau_b"]),
            constants=self.constants,
            modes=tuple(range(2, 21)),
        )

    # --------------------------------------------------------------- figures
    def figures(self) -> list[FigureJob]:
        """One :class:`FigureJob` per row of :data:`FIGURES` (the nonlinear
        figures only with ``nonlinear.enabled``, the design figures only with
        ``design.enabled``)."""
        products = self.products()
        return [
            self._figure(name, rule, caption)
            for name, rule, caption in FIGURES
            if FIGURE_PRODUCTS[name] in products
        ]

    def _figure(self, name: str, rule: str, caption: str) -> FigureJob:
        inputs, options = self._figure_inputs(name)
        spec = FigureSpec(name, int(self.config["figures"]["dpi"]), options)
        return FigureJob(rule, name, inputs, self.figure_files(name), caption, spec)

    def _figure_inputs(self, name: str) -> tuple[dict[str, Any], dict[str, Any]]:
        if name == "fig2":
            return {"charts": self.chart_files("fig2")}, {}
        if name == "fig3":
            points = {
                p: list(self.pair(p)) for p in self.config["charts"]["fig3b"]["points"]
            }
            return (
                {
                    "charts": self.chart_files("fig3b"),
                    "convergence": _results(layout.CONVERGENCE_TABLE),
                },
                {"points": points},
            )
        if name in ("fig4", "fig5"):
            shown = sorted(
                {self.panels[c]["gains"] for c in self.panels if c.startswith(name)}
            )
            what = "assisted model" if name == "fig4" else "exoskeleton stabilizes"
            title = f"Fig. {name[-1]}: {what}, reflex gains {', '.join(shown)}"
            return {"charts": self.chart_files(name)}, {"suptitle": title}
        if name == "fig6":
            gains = self.gains[0]
            nb, ne = len(self.tau_b) - 1, len(self.tau_e) - 1
            corners = [(0, 0), (0, ne), (nb, 0), (nb, ne)]
            options = {
                "gains": gains,
                "tau_b": sorted({float(self.tau_b[0]), float(self.tau_b[-1])}),
                "tau_e": sorted({float(self.tau_e[0]), float(self.tau_e[-1])}),
            }
            return {"chunks": self.chunks_holding(gains, corners)}, options
        if name == "fig7":
            return {"areas": _results(layout.AREAS)}, {}
        if name == "tau_e_max":
            return {"table": _results(layout.TAU_E_MAX_TABLE)}, {}
        if name in ("sway4", "sway5"):
            fig = f"fig{name[-1]}"
            title = (
                f"Sway after a held lean of {self.nonlinear['sway']['theta0']:g} rad "
                f"at the settings of Fig. {name[-1]}: nonlinear model and linear "
                "prediction (eq. 27)"
            )
            return {"sway": self.sway_file(fig)}, {"suptitle": title}
        if name == "recovery":
            charts = [
                _results(layout.chart_file(c)) for c in self.basin_panels.values()
            ]
            return {"recovery": _results(layout.RECOVERY), "charts": charts}, {}
        if name in DESIGN_FIGURES:
            return {"design": _results(layout.DESIGN)}, {}
        if name in SWAY_STATS_FIGURES:
            return {"sway_stats": _results(layout.SWAY_STATS)}, {}
        raise KeyError(name)  # pragma: no cover - FIGURES lists every name

    # --------------------------------------------------------------- targets
    def data_files(self) -> list[str]:
        """Every HDF5/NetCDF file the run writes (chunks, charts, τ_e*, areas,
        with ``nonlinear.enabled`` the sways and recovery maps, with
        ``design.enabled`` the design dataset)."""
        out = [f for g in self.gains for f in self.chunk_files(g)]
        out += [_results(layout.chart_file(c)) for c in self.charts]
        out += self.tau_e_max_files()
        out.append(_results(layout.AREAS))
        out += [_results(layout.sway_file(f)) for f in self.sway_figures]
        out += [f for files in self.recovery_chunk_files().values() for f in files]
        if "nonlinear" in self.products():
            out.append(_results(layout.RECOVERY))
        if self.design_enabled:
            out.append(_results(layout.DESIGN))
        if self.sway_stats_enabled:
            out.append(_results(layout.SWAY_STATS))
        return out

    def targets(self) -> list[str]:
        """Every output of the run: ``rule all`` asks for all of them.

        Intermediate files (chunks, chart data, τ_e* files) are targets too, so a
        deleted one is rebuilt and everything made from it is remade, instead of
        "Nothing to be done" over results that no longer match their inputs.
        """
        products = self.products()
        out = self.data_files()
        tables = [layout.AREAS_TABLE, layout.HEALTH_TABLE]
        if "tables" in products:
            tables += [layout.TABLE1, layout.CONVERGENCE_TABLE]
        if "tau_e_max" in products:
            tables.append(layout.TAU_E_MAX_TABLE)
        out += [_results(p) for p in tables]
        if "nonlinear" in products:
            out.append(_results(layout.RECOVERY_TABLE))
        if self.design_enabled:
            out.append(_results(layout.DESIGN_TABLE))
        if self.sway_stats_enabled:
            out.append(_results(layout.SWAY_TABLE))
        for job in self.figures():
            out += job.outputs
        return out
