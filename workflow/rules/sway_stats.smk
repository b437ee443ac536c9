# Stationary sway under torque noise (docs/sway.md): for every panel of the
# sway_stats section, maps over (Kpe, Kde) of the RMS sway and mean velocity,
# the unassisted reference, and the table of the least-RMS gains beside the
# design's fastest decay. One job; nothing is asked for with
# sway_stats.enabled: false.


rule sway_stats:
    output:
        nc="results/sway_stats.nc",
        csv=report(
            "results/tables/sway.csv",
            caption="../report/sway_table.rst",
            category="Sway under noise",
        ),
    log:
        "logs/sway_stats.log",
    benchmark:
        "benchmarks/sway_stats.tsv"
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=to_params(PLAN.sway_stats_spec()),
    script:
        "../../scripts/sway_stats.py"
