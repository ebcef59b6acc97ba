# figures.smk: the paper's figures, rendered from netCDF only (no simulation here).
# Input functions live in common.smk.


rule fig1_surface_3d:
    input:
        fig1_input,
    output:
        report(
            figure_paths("fig1_surface_3d"),
            caption="../report/fig1.rst",
            category="Figures",
        ),
    log:
        "logs/figures/fig1_surface_3d.log",
    benchmark:
        "logs/figures/fig1_surface_3d.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=code_hash("plotting", "commands/figure.py"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig1 {input} --out figures/fig1_surface_3d {params.options} > {log} 2>&1"


rule fig2_lem_ci_sweep:
    input:
        sweep_inputs("fig2"),
    output:
        report(
            figure_paths("fig2_lem_ci_sweep"),
            caption="../report/fig2.rst",
            category="Figures",
        ),
    log:
        "logs/figures/fig2_lem_ci_sweep.log",
    benchmark:
        "logs/figures/fig2_lem_ci_sweep.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=code_hash("plotting", "commands/figure.py"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig2 {input} --out figures/fig2_lem_ci_sweep {params.options} > {log} 2>&1"


rule fig3_ocn_gamma:
    input:
        fig3_inputs,
    output:
        report(
            figure_paths("fig3_ocn_gamma"),
            caption="../report/fig3.rst",
            category="Figures",
        ),
    log:
        "logs/figures/fig3_ocn_gamma.log",
    benchmark:
        "logs/figures/fig3_ocn_gamma.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=code_hash("plotting", "commands/figure.py"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig3 {input} --out figures/fig3_ocn_gamma {params.options} > {log} 2>&1"


rule fig4_coordinates:
    input:
        fig4_input,
    output:
        report(
            figure_paths("fig4_coordinates"),
            caption="../report/fig4.rst",
            category="Figures",
        ),
    log:
        "logs/figures/fig4_coordinates.log",
    benchmark:
        "logs/figures/fig4_coordinates.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=code_hash("plotting", "commands/figure.py", "routing"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig4 {input} --out figures/fig4_coordinates {params.options} > {log} 2>&1"


rule fig5_area_distribution:
    input:
        fig5_inputs,
    output:
        report(
            figure_paths("fig5_area_distribution"),
            caption="../report/fig5.rst",
            category="Figures",
        ),
    log:
        "logs/figures/fig5_area_distribution.log",
    benchmark:
        "logs/figures/fig5_area_distribution.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=code_hash("plotting", "commands/figure.py", "exceedance.py"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig5 {input} --out figures/fig5_area_distribution {params.options}"
        " > {log} 2>&1"


rule fig6_long_profiles:
    input:
        sweep_inputs("fig6"),
    output:
        report(
            figure_paths("fig6_long_profiles"),
            caption="../report/fig6.rst",
            category="Figures",
        ),
    log:
        "logs/figures/fig6_long_profiles.log",
    benchmark:
        "logs/figures/fig6_long_profiles.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=code_hash("plotting", "commands/figure.py"),
        options=FIGURE_OPTIONS,
        x_range=" ".join(str(v) for v in FIG["fig6"]["x_range"]),
        fields=" ".join(str(v) for v in FIG["fig6"]["fields_ci"]),
    shell:
        "{params.landvar} figure fig6 {input} --out figures/fig6_long_profiles {params.options}"
        " --x-range {params.x_range} --fields-ci {params.fields} > {log} 2>&1"


PAPER_FIGURES = [
    "fig1_surface_3d",
    "fig2_lem_ci_sweep",
    "fig3_ocn_gamma",
    "fig4_coordinates",
    "fig5_area_distribution",
    "fig6_long_profiles",
]


ALL_TARGETS = [p for stem in PAPER_FIGURES for p in figure_paths(stem)] + [
    "figures/claims.md"
]
