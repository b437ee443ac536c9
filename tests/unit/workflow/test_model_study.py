"""The pipeline on another model: the ``model`` config section, the plan of each
model, and the jobs' systems against independent references."""

from __future__ import annotations

import csv
import dataclasses
import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr
import yaml

from delaystab.geometry.regions import exoskeleton_region, stable_region
from delaystab.geometry.tau_e_max import plane_tau_max, tau_e_max
from delaystab.model.bodies import (
    MODELS,
    build_model,
    double_pendulum_matrices,
    segments_from_body,
)
from delaystab.model.modelfile import read_model_file
from delaystab.model.models import BodyConstants, assisted_model
from delaystab.spectrum.rightmost import rightmost
from delaystab.study.areamap_model import compute_combination_system, plane_axes
from delaystab.study.charts import exoskeleton_panel
from delaystab.study.model_chart import model_panel
from delaystab.study.models import ModelSpec, combination_system, file_sha256
from delaystab.workflow.config import ConfigError
from delaystab.workflow.plan import MODEL_PRODUCTS, PRODUCTS, Plan
from delaystab.workflow.schema import load_schema
from delaystab.workflow.specs import (
    AggregateSpec,
    AreaMapChunkSpec,
    ModelAggregateSpec,
    ModelChunkSpec,
    ModelDesignAggregateSpec,
    ModelPanelChartSpec,
    ModelTauEMaxSpec,
    PanelChartSpec,
    TauEMaxSpec,
    from_params,
    to_params,
)
from delaystab.workflow.tasks import (
    run_aggregate,
    run_area_map_chunk,
    run_chart,
    run_figure,
    run_table_tau_e_max,
    run_tau_e_max,
)

from .modelstudies import COUPLED, EQ27, EXAMPLES
from .modelstudies import merged_config as _config

C = BodyConstants()


def _file_overlay(path: Path) -> str:
    stem = path.stem
    return (
        f"model: {{file: {path}}}\nnonlinear: {{enabled: false}}\n"
        f"area_map: {{gains: [{stem}]}}\n"
        f"tau_e_max: {{gains: [{stem}]}}\n"
        f"charts:\n  fig4: [{{gains: {stem}, tau_b: 0.2, tau_e: 0.1}}]\n"
        f"  fig5: [{{gains: {stem}, tau_b: 0.2, tau_e: 0.067}}]\n"
    )


# ---------------------------------------------------------------- config
def test_schema_lists_exactly_the_built_in_models():
    props = load_schema()["properties"]["model"]["properties"]
    assert sorted(props["name"]["enum"]) == sorted(MODELS)


@pytest.mark.parametrize("name", ["activation", "double-pendulum"])
def test_the_examples_are_valid_configs(name):
    config = _config(EXAMPLES / f"{name}.yaml")
    assert config["model"]["name"] == name
    assert config["nonlinear"]["enabled"] is False


def test_a_model_file_study_is_valid_and_names_its_one_gain_set(tmp_path):
    config = _config(_file_overlay(EQ27))
    plan = Plan(config)
    assert plan.gain_sets == {"eq27": {}}
    assert plan.model.file_sha256 == file_sha256(EQ27)
    bad = _file_overlay(EQ27).replace("gains: [eq27]", "gains: [P0]")
    with pytest.raises(ConfigError, match=r"^config key 'area_map.gains\[0\]'.*eq27"):
        _config(bad)
    assert plan.tau_e_max_gains == ["eq27"]
    bad = _file_overlay(EQ27).replace("tau_e_max: {gains: [eq27]}", "")
    with pytest.raises(ConfigError, match=r"^config key 'tau_e_max.gains\[0\]'.*eq27"):
        _config(bad)


