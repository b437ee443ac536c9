# Helpers of the rules: the plan of the run (every job's spec and files, from the
# validated config), the wildcard constraints, and the input and params functions.
# No rule is defined here.
from delaystab.store.integrity import quarantine
from delaystab.workflow.plan import Plan
from delaystab.workflow.specs import to_params

PLAN = Plan(config)
# A study on another model says which products it leaves out (nothing is printed
# for the paper's scalar path).
for _note in PLAN.notes():
    print(_note)

# A damaged result file (truncated, garbage, unfinished, a stored value whose
# checksum fails) is set aside as *.damaged: every result is a target of `rule all`,
# so this run rebuilds it and what uses it. A dry run (-n) only says what a run
# would set aside; jobs that Snakemake starts in their own process (cluster jobs)
# leave it to the main process.
DRY_RUN = bool(workflow.output_settings.dryrun)
if workflow.exec_mode.name == "DEFAULT":
    for _path, _why in quarantine(PLAN.data_files(), dry_run=DRY_RUN):
        if DRY_RUN:
            print(
                f"WARNING: {_path.with_suffix('')} is damaged ({_why}); a run (not "
                f"-n) moves it to {_path} and rebuilds it"
            )
        else:
            print(
                f"WARNING: {_path.with_suffix('')} is damaged ({_why}); moved to "
                f"{_path}, it will be rebuilt"
            )


wildcard_constraints:
    **PLAN.wildcard_constraints(),


def chunk_params(wildcards):
    """What one area-map job depends on (a change reruns just that job)."""
    return to_params(PLAN.chunk_spec(wildcards.gains, wildcards.chunk))


def aggregate_inputs(wildcards):
    """Every chunk file, by gain set."""
    return PLAN.all_chunk_files()


def chart_params(wildcards):
    """What one chart depends on: only the gain sets it shows."""
    return to_params(PLAN.chart_spec(wildcards.chart))


def tau_e_max_params(wildcards):
    return to_params(PLAN.tau_e_max_spec(wildcards.gains))


def sway_params(wildcards):
    """What one sway job depends on: its figure's panels and the nonlinear keys."""
    return to_params(PLAN.sway_spec(wildcards.sway_fig))


def recovery_chunk_params(wildcards):
    """What one recovery-map job depends on (a change reruns just that job)."""
    return to_params(
        PLAN.recovery_chunk_spec(wildcards.basin_gains, wildcards.basin_chunk)
    )


def recovery_inputs(wildcards):
    """Every recovery chunk file, by gain set."""
    return PLAN.recovery_chunk_files()
