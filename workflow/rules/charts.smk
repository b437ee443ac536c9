# Data of the stability charts of Figs. 2-5: margin map plus closed-form boundary.


rule chart:
    output:
        "results/charts/{chart}.nc",
    params:
        spec=chart_spec,
    log:
        "logs/charts/{chart}.log",
    benchmark:
        "benchmarks/charts/{chart}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../../scripts/chart.py"
