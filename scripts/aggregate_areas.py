"""Rule aggregate_areas: all chunks to areas.nc, the areas and health tables."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_aggregate

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    chunks = {name: list(files) for name, files in snakemake.input.items()}
    out = snakemake.output
    run_aggregate(snakemake.params.spec, chunks, out.nc, out.csv, out.health)