def test_a_neutral_model_file_study_plans_no_tau_e_max_and_says_why(tmp_path):
    data = yaml.safe_load(EQ27.read_text())
    data["neutral"] = [{"tau": 0.2, "B": [[0, 0], [0, -0.1]]}]
    path = _write_file(tmp_path, "eq27.yaml", data)
    plan = Plan(_config(_file_overlay(path)))
    with pytest.raises(ValueError) as err:
        plane_tau_max(read_model_file(path).system, scan_points=10)
    assert plan.tau_e_max_refusal == str(err.value) and "neutral" in str(err.value)
    assert "tau_e_max" not in plan.products() and plan.tau_e_max_gains == []
    assert not any("tau_e_max" in t for t in plan.targets())
    assert "tau_e_max not planned" in plan.notes()[-1]
    assert Plan(_config(_file_overlay(EQ27))).tau_e_max_refusal == ""


def test_tau_e_max_gain_sets_of_the_wrong_form_are_refused():
    with pytest.raises(ConfigError, match=r"^config key 'tau_e_max.gains\[0\]'.*K_P"):
        _config(EXAMPLES / "double-pendulum.yaml", "tau_e_max: {gains: [P0]}")


def _write_file(tmp_path: Path, name: str, data: dict) -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"plane": None}, "needs a plane"),
        (
            {
                "delays": [
                    {"tau": 0.2, "A": [[0, 0], [-11.1328, -3.6064]]},
                    {"tau": 0.3, "A": [[0, 0], [-1, 0]]},
                ]
            },
            "2 non-plane delays",
        ),
        (
            {"plane": {"tau": 0.1, "b": [0, 1], "c1": [1, 0], "c2": [1, 0]}},
            "not a PD plane",
        ),
    ],
    ids=["no plane", "two delays", "not PD"],
)
def test_a_model_file_the_study_cannot_use_is_refused(tmp_path, change, message):
    data = {**yaml.safe_load(EQ27.read_text()), **change}
    data = {k: v for k, v in data.items() if v is not None}
    path = _write_file(tmp_path, "mine.yaml", data)
    with pytest.raises(ConfigError, match=rf"^config key 'model.file'.*{message}"):
        _config(_file_overlay(path))


def test_a_model_file_with_parameters_or_a_bad_stem_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"^config key 'model\.parameters'"):
        _config(_file_overlay(EQ27).replace("{file:", "{parameters: {J_exo: 1}, file:"))
    path = _write_file(tmp_path, "my-model.yaml", yaml.safe_load(EQ27.read_text()))
    with pytest.raises(ConfigError, match=r"^config key 'model\.file'.*stem"):
        _config(f"model: {{file: {path}}}\nnonlinear: {{enabled: false}}\n")


def test_matrix_gain_sets_are_accepted_where_unused_on_the_paper_model():
    config = _config("reflex_gains:\n  M: " + json.dumps(COUPLED) + "\n")
    assert Plan(config).scalar


# ------------------------------------------------------------------ plan
def test_the_default_plan_is_the_scalar_path_with_every_product():
    plan = Plan(_config())
    assert plan.scalar and plan.products() == frozenset(PRODUCTS)
    assert plan.notes() == []
    chunk = to_params(plan.chunk_spec("P0", 0))
    assert set(chunk) == {f.name for f in dataclasses.fields(AreaMapChunkSpec)}
    assert type(plan.aggregate_spec()) is AggregateSpec
    assert type(plan.chart_spec("fig4a")) is PanelChartSpec
    assert type(plan.tau_e_max_spec("P2")) is TauEMaxSpec
    explicit = Plan(_config("model: {name: paper, parameters: {J_exo: 0, tau_d: 0}}"))
    assert explicit.targets() == plan.targets()
    assert to_params(explicit.chunk_spec("P1", 2)) == to_params(
        plan.chunk_spec("P1", 2)
    )


def test_the_paper_model_with_an_exoskeleton_inertia_runs_the_system_path():
    plan = Plan(_config("model: {parameters: {J_exo: 5}}\nnonlinear: {enabled: false}"))
    assert not plan.scalar and plan.products() == MODEL_PRODUCTS


