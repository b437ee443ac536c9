"""The sway-statistics job of a model study: its plan, its config checks and the
task end to end on a tiny grid (the maps themselves: tests/unit/study/
test_sway_model.py)."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest
import xarray as xr

from delaystab.model.bodies import build_model
from delaystab.stochastic.sway import stationary_sway_system
from delaystab.stochastic.transfer import model_channels
from delaystab.workflow.config import ConfigError
from delaystab.workflow.plan import Plan
from delaystab.workflow.specs import (
    ModelSwayStatsSpec,
    SwayStatsSpec,
    from_params,
    to_params,
)
from delaystab.workflow.tasks.sway_stats import run_sway_stats

from .modelstudies import COUPLED, EQ27, EXAMPLES
from .modelstudies import merged_config as _config


def test_the_default_plan_keeps_the_scalar_sway_spec():
    spec = Plan(_config()).sway_stats_spec()
    assert type(spec) is SwayStatsSpec
    assert set(to_params(spec)) == {f.name for f in dataclasses.fields(SwayStatsSpec)}


@pytest.mark.parametrize("name", ["activation", "double-pendulum"])
def test_a_model_study_plans_the_sway_job_with_its_model(name):
    plan = Plan(_config(EXAMPLES / f"{name}.yaml"))
    targets = plan.targets()
    for f in ("results/sway_stats.nc", "results/tables/sway.csv"):
        assert f in targets
    assert any(t.startswith("results/figures/sway_stats.") for t in targets)
    spec = plan.sway_stats_spec()
    assert isinstance(spec, ModelSwayStatsSpec) and spec.model == plan.model
    names = sorted({p[1] for p in spec.panels})
    assert [g for g, _ in spec.reflex] == names
    for g, r in spec.reflex:
        assert json.loads(r) == plan.gain_sets[g]
    # the panels are the Fig. 4/5 panels of the study
    assert [p[0] for p in spec.panels] == list(plan.panels)
    assert from_params(ModelSwayStatsSpec, to_params(spec)) == spec
    assert "sway_stats" not in plan.notes()[0].split("not planned on this model")[1]


def test_sway_off_on_a_model_plans_no_sway_job():
    config = _config(EXAMPLES / "activation.yaml", "sway_stats: {enabled: false}")
    assert not any("sway" in t for t in Plan(config).targets())


@pytest.mark.parametrize(
    ("overlay", "message"),
    [
        ("sway_stats: {output: cop}", "double-pendulum defines the sway outputs "
         "theta, com"),
        ("sway_stats: {panels: [{gains: P0, tau_b: 0.1, tau_e: 0.1}]}",
         "reflex_gains.P0 is a pair"),
    ],
    ids=["cop", "pair gain set"],
)  # fmt: skip
def test_a_sway_study_the_double_pendulum_cannot_run_is_refused(overlay, message):
    key = "output" if "output" in overlay else r"panels\[0\]\.gains"
    with pytest.raises(ConfigError, match=rf"^config key 'sway_stats\.{key}'"):
        _config(EXAMPLES / "double-pendulum.yaml", overlay)
    with pytest.raises(ConfigError, match=message):
        _config(EXAMPLES / "double-pendulum.yaml", overlay)


def test_a_model_file_study_has_theta_only():
    overlay = (
        f"model: {{file: {EQ27}}}\nnonlinear: {{enabled: false}}\n"
        "area_map: {gains: [eq27]}\ntau_e_max: {gains: [eq27]}\n"
        "charts:\n  fig4: [{gains: eq27, tau_b: 0.2, tau_e: 0.1}]\n"
        "  fig5: [{gains: eq27, tau_b: 0.2, tau_e: 0.067}]\n"
    )
    plan = Plan(_config(overlay))
    assert dict(plan.sway_stats_spec().reflex) == {"eq27": "{}"}
    with pytest.raises(ConfigError, match=r"^config key 'sway_stats\.output'"):
        _config(overlay, "sway_stats: {output: com}")


def test_the_task_writes_a_self_describing_model_file(tmp_path):
    tiny = (
        "sway_stats: {resolution: 5, output: com, panels: [{gains: coupled, "
        "tau_b: 0.1, tau_e: 0.1}]}\ndesign: {rounds: 4, starts: 2}\n"
        "galerkin: {modes: 10}\n"
    )
    plan = Plan(_config(EXAMPLES / "double-pendulum.yaml", tiny))
    nc, table = tmp_path / "sway_stats.nc", tmp_path / "sway.csv"
    run_sway_stats(to_params(plan.sway_stats_spec()), str(nc), str(table))
    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        assert ds.attrs["model"] == "double-pendulum"
        assert json.loads(ds.attrs["reflex_gains"]) == {"coupled": COUPLED}
        assert json.loads(ds.attrs["config_json"])["model"]["name"] == "double-pendulum"
        assert ds.attrs["output"] == "com" and ds.rms.attrs["units"] == "m"
        for v in ("rms", "mean_velocity", "status", "unassisted_rms", "least_rms"):
            assert ds[v].attrs["long_name"], v
        rms = ds.rms.values[0]
        i, j = np.argwhere(np.isfinite(rms))[0]
        kpe, kde = float(ds.Kpe[0, i]), float(ds.Kde[0, j])
        least = float(ds.least_rms[0])
    # one point against the gate on the system built here
    system = build_model(
        "double-pendulum",
        {**COUPLED, "body_mass": 60, "height": 1.75, "tau_b": 0.1},
        tau_e=0.1,
        gains=(kpe, kde),
    )
    ch = model_channels("double-pendulum", None, "com")
    ref = stationary_sway_system(system, ch.noise_b, ch.output_c, modes=10)
    assert rms[i, j] == pytest.approx(float(ref.measures.values["rms"]), rel=1e-9)
    with table.open() as f:
        rows = list(csv.reader(f))
    assert rows[1][0] == "sway_a" and rows[1][4] == "com"
    assert float(rows[1][8]) == least
