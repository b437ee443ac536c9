"""Rule aggregate_areas: all chunks to results/areas.nc and the areas table."""

from delaystab.logs import log_to
from delaystab.tasks import run_aggregate

with log_to(snakemake.log[0]):
    chunks = {name: list(files) for name, files in snakemake.input.items()}
    run_aggregate(
        snakemake.params.spec, chunks, snakemake.output.nc, snakemake.output.csv
    )