@pytest.mark.parametrize("name", ["activation", "double-pendulum"])
def test_a_model_study_plans_its_linear_products(name):
    plan = Plan(_config(EXAMPLES / f"{name}.yaml"))
    assert plan.products() == MODEL_PRODUCTS == {
        "area_map", "panels", "design", "tau_e_max", "sway_stats"
    }  # fmt: skip
    assert plan.charts == list(plan.panels)
    figures = [f.name for f in plan.figures()]
    assert set(figures) == {
        "fig4", "fig5", "fig6", "fig7", "tau_e_max", "design", "design_margin",
        "sway_stats",
    }  # fmt: skip
    assert plan.sway_figures == []
    given = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())["tau_e_max"]
    assert plan.tau_e_max_gains == given["gains"]
    targets = plan.targets()
    n_chunks = len(plan.gains) * len(plan.chunks)
    assert sum("/area_map/" in t for t in targets) == n_chunks
    assert sorted(t for t in targets if "/tau_e_max/" in t) == sorted(
        f"results/tau_e_max/{g}.nc" for g in given["gains"]
    )
    assert "results/tables/tau_e_max.csv" in targets
    constraint = plan.wildcard_constraints()["gains"]
    assert all(re.fullmatch(constraint, g) for g in given["gains"])
    for g in given["gains"]:
        te = plan.tau_e_max_spec(g)
        assert isinstance(te, ModelTauEMaxSpec) and te.model == plan.model
        assert json.loads(te.reflex) == plan.gain_sets[g]
        assert te.scan_points == given["scan_points"]
        assert from_params(ModelTauEMaxSpec, to_params(te)) == te
    assert sum(Path(t).name == "design.nc" for t in targets) == 1
    assert not any("/sway/" in t for t in targets)  # the nonlinear model's sways
    for absent in ("recovery", "table1", "fig2"):
        assert not any(absent in Path(t).name or f"/{absent}/" in t for t in targets)
    spec = plan.chunk_spec(plan.gains[0], 0)
    assert isinstance(spec, ModelChunkSpec) and spec.model.name == name
    assert spec.design.enabled
    assert isinstance(plan.design_aggregate_spec(), ModelDesignAggregateSpec)
    assert isinstance(plan.aggregate_spec(), ModelAggregateSpec)
    assert isinstance(plan.chart_spec(plan.charts[0]), ModelPanelChartSpec)
    assert "not planned on this model" in plan.notes()[0]


def test_gain_sets_without_reflex_pairs_have_nan_pairs():
    plan = Plan(_config(EXAMPLES / "double-pendulum.yaml"))
    assert np.isnan(plan.pair("coupled")).all()
    assert json.loads(plan.reflex("coupled")) == COUPLED
    act = Plan(_config(EXAMPLES / "activation.yaml"))
    assert act.pair("P1") == (1.8, 1.0)
    assert json.loads(act.reflex("P1")) == {"Kpb": 1.8, "Kdb": 1.0}


# ---------------------------------------------------- systems (references)
LAMS = np.array([0.3 + 2.1j, -0.7 + 5.3j, 1.9 - 0.4j])


def test_activation_combination_against_its_scalar_characteristic_function():
    """det Δ = (λ + 1/τ_a) f(λ), f the closed form of the activation model:
    f = λ² − mgl/J + S(K̄pb + K̄db λ)e^{−λτ_b}/(J(1 + τ_a λ))
        + (K_pe + K_de λ)e^{−λτ_e}/J."""
    ta, kpb, kdb, tb, te, kpe, kde = 0.04, 1.8, 1.0, 0.17, 0.09, 300.0, 80.0
    model = ModelSpec("activation", json.dumps({"tau_a": ta}))
    system = combination_system(model, {"Kpb": kpb, "Kdb": kdb}, tb, te)
    system = system.with_gains(kpe, kde)
    lam = LAMS
    J, S = C.inertia, C.torque_scale
    f = (
        lam**2
        - C.mass * C.gravity * C.length / J
        + S * (kpb + kdb * lam) * np.exp(-lam * tb) / (J * (1 + ta * lam))
        + (kpe + kde * lam) * np.exp(-lam * te) / J
    )
    np.testing.assert_allclose(system.det(lam), (lam + 1 / ta) * f, rtol=1e-12)


