# landvar: every experiment of "Variational Analysis of Landscape Elevation and Drainage Networks".
# Units: lengths in m, time in yr. Every key is documented (with its default) in
# workflow/schemas/config.schema.yaml; unknown keys are rejected before any job runs.

# Base seed: each random initial condition uses seed + the case's own seed offset, so the
# whole paper is reproducible from this one number (same config -> bit-identical netCDF data).
seed: 20201214

# Domains of the LEM runs. Edge nodes are outlets held at h = 0. `length` is the l of
# CI = K l^(m+1) / D: the distance between the two h = 0 edges that set the scale (the square's
# side; for the long domain the distance between its long edges), science notes §1.
domains:
  square: # Figs. 1, 2, 4, 5: 100 m x 100 m, 1 m spacing
    nx: 101
    ny: 101
    dx: 1.0
    length: 100.0
  long: # Fig. 6: 700 m x 100 m, 1 m spacing
    nx: 701
    ny: 101
    dx: 1.0
    length: 100.0

lem:
  D: 0.005 # soil diffusivity [m2 yr-1] (Figs. 1, 2, 6 captions)
  U: 0.01 # uplift rate [m yr-1]
  solver:
    tolerance: 1.0e-6 # converged when max|dh/dt| <= tolerance * U on the discrete equation
    max_steps: 3000 # pseudo-time steps before giving up (the result then says converged = false)
    max_wall_seconds: 900 # wall-time limit per run [s]
    perturbation: 1.0e-3 # amplitude of the seeded random initial surface [m]
  # Steady-state sweeps: every (m, ci) pair of a sweep is one run on its domain.
  # A sweep may add `initial: {from: <sweep>}`: each run then starts from that sweep's steady
  # state of the same m and ci (grid sequencing onto a finer grid of the same extent).
  sweeps:
    fig2: # Fig. 2 (and Figs. 1, 4, 5): m x CI grid on the square
      domain: square
      m: [0.5, 1.0, 1.5]
      ci: [10, 100, 1000, 10000, 100000]
    fig6: # Fig. 6: long domain, m = 0.5, unchannelled (CI = 10) to channelized (CI = 1e3)
      domain: long
      m: [0.5]
      ci: [10, 100, 1000]
    onset: # §2: just above CI_cr (~30-37), "only first order non-branched channels"?
      domain: square
      m: [0.5, 1.0, 1.5]
      ci: [50]
  # D = 0 (the paper's variational limit, CI -> infinity): K a^m |grad h| = U solved exactly.
  # Several seeds give different networks; the claims table checks the D = 0 identity, the
  # m = 1 invariance of the mean elevation and the second variation on these.
  d0:
    domain: square
    m: [0.5, 1.0, 1.5]
    K: 0.01 # erodibility [m^(1-m) yr-1]
    seeds: [1, 2, 3]
  # K = 0 (no erosion): D lap h + U = 0, for the K = 0 functional of the claims table.
  k0:
    domain: square

ocn:
  patience: 1000 # stop after this many consecutive proposals without improvement (paper)
  initial: random # random spanning forest ("random") or steepest descent on a noisy pyramid
  link_length: false # false: J = sum A^gamma (paper); true: weight by link length 1 or sqrt 2
  lattices:
    lattice30: { nx: 30, ny: 30 } # Fig. 3
    lattice100: { nx: 100, ny: 100 } # Fig. 5
  runs:
    # gamma = 1 - m. Fig. 3c minimises with gamma < 0 (spirals); Fig. 5 maximises it (trees).
    - { lattice: lattice30, gamma: 1.5, sense: min, seed: 1 } # Fig. 3a: shortest paths
    - { lattice: lattice30, gamma: 0.5, sense: min, seed: 1 } # Fig. 3b: trees
    - { lattice: lattice30, gamma: -0.5, sense: min, seed: 1 } # Fig. 3c: spirals
    - { lattice: lattice100, gamma: 0.5, sense: min, seed: 1 } # Fig. 5a (m = 0.5)
    - { lattice: lattice100, gamma: 0.5, sense: min, seed: 2 } # spread of beta over seeds
    - { lattice: lattice100, gamma: 0.5, sense: min, seed: 3 }
    - { lattice: lattice100, gamma: -0.5, sense: max, seed: 1 } # Fig. 5b (m = 1.5)

