# Snakemake profile for running the workflow on a SLURM cluster with
# snakemake-executor-plugin-slurm (2.8.x):
#
#   snakemake --profile profiles/slurm --configfile <your config>.yaml
#
# Snakemake itself runs on the login/submit node and submits one SLURM job
# per rule job (rules listed in `localrules` run on the submit node).
# See tests/cluster/README.md for what to edit and how to resume.

executor: slurm
# Maximum number of SLURM jobs queued/running at the same time.
jobs: 100

default-resources:
  # EDIT: your cluster's partition and account. Left empty (""), the plugin
  # uses the partition that `sinfo` marks as default (with `*`) and tries to
  # guess the account from your recent jobs (`sacct`); if it cannot, it
  # submits without `--account`, which is what clusters without accounting
  # need. Set them to e.g. "compute" and "myproject" if your site requires.
  slurm_partition: ""
  slurm_account: ""
  # Wall time per job in minutes, and memory per job in MB, for rules that
  # do not set their own below.
  runtime: 30
  mem_mb: 2000
  # Do NOT set cpus_per_task here: it would override every rule's `threads`.
  # The plugin requests `--cpus-per-task=<threads>` for each rule.

# Threads per job of the expensive rule: a job runs this many worker processes over
# its combinations (results do not depend on it, bit for bit).
set-threads:
  area_map_chunk: 2

# Per-rule resources where they differ from the defaults above.
set-resources:
  # The expensive per-chunk rule (its threads: set-threads above). Each job
  # should take minutes; tune `area_map.chunk_size` in your config to get
  # there, and raise runtime/memory here if your chunks are larger.
  area_map_chunk:
    runtime: 60
    mem_mb: 4000
  # Cheap rules. (If the workflow marks them as localrules they run on the
  # submit node and these values are only used for local scheduling.)
  aggregate_areas:
    runtime: 15
    mem_mb: 2000

# `figure_*` and `table_*` rules are cheap: the defaults above (30 min,
# 2000 MB) fit them. Snakemake profiles have no wildcards for rule names, so
# add an entry under set-resources per rule if one needs more.

# Shared filesystems can show finished outputs to the submit node late.
latency-wait: 60
# Resubmit a failed job once more (e.g. node failure, transient I/O error).
retries: 1
rerun-incomplete: true
printshellcmds: true

# Job status checks: on a real (multi-node) cluster with SLURM accounting
# (slurmdbd), keep the plugin's default status command, `sacct`, and its
# default first-check delay. The test harness (tests/cluster/run_slurm_test.sh)
# runs a single-node SLURM without accounting and therefore adds
# `--slurm-status-command squeue --slurm-init-seconds-before-status-checks 5`
# on the command line; without accounting `sacct` never reports the jobs and
# the run would wait forever.
