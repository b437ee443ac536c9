"""The plan of a run: names, specs, files, wildcard constraints, targets."""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest

from delaystab.store import layout
from delaystab.workflow.config import validate_config
from delaystab.workflow.plan import FIGURES, Plan, panel_names

from .test_config import BASE


def _plan(**overrides) -> Plan:
    config = copy.deepcopy(BASE)
    config.update(overrides)
    validate_config(config)
    return Plan(config)


def test_panel_names_never_run_out_of_letters():
    names = panel_names("fig4", 28)
    assert names[:3] == ["fig4a", "fig4b", "fig4c"]
    assert names[25:] == ["fig4z", "fig4aa", "fig4ab"]
    assert len(set(names)) == 28 and all(n.isalnum() for n in names)


def test_wildcards_accept_exactly_the_configured_names():
    plan = _plan()
    wc = plan.wildcard_constraints()
    assert re.fullmatch(wc["gains"], "P2") and not re.fullmatch(wc["gains"], "P4")
    assert re.fullmatch(wc["chart"], "fig5c") and not re.fullmatch(wc["chart"], "fig4d")
    assert re.fullmatch(wc["chunk"], "0002") and not re.fullmatch(wc["chunk"], "0003")


def test_chunks_cover_every_combination_once():
    plan = _plan()
    combos = [
        c for k in range(len(plan.chunks)) for c in plan.chunk_spec("P0", k).combos
    ]
    grid = {(float(b), float(e)) for b in plan.tau_b for e in plan.tau_e}
    assert len(combos) == len(grid) == 225 and set(combos) == grid
    assert plan.chunk_files("P0")[2] == "results/" + layout.chunk_file("P0", 2)


def test_specs_hold_only_what_their_job_uses():
    plan = _plan()
    fig5b = plan.chart_spec("fig5b")
    assert fig5b.gains == "P2" and fig5b.pair == (3.5, 1.6) and fig5b.tau_e == 0.071
    fig2 = plan.chart_spec("fig2")
    assert not hasattr(fig2, "constants")  # the pendulum has its own parameters
    assert plan.tau_e_max_spec("P2").scan_points == 100
    assert plan.aggregate_spec().gains[0] == ("P0", (2.13, 0.69))


def test_figure_6_reads_exactly_the_chunks_of_its_corners():
    plan = _plan()
    (fig6,) = [j for j in plan.figures() if j.name == "fig6"]
    # 15 x 15 combinations in chunks of 75: corners in chunks 0 and 2
    assert fig6.inputs["chunks"] == [plan.chunk_files("P0")[k] for k in (0, 2)]
    assert fig6.spec.options["tau_b"] == [0.075, 0.256]
    assert fig6.spec.options["tau_e"] == [0.055, 0.124]


def test_the_figure_table_and_the_targets():
    plan = _plan()
    jobs = plan.figures()
    assert [j.name for j in jobs] == [row[0] for row in FIGURES]
    assert all(j.outputs == plan.figure_files(j.name) for j in jobs)
    targets = plan.targets()
    assert "results/areas.nc" in targets and "results/figures/fig7.pdf" in targets
    # every file the run writes: 4 x 3 chunks, 8 charts, 4 tau_e* files, areas.nc,
    # 5 tables, 2 formats of every figure; and the nonlinear model's 2 sways,
    # 3 recovery chunks, recovery.nc and its table; design.nc and its table;
    # sway_stats.nc and its table
    assert set(plan.data_files()) <= set(targets)
    n = 12 + 8 + 4 + 1 + 5 + 2 * len(FIGURES) + 2 + 3 + 1 + 1 + 2 + 2
    assert len(targets) == n == len(set(targets))


def test_fig3_marks_the_configured_points():
    plan = _plan(charts={"fig3b": {"points": ["P1"]}})
    (fig3,) = [j for j in plan.figures() if j.name == "fig3"]
    assert fig3.spec.options == {"points": {"P1": [1.8, 1.0]}}
    assert np.isclose(plan.convergence_spec().pair, (2.13, 0.69)).all()


def test_convergence_falls_back_to_the_papers_p0():
    config = copy.deepcopy(BASE)
    config["reflex_gains"] = {"Q": [2.0, 0.7]}
    config["area_map"] = {"gains": ["Q"]}
    config["tau_e_max"] = {"gains": ["Q"]}
    config["charts"] = {
        "fig3b": {"points": ["Q"]},
        "fig4": [{"gains": "Q", "tau_b": 0.2, "tau_e": 0.1}],
        "fig5": [{"gains": "Q", "tau_b": 0.2, "tau_e": 0.1}],
    }
    validate_config(config)
    assert Plan(config).convergence_spec().pair == pytest.approx((2.13, 0.69))
