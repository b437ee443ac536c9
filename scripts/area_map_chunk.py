"""Rule area_map_chunk: one chunk of the Fig. 7 study to one HDF5 file."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_area_map_chunk

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_area_map_chunk(
        snakemake.params.spec, snakemake.output[0], threads=snakemake.threads
    )
