# lem.smk: one steady state of dh/dt = D lap h - K a^m |grad h| + U per case.


rule lem_steady_state:
    input:
        params=lem_params_path("{case}"),
    output:
        lem_path("{case}"),
    log:
        "logs/lem/{case}.log",
    benchmark:
        "logs/lem/{case}.bench.tsv"
    threads: 1
    resources:
        mem_mb=lem_mem_mb,
        runtime=lem_runtime,
    params:
        landvar=LANDVAR,
        code=code_hash("lem", "routing", "io.py"),
    shell:
        "NUMBA_NUM_THREADS={threads} {params.landvar} lem --params {input.params} --out {output}"
        " > {log} 2>&1"