def test_double_pendulum_combination_against_the_second_order_form():
    """det Δ · det M = det(Mλ² − G + Cᵀ(K_P + λK_D)C e^{−λτ_b}
    + (K_pe + λK_de) Cᵀe₁e₁ᵀC e^{−λτ_e})."""
    tb, te, kpe, kde = 0.12, 0.07, 150.0, 40.0
    system = combination_system(ModelSpec("double-pendulum"), COUPLED, tb, te)
    system = system.with_gains(kpe, kde)
    M, G, Cj = double_pendulum_matrices(segments_from_body(60.0, 1.75))
    KP, KD = np.array(COUPLED["K_P"]), np.array(COUPLED["K_D"])
    e1 = np.array([[1.0], [0.0]])
    for lam in LAMS:
        Q = (
            M * lam**2
            - G
            + Cj.T @ (KP + lam * KD) @ Cj * np.exp(-lam * tb)
            + (kpe + lam * kde) * Cj.T @ e1 @ e1.T @ Cj * np.exp(-lam * te)
        )
        assert system.det(lam) * np.linalg.det(M) == pytest.approx(
            np.linalg.det(Q), rel=1e-10
        )


def test_a_model_file_combination_takes_the_study_delays():
    """eq27.yaml (P0) with τ_b and τ_e of the study: eq. 27's closed form."""
    model = ModelSpec("file", "{}", str(EQ27), file_sha256(EQ27))
    tb, te, kpe, kde = 0.15, 0.08, 200.0, 50.0
    system = combination_system(model, {}, tb, te).with_gains(kpe, kde)
    lam = LAMS
    f = (
        lam**2
        - 9.81
        + (11.1328 + 3.6064 * lam) * np.exp(-lam * tb)
        + (kpe + kde * lam) / 60.0 * np.exp(-lam * te)
    )
    np.testing.assert_allclose(system.det(lam), f, rtol=1e-5)
    stale = dataclasses.replace(model, file_sha256="0" * 64)
    with pytest.raises(ValueError, match="changed since the run was planned"):
        combination_system(stale, {}, tb, te)


# ------------------------------------------------------ jobs (references)
#: eq. 27 at P1 as a system (model paper, J_exo = 0 by the system path)
P1 = {"Kpb": 1.8, "Kdb": 1.0}


def _paper_system(tb, te):
    return combination_system(ModelSpec("paper"), P1, tb, te)


def test_system_combination_matches_the_scalar_path_of_eq_27():
    """Area from the D-subdivision of det Δ against the scalar closed form; the
    certified margin map against the scalar Galerkin roots."""
    tb, te, n = 0.2, 0.1, 21
    r = compute_combination_system(
        _paper_system(tb, te),
        tb,
        te,
        modes=14,
        resolution=n,
        window="first-quadrant",
        health_modes_offset=4,
    )
    ref = exoskeleton_region(1.8, 1.0, tb, te, constants=C)
    assert r.area == pytest.approx(ref.area, rel=1e-6)
    assert r.area_grid == pytest.approx(ref.area, rel=0.05)
    P, D = np.meshgrid(r.Kpe, r.Kde, indexing="ij")
    scalar = rightmost(assisted_model(1.8, 1.0, tb, P, D, te, C), 14)
    ok = ~scalar.flagged
    np.testing.assert_allclose(
        r.spectral_abscissa[ok], scalar.spectral_abscissa[ok], atol=1e-8
    )
    assert r.unverified_points == 0 and r.flagged_points == 0
    assert r.mode_disagreement < 1e-6 and r.max_residual < 1e-8


