$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the landvar pipeline (config/config.yaml). Every key has a description and a
  default; unknown keys are rejected so that a typo fails before any job runs.
type: object
additionalProperties: false
required: [domains, lem, ocn, figures]

$defs:
  positive_number:
    type: number
    exclusiveMinimum: 0
  domain:
    type: object
    description: A rectangular grid whose edge nodes are outlets held at h = 0.
    additionalProperties: false
    required: [nx, ny, dx, length]
    properties:
      nx:
        type: integer
        minimum: 3
        description: Number of nodes along x (columns).
        default: 101
      ny:
        type: integer
        minimum: 3
        description: Number of nodes along y (rows).
        default: 101
      dx:
        $ref: "#/$defs/positive_number"
        description: Node spacing [m].
        default: 1.0
      length:
        $ref: "#/$defs/positive_number"
        description: >-
          Length l of CI = K l^(m+1) / D [m]: the distance between the two h = 0 edges that set
          the scale (science notes §1).
        default: 100.0
  number_list:
    type: array
    minItems: 1
    uniqueItems: true

properties:
  seed:
    type: integer
    minimum: 0
    description: Base seed; every random initial condition is derived from it and the case's seed.
    default: 20201214

  max_mem_mb:
    type: integer
    minimum: 1000
    description: >-
      Largest memory one job may need [MiB]. Every run's need is estimated from its grid
      (landvar.resources, the same model the rules request from SLURM with); a config with a run
      that needs more stops before any job. Raise it for a cluster with larger nodes, e.g.
      `snakemake --config max_mem_mb=256000` (the slurm profile sets it).
    default: 16000

  domains:
    type: object
    description: Named LEM domains (names are alphanumeric and appear in file names).
    minProperties: 1
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9]*$"
    additionalProperties:
      $ref: "#/$defs/domain"
    default: {}

  lem:
    type: object
    description: Landscape evolution model runs (dh/dt = D lap h - K a^m |grad h| + U).
    additionalProperties: false
    required: [D, U, sweeps]
    properties:
      D:
        type: number
        exclusiveMinimum: 0
        description: Soil diffusivity D [m2 yr-1] of the CI sweeps (K follows from CI).
        default: 0.005
      U:
        $ref: "#/$defs/positive_number"
        description: Uplift rate U [m yr-1].
        default: 0.01
      solver:
        type: object
        description: Steady-state solver settings.
        additionalProperties: false
        default: {}
        properties:
          tolerance:
            $ref: "#/$defs/positive_number"
            exclusiveMaximum: 1
            description: >-
              Converged when max |dh/dt| of the discrete equation <= tolerance * U; in (0, 1).
            default: 1.0e-6
          max_steps:
            type: integer
            minimum: 1
            description: Pseudo-time steps before the run stops unconverged (and says so).
            default: 2000
          max_wall_seconds:
            $ref: "#/$defs/positive_number"
            description: Wall-time limit of one run [s].
            default: 3600
          perturbation:
            type: number
            minimum: 0
            description: Amplitude of the seeded random initial surface [m].
            default: 1.0e-3
      sweeps:
        type: object
        description: >-
          Named steady-state sweeps; each (m, ci) pair is one run on the sweep's domain. `fig2`
          (Fig. 2, on the square) and `fig6` (Fig. 6, on the long domain) are the figures' own;
          more sweeps may be added.
        required: [fig2, fig6]
        propertyNames:
          pattern: "^[A-Za-z][A-Za-z0-9]*$"
        default: {}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [domain, m, ci]
          properties:
            domain:
              type: string
              description: Name of a domain in `domains`.
              default: square
            m:
              $ref: "#/$defs/number_list"
              items: { $ref: "#/$defs/positive_number" }
              description: Area exponents m of the erosion term.
              default: [0.5]
            ci:
              $ref: "#/$defs/number_list"
              items: { $ref: "#/$defs/positive_number" }
              description: Channelization indices CI = K l^(m+1) / D.
              default: [10]
            extra_seeds:
              type: array
              description: >-
                Replicates: each (m, ci) is run again with the seed `seed + s` for every s
                listed, as case `<domain>_m<m>_ci<ci>_seed<s>` (the claims read them as seeds
                of that CI; the figures show the runs with the config's own seed).
              items: { type: integer, minimum: 1 }
              uniqueItems: true
            initial:
              type: object
              description: >-
                Start each run from the steady state of the same m and ci in another sweep, on
                a coarser or finer grid over the same physical domain (grid sequencing,
                bilinear) or on the same grid (continuation); recorded in the file's
                initial_surface, initial_grid and initial_interpolation attributes. Without it
                the start is the seeded random surface.
              additionalProperties: false
              required: [from]
              properties:
                from:
                  type: string
                  description: Name of the sweep (in `lem.sweeps`) whose run is the start.
      d0:
        type: object
        description: D = 0 runs (no diffusion, the variational limit), K given directly, one per m and seed.
        additionalProperties: false
        required: [domain, m, K, seeds]
        properties:
          domain:
            type: string
            description: Name of a domain in `domains`.
            default: square
          m:
            $ref: "#/$defs/number_list"
            items: { $ref: "#/$defs/positive_number" }
            description: Area exponents m.
            default: [0.5, 1.0, 1.5]
          K:
            $ref: "#/$defs/positive_number"
            description: Erodibility K [m^(1-m) yr-1].
            default: 0.01
          seeds:
            $ref: "#/$defs/number_list"
            items: { type: integer, minimum: 0 }
            description: Seeds of the random initial surfaces (each gives its own network).
            default: [1, 2, 3]
      k0:
        type: object
        description: >-
          K = 0 run (no erosion: the Poisson problem D lap h + U = 0) on one domain, for the
          K = 0 functional of the claims table; D and U as above.
        additionalProperties: false
        required: [domain]
        properties:
          domain:
            type: string
            description: Name of a domain in `domains`.
            default: square

  ocn:
    type: object
    description: Optimal channel networks, J = sum over nodes of A^gamma, greedy optimisation.
    additionalProperties: false
    required: [lattices, runs]
    properties:
      patience:
        type: integer
        minimum: 1
        description: Stop after this many consecutive proposals without improvement.
        default: 1000
      initial:
        type: string
        enum: [random, pyramid]
        description: Initial network, a seeded random spanning forest or D8 descent on a noisy pyramid.
        default: pyramid
      link_length:
        type: boolean
        description: Weight each node by its link length (1 or sqrt 2); the paper does not.
        default: false
      lattices:
        type: object
        description: Named lattices; perimeter nodes are outlets.
        minProperties: 1
        propertyNames:
          pattern: "^[A-Za-z][A-Za-z0-9]*$"
        default: {}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [nx, ny]
          properties:
            nx:
              type: integer
              minimum: 3
              description: Nodes along x.
              default: 30
            ny:
              type: integer
              minimum: 3
              description: Nodes along y.
              default: 30
      runs:
        type: array
        description: One entry per optimisation.
        minItems: 1
        default: []
        items:
          type: object
          additionalProperties: false
          required: [lattice, gamma, sense]
          properties:
            lattice:
              type: string
              description: Name of a lattice in `lattices`.
              default: lattice30
            gamma:
              type: number
              description: Exponent gamma = 1 - m.
              default: 0.5
            sense:
              type: string
              enum: [min, max]
              description: Minimise or maximise J (the paper maximises for gamma < 0).
              default: min
            seed:
              type: integer
              minimum: 0
              description: Seed of the initial network and of the proposals.
              default: 1

  stability:
    type: object
    description: Linear stability of the unchannelled stripe (where channelization begins).
    additionalProperties: false
    default: {}
    properties:
      continuum:
        type: object
        description: >-
          Continuum linear stability analysis (landvar stability-lsa): per m, the critical CI of
          the 1-D hillslope of width l and the fastest growth rate at the ci_curve values.
        additionalProperties: false
        required: [m, ci_curve]
        properties:
          m:
            $ref: "#/$defs/number_list"
            items: { $ref: "#/$defs/positive_number" }
            description: Area exponents m.
            default: [0.5, 0.75, 1.0, 1.25, 1.5]
          ci_curve:
            $ref: "#/$defs/number_list"
            items: { $ref: "#/$defs/positive_number" }
            description: CI values at which the fastest growth rate is tabulated (figS6).
            default: [10, 20, 30, 40, 50, 70, 100]
          points:
            type: integer
            minimum: 16
            description: >-
              Chebyshev collocation intervals across the half-width (CI_cr is also computed with
              half as many, the refinement check).
            default: 96
          domain:
            type: string
            description: Domain whose `length` is the stripe width l (for the wavelength in m).
            default: long
      discrete:
        type: object
        description: >-
          Channelization threshold of the LEM's own discrete scheme (landvar
          stability-discrete): per m and resolution, the CI where small perturbations of the
          x-invariant stripe steady state start to grow, on a stripe periodic in x of the
          continuum block's width l, by transient runs. Needs stability.continuum (merged with
          it into results/stability/ci_critical.nc).
        additionalProperties: false
        required: [runs, bracket]
        properties:
          runs:
            type: array
            minItems: 1
            description: One entry per resolution.
            items:
              type: object
              additionalProperties: false
              required: [cells, m]
              properties:
                cells:
                  type: integer
                  minimum: 3
                  description: >-
                    Cells across the stripe, odd so that the divide falls between two rows;
                    dx = l / cells (99: 1.01 m, 199: 0.503 m).
                m:
                  $ref: "#/$defs/number_list"
                  items: { $ref: "#/$defs/positive_number" }
                  description: Area exponents m (each one of stability.continuum.m).
                ci_curve:
                  type: array
                  items: { $ref: "#/$defs/positive_number" }
                  uniqueItems: true
                  description: CI values at which the growth rate is tabulated (figS6 points).
                  default: []
          period:
            $ref: "#/$defs/positive_number"
            description: Length of the periodic stripe in widths l (sets the wavelengths it holds).
            default: 2.0
          bracket:
            type: array
            items: { $ref: "#/$defs/positive_number" }
            minItems: 2
            maxItems: 2
            description: CI interval searched for the threshold (the rate must change sign).
          scan:
            type: array
            items: { $ref: "#/$defs/positive_number" }
            minItems: 3
            maxItems: 3
            description: >-
              One-wavelength stripes scanned for the fastest period at the long stripe's
              threshold: from, to, step, in widths l.
            default: [0.3, 0.6, 0.01]
          rtol:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 0.1
            description: Relative tolerance of CI_cr.
            default: 1.0e-3
          dt:
            $ref: "#/$defs/positive_number"
            description: Step of the threshold runs [l^2/D] (CI_cr does not depend on it).
            default: 5.0e-3
          t_end:
            $ref: "#/$defs/positive_number"
            description: Length of each threshold run [l^2/D].
            default: 1.0
          dt_curve:
            $ref: "#/$defs/positive_number"
            description: Coarser of the two steps of the tabulated rates [l^2/D].
            default: 1.0e-3
          t_end_curve:
            $ref: "#/$defs/positive_number"
            description: Length of each tabulated run [l^2/D].
            default: 0.5
          seed:
            type: integer
            minimum: 0
            description: Seed of the random perturbation.
            default: 0

  resolution:
    type: object
    description: >-
      Grid convergence of steady states (issue 15, figS5 and the claims rows
      grid-resolution-<case>): each (m, ci) of `cases` is run on the physical domain of
      `domain` at every dx of `dx` (case `<domain>_m<m>_ci<ci>_dx<dx>`, same D, U, seed and K =
      CI D / l^(m+1) on every grid), each finer run starting from the next coarser steady state
      (grid sequencing, recorded in its initial_* attributes; the coarsest from the seeded
      random surface); `landvar resolution` then computes the statistics in physical units and
      their dx -> 0 analysis per case (results/resolution/<case>.nc). Optional: without it no
      resolution run is made and figS5 must be left out of figures.supplementary.
    additionalProperties: false
    required: [domain, dx, cases]
    properties:
      domain:
        type: string
        description: >-
          Name of a domain in `domains` whose physical extent ((nx - 1) dx by (ny - 1) dx) and
          `length` l the study keeps fixed; its own nx, ny, dx are not used. Every dx must
          divide both extents.
        default: square
      dx:
        $ref: "#/$defs/number_list"
        items: { $ref: "#/$defs/positive_number" }
        minItems: 3
        description: >-
          Node spacings [m], at least three (the Richardson analysis uses the three finest).
        default: [2.0, 1.0, 0.5]
      cases:
        type: array
        minItems: 1
        description: The (m, ci) of each case.
        default: [{ m: 0.5, ci: 1000 }]
        items:
          type: object
          additionalProperties: false
          required: [m, ci]
          properties:
            m:
              $ref: "#/$defs/positive_number"
              description: Area exponent m.
              default: 0.5
            ci:
              $ref: "#/$defs/positive_number"
              description: Channelization index CI = K l^(m+1) / D.
              default: 1000
      channel_threshold:
        $ref: "#/$defs/positive_number"
        description: >-
          Channel nodes have D-infinity specific catchment area a >= this [m] (drainage density,
          valley count, valley floors of the lattice fraction). The default is l of the
          default square: on an unchannelled surface a <= l/2, so a >= l needs flow converging
          at least two-fold (as the claims' channelization threshold).
        default: 100.0
      beta_range:
        type: array
        items: { $ref: "#/$defs/positive_number" }
        minItems: 2
        maxItems: 2
        description: >-
          Range of a [m] over which beta of P(a >= x) is fitted, the same on every grid (not in
          cells). The default: from two cells of the coarsest default grid (2 x 2 m) to l/2,
          the largest a of an unchannelled hillslope.
        default: [4.0, 50.0]
      reference_dx:
        $ref: "#/$defs/positive_number"
        description: >-
          The grid whose relative error against the dx -> 0 limit the claims judge [m], one of
          `dx` (the paper's 1 m).
        default: 1.0
      ring_fraction:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.5
        description: The valley count's ring lies this fraction of l in from the edges.
        default: 0.1
      solver:
        type: object
        description: >-
          Solver settings of the resolution runs that differ from lem.solver (fine grids need
          more steps and wall time); a key left out takes lem.solver's value.
        additionalProperties: false
        default: {}
        properties:
          max_steps:
            type: integer
            minimum: 1
            description: Pseudo-time steps before a run stops unconverged (default lem.solver's).
          max_wall_seconds:
            $ref: "#/$defs/positive_number"
            description: Wall-time limit of one run [s] (default lem.solver's).

  figures:
    type: object
    description: What the figures show and how they are rendered.
    additionalProperties: false
    properties:
      formats:
        type: array
        items: { type: string, enum: [pdf, png, svg] }
        minItems: 1
        uniqueItems: true
        description: File formats written for every figure.
        default: [pdf, png]
      dpi:
        type: integer
        minimum: 50
        maximum: 1200
        description: Resolution of raster formats [dots per inch].
        default: 200
      supplementary:
        type: array
        items:
          type: string
          enum:
            - figS1_identity_residuals
            - figS2_second_variation
            - figS3_dual_perturbations
            - figS4_k0_functional
            - figS5_grid_convergence
            - figS6_channelization_threshold
        uniqueItems: true
        description: >-
          Supplementary figures of the variational checks built by the default target (read from
          results/diagnostics/): figS1 the identity residuals of every eroding steady state,
          figS2 the second variation of J2 (m != 1 runs with D = 0 or with diffusion supporting
          at most 5 % of sum h, the claims' selection), figS3 the dual-test reroute
          distributions (the same runs and the OCNs),
          figS4 the K = 0 functionals (needs lem.k0), figS5 the grid convergence (needs
          resolution), figS6 the channelization threshold (needs stability.continuum). Leave
          one out to skip it.
        default:
          - figS1_identity_residuals
          - figS2_second_variation
          - figS3_dual_perturbations
          - figS4_k0_functional
          - figS5_grid_convergence
          - figS6_channelization_threshold
      fig1:
        type: object
        description: Fig. 1, 3-D view of one steady state of a sweep.
        additionalProperties: false
        properties:
          domain: { type: string, description: Domain of the case., default: square }
          m: { $ref: "#/$defs/positive_number", description: Area exponent m., default: 0.5 }
          ci: { $ref: "#/$defs/positive_number", description: Channelization index., default: 1000 }
        default: {}
      fig3:
        type: object
        description: Fig. 3, the OCNs of one lattice side by side (every run on it, config order).
        additionalProperties: false
        properties:
          lattice: { type: string, description: Lattice whose runs are shown., default: lattice30 }
        default: {}
      fig4:
        type: object
        description: Fig. 4, curvilinear (streamline / contour) coordinates on a steady state.
        additionalProperties: false
        properties:
          domain: { type: string, description: Domain of the case., default: square }
          m: { $ref: "#/$defs/positive_number", description: Area exponent m., default: 0.5 }
          ci: { $ref: "#/$defs/positive_number", description: Channelization index., default: 1000 }
        default: {}
      fig5:
        type: object
        description: >-
          Fig. 5, a-distributions of OCN and LEM: for each m, the LEM steady state (domain, m, ci)
          against the OCN on `lattice` with gamma = 1 - m, minimised for m < 1, maximised for m > 1.
        additionalProperties: false
        properties:
          domain: { type: string, description: Domain of the LEM runs., default: square }
          ci: { $ref: "#/$defs/positive_number", description: CI of the LEM runs., default: 100000 }
          lattice: { type: string, description: Lattice of the OCN runs., default: lattice100 }
          m:
            type: array
            items: { $ref: "#/$defs/positive_number" }
            minItems: 1
            description: Area exponents compared (one row of panels each).
            default: [0.5, 1.5]
        default: {}
      fig6:
        type: object
        description: Fig. 6, mean elevation profiles of the long domain.
        additionalProperties: false
        properties:
          x_range:
            type: array
            items: { type: number }
            minItems: 2
            maxItems: 2
            description: Profiles average h over x in this range [m].
            default: [100.0, 600.0]
          fields_ci:
            type: array
            items: { $ref: "#/$defs/positive_number" }
            minItems: 1
            description: CI values whose normalized h fields are shown.
            default: [10, 1000]
        default: {}
    default: {}
