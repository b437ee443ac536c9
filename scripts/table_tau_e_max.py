"""Rule table_tau_e_max: the per-gain-set files to one CSV table."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_table_tau_e_max

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_table_tau_e_max(list(snakemake.input), snakemake.output[0])
