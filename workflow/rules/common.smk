# Helpers shared by the rules: config checks, the chunking of the area map, and
# the targets of `rule all`. No rule is defined here.
from delaystab.config import axis_values, check_config, chunk_combinations

# Fail before any job starts, with a message naming the key (issue: bad configs).
check_config(config)

FORMATS = config.get("figures", {}).get("formats", ["png", "pdf"])
AREA = config["area_map"]
TAU_B = axis_values("area_map.tau_b", AREA["tau_b"])
TAU_E = axis_values("area_map.tau_e", AREA["tau_e"])
CHUNK_SIZE = AREA.get("chunk_size", 75)
CHUNKS = chunk_combinations(TAU_B, TAU_E, CHUNK_SIZE)
GAINS = list(AREA["gains"])
CHART_PANELS = {
    "fig2": None,
    "fig3b": None,
    **{
        f"fig4{chr(97 + i)}": p
        for i, p in enumerate(config.get("charts", {}).get("fig4", []))
    },
    **{
        f"fig5{chr(97 + i)}": p
        for i, p in enumerate(config.get("charts", {}).get("fig5", []))
    },
}
TAU_E_MAX = config.get("tau_e_max", {})
TAU_E_MAX_GAINS = list(TAU_E_MAX.get("gains", GAINS))


wildcard_constraints:
    gains="[A-Za-z0-9_]+",
    chunk=r"\d\d\d\d+",
    chart="fig2|fig3b|fig4[a-z]|fig5[a-z]",
    ext="png|pdf|svg",


def chunk_id(k):
    return f"{k:04d}"


def chunk_files(gains):
    return [
        f"results/area_map/{gains}/chunk_{chunk_id(k)}.h5" for k in range(len(CHUNKS))
    ]


def all_chunk_files(wildcards=None):
    return {g: chunk_files(g) for g in GAINS}


def chunk_spec(wildcards):
    """Everything one area-map job depends on (a change reruns just that job)."""
    k = int(wildcards.chunk)
    pair = config["reflex_gains"][wildcards.gains]
    return {
        "gains": wildcards.gains,
        "pair": [float(pair[0]), float(pair[1])],
        "chunk": k,
        "combos": [[float(TAU_B[i]), float(TAU_E[j])] for i, j in CHUNKS[k]],
        "modes": int(config["galerkin"]["modes"]),
        "resolution": int(AREA.get("resolution", 101)),
        "window": AREA.get("window", "first-quadrant"),
        "health_modes_offset": int(AREA.get("health_modes_offset", 4)),
        "constants": dict(config["constants"]),
    }


def aggregate_spec(wildcards):
    return {
        "gains": {g: [float(v) for v in config["reflex_gains"][g]] for g in GAINS},
        "tau_b": [float(t) for t in TAU_B],
        "tau_e": [float(t) for t in TAU_E],
        "resolution": int(AREA.get("resolution", 101)),
        "modes": int(config["galerkin"]["modes"]),
        "health": dict(config.get("health", {})),
        "config": config,
    }


def chart_spec(wildcards):
    """What one chart depends on: only the gain sets it shows."""
    charts = config.get("charts", {})
    panel = CHART_PANELS.get(wildcards.chart)
    if wildcards.chart == "fig3b":
        shown = charts.get("fig3b", {}).get("points", [])
    elif panel is not None:
        shown = [panel["gains"]]
    else:
        shown = []
    return {
        "chart": wildcards.chart,
        "resolution": int(charts.get("resolution", 201)),
        "modes": int(config["galerkin"]["modes"]),
        "constants": dict(config["constants"]),
        "fig2": charts.get("fig2", {}) if wildcards.chart == "fig2" else {},
        "fig3b": charts.get("fig3b", {}) if wildcards.chart == "fig3b" else {},
        "panel": panel,
        "reflex_gains": {
            k: [float(v) for v in config["reflex_gains"][k]] for k in shown
        },
    }


def tau_e_max_spec(wildcards):
    pair = config["reflex_gains"][wildcards.gains]
    tb = axis_values("tau_e_max.tau_b", TAU_E_MAX.get("tau_b", AREA["tau_b"]))
    return {
        "gains": wildcards.gains,
        "pair": [float(pair[0]), float(pair[1])],
        "tau_b": [float(t) for t in tb],
        "scan_points": int(TAU_E_MAX.get("scan_points", 100)),
        "constants": dict(config["constants"]),
    }


def figure_spec(wildcards=None):
    return {
        "dpi": int(config.get("figures", {}).get("dpi", 150)),
        "constants": dict(config["constants"]),
        "reflex_gains": {
            k: [float(v) for v in p] for k, p in config["reflex_gains"].items()
        },
        "fig3b": config.get("charts", {}).get("fig3b", {}),
        "modes": int(config["galerkin"]["modes"]),
        "tau_b": [float(TAU_B[0]), float(TAU_B[-1])],
        "tau_e": [float(TAU_E[0]), float(TAU_E[-1])],
        "fig6_gains": GAINS[0],
    }


def chart_files(prefix):
    return [f"results/charts/{c}.nc" for c in CHART_PANELS if c.startswith(prefix)]


def figure_files(name):
    return [f"results/figures/{name}.{ext}" for ext in FORMATS]


def all_targets():
    targets = [
        "results/areas.nc",
        "results/tables/areas.csv",
        "results/tables/table1.csv",
        "results/tables/convergence.csv",
        "results/tables/tau_e_max.csv",
    ]
    for name in ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "tau_e_max"):
        targets += figure_files(name)
    return targets
