# landvar: every figure and claim of "Variational Analysis of Landscape Elevation and Drainage
# Networks" from config/config.yaml.   snakemake --cores all
#
# Path grammar (case names come from landvar.naming, the one home of number formatting):
#   results/params/lem/<domain>_m<m>_ci<ci>.nc     resolved LEM parameters (K from CI)
#   results/params/lem/<domain>_m<m>_d0_seed<s>.nc  D = 0 runs
#   results/lem/<case>.nc                           steady states
#   results/params/ocn/<lattice>_gamma<g>_<min|max>_seed<s>.nc, results/ocn/<net>.nc
#   results/params/lem/<domain>_m<m>_ci<ci>_dx<dx>.nc  runs of the grid convergence study
#   results/diagnostics/<case>.nc                   variational diagnostics of one steady state
#   results/resolution/<domain>_m<m>_ci<ci>.nc      one case's grid convergence analysis
#   results/claims.nc, figures/claims.md            the claims table
#   figures/fig<N>_<slug>.{pdf,png}                 the paper's figures
#   figures/figS<N>_<slug>.{pdf,png}                supplementary figures (variational checks)
#   logs/<stage>/<case>.log, logs/<stage>/<case>.bench.tsv

import sys

from snakemake.utils import min_version

from landvar.config import ConfigError, check_yaml_files

min_version("9.0")

# The YAML text first (Snakemake's loader names no line and keeps the last of two equal keys).
CONFIGFILE = "config/config.yaml"
try:
    check_yaml_files([CONFIGFILE, *workflow.overwrite_configfiles])
except ConfigError as _exc:
    sys.exit(f"config error: {_exc}")


configfile: CONFIGFILE


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/params.smk"
include: "workflow/rules/lem.smk"
include: "workflow/rules/ocn.smk"
include: "workflow/rules/diagnostics.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/resolution.smk"
include: "workflow/rules/figures.smk"


# the figure rules are local by their own localrule directive (figures.smk)
localrules:
    all,
    lem_params,
    ocn_params,
    claims_table,
    stability_critical,


rule all:
    default_target: True
    input:
        ALL_TARGETS,
