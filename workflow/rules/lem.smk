# lem.smk: one steady state of dh/dt = D lap h - K a^m |grad h| + U per case.


rule lem_steady_state:
    input:
        params=lem_params_path("{case}"),
        initial=lem_initial_input,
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
        code=command_hash("lem"),
        initial=lem_initial_args,
    shell:
        PIN_THREADS + "{params.landvar} lem --params {input.params} --out {output}"
        " {params.initial} --max-mem-mb {resources.mem_mb}"
        " > {log} 2>&1"
