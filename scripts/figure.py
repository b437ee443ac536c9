"""Rules figure_*: draw one figure from computed data, in every format asked."""

from delaystab.figures import draw_figure
from delaystab.jobs import blas_threads, log_to

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    draw_figure(
        snakemake.params.figure,
        dict(snakemake.input.items()),
        list(snakemake.output),
        snakemake.params.spec,
    )
