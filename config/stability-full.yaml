# The full discrete-threshold study of issue 16: every m at both resolutions, rates at five CI.
# Merged on top of config/config.yaml:
#   snakemake --cores all --configfile config/stability-full.yaml
# (lists replace, so this `runs` replaces the default's). Its jobs' times are in their
# benchmark files: `python benchmarks/pipeline_timing.py --rundir .` prints them.
stability:
  discrete:
    runs:
      - { cells: 99, m: [0.5, 1.0, 1.5], ci_curve: [15, 20, 25, 30, 35] }
      - { cells: 199, m: [0.5, 1.0, 1.5] }
    scan: [0.3, 0.6, 0.01] # one column apart at dx = 1.01 m (the default steps 2 m)
