# diagnostics.smk: variational diagnostics of every steady state and network, then the claims.


rule diagnose_lem:
    input:
        lem_path("{case}"),
    output:
        diagnostics_path("{case}"),
    log:
        "logs/diagnostics/{case}.log",
    benchmark:
        "logs/diagnostics/{case}.bench.tsv"
    threads: 1
    resources:
        mem_mb=lem_mem_mb,
        runtime=30,
    params:
        landvar=LANDVAR,
        code=command_hash("diagnose"),
        options=diagnose_lem_options,
    shell:
        PIN_THREADS
        + "{params.landvar} diagnose --lem {input} --out {output} {params.options} > {log} 2>&1"


rule diagnose_ocn:
    input:
        ocn_path("{net}"),
    output:
        diagnostics_path("{net}"),
    log:
        "logs/diagnostics/{net}.log",
    benchmark:
        "logs/diagnostics/{net}.bench.tsv"
    threads: 1
    resources:
        mem_mb=ocn_mem_mb,
        runtime=30,
    params:
        landvar=LANDVAR,
        code=command_hash("diagnose"),
    shell:
        PIN_THREADS
        + "{params.landvar} diagnose --ocn {input} --out {output} > {log} 2>&1"


rule claims_table:
    input:
        diagnostics=[diagnostics_path(c) for c in DIAGNOSED_LEM_CASES]
        + [diagnostics_path(n) for n in OCN_CASES],
        stability=stability_results()[-1:] if HAS_STABILITY_LSA else [],
        resolution=RESOLUTION_RESULTS,
    output:
        table="results/claims.nc",
        markdown=report(
            "figures/claims.md", caption="../report/claims.rst", category="Claims"
        ),
    log:
        "logs/claims.log",
    benchmark:
        "logs/claims.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("claims"),
        stability=(
            f"--stability {stability_results()[-1]}" if HAS_STABILITY_LSA else ""
        ),
        resolution=(
            f"--resolution {' '.join(RESOLUTION_RESULTS)}"
            if RESOLUTION_RESULTS
            else ""
        ),
    shell:
        PIN_THREADS
        + "{params.landvar} claims {input.diagnostics} {params.stability} {params.resolution}"
        " --out {output.table}"
        " --markdown {output.markdown} > {log} 2>&1"
