# figures.smk: the paper's figures, rendered from netCDF only (no simulation here).
# Inputs are resolved (and checked against the config) in common.smk: figure_inputs().


rule fig1_surface_3d:
    input:
        figure_inputs("fig1_surface_3d"),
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
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig1 {input} --out figures/fig1_surface_3d {params.options} > {log} 2>&1"


rule fig2_lem_ci_sweep:
    input:
        figure_inputs("fig2_lem_ci_sweep"),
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
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig2 {input} --out figures/fig2_lem_ci_sweep {params.options} > {log} 2>&1"


rule fig3_ocn_gamma:
    input:
        figure_inputs("fig3_ocn_gamma"),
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
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig3 {input} --out figures/fig3_ocn_gamma {params.options} > {log} 2>&1"


rule fig4_coordinates:
    input:
        figure_inputs("fig4_coordinates"),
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
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig4 {input} --out figures/fig4_coordinates {params.options} > {log} 2>&1"


rule fig5_area_distribution:
    input:
        figure_inputs("fig5_area_distribution"),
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
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure fig5 {input} --out figures/fig5_area_distribution {params.options}"
        " > {log} 2>&1"


rule fig6_long_profiles:
    input:
        figure_inputs("fig6_long_profiles"),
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
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
        x_range=" ".join(str(v) for v in FIG["fig6"]["x_range"]),
        fields=" ".join(str(v) for v in FIG["fig6"]["fields_ci"]),
    shell:
        "{params.landvar} figure fig6 {input} --out figures/fig6_long_profiles {params.options}"
        " --x-range {params.x_range} --fields-ci {params.fields} > {log} 2>&1"


# Supplementary figures of the variational checks: diagnostics in, figure out.


rule figS1_identity_residuals:
    input:
        figure_inputs("figS1_identity_residuals"),
    output:
        report(
            figure_paths("figS1_identity_residuals"),
            caption="../report/figS1.rst",
            category="Supplementary figures",
        ),
    log:
        "logs/figures/figS1_identity_residuals.log",
    benchmark:
        "logs/figures/figS1_identity_residuals.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure figS1 {input} --out figures/figS1_identity_residuals"
        " {params.options} > {log} 2>&1"


rule figS2_second_variation:
    input:
        figure_inputs("figS2_second_variation"),
    output:
        report(
            figure_paths("figS2_second_variation"),
            caption="../report/figS2.rst",
            category="Supplementary figures",
        ),
    log:
        "logs/figures/figS2_second_variation.log",
    benchmark:
        "logs/figures/figS2_second_variation.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure figS2 {input} --out figures/figS2_second_variation"
        " {params.options} > {log} 2>&1"


rule figS3_dual_perturbations:
    input:
        figure_inputs("figS3_dual_perturbations"),
    output:
        report(
            figure_paths("figS3_dual_perturbations"),
            caption="../report/figS3.rst",
            category="Supplementary figures",
        ),
    log:
        "logs/figures/figS3_dual_perturbations.log",
    benchmark:
        "logs/figures/figS3_dual_perturbations.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure figS3 {input} --out figures/figS3_dual_perturbations"
        " {params.options} > {log} 2>&1"


rule figS4_k0_functional:
    input:
        figure_inputs("figS4_k0_functional"),
    output:
        report(
            figure_paths("figS4_k0_functional"),
            caption="../report/figS4.rst",
            category="Supplementary figures",
        ),
    log:
        "logs/figures/figS4_k0_functional.log",
    benchmark:
        "logs/figures/figS4_k0_functional.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure figS4 {input} --out figures/figS4_k0_functional"
        " {params.options} > {log} 2>&1"


rule figS6_channelization_threshold:
    input:
        figure_inputs("figS6_channelization_threshold"),
    output:
        report(
            figure_paths("figS6_channelization_threshold"),
            caption="../report/figS6.rst",
            category="Supplementary figures",
        ),
    log:
        "logs/figures/figS6_channelization_threshold.log",
    benchmark:
        "logs/figures/figS6_channelization_threshold.bench.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        landvar=LANDVAR,
        code=command_hash("figure"),
        options=FIGURE_OPTIONS,
    shell:
        "{params.landvar} figure figS6 {input} --out figures/figS6_channelization_threshold"
        " {params.options} > {log} 2>&1"
