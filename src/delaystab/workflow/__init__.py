"""The Snakemake workflow's side of the package: config, plan, specs, tasks.

* :mod:`.config`: the schema (every default), then the semantic checks;
* :mod:`.plan`: from a validated config, every job's spec and files;
* :mod:`.specs`: one frozen dataclass per rule, exactly what the job depends on;
* :mod:`.tasks`: one function per rule, called by the thin ``scripts/``;
* :mod:`.jobs`: a job's log file and BLAS threads.
"""
