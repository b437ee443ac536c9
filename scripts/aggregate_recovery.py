"""Rule aggregate_recovery: every recovery chunk into recovery.nc and its table."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_recovery_aggregate

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_recovery_aggregate(
        snakemake.params.spec,
        {k: list(v) for k, v in snakemake.input.items()},
        snakemake.output.nc,
        snakemake.output.csv,
    )
