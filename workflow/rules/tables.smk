# The paper's tables: Table I and the convergence data of Fig. 3(a).


rule table_1:
    output:
        "results/tables/table1.csv",
    log:
        "logs/table_1.log",
    localrule: True
    conda:
        "../envs/delaystab.yaml"
    script:
        "../../scripts/table_1.py"


rule table_convergence:
    output:
        "results/tables/convergence.csv",
    log:
        "logs/table_convergence.log",
    localrule: True
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=to_params(PLAN.convergence_spec()),
    script:
        "../../scripts/table_convergence.py"