def test_model_panel_matches_the_scalar_panel_of_eq_27():
    tb, te = 0.2, 0.1
    ref = exoskeleton_panel("fig5a", "P1", (1.8, 1.0), tb, te, resolution=11,
                            modes=14, constants=C)  # fmt: skip
    ds = model_panel("fig5a", "P1", _paper_system(tb, te), tb, te, resolution=11,
                     modes=14, description={"model": "paper"})  # fmt: skip
    assert set(ref.data_vars) <= set(ds.data_vars)
    assert ds.attrs["stable_area"] == pytest.approx(ref.attrs["stable_area"], rel=1e-6)
    assert (ds.attrs["gains"], ds.attrs["tau_b"], ds.attrs["model"]) == (
        "P1",
        tb,
        "paper",
    )
    assert ds.spectral_abscissa.dims == ref.spectral_abscissa.dims


# ------------------------------------------------------ tasks (provenance)
def test_model_jobs_record_the_model_in_their_provenance(tmp_path):
    tiny = (
        "area_map: {gains: [coupled], tau_b: [0.1], tau_e: [0.1], resolution: 7}\n"
        "charts: {resolution: 7}\n"
    )
    plan = Plan(_config(EXAMPLES / "double-pendulum.yaml", tiny))
    chunk = tmp_path / "chunk.h5"
    run_area_map_chunk(to_params(plan.chunk_spec("coupled", 0)), str(chunk))
    with h5py.File(chunk) as h5:
        a = dict(h5.attrs)
        area = float(h5["area"][0])
    assert a["model"] == "double-pendulum"
    assert json.loads(a["reflex_gains"]) == COUPLED
    assert json.loads(a["config_json"])["model"]["name"] == "double-pendulum"
    assert np.isnan(a["Kpb_bar"]) and np.isnan(a["Kdb_bar"])
    ref = exact_area(COUPLED, 0.1, 0.1)
    assert area == pytest.approx(ref, rel=1e-6)
    out = [str(tmp_path / n) for n in ("areas.nc", "areas.csv", "health.csv")]
    ds = run_aggregate(
        to_params(plan.aggregate_spec()), {"coupled": [str(chunk)]}, *out
    )
    assert ds.attrs["model"] == "double-pendulum"
    assert json.loads(ds.attrs["model_parameters"]) == {"body_mass": 60, "height": 1.75}
    assert float(ds.area.sel(gains="coupled").squeeze()) == area
    chart = tmp_path / "fig4a.nc"
    run_chart(to_params(plan.chart_spec("fig4a")), str(chart))
    with xr.open_dataset(chart, engine="h5netcdf") as c:
        assert c.attrs["model"] == "double-pendulum"
        assert json.loads(c.attrs["reflex_gains"]) == COUPLED
        assert c.attrs["stable_area"] == pytest.approx(ref, rel=1e-6)


def exact_area(reflex, tb, te) -> float:
    """Area of the double pendulum's stable set at (τ_b, τ_e), from the region of
    the system built directly by :func:`delaystab.model.bodies.build_model`."""
    system = build_model(
        "double-pendulum", {**reflex, "tau_b": tb, "body_mass": 60, "height": 1.75},
        tau_e=te,
    )  # fmt: skip
    return stable_region(system, None, window="first-quadrant", axes=plane_axes()).area


