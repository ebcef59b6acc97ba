# resolution.smk: grid convergence of one case (its LEM runs at every dx of the resolution
# block, made by lem_steady_state with grid sequencing): statistics in physical units, the
# observed order, the Richardson limit and the reference grid's error.


rule resolution_analysis:
    input:
        resolution_inputs,
    output:
        resolution_path("{study}"),
    log:
        "logs/resolution/{study}.log",
    benchmark:
        "logs/resolution/{study}.bench.tsv"
    threads: 1
    resources:
        mem_mb=resolution_mem_mb,
        runtime=30,
    params:
        landvar=LANDVAR,
        code=command_hash("resolution"),
        args=resolution_args,
    shell:
        PIN_THREADS
        + "{params.landvar} resolution --lem {input} --out {output} {params.args} > {log} 2>&1"
