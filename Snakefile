# delaystab: reproduce Sharafi & Uchida (2023) with `snakemake -j2`.
# Settings: config/config.yaml (commented); every default and its description:
# workflow/schemas/config.schema.yaml. Rules: workflow/rules/*.smk.
from pathlib import Path

from snakemake.utils import min_version

from delaystab.workflow.config import validate_config

min_version("9.0")


configfile: "config/config.yaml"


# Schema defaults applied, then the semantic checks: a bad key stops the run here.
validate_config(config, Path(workflow.basedir) / "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/area_map.smk"
include: "workflow/rules/charts.smk"
include: "workflow/rules/tau_e_max.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/nonlinear.smk"
include: "workflow/rules/sway_stats.smk"
include: "workflow/rules/figures.smk"


rule all:
    default_target: True
    input:
        PLAN.targets(),
