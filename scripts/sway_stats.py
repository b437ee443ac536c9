"""Rule sway_stats: sway maps under noise over every panel's exoskeleton gains."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_sway_stats

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_sway_stats(snakemake.params.spec, snakemake.output.nc, snakemake.output.csv)
