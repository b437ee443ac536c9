"""Where each result lives, relative to the results folder (``results/``).

The workflow's rules write these paths and the readers look for them here; a test
checks that the rules' outputs are exactly these.
"""

from __future__ import annotations

__all__ = [
    "AREAS",
    "AREAS_TABLE",
    "CONVERGENCE_TABLE",
    "DESIGN",
    "DESIGN_TABLE",
    "HEALTH_TABLE",
    "RECOVERY",
    "RECOVERY_TABLE",
    "SWAY_STATS",
    "SWAY_TABLE",
    "TABLE1",
    "TAU_E_MAX_TABLE",
    "chart_file",
    "chunk_file",
    "chunk_id",
    "figure_file",
    "recovery_chunk_file",
    "sway_file",
    "tau_e_max_file",
]

AREAS = "areas.nc"
AREAS_TABLE = "tables/areas.csv"
HEALTH_TABLE = "tables/health.csv"
TABLE1 = "tables/table1.csv"
CONVERGENCE_TABLE = "tables/convergence.csv"
TAU_E_MAX_TABLE = "tables/tau_e_max.csv"
RECOVERY = "recovery.nc"
RECOVERY_TABLE = "tables/recovery.csv"
#: Exoskeleton design: the optimum per combination and its margins.
DESIGN = "design.nc"
DESIGN_TABLE = "tables/design.csv"
#: Stationary sway under noise: maps over the exoskeleton gains of every panel,
#: and the least-RMS gains beside the design's fastest decay.
SWAY_STATS = "sway_stats.nc"
SWAY_TABLE = "tables/sway.csv"


def chunk_id(k: int) -> str:
    """The id of chunk ``k`` in file names: four digits or more."""
    return f"{k:04d}"


def chunk_file(gains: str, k: int) -> str:
    """The area-map chunk ``k`` of gain set ``gains``."""
    return f"area_map/{gains}/chunk_{chunk_id(k)}.h5"


def chart_file(name: str) -> str:
    """The data of chart ``name`` (``fig2``, ``fig3b``, ``fig4a``, ...)."""
    return f"charts/{name}.nc"


def tau_e_max_file(gains: str) -> str:
    """τ_e* against τ_b of one gain set."""
    return f"tau_e_max/{gains}.nc"


def figure_file(name: str, ext: str) -> str:
    """Figure ``name`` in format ``ext``."""
    return f"figures/{name}.{ext}"


def recovery_chunk_file(gains: str, k: int) -> str:
    """Chunk ``k`` of the recovery-basin map of the Fig. 5 panel of ``gains``."""
    return f"recovery/{gains}/chunk_{chunk_id(k)}.nc"


def sway_file(figure: str) -> str:
    """The sway after a lean at the settings of every panel of ``figure``
    (``fig4``, ``fig5``)."""
    return f"sway/{figure}.nc"
