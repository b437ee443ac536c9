"""Rule aggregate_design: every chunk's optimum into design.nc and design.csv."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_aggregate_design

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_aggregate_design(
        snakemake.params.spec,
        {k: list(v) for k, v in snakemake.input.items()},
        snakemake.output.nc,
        snakemake.output.csv,
    )
