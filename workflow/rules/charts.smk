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
    params:
        spec=chart_params,
    script:
        "../../scripts/chart.py"
