# Data of the stability charts of Figs. 2-5: margin map plus closed-form boundary.


rule chart:
    output:
        "results/charts/{chart}.nc",
    log:
        "logs/charts/{chart}.log",
    benchmark:
        "benchmarks/charts/{chart}.tsv"
    conda:
        "../envs/delaystab.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        spec=chart_spec,
    script:
        "../../scripts/chart.py"
