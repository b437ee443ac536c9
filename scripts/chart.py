"""Rule chart: margin map and closed-form boundary of one stability chart."""

from delaystab.workflow.jobs import blas_threads, log_to
from delaystab.workflow.tasks import run_chart

with log_to(snakemake.log[0]), blas_threads(snakemake.threads):
    run_chart(snakemake.params.spec, snakemake.output[0])
