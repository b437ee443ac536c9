"""Config edits and the jobs they rerun: each spec holds exactly what its job uses.

After one complete tiny run, each edit below is dry-run on top of it and the set
of rules Snakemake plans must be exactly the expected one: a setting reruns the
jobs that depend on it and nothing else.
"""

from __future__ import annotations

import pytest

from .conftest import TINY, planned_rules, snakemake

pytestmark = pytest.mark.workflow

FIGURES = {
    "figure_2",
    "figure_3",
    "figure_4",
    "figure_5",
    "figure_6",
    "figure_7",
    "figure_tau_e_max",
    "figure_sway4",
    "figure_sway5",
    "figure_recovery",
    "figure_design",
    "figure_design_margin",
    "figure_sway_stats",
}
#: What the design keys rerun. The design runs inside the area-map jobs (they
#: start from the margin maps those jobs compute, for free), so a design key
#: reruns those jobs, and with them everything that reads the chunk files: both
#: aggregates, Fig. 6 (chunks), Fig. 7 (areas.nc) and the design figures. The
#: areas and maps they rewrite are the same numbers as before.
DESIGN_RERUNS = {
    "area_map_chunk",
    "aggregate_areas",
    "aggregate_design",
    "figure_6",
    "figure_7",
    "figure_design",
    "figure_design_margin",
}
SWAY = {"sway", "figure_sway4", "figure_sway5"}
RECOVERY = {"recovery_chunk", "aggregate_recovery", "figure_recovery"}
#: The sway maps under noise (they also take the design's search settings).
SWAY_STATS = {"sway_stats", "figure_sway_stats"}

# (yaml overlay on tiny.yaml, rules that must rerun); `all` always reruns when
# anything does.
RERUNS = [
    ("figures:\n  dpi: 81\n", FIGURES),
    # P2 is shown by its area map, the aggregate, chart fig5b, the Fig. 3b points
    # and its tau_e* job, the sway and recovery map of panel fig5b; not by fig2,
    # Fig. 4 (P0), Fig. 6 (P0) or the tables
    (
        "reflex_gains:\n  P2: [3.4, 1.6]\n",
        {
            "area_map_chunk",
            "aggregate_areas",
            "chart",
            "tau_e_max",
            "table_tau_e_max",
            "figure_3",
            "figure_5",
            "figure_7",
            "figure_tau_e_max",
            "sway",
            "figure_sway5",
            *RECOVERY,
            "aggregate_design",
            "figure_design",
            "figure_design_margin",
            *SWAY_STATS,
        },
    ),
    # the recovery figure draws the linear boundary from the Fig. 5 charts
    (
        "charts:\n  resolution: 21\n",
        {"chart", "figure_2", "figure_3", "figure_4", "figure_5", "figure_recovery"},
    ),
    ("health:\n  max_area_disagreement: 0.05\n", {"aggregate_areas", "figure_7"}),
    (
        "tau_e_max:\n  scan_points: 12\n",
        {"tau_e_max", "table_tau_e_max", "figure_tau_e_max"},
    ),
    # the body constants enter every model but the pendulum's (fig2)
    (
        "constants:\n  mass: 61\n",
        {
            "area_map_chunk",
            "aggregate_areas",
            "chart",
            "tau_e_max",
            "table_tau_e_max",
            "table_convergence",
            "aggregate_design",
            *(FIGURES - {"figure_2"}),
            *SWAY,
            *RECOVERY,
            "sway_stats",
        },
    ),
    ("design:\n  rounds: 21\n", DESIGN_RERUNS | SWAY_STATS),
    ("design:\n  tau_max: 0.9\n", DESIGN_RERUNS),
    # the starting map of the design command only: no job uses it
    ("design:\n  grid: 51\n", set()),
    # off: the chunks are recomputed without the design, nothing reads them anew
    (
        "design:\n  enabled: false\n",
        {"area_map_chunk", "aggregate_areas", "figure_6", "figure_7"},
    ),
    ("figures:\n  formats: [png]\n", set()),
    # the nonlinear keys rerun only the nonlinear jobs that use them
    ("nonlinear:\n  basin:\n    resolution: 4\n", RECOVERY),
    ("nonlinear:\n  basin:\n    torque_limits: [null, 25]\n", RECOVERY),
    ("nonlinear:\n  horizon: 5\n", RECOVERY),
    ("nonlinear:\n  sway:\n    t_end: 2.5\n", SWAY),
    ("nonlinear:\n  theta_fall: 0.13\n", SWAY | RECOVERY),
    ("nonlinear:\n  gravity: sin\n", SWAY | RECOVERY),
    ("nonlinear:\n  enabled: false\n", set()),
    ("sway_stats:\n  resolution: 9\n", SWAY_STATS),
    ("sway_stats:\n  noise: {tau: 0.1}\n", SWAY_STATS),
    ("sway_stats:\n  enabled: false\n", set()),
]


@pytest.mark.parametrize(("overlay", "expected"), RERUNS, ids=[r[0] for r in RERUNS])
def test_a_config_edit_reruns_exactly_the_jobs_that_use_it(
    tiny_run, tmp_path, overlay, expected
):
    edit = tmp_path / "edit.yaml"
    edit.write_text(overlay)
    out = snakemake(tiny_run, "-n", "--configfile", str(TINY), str(edit))
    planned = set(planned_rules(out.stdout + out.stderr)) - {"all"}
    assert planned == expected, out.stdout[-3000:]


def test_the_unchanged_config_reruns_nothing(tiny_run):
    out = snakemake(tiny_run, "-n", "--configfile", str(TINY))
    assert planned_rules(out.stdout + out.stderr) == {}
    assert "Nothing to be done" in out.stdout + out.stderr


def test_editing_one_gain_set_reruns_only_its_chunks_and_charts(tiny_run, tmp_path):
    edit = tmp_path / "edit.yaml"
    edit.write_text("reflex_gains:\n  P2: [3.4, 1.6]\n")
    out = snakemake(tiny_run, "-n", "--configfile", str(TINY), str(edit))
    jobs = [ln.strip() for ln in out.stdout.splitlines() if "wildcards:" in ln]
    chunks = [j for j in jobs if "chunk=" in j]
    charts = [j for j in jobs if "chart=" in j]
    assert chunks and all("gains=P2" in j for j in chunks), jobs
    assert sorted(charts) == ["wildcards: chart=fig3b", "wildcards: chart=fig5b"]
