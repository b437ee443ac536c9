# Largest tolerable exoskeleton delay against the reflex delay, per gain set.


rule tau_e_max:
    output:
        "results/tau_e_max/{gains}.nc",
    log:
        "logs/tau_e_max/{gains}.log",
    benchmark:
        "benchmarks/tau_e_max/{gains}.tsv"
    conda:
        "../envs/delaystab.yaml"
    params:
        spec=tau_e_max_params,
    script:
        "../../scripts/tau_e_max.py"


rule table_tau_e_max:
    input:
        PLAN.tau_e_max_files(),
    output:
        "results/tables/tau_e_max.csv",
    log:
        "logs/table_tau_e_max.log",
    localrule: True
    conda:
        "../envs/delaystab.yaml"
    script:
        "../../scripts/table_tau_e_max.py"
