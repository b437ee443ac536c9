# Snakemake profile for running the workflow on a laptop/workstation:
#
#   snakemake --profile profiles/local --configfile <your config>.yaml
#
# Use `--cores N` on the command line to override the core count.

# Use all cores of this machine; set a number (e.g. 2) to keep some free.
cores: all
# Total memory (MB) Snakemake may hand out to concurrently running jobs;
# lower it if your machine has less than 8 GB free.
resources:
  - mem_mb=8000
default-resources:
  - mem_mb=2000
set-resources:
  area_map_chunk:
    mem_mb: 4000
rerun-incomplete: true
printshellcmds: true
# Stop at the first failing job instead of running everything else first.
keep-going: false
