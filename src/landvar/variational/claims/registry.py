"""The registry: every claim of the paper the table checks, and :func:`evaluate`."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence

from landvar.variational.claims.channels import (
    ONSET_FACTOR,
    RESOLVED_CELLS,
    measure_branching_ci,
    measure_branching_m,
    measure_onset,
)
from landvar.variational.claims.identities import (
    measure_identity_boundary,
    measure_identity_d0,
    measure_identity_dh,
    measure_k0,
    measure_m1_invariance,
    measure_ocn_energy,
)
from landvar.variational.claims.model import (
    Claim,
    Diagnostics,
    Row,
)
from landvar.variational.claims.networks import (
    REALISTIC_BETA,
    REALISTIC_SINUOSITY,
    SHORTEST_RATIO,
    SPIRAL_FACTOR,
    measure_beta,
    measure_gamma_regimes,
    measure_similarity,
)
from landvar.variational.claims.profiles import (
    measure_channelization,
    measure_fig6,
    measure_fig6_relief,
)
from landvar.variational.claims.resolution import GRID_RESOLUTION, resolution_claims
from landvar.variational.claims.select import (
    _D0_ONLY,
    _NEGL,
    _NEGL_SET,
    MIN_FIT_DECADES,
)
from landvar.variational.claims.stability import (
    measure_ci_critical_m1,
    measure_ci_critical_trend,
    measure_stability,
)
from landvar.variational.claims.variations import (
    measure_dual,
    measure_j2_critical,
    measure_m1_saddle,
    measure_spanning_trees,
    measure_sv_along,
    measure_sv_general,
    measure_tendency,
)

REGISTRY: tuple[Claim, ...] = (
    Claim(
        id="identity-d0",
        where="§4.3 and App. A (eqs. functional_D0_C_a, int_flov_3, OCN_D0)",
        statement="At a D = 0 steady state ∫h = (U/K)∫a^(1−m).",
        paper_value="equality",
        method=f"{_D0_ONLY}: exact D∞ grid form Σcell_area·h = (U/K)dx²Σa^(1−m)F (notes §3), "
        "relative residual; the continuum trapezoid form is reported alongside",
        tolerance=1e-5,
        tolerance_text="|residual| ≤ 1e-5 (the grid form's residual is −(dx²/K)ΣFa^(1−m)R/Σh, "
        "i.e. of the order of the LEM's steady-state tolerance max|R|/U ≤ 1e-6)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_identity_d0,
    ),
    Claim(
        id="ocn-energy-elevation",
        where="§3 (eq. OCN_obj and the sentence after it)",
        statement="The OCN energy Σ A_i^γ (γ = 1 − m) is proportional to the mean elevation of "
        "the discretised domain.",
        paper_value="Σh ∝ ΣA^γ",
        method=f"{_D0_ONLY}: ratio Σcell_area·h / ((U/K)dx²Σa^(1−m)) (no link factor)",
        tolerance=1e-3,
        tolerance_text="|ratio − 1| ≤ 1e-3 (100× the grid identity's tolerance; link-length "
        "effects are O(0.1))",
        corrected_statement="Σcell_area·h = (U/K)dx²Σa^(1−m)F with the link factor "
        "F = cos r + (4r/π) sin r ∈ [1, √2] (notes §3–4)",
        corrected_tolerance=1e-5,
        measure=measure_ocn_energy,
    ),
    Claim(
        id="m1-invariance",
        where="§4.3 (after eq. min_condition_D0)",
        statement="For m = 1 (D = 0) all steady states have the same mean elevation U/K, "
        "whatever their network.",
        paper_value="K·mean(h)/U = 1 for every network",
        method="m = 1, D = 0 steady states on one grid with different seeds: K·mean(h)/U of "
        "each (interior-node means), judged by its largest distance from 1; the spread "
        "(max−min)/mean over networks is reported beside it",
        tolerance=1e-3,
        tolerance_text="|K·mean(h)/U − 1| ≤ 1e-3 for every run (1000× the solver tolerance; "
        "the link factor alone moves it by O(0.1))",
        corrected_statement="on the D∞ grid K·mean(h)/U = mean(F) exactly, which depends on the "
        "network through the flow directions (notes §5)",
        corrected_tolerance=1e-5,
        measure=measure_m1_invariance,
    ),
    Claim(
        id="identity-general-dh",
        where="§6 and App. B (eqs. functional_G_C_1 with int_flov_3)",
        statement="At a steady state with D > 0, ∫h = (U/K)∫a^(1−m) + (D/K)∫a^(1−m)Δh.",
        paper_value="equality",
        method="steady states with K > 0, D > 0: exact D∞ grid form "
        "Σcell_area·h = (dx²/K)ΣFa^(1−m)(U + DΔ₅h), relative residual",
        tolerance=1e-5,
        tolerance_text="|residual| ≤ 1e-5 (of the order of the steady-state tolerance)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_identity_dh,
    ),
    Claim(
        id="identity-general-boundary",
        where="§6 (eqs. functional_G, functional_G_C_2)",
        statement="At a steady state the functional J_G = ∫h − (D/K)∫hΔa^(1−m) equals "
        "(U/K)∫a^(1−m) + (D/K)∮a^(1−m)∂h/∂n: the D = 0 objective plus a boundary flux.",
        paper_value="J_G = (U/K)∫a^(1−m) + (D/K)∮a^(1−m)∂h/∂n at the critical point",
        method="steady states with K > 0, D > 0, in the grid's exact form: J_G = Σcell h − "
        "(D dx²/K)Σ hΔ₅f with f = Fa^(1−m) inside (the identity's weight, link factor F) and "
        "a^(1−m) on the edge nodes, against (dx²U/K)Σf + (D/K)∮f(h_b − h_1)/dx (summation by "
        "parts of the 5-point Laplacian, exact with h = 0 on the edges); residual relative to Σh",
        tolerance=1e-5,
        tolerance_text="|residual| ≤ 1e-5 (of the order of the steady-state tolerance, like the "
        "Δh form it is summed from)",
        corrected_statement="∫h = (U/K)∫a^(1−m) + (D/K)∫a^(1−m)Δh (notes §5): the identity "
        "without the weak term ∫hΔa^(1−m), which diverges pointwise at divides (notes §6.3)",
        corrected_tolerance=1e-5,
        measure=measure_identity_boundary,
    ),
    Claim(
        id="second-variation-along",
        where="§4.3 (eqs. 2nd_var_D0, min_condition_D0)",
        statement="δ²J2 has the sign of (1 − m): minima for 0 < m < 1, maxima for m > 1 — "
        "checked for variations along the flow (∇g ∥ ∇h), where the paper's formula is exact.",
        paper_value="sign(δ²J2) = sign(1 − m)",
        method=f"{_NEGL}: FD curvature d²J2[h + εg]/dε² (Richardson) for g = φ_j(h), j = 1…4 "
        "(algebraic: the sign along ∇h holds on any surface, so it does not show that steady "
        "states are extrema)",
        tolerance=0.0,
        tolerance_text="every variation (a sign claim has no slack)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_sv_along,
    ),
    Claim(
        id="j2-critical-point",
        where="§4.3 (eqs. functional_D0_C_DZ, 2nd_var_D0: 'the second variation at the "
        "critical points')",
        statement="Steady states are critical points of J2[h] = (U/K)^(1/m)∫|∇h|^((m−1)/m), so "
        "the sign of δ²J2 classifies them as minima or maxima.",
        paper_value="δJ2 = 0 at steady states",
        method=f"{_NEGL}: J2_F = (U/K)^(1/m) dx² Σ F s^p on the D∞ facet slopes s the steady "
        "state satisfies (link factor F; J2_F = Σh at a D = 0 steady state), its exact first "
        "variation with the facets held, for the along-flow and random variations g, normalised "
        "by |p| Σ cell_area |g|",
        tolerance=0.01,
        tolerance_text="≤ 0.01 for every variation (at a critical point the normalised first "
        "variation is of the order of the steady-state residual, ~1e-6)",
        corrected_statement="At a D = 0 steady state δJ2[g] = p∫g, p = (m−1)/m (from "
        "∇·(a ŝ) = 1): steady states are critical points of J2 − p∫h, whose second variation is "
        "δ²J2 — the paper's curvature analysis applies to that functional. On the D∞ grid "
        "δJ2_F[g] = pΣcell g + T[g], T the facet-angle term (facet_j2)",
        # median |δJ2_F − pΣg| / (|p|Σ|g|) ≤ 0.1: the facet-angle term is a grid-scale
        # remainder of the D∞ scheme; up to a tenth of the variation's scale the corrected
        # functional still counts as stationary on the grid
        corrected_tolerance=0.1,
        measure=measure_j2_critical,
    ),
    Claim(
        id="second-variation-general",
        where="§4.3 (eq. min_condition_D0: 'positive definite for any non-zero variation g')",
        statement="δ²J2 = ((1−m)/m²)(U/K)^(1/m)∫|∇g|²|∇h|^(−(m+1)/m) has the sign of (1 − m) for "
        "every variation g.",
        paper_value="definite, sign(1 − m)",
        method=f"{_NEGL}: spectrum of the full second variation on the smoothest sine modes "
        "(Rayleigh–Ritz) and the FD curvature of seeded random smooth modes",
        tolerance=0.0,
        tolerance_text="no eigenvalue and no random mode of the wrong sign",
        corrected_statement="δ²J2 = (U/K)^(1/m)∫|∇h|^(p−2)[p(p−1)(∇g·n̂)² + p|∇g_⊥|²], "
        "p = (m−1)/m: the sign of (1 − m) holds along the flow only; cross-flow variations have "
        "the opposite sign, so in 2-D the critical points are saddles (notes §6.1)",
        corrected_tolerance=0.0,
        measure=measure_sv_general,
    ),
    Claim(
        id="dual-extremum",
        where="§4.2, §5 (eq. OCN_D0 with the second variation)",
        statement="Steady-state networks are local minima of ∫a^(1−m) for m < 1 and local "
        "maxima for m > 1.",
        paper_value="fraction of increasing reroutes ≈ 1 (m < 1), ≈ 0 (m > 1)",
        method=f"{_NEGL}: D8 steepest-descent network of the steady state; 2000 seeded "
        "single-link reroutes (loop-free, no crossing diagonals); fraction of the non-neutral "
        "ones that increase ΣA^(1−m) (areas recomputed); the same for controls: a random "
        "spanning forest, a noisy-pyramid network and the other m's steady networks",
        tolerance=0.05,
        tolerance_text="|fraction − target| ≤ 0.05 ('≈'); conclusive only where the steady "
        "networks differ from every control by more than 0.05",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_dual,
    ),
    Claim(
        id="m1-saddle",
        where="Abstract, §4.3 (after eq. min_condition_D0), §7",
        statement="At m = 1 the critical surfaces are saddle points of the D = 0 objective "
        "(between the minima of m < 1 and the maxima of m > 1).",
        paper_value="saddle",
        method="m = 1 steady states with D = 0 or negligible diffusion: the dual test's seeded "
        "single-link reroutes of the steepest-descent network; a saddle needs reroutes that "
        "raise and reroutes that lower Σa^(1−m)",
        tolerance=0.0,
        tolerance_text="a saddle: some reroutes of each sign in every run",
        corrected_statement="degenerate, not a saddle: Σa⁰ is the node count and J2 the "
        "constant (U/K)·area, so every reroute and every variation is neutral",
        corrected_tolerance=0.0,
        measure=measure_m1_saddle,
    ),
    Claim(
        id="tendency-to-optimum",
        where="§7 (Conclusions)",
        statement="Landscapes tend toward an optimal state: along their evolution "
        "J = ∫a^(1−m) falls for m < 1 and rises for m > 1.",
        paper_value="J monotone toward its optimum",
        method="eroding m ≠ 1 steady states: J = dx²Σa^(1−m) after every accepted solver step "
        "(LEMResult.objective_history); judged on physical-time evolution (the solver's "
        "physical-time phase), the pseudo-time path reported beside it",
        tolerance=0.9,
        tolerance_text="net change of the predicted sign in every physical-time phase, and at "
        "least 90 % of its moving steps the predicted way (monotone up to the network's "
        "reorganisations)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_tendency,
    ),
    Claim(
        id="ocn-gamma-regimes",
        where="Fig. 3, §3 and §5",
        statement="γ > 1 gives shortest paths to the outlets, minimising with γ < 0 gives loops "
        "or spirals, and maximising with γ < 0 gives realistic networks like the trees of "
        "0 < γ < 1.",
        paper_value="shortest paths / spirals / realistic",
        method="every OCN: mean path length over the mean D8 distance to the perimeter, "
        "sinuosity (mean path length / D8 distance to the node's own outlet) and β, by γ and "
        "sense, against the minimised 0 < γ < 1 trees",
        tolerance=SHORTEST_RATIO,
        tolerance_text=f"fixed before measuring: shortest = path ratio ≤ {SHORTEST_RATIO:g}; "
        f"spirals = sinuosity ≥ {SPIRAL_FACTOR:g}× the trees' largest; realistic = sinuosity "
        f"within {REALISTIC_SINUOSITY:.0%} of the trees' mean and β within "
        f"{REALISTIC_BETA:g} of theirs on the same lattice; inconclusive unless all three "
        "regimes are in the runs",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_gamma_regimes,
    ),
    Claim(
        id="spanning-trees-local-minima",
        where="§5 (after eq. OCN_obj, citing Banavar et al. 2000)",
        statement="For 0 < γ < 1 (0 < m < 1) each spanning tree is a local minimum of ΣA^γ "
        "(read against the moves of the OCN search: single-link reroutes).",
        paper_value="every single-link reroute of a spanning tree raises J",
        method="the dual test's seeded random spanning forest of each steady state's grid "
        "(perimeter outlets; landvar.ocn.initial.random_network), 2000 sampled single-link "
        "reroutes scored under γ = 1 − m of the steady states with 0 < m < 1: the fraction "
        "of non-neutral reroutes that raise J",
        tolerance=0.0,
        tolerance_text="exact: a local minimum has no reroute that lowers J (fraction 1)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_spanning_trees,
    ),
    Claim(
        id="k0-functional",
        where="§6 and App. C (eqs. functional_K0, 1st_var_1_K0)",
        statement="The K = 0 steady state D Δh + U = 0 is the minimiser of ∫h + D/(2U)|∇h|².",
        paper_value="minimum at h_ss",
        method="K = 0 steady states: line minimiser ε* of each functional along h_ss + εg "
        "(g a seeded smooth mode, max|g| = max h_ss; both functionals exactly quadratic in ε)",
        tolerance=1e-5,
        tolerance_text="|ε*| ≤ 1e-5 (the corrected functional's ε* is bounded by the "
        "steady-state residual, ~1e-6)",
        corrected_statement="h_ss minimises ∫D/(2U)|∇h|² − h, minimum −½∫h_ss; the paper's "
        "functional is minimised by −h_ss (sign slip in its integration by parts, notes §6.2)",
        corrected_tolerance=1e-5,
        measure=measure_k0,
    ),
    Claim(
        id="beta-ocn",
        where="§5 (Fig. 5a)",
        statement="Greedy (feasible) OCNs with γ = 0.5 have P(a ≥ x) ~ x^(−β) with β ≈ 0.43.",
        paper_value="β ≈ 0.43",
        method="γ = 0.5 minimised OCNs on lattices whose fit range spans at least "
        f"{MIN_FIT_DECADES:g} decades (Fig. 5's, not Fig. 3's 30 × 30): β by the fixed fit rule "
        "of landvar.exceedance (interior nodes, range [2, min(nx, ny) − 2] cells, OLS on 20 "
        "log-spaced points); mean ± std over seeds; the mean on other ranges beside it",
        tolerance=0.035,
        tolerance_text="|β − 0.43| ≤ 0.035 (half the gap to the near-global-optimum 0.5, so the "
        "two regimes stay distinguishable)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_beta,
    ),
    Claim(
        id="ocn-lem-similarity",
        where="§5 (Fig. 5)",
        statement="OCNs (minimised for m = 0.5, maximised for m = 1.5) and LEM steady states have "
        "very similar power-law distributions of a at small a.",
        paper_value="similar exponents",
        method="per m: Δβ = mean β_LEM − mean β_OCN (same fit rule, runs whose fit range spans "
        f"at least {MIN_FIT_DECADES:g} decades; LEM runs with {_NEGL_SET}); two-sample KS "
        "distance on the common fit range as a secondary statistic",
        tolerance=0.035,
        tolerance_text="|Δβ| ≤ 0.035 (the resolution the paper needs to tell 0.43 from 0.5)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_similarity,
    ),
    Claim(
        id="channelization-threshold",
        where="§2 (Fig. 2)",
        statement="Steady states are smooth and unchannelled at low CI and channelled above a "
        "critical CI.",
        paper_value="one transition per series (qualitative; the value, CI_cr ≈ 37 at m = 1, is "
        "row ci-critical-m1)",
        method="steady states with K, D > 0 grouped by m and grid: the largest specific "
        "catchment area a over the distance l between the h = 0 edges, against CI",
        tolerance=1.0,
        tolerance_text="channelled if max a ≥ l: without converging flow a is at most the flow "
        "path length, ≤ l/2 from a smooth divide to the nearest edge, so a ≥ l needs flow "
        "concentrated at least 2-fold (a channel); one transition per series",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_channelization,
    ),
    Claim(
        id="channels-first-order-onset",
        where="§2 ('the surface becomes channelized with only first order non-branched channels')",
        statement="Just above the channelization threshold the channels are first order and "
        "unbranched.",
        paper_value="Strahler order 1, no confluence",
        method=f"resolved (ℓ_D ≥ {RESOLVED_CELLS:g} cells) steady states with CI_cr < CI ≤ "
        f"{ONSET_FACTOR:g} CI_cr (continuum CI_cr of their m): largest Strahler order and "
        "confluences of the D8 network's channels (a > l/2)",
        tolerance=0.0,
        tolerance_text="every such run: order 1 and no confluence",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_onset,
    ),
    Claim(
        id="branching-with-ci",
        where="§2 ('the surface becomes progressively channelized with more branching')",
        statement="Beyond CI_cr branching grows with CI.",
        paper_value="more branching as CI grows",
        method=f"per (m, grid) series of resolved (ℓ_D ≥ {RESOLVED_CELLS:g} cells) channelled "
        "steady states, and per (m, dx) series of the grid-convergence study (resolved, converged, "
        "not unstable), ascending CI: channel heads and largest Strahler order of the D8 network's "
        "channels (a > l/2)",
        tolerance=0.0,
        tolerance_text="heads rise strictly and the largest order never falls from one CI to "
        "the next",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_branching_ci,
    ),
    Claim(
        id="branching-with-m",
        where="§2 ('higher m values tend to have more branched networks with wider channels and "
        "higher bifurcation angles')",
        statement="At equal CI, higher m gives more branched networks with wider channels and "
        "higher bifurcation angles.",
        paper_value="branching, valley width and bifurcation angle rise with m",
        method=f"at each CI with two or more resolved (ℓ_D ≥ {RESOLVED_CELLS:g} cells) channelled "
        "m on one grid, and on each grid of the grid-convergence study where two or more m share "
        "a CI (resolved, converged, not unstable): channel heads, mean bifurcation angle (five "
        "links up each tributary; on the study's grids the reference grid's five links) and "
        "valley width (concave-up area over channel length) of the D8 network's channels "
        "(a > l/2), against m",
        tolerance=0.0,
        tolerance_text="all three rise strictly with m at every such CI and grid",
        corrected_statement="At equal CI, higher m gives higher bifurcation angles (branching "
        "as measured by channel heads, and valley width, not required)",
        corrected_tolerance=0.0,
        measure=measure_branching_m,
    ),
    Claim(
        id="steady-states-stable",
        where="§2, §6 (the steady states of Figs. 1, 2, 4–6)",
        statement="The steady states shown are ones a landscape evolving by the model would "
        "reach, i.e. linearly stable.",
        paper_value="implied",
        method="steady states with K, D > 0: eigenvalues of the Jacobian of the steady-state "
        "residual including the dependence of the D∞ areas on h (facets frozen; "
        "shift-invert Arnoldi), grouped by grid; σ_max = largest real part",
        tolerance=0.0,
        tolerance_text="σ_max < 0 for every steady state (no perturbation grows)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_stability,
    ),
    Claim(
        id="ci-critical-m1",
        where="§2 (from Bonetti et al. 2020)",
        statement="On the infinite stripe the channelization threshold, from the linearisation "
        "around the unchannelled solution, is CI_cr ≈ 37 for m = 1.",
        paper_value="≈ 37",
        method="continuum linear stability of the unchannelled stripe (landvar stability-lsa): "
        "the CI where the growth rate of the fastest perturbation e^{ikx+σt} (max over k and "
        "the two parities about the divide) crosses 0; Chebyshev collocation, checked with half "
        "the points",
        tolerance=0.5,
        tolerance_text="|CI_cr − 37| ≤ 0.5 (the paper gives two significant figures)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_ci_critical_m1,
    ),
    Claim(
        id="ci-critical-trend",
        where="§2",
        statement="Higher m values correspond to smaller CI_cr.",
        paper_value="CI_cr decreasing in m",
        method="CI_cr(m) of the discrete model (landvar stability-discrete: the LEM's D∞ scheme "
        "on a stripe periodic in x, the CI where transients of small perturbations of the "
        "unchannelled state start to grow) on the resolution run for the most m; the continuum "
        "theory's CI_cr(m) when no discrete thresholds were run",
        tolerance=0.0,
        tolerance_text="CI_cr strictly decreasing from each m to the next",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_ci_critical_trend,
    ),
    Claim(
        id="fig6-relief",
        where="§6 (Fig. 6a)",
        statement="On the long domain, higher CI gives a flatter mean elevation profile h̄: "
        "lower relief.",
        paper_value="relief falls with CI",
        method="long-domain steady states: relief max(h̄) of the profile averaged over "
        "100 < x < 600 m (mean over seeds), against CI",
        tolerance=0.0,
        tolerance_text="strictly decreasing with CI",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_fig6_relief,
    ),
    Claim(
        id="fig6-flatter-profile",
        where="§6 (Fig. 6a)",
        statement="On the long domain, higher CI gives a more uniform (fuller) mean elevation "
        "profile h̄.",
        paper_value="fullness increases with CI",
        method="long-domain steady states: fullness mean(h̄)/max(h̄) of the profile averaged "
        "over 100 < x < 600 m, mean ± std over seeds, against CI; null: the 1-D unchannelled "
        "profile's fullness at the same CI",
        tolerance=0.0,
        tolerance_text="each CI step raises the mean by more than twice the seed spread "
        "(inconclusive with fewer than two seeds per CI)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_fig6,
    ),
)


#: claims measured once per case of a study: (template, expansion into one claim per case
#: found in the diagnostics). Without any case the template gives one row, ``not measured``.
PER_CASE: tuple[tuple[Claim, Callable[[Diagnostics, Claim], list[Claim]]], ...] = (
    (GRID_RESOLUTION, resolution_claims),
)


def evaluate(
    diagnostics: Diagnostics,
    registry: Sequence[Claim] = REGISTRY,
    tolerances: Mapping[str, float] | None = None,
    per_case: Sequence[tuple[Claim, Callable[[Diagnostics, Claim], list[Claim]]]] = PER_CASE,
) -> list[Row]:
    """Measure every claim of ``registry`` on ``diagnostics``.

    Parameters
    ----------
    diagnostics : sequence of dicts
        Diagnostics of LEM steady states and OCNs (each with ``kind``).
    registry : sequence of Claim
        Claims to evaluate (default :data:`REGISTRY`).
    tolerances : mapping, optional
        Tolerance overrides by claim id (e.g. from the pipeline config); a template's id
        overrides every one of its cases.
    per_case : sequence of (Claim, expansion)
        Claims with one row per case of a study (default :data:`PER_CASE`), after the registry's.
    """
    tolerances = dict(tolerances or {})
    known = {c.id for c in registry} | {template.id for template, _ in per_case}
    unknown = set(tolerances) - known
    if unknown:
        raise ValueError(f"tolerances for unknown claims: {sorted(unknown)}")
    rows = []
    for claim in registry:
        if claim.id in tolerances:
            claim = dataclasses.replace(claim, tolerance=float(tolerances[claim.id]))
        rows.append(Row(claim, claim.measure(diagnostics, claim)))
    for template, expand in per_case:
        if template.id in tolerances:
            template = dataclasses.replace(template, tolerance=float(tolerances[template.id]))
        for claim in expand(diagnostics, template) or [template]:
            rows.append(Row(claim, claim.measure(diagnostics, claim)))
    return rows
