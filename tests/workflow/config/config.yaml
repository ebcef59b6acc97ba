# Tiny config for the end-to-end workflow tests: every rule and every figure in a few minutes on
# 2 cores. For the documented full config, see config/config.yaml.
seed: 7
domains:
  square:
    nx: 25
    ny: 25
    dx: 4.0
    length: 96.0
  long:
    nx: 57
    ny: 17
    dx: 6.0
    length: 96.0
  small: # the resolution study's domain: 40 m x 40 m at dx 4, 2, 1 (11², 21², 41²)
    nx: 11
    ny: 11
    dx: 4.0
    length: 40.0
lem:
  D: 0.005
  U: 0.01
  solver:
    tolerance: 1.0e-6
    max_steps: 2000
    max_wall_seconds: 300
    perturbation: 1.0e-3
  sweeps:
    fig2:
      domain: square
      m: [0.5, 1.5]
      ci: [10, 1000]
    fig6:
      domain: long
      m: [0.5]
      ci: [10, 100]
  d0:
    domain: square
    m: [0.5, 1.0, 1.5]
    K: 0.01
    seeds: [1, 2]
  k0:
    domain: square
ocn:
  patience: 200
  initial: random
  link_length: false
  lattices:
    small: { nx: 12, ny: 12 }
  runs:
    - { lattice: small, gamma: 1.5, sense: min, seed: 1 }
    - { lattice: small, gamma: 0.5, sense: min, seed: 1 }
    - { lattice: small, gamma: -0.5, sense: min, seed: 1 }
    - { lattice: small, gamma: -0.5, sense: max, seed: 1 }
stability:
  continuum:
    m: [0.5, 1.5]
    ci_curve: [20, 40, 60]
    points: 32
    domain: long
  discrete:
    runs:
      - { cells: 19, m: [1.5], ci_curve: [20] }
    bracket: [15, 45]
    scan: [0.2, 0.6, 0.01] # on this coarse lattice the fastest period is ~0.3 l
    t_end: 0.5
    dt: 1.0e-2
    t_end_curve: 0.2
    dt_curve: 5.0e-3
resolution:
  domain: small
  dx: [4.0, 2.0, 1.0]
  cases:
    - { m: 0.5, ci: 1000 }
  channel_threshold: 40.0
  beta_range: [8.0, 20.0]
  reference_dx: 2.0
figures:
  formats: [pdf, png]
  dpi: 80
  fig1: { domain: square, m: 0.5, ci: 1000 }
  fig3: { lattice: small }
  fig4: { domain: square, m: 0.5, ci: 1000 }
  fig5: { domain: square, ci: 1000, lattice: small, m: [0.5, 1.5] }
  fig6: { x_range: [60.0, 276.0], fields_ci: [10, 100] }
