"""Rule recovery_chunk: one chunk of a Fig. 5 panel's recovery-basin map."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_recovery_chunk

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_recovery_chunk(snakemake.params.spec, snakemake.output[0])
