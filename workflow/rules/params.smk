# params.smk: resolve each case of the config into a parameter file (K from CI, seeds, grid).
# Later rules read these files, never the file names.


rule lem_params:
    output:
        lem_params_path("{case}"),
    log:
        "logs/params/lem/{case}.log",
    benchmark:
        "logs/params/lem/{case}.bench.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        landvar=LANDVAR,
        args=lem_params_args,
        code=command_hash("lem-params"),
    shell:
        PIN_THREADS
        + "{params.landvar} lem-params {params.args} --out {output} > {log} 2>&1"


rule ocn_params:
    output:
        ocn_params_path("{net}"),
    log:
        "logs/params/ocn/{net}.log",
    benchmark:
        "logs/params/ocn/{net}.bench.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        landvar=LANDVAR,
        args=ocn_params_args,
        code=command_hash("ocn-params"),
    shell:
        PIN_THREADS
        + "{params.landvar} ocn-params {params.args} --out {output} > {log} 2>&1"
