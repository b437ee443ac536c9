# The Fig. 7 study: chunks of (tau_b, tau_e) combinations per gain set, each job
# writing one HDF5 file; then one aggregate over all of them.


rule area_map_chunk:
    output:
        "results/area_map/{gains}/chunk_{chunk}.h5",
    log:
        "logs/area_map/{gains}/chunk_{chunk}.log",
    benchmark:
        "benchmarks/area_map/{gains}/chunk_{chunk}.tsv"
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=chunk_params,
    script:
        "../../scripts/area_map_chunk.py"


rule aggregate_areas:
    input:
        unpack(aggregate_inputs),
    output:
        nc="results/areas.nc",
        csv="results/tables/areas.csv",
        health=report(
            "results/tables/health.csv",
            caption="../report/health.rst",
            category="Numerical health",
        ),
    log:
        "logs/aggregate_areas.log",
    localrule: True
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=to_params(PLAN.aggregate_spec()),
    script:
        "../../scripts/aggregate_areas.py"


# Exoskeleton design: the optimum of every combination, computed by
# the area-map jobs (from their margin maps), stacked here. Only with
# design.enabled.
if PLAN.design_enabled:

    rule aggregate_design:
        input:
            unpack(aggregate_inputs),
        output:
            nc="results/design.nc",
            csv="results/tables/design.csv",
        log:
            "logs/aggregate_design.log",
        benchmark:
            "benchmarks/aggregate_design.tsv"
        localrule: True
        conda:
            "../envs/delaystab.yaml"
        params:
            spec=to_params(PLAN.design_aggregate_spec()),
        script:
            "../../scripts/aggregate_design.py"
