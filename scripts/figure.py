"""Rules figure_*: draw one figure from computed data, in every format asked."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_figure

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_figure(
        snakemake.params.spec, dict(snakemake.input.items()), list(snakemake.output)
    )
