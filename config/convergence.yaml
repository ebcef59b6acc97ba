# The full grid convergence study (issue 15), merged on top of config/config.yaml:
#   snakemake --profile profiles/slurm --configfile config/config.yaml config/convergence.yaml
# Four cases on the 100 m square (l = 100 m) at dx = 1, 0.5, 0.25, 0.125 m (101² ... 801²
# nodes); the Richardson analysis uses the three finest, and the 1 m grid's error is judged.
# Run once case by case with shorter wall limits (config/README.md, its cost): m = 1 converged on
# every grid; m = 0.5 did not settle at 201² or 401², nor m = 1.5 at 801² (docs/solver.md). A run
# that stops unconverged is written with converged = 0, measured, and its row is inconclusive.
resolution:
  dx: [1.0, 0.5, 0.25, 0.125]
  cases:
    - { m: 0.5, ci: 1000 }
    - { m: 1.0, ci: 1000 }
    - { m: 1.5, ci: 1000 }
    - { m: 1.5, ci: 10000 }
  beta_range: [2.0, 50.0] # [m]: two cells of the coarsest (1 m) grid to l/2
  solver:
    # the LEM's own wall limit, 6.5 h per run; each job asks SLURM for the larger of its grid's
    # estimate (432 min at 801²) and this limit plus 10 min (common.smk lem_runtime), so a run
    # ends unconverged rather than killed; the step limit well above config/config.yaml's 3000
    max_steps: 20000
    max_wall_seconds: 23400
