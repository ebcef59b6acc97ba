# The full channelization-threshold study: the discrete model for every m at both resolutions
# (dx = 1.01 and 0.503 m), rates at five CI, the continuum theory with 64 collocation points.
# Merged on top of config/config.yaml:
#   snakemake --cores all --configfile config/stability-full.yaml
# (lists replace, so this `runs` replaces the default's). Its jobs' times are in their
# benchmark files: `python benchmarks/pipeline_timing.py --rundir .` prints them.
stability:
  continuum:
    points: 64
  discrete:
    runs:
      - { cells: 99, m: [0.5, 1.0, 1.5], ci_curve: [15, 20, 25, 30, 35] }
      - { cells: 199, m: [0.5, 1.0, 1.5] }
    scan: [0.3, 0.6, 0.01] # one column apart at dx = 1.01 m (the default steps 2 m)
    t_end_curve: 0.5
