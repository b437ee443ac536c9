"""Rule tau_e_max: largest tolerable exoskeleton delay against tau_b."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_tau_e_max

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_tau_e_max(snakemake.params.spec, snakemake.output[0])