# ------------------------------------------------------------- tau_e* jobs
def test_model_tau_e_max_job_is_the_direct_walk_in_the_scalar_layout(tmp_path):
    """The job on the double pendulum against plane_tau_max on the system built
    directly; the file, table and figure in the scalar layout, NaN pair."""
    tiny = "tau_e_max: {gains: [coupled], tau_b: [0.16], scan_points: 20}\n"
    plan = Plan(_config(EXAMPLES / "double-pendulum.yaml", tiny))
    out = tmp_path / "coupled.nc"
    run_tau_e_max(to_params(plan.tau_e_max_spec("coupled")), str(out))
    system = build_model(
        "double-pendulum",
        {**COUPLED, "tau_b": 0.16, "body_mass": 60, "height": 1.75},
        tau_e=0.5,
    )
    ref = plane_tau_max(system, scan_points=20)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.tau_b.values.tolist() == [0.16]
        assert ref.tau_e_max is not None
        assert float(ds.tau_e_max[0]) == ref.tau_e_max
        assert int(ds.unbounded[0]) == 0
        assert int(ds.certified[0]) == int(ref.certified) == 1
        assert (float(ds.witness_Kpe[0]), float(ds.witness_Kde[0])) == ref.witness
        assert str(ds.intervals.values[0]) == ";".join(
            f"{a:.6f}-{b:.6f}" for a, b in ref.intervals
        )
        for v in ("tau_e_max", "certified", "witness_Kpe", "intervals"):
            assert ds[v].attrs["long_name"]
        assert ds.tau_e_max.attrs["units"] == "s"
        assert ds.attrs["model"] == "double-pendulum"
        assert json.loads(ds.attrs["reflex_gains"]) == COUPLED
        assert json.loads(ds.attrs["config_json"])["model"]["name"] == "double-pendulum"
        assert np.isnan(ds.attrs["Kpb_bar"]) and np.isnan(ds.attrs["Kdb_bar"])
    table = tmp_path / "tau_e_max.csv"
    run_table_tau_e_max([str(out)], str(table))
    with open(table) as fh:
        (row,) = list(csv.DictReader(fh))
    assert row["gains"] == "coupled" and row["Kpb_bar"] == "nan"
    assert float(row["tau_e_max_s"]) == ref.tau_e_max and row["certified"] == "1"
    (job,) = [j for j in plan.figures() if j.name == "tau_e_max"]
    png = tmp_path / "tau_e_max.png"
    run_figure(to_params(job.spec), {"table": str(table)}, [str(png)])
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_eq_27_tau_e_max_on_the_system_path_matches_the_scalar_walk(tmp_path):
    """τ_e* of eq. 27 by the system walk (the model file eq27.yaml, P0; the
    ``paper`` model with J_exo = 0 through a model spec, P2) against the scalar
    witness walk: the same verdict, τ_e* within twice the bisection tolerance."""
    tiny = "tau_e_max: {gains: [eq27], tau_b: [0.2], scan_points: 20}\n"
    plan = Plan(_config(_file_overlay(EQ27), tiny))
    spec = plan.tau_e_max_spec("eq27")
    assert isinstance(spec, ModelTauEMaxSpec) and spec.model.name == "file"
    run_tau_e_max(to_params(spec), str(tmp_path / "eq27.nc"))
    paper = dataclasses.replace(
        spec,
        gains="P2",
        pair=(3.5, 1.6),
        model=ModelSpec("paper", json.dumps({"J_exo": 0, "tau_d": 0})),
        reflex=json.dumps({"Kpb": 3.5, "Kdb": 1.6}),
    )
    run_tau_e_max(to_params(paper), str(tmp_path / "P2.nc"))
    # P0 at τ_b = 0.2 s holds the body unassisted (τ_e* unbounded), P2 does not
    for name, (kpb, kdb), bounded in (
        ("eq27", (2.13, 0.69), False),
        ("P2", (3.5, 1.6), True),
    ):
        ref = tau_e_max(kpb, kdb, 0.2, constants=C, scan_points=20)
        assert (ref.tau_e_max is not None) == bounded
        with xr.open_dataset(tmp_path / f"{name}.nc", engine="h5netcdf") as ds:
            assert int(ds.unbounded[0]) == int(not bounded)
            if bounded:
                got = float(ds.tau_e_max[0])
                assert got == pytest.approx(ref.tau_e_max, abs=2e-5)
            else:
                assert np.isnan(float(ds.tau_e_max[0]))
            assert int(ds.certified[0]) == int(ref.certified) == 1
            assert ds.attrs["model"] == ("file" if name == "eq27" else "paper")
