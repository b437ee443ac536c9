"""Rule table_1: the paper's Table I, computed, beside the printed values."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_table1

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_table1(snakemake.output[0])
