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
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        spec=tau_e_max_spec,
    script:
        "../../scripts/tau_e_max.py"


rule table_tau_e_max:
    input:
        expand("results/tau_e_max/{gains}.nc", gains=TAU_E_MAX_GAINS),
    output:
        "results/tables/tau_e_max.csv",
    log:
        "logs/table_tau_e_max.log",
    conda:
        "../envs/delaystab.yaml"
    script:
        "../../scripts/table_tau_e_max.py"
