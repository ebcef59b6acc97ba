# figures.smk: the paper's figures, rendered from netCDF only (no simulation here).
# One rule per entry of landvar.naming.FIGURES (key -> stem), each named by its stem. Inputs
# are resolved (and checked against the config) in common.smk: figure_inputs(), figure_args().


for _key, _stem in FIGURE_STEMS.items():

    rule:
        name:
            _stem
        input:
            figure_inputs(_stem),
        output:
            report(
                figure_paths(_stem),
                caption=f"../report/{_key}.rst",
                category=(
                    "Supplementary figures" if is_supplementary(_key) else "Figures"
                ),
            ),
        log:
            f"logs/figures/{_stem}.log",
        benchmark:
            f"logs/figures/{_stem}.bench.tsv"
        localrule: True
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            # the loop variables are bound here: shell commands are formatted when the job
            # runs, after the loop has moved on
            landvar=LANDVAR,
            code=command_hash("figure"),
            key=_key,
            stem=_stem,
            args=figure_args(_key),
        shell:
            PIN_THREADS
            + "{params.landvar} figure {params.key} {input} --out figures/{params.stem}"
            " {params.args} > {log} 2>&1"
