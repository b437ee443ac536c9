# The nonlinear model in the time domain (docs/nonlinear.md): the sway after a
# held lean at every Fig. 4/5 panel's settings (one job per figure), and recovery-basin maps over the
# exoskeleton gains of every Fig. 5 panel, in chunks of (torque limit, Kpe, Kde)
# points per job, then one aggregate. Nothing is planned with
# nonlinear.enabled: false.


rule sway:
    output:
        "results/sway/{sway_fig}.nc",
    log:
        "logs/sway/{sway_fig}.log",
    localrule: True
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=sway_params,
    script:
        "../../scripts/sway.py"


rule recovery_chunk:
    output:
        "results/recovery/{basin_gains}/chunk_{basin_chunk}.nc",
    log:
        "logs/recovery/{basin_gains}/chunk_{basin_chunk}.log",
    benchmark:
        "benchmarks/recovery/{basin_gains}/chunk_{basin_chunk}.tsv"
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=recovery_chunk_params,
    script:
        "../../scripts/recovery_chunk.py"


rule aggregate_recovery:
    input:
        unpack(recovery_inputs),
    output:
        nc="results/recovery.nc",
        csv=report(
            "results/tables/recovery.csv",
            caption="../report/recovery_table.rst",
            category="Nonlinear model",
        ),
    log:
        "logs/aggregate_recovery.log",
    localrule: True
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=to_params(PLAN.recovery_aggregate_spec()),
    script:
        "../../scripts/aggregate_recovery.py"
