"""The rule tasks, run as the scripts run them, on tiny specs."""

from __future__ import annotations

import copy
import csv

import h5py
import numpy as np
import pytest
import xarray as xr

from delaystab.geometry.regions import exoskeleton_region
from delaystab.store import layout
from delaystab.workflow import tasks
from delaystab.workflow.config import validate_config
from delaystab.workflow.plan import Plan
from delaystab.workflow.specs import to_params

from .test_config import BASE


@pytest.fixture(scope="module")
def plan():
    config = copy.deepcopy(BASE)
    config["area_map"] = {
        "gains": ["P0", "P2"],
        "tau_b": [0.2],
        "tau_e": [0.06, 0.1],
        "resolution": 9,
        "chunk_size": 2,
    }
    config["charts"] = {"resolution": 7}
    config["tau_e_max"] = {"gains": ["P2"], "tau_b": [0.2], "scan_points": 20}
    validate_config(config)
    return Plan(config)


@pytest.fixture(scope="module")
def results(plan, tmp_path_factory):
    """Chunks and the aggregate of the tiny plan, written by the tasks."""
    root = tmp_path_factory.mktemp("tasks")
    for gains in plan.gains:
        for k, path in enumerate(plan.chunk_files(gains)):
            tasks.run_area_map_chunk(to_params(plan.chunk_spec(gains, k)), root / path)
    out = {n: root / f"results/{n}" for n in ("areas.nc", "areas.csv", "health.csv")}
    chunks = {g: [root / p for p in plan.chunk_files(g)] for g in plan.gains}
    tasks.run_aggregate(
        to_params(plan.aggregate_spec()),
        chunks,
        out["areas.nc"],
        out["areas.csv"],
        out["health.csv"],
    )
    return root


def test_chunk_and_aggregate(results):
    with xr.open_dataset(results / "results/areas.nc", engine="h5netcdf") as ds:
        assert ds.area.shape == (2, 1, 2)
        ref = exoskeleton_region(2.13, 0.69, 0.2, 0.1).area
        assert float(ds.area.sel(gains="P0", tau_b=0.2, tau_e=0.1)) == ref
    with h5py.File(results / "results" / layout.chunk_file("P0", 0)) as f:
        spec = f.attrs["config_json"]
        assert '"chunk": 0' in spec and '"resolution": 9' in spec
        assert f["spectral_abscissa"].shape == (2, 9, 9)
    with open(results / "results/areas.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 4


def test_health_warnings_name_only_the_exceeded_tolerances(plan, results, capsys):
    params = to_params(plan.aggregate_spec())
    params["health"]["max_area_disagreement"] = 0.0
    chunks = {g: [results / p for p in plan.chunk_files(g)] for g in plan.gains}
    out = results / "strict"
    tasks.run_aggregate(params, chunks, out / "a.nc", out / "a.csv", out / "h.csv")
    text = capsys.readouterr().out
    assert "WARNING numerical health: gains=P0 tau_b=0.2 tau_e=0.1 " in text
    assert "(mask 8: area_disagreement)" in text
    assert "polish_residual" not in text


def test_charts_tables_and_tau_e_max(plan, tmp_path):
    tasks.run_chart(to_params(plan.chart_spec("fig5b")), tmp_path / "c.nc")
    with xr.open_dataset(tmp_path / "c.nc", engine="h5netcdf") as ds:
        assert ds.attrs["gains"] == "P2" and ds.spectral_abscissa.shape == (7, 7)
    tasks.run_table1(tmp_path / "t1.csv")
    assert len((tmp_path / "t1.csv").read_text().splitlines()) == 13
    tasks.run_convergence(to_params(plan.convergence_spec()), tmp_path / "cv.csv")
    rows = (tmp_path / "cv.csv").read_text().splitlines()
    assert rows[0] == "modes,abs_D_lambda_N" and len(rows) == 20
    tasks.run_tau_e_max(to_params(plan.tau_e_max_spec("P2")), tmp_path / "P2.nc")
    tasks.run_table_tau_e_max([tmp_path / "P2.nc"], tmp_path / "te.csv")
    with open(tmp_path / "te.csv") as fh:
        (row,) = list(csv.DictReader(fh))
    assert 0.0705 <= float(row["tau_e_max_s"]) <= 0.0725


def test_figures_from_the_written_files(plan, results, tmp_path):
    (fig7,) = [j for j in plan.figures() if j.name == "fig7"]
    tasks.run_figure(
        to_params(fig7.spec),
        {"areas": str(results / "results/areas.nc")},
        [str(tmp_path / "fig7.png")],
    )
    assert (tmp_path / "fig7.png").read_bytes()[:4] == b"\x89PNG"
    (fig6,) = [j for j in plan.figures() if j.name == "fig6"]
    chunks = [str(results / p) for p in fig6.inputs["chunks"]]
    tasks.run_figure(
        to_params(fig6.spec), {"chunks": chunks}, [str(tmp_path / "6.png")]
    )
    assert (tmp_path / "6.png").exists()
    assert not np.any([p.name.endswith(".tmp") for p in tmp_path.iterdir()])


def test_every_task_is_exported_and_loads_from_its_module():
    for name, module in tasks.MODULES.items():
        func = getattr(tasks, name)
        assert func.__module__ == f"delaystab.workflow.tasks.{module}", name
    assert set(tasks.__all__) == set(tasks.MODULES)
    with pytest.raises(AttributeError, match="run_nothing"):
        tasks.run_nothing  # noqa: B018


@pytest.mark.parametrize(
    ("task", "absent"),
    [
        # an area-map job writes HDF5 and draws nothing
        ("run_area_map_chunk", ("matplotlib", "xarray", "pandas")),
        # a chart or tau_e* job needs no design engine and draws nothing
        ("run_chart", ("matplotlib", "scipy.optimize", "delaystab.design")),
        ("run_tau_e_max", ("matplotlib", "scipy.optimize", "delaystab.design")),
        # a figure job reads files: no numerics, no geometry engine
        ("run_figure", ("numba", "shapely", "delaystab.spectrum")),
    ],
)
def test_a_job_imports_only_what_its_rule_needs(task, absent):
    import subprocess
    import sys

    code = (
        "import sys\n"
        f"from delaystab.workflow.tasks import {task}\n"
        f"print(' '.join(m for m in {absent!r} if m in sys.modules))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "", f"{task} imports {out.stdout.strip()}"
