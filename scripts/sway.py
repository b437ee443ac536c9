"""Rule sway: the sway after a held lean at one Fig. 4/5 panel's settings."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_sway

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_sway(snakemake.params.spec, snakemake.output[0])
