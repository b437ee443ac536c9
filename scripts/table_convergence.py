"""Rule table_convergence: Fig. 3(a) data, |D(lambda_N)| against N."""

from delaystab.logs import log_to
from delaystab.tasks import run_convergence

with log_to(snakemake.log[0]):
    run_convergence(snakemake.params.spec, snakemake.output[0])
