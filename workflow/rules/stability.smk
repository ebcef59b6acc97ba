# stability.smk: linear stability of the unchannelled stripe (CI_cr(m)).


rule stability_lsa:
    output:
        STABILITY_LSA,
    log:
        "logs/stability/lsa.log",
    benchmark:
        "logs/stability/lsa.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        landvar=LANDVAR,
        code=command_hash("stability-lsa"),
        args=stability_lsa_args,
    shell:
        "OPENBLAS_NUM_THREADS={threads} OMP_NUM_THREADS={threads}"
        " {params.landvar} stability-lsa {params.args} --out {output} > {log} 2>&1"
