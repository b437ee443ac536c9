# delaystab: reproduce Sharafi & Uchida (2023) with `snakemake -j2`.
# Settings: config/config.yaml (commented); rules: workflow/rules/*.smk.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/area_map.smk"
include: "workflow/rules/charts.smk"
include: "workflow/rules/tau_e_max.smk"
include: "workflow/rules/figures.smk"


rule all:
    default_target: True
    input:
        all_targets(),
