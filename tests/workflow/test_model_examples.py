"""The example studies of config/examples, run for real on tiny grids.

Each runs ``snakemake -j2 --configfile config/examples/X.yaml`` with a tiny
override (tests/workflow/tiny-X.yaml) in a throw-away copy of the repository; the
areas are checked against the exact region of the model built directly, τ_e*
against the plane-delay walk on that system, and every result file names the
model.
"""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import xarray as xr

from delaystab.geometry.regions import stable_region
from delaystab.geometry.tau_e_max import plane_tau_max
from delaystab.model.bodies import build_model
from delaystab.study.areamap_model import plane_axes

from .conftest import ROOT, copy_workflow, planned_rules, snakemake

pytestmark = pytest.mark.slow

COUPLED = {
    "K_P": [[834.4, 154.3], [160.0, 137.8]],
    "K_D": [[140.0, 31.0], [42.0, 26.0]],
}
#: example -> (gain set, model parameters of that set) checked exactly
CHECKED = {
    "activation": ("P1", {"tau_a": 0.04, "Kpb": 1.8, "Kdb": 1.0}),
    "double-pendulum": ("coupled", {**COUPLED, "body_mass": 60, "height": 1.75}),
}
#: example -> (gain set, its model parameters, τ_b) of the tiny τ_e* study
TAU_E_MAX = {
    "activation": ("P3", {"tau_a": 0.04, "Kpb": 3.5, "Kdb": 0.4}, 0.2),
    "double-pendulum": ("coupled", CHECKED["double-pendulum"][1], 0.14),
}


@pytest.mark.parametrize("name", sorted(CHECKED))
def test_an_example_study_runs_and_records_its_model(tmp_path, name):
    wd = copy_workflow(tmp_path / "repo")
    args = ["--configfile", f"config/examples/{name}.yaml",
            f"tests/workflow/tiny-{name}.yaml"]  # fmt: skip
    dry = snakemake(wd, "-n", *args)
    rules = planned_rules(dry.stdout)
    assert set(rules) == {
        "area_map_chunk", "chart", "aggregate_areas", "aggregate_design",
        "figure_4", "figure_5", "figure_6", "figure_7", "figure_design",
        "figure_design_margin", "tau_e_max", "table_tau_e_max",
        "figure_tau_e_max", "sway_stats", "figure_sway_stats", "all",
    }  # fmt: skip
    assert "not planned on this model" in dry.stdout
    snakemake(wd, "-j2", *args)
    results = wd / "results"
    gains, params = CHECKED[name]
    tb, te = (0.2, 0.1) if name == "activation" else (0.14, 0.05)
    system = build_model(name, {**params, "tau_b": tb}, tau_e=te)
    exact = stable_region(system, None, window="first-quadrant", axes=plane_axes())
    with xr.open_dataset(results / "areas.nc", engine="h5netcdf") as ds:
        assert ds.attrs["model"] == name
        area = float(ds.area.sel(gains=gains, tau_b=tb, tau_e=te))
        assert int(ds.health.sel(gains=gains, tau_b=tb, tau_e=te)) == 0
    assert area == pytest.approx(exact.area, rel=1e-6)
    chunk = results / "area_map" / gains / "chunk_0000.h5"
    with h5py.File(chunk) as h5:
        assert h5.attrs["model"] == name
        assert json.loads(h5.attrs["config_json"])["model"]["name"] == name
    for chart in ("fig4a", "fig5a"):
        with xr.open_dataset(results / "charts" / f"{chart}.nc") as ds:
            assert ds.attrs["model"] == name
    with xr.open_dataset(results / "sway_stats.nc", engine="h5netcdf") as ds:
        assert ds.attrs["model"] == name
        assert json.loads(ds.attrs["config_json"])["model"]["name"] == name
        assert list(ds.panel.values) == ["fig4a", "fig5a"]
        for v in ("rms", "mean_velocity", "unassisted_rms", "least_rms", "status"):
            assert ds[v].attrs["long_name"], v
        assert ds.rms.attrs["units"] == "rad"
        assert ds.Kpe.attrs["units"] and ds.Kde.attrs["units"]
        assert int((ds.status == 0).sum()) > 0
        assert ds.rms.sizes["i_Kpe"] == 7
    assert (results / "tables" / "sway.csv").stat().st_size > 0
    for fig in ("fig4", "fig5", "fig6", "fig7", "tau_e_max", "sway_stats"):
        assert (results / "figures" / f"{fig}.png").stat().st_size > 0
    check_tau_e_max(results, name)
    with xr.open_dataset(results / "design.nc", engine="h5netcdf") as ds:
        assert ds.attrs["model"] == name
        d = ds.sel(gains=gains, tau_b=tb, tau_e=te)
        alpha, verified = float(d.alpha_opt), int(d.verified)
    with h5py.File(chunk) as h5:
        i = list(h5["tau_b"][()]).index(tb) if "tau_b" in h5 else 0
        best = float(np.nanmin(h5["spectral_abscissa"][i]))
    # the optimum is verified and no slower than the best point of its map
    assert verified == 1
    assert alpha <= best + 1e-9
    assert (ROOT / "config" / "examples" / f"{name}.yaml").exists()


def check_tau_e_max(results, name: str) -> None:
    """The τ_e* file is self-describing, names the model, and holds what
    plane_tau_max gives on the system built directly (certified where it is)."""
    gains, params, tb = TAU_E_MAX[name]
    system = build_model(name, {**params, "tau_b": tb}, tau_e=0.5)
    ref = plane_tau_max(system, scan_points=20)
    assert ref.tau_e_max is not None
    with xr.open_dataset(results / "tau_e_max" / f"{gains}.nc") as ds:
        assert ds.attrs["model"] == name
        assert json.loads(ds.attrs["config_json"])["model"]["name"] == name
        for v in ("tau_e_max", "unbounded", "certified", "intervals"):
            assert ds[v].attrs["long_name"] and "units" in ds[v].attrs
        assert ds.tau_b.attrs["units"] == "s"
        assert float(ds.tau_e_max.sel(tau_b=tb)) == ref.tau_e_max
        assert int(ds.certified.sel(tau_b=tb)) == int(ref.certified)
    table = (results / "tables" / "tau_e_max.csv").read_text().splitlines()
    assert table[0].startswith("gains,Kpb_bar,Kdb_bar,tau_b_s,tau_e_max_s")
    assert len(table) == 2 and table[1].startswith(f"{gains},")
