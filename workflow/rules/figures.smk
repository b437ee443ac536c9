# The figures (PNG/PDF under results/figures): one rule per row of the figure
# table (delaystab.workflow.plan.FIGURES). Cheap: they only read computed data.


for fig in PLAN.figures():

    rule:
        name:
            fig.rule
        input:
            **fig.inputs,
        output:
            report(fig.outputs, caption=f"../report/{fig.caption}", category="Figures"),
        log:
            f"logs/figures/{fig.name}.log",
        benchmark:
            f"benchmarks/figures/{fig.name}.tsv"
        localrule: True
        conda:
            "../envs/delaystab.yaml"
        params:
            spec=to_params(fig.spec),
        script:
            "../../scripts/figure.py"
