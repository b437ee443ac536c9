"""Rule chart: margin map and closed-form boundary of one stability chart."""

from delaystab.logs import log_to
from delaystab.tasks import run_chart

with log_to(snakemake.log[0]):
    run_chart(snakemake.params.spec, snakemake.output[0])
