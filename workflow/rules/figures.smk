# Tables and figures of the paper (PNG/PDF under results/figures, CSV under
# results/tables). Cheap rules: they only read computed data and plot.


localrules:
    aggregate_areas,
    table_tau_e_max,
    table_1,
    table_convergence,
    figure_2,
    figure_3,
    figure_4,
    figure_5,
    figure_6,
    figure_7,
    figure_tau_e_max,


rule table_1:
    output:
        "results/tables/table1.csv",
    log:
        "logs/table_1.log",
    conda:
        "../envs/delaystab.yaml"
    script:
        "../../scripts/table_1.py"


rule table_convergence:
    output:
        "results/tables/convergence.csv",
    log:
        "logs/table_convergence.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
    script:
        "../../scripts/table_convergence.py"


rule figure_2:
    input:
        charts=chart_files("fig2"),
    output:
        report(figure_files("fig2"), caption="../report/fig2.rst", category="Figures"),
    log:
        "logs/figures/fig2.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="fig2",
    script:
        "../../scripts/figure.py"


rule figure_3:
    input:
        charts=chart_files("fig3b"),
        convergence="results/tables/convergence.csv",
    output:
        report(figure_files("fig3"), caption="../report/fig3.rst", category="Figures"),
    log:
        "logs/figures/fig3.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="fig3",
    script:
        "../../scripts/figure.py"


rule figure_4:
    input:
        charts=chart_files("fig4"),
    output:
        report(figure_files("fig4"), caption="../report/fig4.rst", category="Figures"),
    log:
        "logs/figures/fig4.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="fig4",
    script:
        "../../scripts/figure.py"


rule figure_5:
    input:
        charts=chart_files("fig5"),
    output:
        report(figure_files("fig5"), caption="../report/fig5.rst", category="Figures"),
    log:
        "logs/figures/fig5.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="fig5",
    script:
        "../../scripts/figure.py"


rule figure_6:
    output:
        report(figure_files("fig6"), caption="../report/fig6.rst", category="Figures"),
    log:
        "logs/figures/fig6.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="fig6",
    script:
        "../../scripts/figure.py"


rule figure_7:
    input:
        areas="results/areas.nc",
    output:
        report(figure_files("fig7"), caption="../report/fig7.rst", category="Figures"),
    log:
        "logs/figures/fig7.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="fig7",
    script:
        "../../scripts/figure.py"


rule figure_tau_e_max:
    input:
        table="results/tables/tau_e_max.csv",
    output:
        report(
            figure_files("tau_e_max"),
            caption="../report/tau_e_max.rst",
            category="Figures",
        ),
    log:
        "logs/figures/tau_e_max.log",
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=figure_spec,
        figure="tau_e_max",
    script:
        "../../scripts/figure.py"