# Linear stability of the unchannelled stripe of width l (the long domain's), notes §8: where the
# 1-D hillslope's fastest perturbation stops decaying (CI_cr; the paper: ~37 for m = 1).
stability:
  continuum:
    m: [0.5, 0.75, 1.0, 1.25, 1.5]
    ci_curve: [10, 15, 20, 25, 30, 33, 35, 36, 37, 38, 39, 40, 42, 45, 50, 60, 70, 100]
    points: 48 # CI_cr within 1e-5 of 96 points'; 32 leave a spurious short wave at CI = 100
    domain: long
  # The same threshold in the model as discretised (its D∞ routing and 5-point Laplacian), on a
  # stripe of width l periodic in x: transients of small perturbations of the unchannelled
  # state, at dx = l/99 (1.01 m). The grid's effect (dx = l/199 too, every m) is the full study,
  # config/stability-full.yaml.
  discrete:
    runs: # one entry per resolution; ci_curve: the CI values of figS6's discrete points
      - { cells: 99, m: [0.5, 1.0, 1.5], ci_curve: [20, 25, 30] }
    period: 2.0 # the long stripe is 2 l (wavelengths 2 l / n), then one-wavelength stripes
    bracket: [20, 40]
    scan: [0.3, 0.6, 0.02] # one-wavelength stripes 0.3 l ... 0.6 l, 2 m apart
    t_end_curve: 0.3

# Grid convergence (issue 15, figS5, claims rows grid-resolution-<case>): each case on the
# square's 100 m x 100 m with its l = 100 m at every dx, D, U, K and the seed as in the
# sweeps; each finer run starts from the next coarser steady state. The default stays cheap:
# dx = 2, 1, 0.5 m (51², 101², 201²) took 2.9 s, 5.0 s and 25 s on this machine (one core,
# m = 0.5, CI = 1e3, each converged); at dx = 0.25 m (401²) this case does not converge
# (docs/solver.md), so the default stops at 0.5 m (config/README.md, "resolution").
# The full study (dx down to 0.125 m, four cases) is config/convergence.yaml, for the cluster.
resolution:
  domain: square
  dx: [2.0, 1.0, 0.5]
  cases:
    - { m: 0.5, ci: 1000 } # l_D = l CI^(-1/(m+1)) = 1 m: one cell of the paper's grid
  channel_threshold: 100.0 # a >= l: at least two-fold converging flow (unchannelled a <= l/2)
  beta_range: [4.0, 50.0] # [m]: two cells of the coarsest grid to l/2
  reference_dx: 1.0 # the paper's grid

figures:
  formats: [pdf, png]
  dpi: 200
  fig1: { domain: square, m: 0.5, ci: 1000 } # 3-D view of a channelized steady state
  fig3: { lattice: lattice30 } # every OCN run on this lattice, in config order
  fig4: { domain: square, m: 0.5, ci: 1000 } # streamline / contour coordinates on a real surface
  fig5: # OCN vs LEM a-distributions: LEM (domain, m, ci) vs the OCN with gamma = 1 - m
    domain: square
    ci: 100000
    lattice: lattice100
    m: [0.5, 1.5]
  fig6: # long-domain profiles averaged over 100 m < x < 600 m; fields shown for two CI
    x_range: [100.0, 600.0]
    fields_ci: [10, 1000]
  # Supplementary figures of the variational checks (science notes §5-6), from the diagnostics:
  # S1 identity residuals of every run, S2 second variation of J2 (D = 0 and nearly so runs),
  # S3 dual-test reroutes (same runs and the OCNs), S4 the K = 0 functionals (k0 run),
  # S5 the grid convergence (resolution), S6 the channelization threshold (stability.continuum).
  supplementary:
    - figS1_identity_residuals
    - figS2_second_variation
    - figS3_dual_perturbations
    - figS4_k0_functional
    - figS5_grid_convergence
    - figS6_channelization_threshold
