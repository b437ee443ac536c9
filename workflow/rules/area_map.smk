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
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        spec=chunk_spec,
    script:
        "../../scripts/area_map_chunk.py"


rule aggregate_areas:
    input:
        unpack(all_chunk_files),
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
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=aggregate_spec,
    script:
        "../../scripts/aggregate_areas.py"
