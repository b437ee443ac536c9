"""Rule table_convergence: Fig. 3(a) data, |D(lambda_N)| against N."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_convergence

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_convergence(snakemake.params.spec, snakemake.output[0])
