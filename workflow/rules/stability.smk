# stability.smk: where the unchannelled stripe channelizes (CI_cr(m)): continuum theory,
# the discrete model's transients, and their merge.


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
        PIN_THREADS
        + "{params.landvar} stability-lsa {params.args} --out {output} > {log} 2>&1"


rule stability_discrete:
    output:
        stripe_path("{case}"),
    log:
        "logs/stability/{case}.log",
    benchmark:
        "logs/stability/{case}.bench.tsv"
    wildcard_constraints:
        case="stripe_[^/]+",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    params:
        landvar=LANDVAR,
        code=command_hash("stability-discrete"),
        args=stability_discrete_args,
    shell:
        PIN_THREADS
        + "{params.landvar} stability-discrete {params.args} --out {output} > {log} 2>&1"


rule stability_critical:
    input:
        lsa=STABILITY_LSA,
        discrete=[stripe_path(c) for c in STRIPE_CASES],
    output:
        STABILITY_CRITICAL,
    log:
        "logs/stability/ci_critical.log",
    benchmark:
        "logs/stability/ci_critical.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("stability-critical"),
    shell:
        PIN_THREADS + "{params.landvar} stability-critical --lsa {input.lsa}"
        " --discrete {input.discrete} --out {output} > {log} 2>&1"
