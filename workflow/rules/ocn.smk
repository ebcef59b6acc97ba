# ocn.smk: one optimal channel network (greedy optimisation of sum A^gamma) per run.


rule ocn_optimise:
    input:
        params=ocn_params_path("{net}"),
    output:
        ocn_path("{net}"),
    log:
        "logs/ocn/{net}.log",
    benchmark:
        "logs/ocn/{net}.bench.tsv"
    threads: 1
    resources:
        mem_mb=ocn_mem_mb,
        runtime=ocn_runtime,
    params:
        landvar=LANDVAR,
        code=command_hash("ocn"),
    shell:
        PIN_THREADS + "{params.landvar} ocn --params {input.params} --out {output}"
        " --max-mem-mb {resources.mem_mb}"
        " > {log} 2>&1"
