"""Metadata of every variable landvar writes: dims, CF units and long name, per kind of file.

One table per ``landvar_kind`` (:data:`FIELDS`). :mod:`landvar.io` annotates every file it
writes from the table of its kind and checks the dims it finds there; its layouts
(``io.LAYOUTS``) take the dims of the variables a reader may rely on from here. The
diagnostics table is also the list of what ``landvar.variational.diagnose`` may return.

Plain data: no numerics, no files. Units are CF/UDUNITS strings ("1" for dimensionless).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class Field:
    """Metadata of one netCDF variable: dimensions, CF units and long name."""

    dims: tuple[str, ...]
    units: str
    long_name: str


def _fields(rows: Mapping[str, tuple[tuple[str, ...], str, str]]) -> dict[str, Field]:
    return {
        name: Field(tuple(dims), units, long_name)
        for name, (dims, units, long_name) in rows.items()
    }


_YX = ("y", "x")

#: node coordinates of every gridded kind
COORDINATES = _fields(
    {
        "x": (("x",), "m", "x coordinate of node (column)"),
        "y": (("y",), "m", "y coordinate of node (row)"),
    }
)

#: a routed surface (``landvar lem`` and ``landvar route``)
ROUTED = _fields(
    {
        "contributing_area": (_YX, "m2", "D-infinity contributing area A"),
        "specific_catchment_area": (_YX, "m", "D-infinity specific catchment area a = A/dx"),
        "facet_slope": (_YX, "1", "slope of the steepest D-infinity facet"),
        "facet_angle": (_YX, "rad", "D-infinity facet angle r in [0, pi/4]"),
    }
)

#: ``landvar lem``: a steady state and how the solver got there
LEM = {
    **COORDINATES,
    **ROUTED,
    **_fields(
        {
            "step": (("step",), "1", "accepted solver step"),
            "elevation": (_YX, "m", "surface elevation h"),
            "steady_state_residual": (
                _YX, "m yr-1", "steady-state residual R = D lap(h) - K a^m S + U"
            ),
            "residual_history": (("step",), "1", "max|R|/U after each accepted solver step"),
            "dt_history": (
                ("step",), "yr", "pseudo-time step of each accepted step (inf: D = 0 sweep)"
            ),
            "objective_history": (
                ("step",), "m^(3-m)",
                "J = dx^2 sum a^(1-m) over the interior after each accepted step",
            ),
            "max_residual": ((), "1", "final max|R|/U over the grid"),
            "converged": ((), "1", "1 if max|R| <= tol U was reached, else 0"),
            "steps": ((), "1", "number of accepted solver steps"),
            "pseudo_time": ((), "yr", "sum of the accepted pseudo-time steps"),
            "mean_elevation": ((), "m", "trapezoid mean elevation sum(h) / ((nx-1)(ny-1))"),
        }
    ),
}  # fmt: skip

#: ``landvar route``
ROUTING = {**COORDINATES, **ROUTED}

#: ``landvar ocn``: an optimised network, its counters and energy trace
OCN = {
    **COORDINATES,
    **_fields(
        {
            "ocn_receiver": (
                _YX, "1",
                "flat index row*nx+col of the D8 receiver node, -1 at outlets (perimeter)",
            ),
            "ocn_area": (_YX, "1", "OCN drainage area A in nodes, own node included"),
            "ocn_specific_catchment_area": (
                _YX, "m", "OCN specific catchment area a = A dx^2 / dx = A dx with dx = 1 m"
            ),
            "ocn_path_length": (_YX, "1", "D8 links from node to its outlet"),
            "ocn_energy": ((), "1", "OCN energy J = sum_i F_i A_i^gamma (full recomputation)"),
            "ocn_initial_energy": ((), "1", "OCN energy J of the initial network"),
            "ocn_proposals": ((), "1", "number of proposed moves"),
            "ocn_accepted": ((), "1", "number of accepted moves"),
            "ocn_evaluated": (
                (), "1", "number of valid proposals whose energy change was computed"
            ),
            "ocn_rejected_crossing": (
                (), "1", "proposals rejected for crossing a diagonal link"
            ),
            "ocn_rejected_loop": ((), "1", "proposals rejected for closing a loop"),
            "ocn_improved": ((), "1", "number of accepted strict improvements of J"),
            "ocn_trace_proposals": (("ocn_trace",), "1", "proposals made at trace sample"),
            "ocn_trace_energy": (("ocn_trace",), "1", "energy J at trace sample (incremental)"),
            "ocn_trace_accepted": (("ocn_trace",), "1", "accepted moves at trace sample"),
        }
    ),
}  # fmt: skip

#: ``landvar diagnose``: every entry the diagnose functions can return
DIAGNOSTICS = _fields(
    {
        # parameters
        "m": ((), "1", "erosion exponent m (1 - gamma for OCNs)"),
        "gamma": ((), "1", "OCN exponent gamma of sum A^gamma"),
        "K": ((), "m^(1-m) yr-1", "erodibility K"),
        "D": ((), "m2 yr-1", "diffusivity D"),
        "U": ((), "m yr-1", "uplift rate U"),
        "dx": ((), "m", "node spacing"),
        "ny": ((), "1", "number of node rows"),
        "nx": ((), "1", "number of node columns"),
        "length": ((), "m", "distance l between the h = 0 edges used in CI"),
        "ci": ((), "1", "channelization index K l^(m+1) / D (inf for D = 0)"),
        "seed": ((), "1", "seed of the random perturbations of the diagnostics"),
        # identities, exact grid forms
        "sum_cell_h": ((), "m3", "sum of cell_area * h"),
        "sum_area_drop": ((), "m3", "sum of A * (h - sum_k P_k h_k), D-infinity"),
        "sum_slope_link": ((), "m3", "dx^2 sum a s F"),
        "uplift_term_grid": ((), "m3", "(dx^2/K) sum F a^(1-m) U"),
        "diffusion_term_grid": ((), "m3", "(D dx^2/K) sum F a^(1-m) Laplacian(h)"),
        "boundary_term_grid": ((), "m3", "(D/K) boundary integral of a^(1-m) dh/dn, 2nd order"),
        "residual_dinf": ((), "1", "relative residual of sum cell_area h = sum A dh"),
        "residual_link": ((), "1", "relative residual of sum A dh = dx^2 sum a s F"),
        "residual_d0_grid": ((), "1", "relative residual of sum cell_area h = uplift_term_grid"),
        "residual_grid": (
            (),
            "1",
            "relative residual of the exact grid identity (uplift + diffusion)",
        ),
        "residual_boundary_grid": (
            (),
            "1",
            "relative gap sum cell_area h vs uplift + boundary term",
        ),
        "boundary_mismatch": ((), "1", "|boundary - diffusion term| / max of both"),
        "diffusion_share_abs": ((), "1", "(D dx^2/K) sum F a^(1-m) |Lap h| / sum cell_area h"),
        "weak_term_grid": ((), "m3", "(D dx^2/K) sum h Lap(F a^(1-m)), the paper's weak term"),
        "functional_G_grid": ((), "m3", "J_G = sum cell_area h - weak term (eq. functional_G)"),
        "boundary_link_grid": ((), "m3", "(D/K) boundary flux of F a^(1-m), first-order links"),
        "residual_functional_G_grid": (
            (),
            "1",
            "relative gap J_G vs uplift + boundary flux (eq. functional_G_C_2, grid form)",
        ),
        "weak_divide_share": ((), "1", "share of sum |h Lap(F a^(1-m))| on nodes with a < 2 dx"),
        "residual_predicted": (
            (),
            "1",
            "identity residual predicted from the steady-state residual",
        ),
        "steady_residual": ((), "1", "max |U + D Lap h - K a^m s| / U"),
        "mean_F": ((), "1", "mean link factor F of the interior nodes"),
        "mean_h_interior": ((), "m", "mean elevation of the interior nodes"),
        "mean_h_trapezoid": ((), "m", "domain mean elevation, trapezoid rule"),
        "n_pits": ((), "1", "interior pits resolved by the routing"),
        "ocn_energy_ratio": ((), "1", "sum cell_area h / ((U/K) dx^2 sum a^(1-m)), no link factor"),
        # identities, continuum forms with the D-infinity a
        "int_h": ((), "m3", "integral of h (trapezoid)"),
        "uplift_term": ((), "m3", "(U/K) integral of a^(1-m) (trapezoid)"),
        "diffusion_term": ((), "m3", "(D/K) integral of a^(1-m) Laplacian(h)"),
        "boundary_term": ((), "m3", "(D/K) boundary integral of a^(1-m) dh/dn, 1st order"),
        "weak_term": ((), "m3", "(D/K) integral of h Laplacian(a^(1-m)) (summed by parts)"),
        "functional_G": ((), "m3", "paper's J_G = int h - weak_term"),
        "residual_d0": ((), "1", "relative residual of int h = (U/K) int a^(1-m)"),
        "residual_dh": ((), "1", "relative residual of the continuum Laplacian (dh) form"),
        "residual_boundary": ((), "1", "relative gap int h vs the paper's boundary form"),
        "residual_functional_G": ((), "1", "relative residual of J_G = boundary form"),
        # second variation
        "sv_along_full": (("along_mode",), "m3", "full second variation of J2, along-flow g"),
        "sv_along_paper": (("along_mode",), "m3", "paper's eq. 2nd_var_D0, along-flow g"),
        "sv_along_fd": (("along_mode",), "m3", "finite-difference curvature of J2, along-flow g"),
        "sv_along_cross_fraction": (("along_mode",), "1", "cross-flow fraction of along-flow g"),
        "sv_random_full": (("random_mode",), "m3", "full second variation of J2, random smooth g"),
        "sv_random_paper": (("random_mode",), "m3", "paper's eq. 2nd_var_D0, random smooth g"),
        "sv_random_fd": (("random_mode",), "m3", "finite-difference curvature, random smooth g"),
        "sv_random_cross_fraction": (("random_mode",), "1", "cross-flow fraction of random g"),
        "sv_cross_full": (("cross_mode",), "m3", "full second variation of J2, cross-flow g"),
        "sv_cross_paper": (("cross_mode",), "m3", "paper's eq. 2nd_var_D0, cross-flow g"),
        "sv_cross_fd": (("cross_mode",), "m3", "finite-difference curvature of J2, cross-flow g"),
        "sv_cross_cross_fraction": (("cross_mode",), "1", "cross-flow fraction of cross-flow g"),
        "sv_cross_eigenvalue": (
            ("cross_mode",),
            "m",
            "smooth-mode eigenvalue of the cross-flow g (the end of the spectrum of sign m - 1)",
        ),
        **{
            f"sv_{tag}_{key}": ((f"{tag}_mode", *dims), units, f"{text}, {family}")
            for tag, family in (
                ("along", "along-flow g"),
                ("random", "random smooth g"),
                ("cross", "cross-flow g"),
            )
            for key, dims, units, text in (
                ("first", (), "m3", "first variation dJ2[h + eps g]/deps at eps = 0"),
                (
                    "first_d0",
                    (),
                    "m3",
                    "p * integral of g, the first variation at a D = 0 steady state",
                ),
                ("step_scale", (), "1", "step scale min |grad h| / |grad g| of the J2 line"),
                ("facet_first", (), "m3", "first variation of the D-infinity facet J2_F"),
                ("facet_p_sum", (), "m3", "p * sum of cell_area * g (continuum steady value)"),
                ("facet_angle", (), "m3", "D-infinity facet-angle term T[g] of dJ2_F"),
                ("facet_defect", (), "m3", "steady-state defect p sum (w - A) Lg of dJ2_F"),
                ("facet_norm", (), "m3", "|p| * sum of cell_area * |g|, the scale of dJ2_F"),
                ("line", ("sv_step",), "m3", "J2[h + eps g] - J2[h], eps = sv_step * step scale"),
            )
        },
        "sv_step": (("sv_step",), "1", "steps of the J2 lines as fractions of their step scale"),
        "j2_facet": ((), "m3", "J2_F = (U/K)^(1/m) dx^2 sum F s^p on the D-infinity facets"),
        "j2_facet_tied_nodes": ((), "1", "nodes with tied facets (J2_F not differentiable)"),
        "sv_eigenvalues": (("smooth_mode",), "m", "second-variation spectrum on sine modes"),
        "sv_cross_fraction_min": ((), "1", "cross-flow fraction of the lowest smooth mode"),
        "sv_cross_fraction_max": ((), "1", "cross-flow fraction of the highest smooth mode"),
        "sv_fd_max_rel_error": ((), "1", "max |FD - full| / |full| over all variations"),
        "sv_zero_gradient_cells": ((), "1", "cells with zero gradient (second variation skipped)"),
        "j2": ((), "m3", "J2 = (U/K)^(1/m) sum over cells of |grad h|^((m-1)/m) dx^2"),
        # dual test
        "dual_energy": ((), "cells^(1-m)", "sum over interior nodes of A^(1-m), A in cells"),
        "objective_start": ((), "m^(3-m)", "J = dx^2 sum a^(1-m) after the solver's first step"),
        "objective_end": ((), "m^(3-m)", "J = dx^2 sum a^(1-m) at the steady state"),
        "objective_frac_toward": (
            (),
            "1",
            "fraction of the solver's steps moving J the predicted way (m<1 down)",
        ),
        "objective_physical_frac_toward": (
            (),
            "1",
            "the same over the solver's physical-time phase (NaN: none)",
        ),
        "objective_physical_change": (
            (),
            "1",
            "relative change of J over the physical-time phase (NaN: none)",
        ),
        "path_length_ratio": (
            (),
            "1",
            "OCN mean path length over mean D8 distance to the perimeter (1: shortest)",
        ),
        "sinuosity": ((), "1", "OCN mean of path length over D8 distance to the node's own outlet"),
        "dual_n_valid": ((), "1", "valid single-link reroutes tried"),
        "dual_frac_increase": ((), "1", "fraction of reroutes increasing sum A^(1-m)"),
        "dual_frac_decrease": ((), "1", "fraction of reroutes decreasing sum A^(1-m)"),
        "dual_frac_increase_nonneutral": ((), "1", "fraction increasing among non-neutral moves"),
        "dual_median_rel_change": ((), "1", "median relative change of sum A^(1-m)"),
        "dual_crossings_initial": ((), "1", "crossing diagonal pairs in the tested network"),
        "dual_delta": (
            ("dual_trial",),
            "cells^(1-m)",
            "change of sum A^(1-m) by each valid reroute",
        ),
        "dual_cross_frac_increase_nonneutral": (
            (),
            "1",
            "the same network scored under m' = 2 - m: fraction increasing, non-neutral",
        ),
        "dual_null_random_frac_increase_nonneutral": (
            (),
            "1",
            "seeded random spanning forest on the grid: fraction increasing, non-neutral",
        ),
        "dual_null_pyramid_frac_increase_nonneutral": (
            (),
            "1",
            "steepest descent on a seeded noisy pyramid: fraction increasing, non-neutral",
        ),
        "diffusive_length": ((), "m", "diffusive length (D/K)^(1/(m+1)) (0 for D = 0)"),
        "diffusive_length_cells": ((), "1", "diffusive length in grid cells"),
        "channel_threshold": ((), "m", "D8 specific area above which a node is a channel"),
        "channel_nodes": ((), "1", "channel nodes of the D8 network"),
        "channel_heads": ((), "1", "channel heads (channel nodes without channel donors)"),
        "strahler_max": ((), "1", "largest Strahler order of the channel network"),
        "confluences": ((), "1", "confluences of the channel network"),
        "bifurcation_angle_mean": ((), "degree", "mean bifurcation angle over 5 links"),
        "bifurcation_angle_median": ((), "degree", "median bifurcation angle over 5 links"),
        "valley_area": ((), "m2", "area of the concave-up (5-point Laplacian > 0) interior nodes"),
        "channel_length": ((), "m", "length of the D8 channel links (dx or sqrt(2) dx each)"),
        "valley_width": ((), "m", "valley area over channel length: mean valley width"),
        "dual_exhaustive_n_valid": ((), "1", "valid moves among every (node, direction) pair"),
        "dual_exhaustive_frac_increase_nonneutral": (
            (),
            "1",
            "every single-link move: fraction increasing sum A^(1-m), non-neutral",
        ),
        "dual_link_frac_increase_nonneutral": (
            (),
            "1",
            "link-length energy sum L A^(1-m): fraction increasing, non-neutral",
        ),
        **{
            f"dual_{prefix}greedy_{key}": ((), "1", f"{text}, {network}")
            for prefix, network in (
                ("", "steady network"),
                ("null_random_", "random spanning forest"),
                ("null_pyramid_", "noisy-pyramid network"),
            )
            for key, text in (
                ("moves", "greedy walk to the nearest local optimum: improving moves"),
                ("changed_fraction", "greedy walk: fraction of links changed"),
                ("rel_energy_change", "greedy walk: relative change of sum A^(1-m)"),
                ("remaining", "improving single-link moves left after the greedy walk"),
            )
        },
        # K = 0
        "k0_eps": (("k0_eps",), "1", "step along h_ss + eps g (g scaled to max h_ss)"),
        "k0_J_paper": (("k0_eps",), "m3", "paper's K = 0 functional int h + D/(2U)|grad h|^2"),
        "k0_J_corrected": (("k0_eps",), "m3", "corrected functional int D/(2U)|grad h|^2 - h"),
        "k0_argmin_paper": ((), "1", "minimiser eps* of the paper's functional along g"),
        "k0_argmin_corrected": ((), "1", "minimiser eps* of the corrected functional along g"),
        "k0_dJ_paper": ((), "m3", "first variation of the paper's functional at h_ss"),
        "k0_dJ_corrected": ((), "m3", "first variation of the corrected functional at h_ss"),
        "k0_rel_min_corrected": ((), "1", "(min J_corr + int h / 2) / (int h / 2)"),
        "k0_self_eps": (("k0_self_eps",), "1", "step along h_ss + eps h_ss (g = h_ss)"),
        "k0_self_J_paper": (
            ("k0_self_eps",),
            "m3",
            "paper's K = 0 functional along (1 + eps) h_ss",
        ),
        "k0_self_J_corrected": (
            ("k0_self_eps",),
            "m3",
            "corrected functional along (1 + eps) h_ss",
        ),
        "k0_self_argmin_paper": (
            (),
            "1",
            "minimiser eps* of the paper's functional along g = h_ss",
        ),
        "k0_self_argmin_corrected": ((), "1", "minimiser eps* of the corrected one along g = h_ss"),
        "k0_self_min_paper": ((), "m3", "minimum of the paper's functional along g = h_ss"),
        "k0_self_min_corrected": ((), "m3", "minimum of the corrected functional along g = h_ss"),
        "k0_min_paper": ((), "m3", "minimum of the paper's functional along h_ss + eps g"),
        "k0_min_corrected": ((), "m3", "minimum of the corrected functional along h_ss + eps g"),
        "k0_J0_paper": ((), "m3", "paper's functional at h_ss (eps = 0)"),
        "k0_J0_corrected": ((), "m3", "corrected functional at h_ss (eps = 0)"),
        "k0_d2J": ((), "m3", "second variation (D/U) int |grad g|^2 of both functionals"),
        # linear stability (landvar.lem.spectrum), K > 0 and D > 0
        "relaxation_time": ((), "yr", "relaxation time t_r of the run (unit of the shifts)"),
        "sigma_max": ((), "yr-1", "largest real part of the eigenvalues found, linearised model"),
        "sigma_max_relaxation": ((), "1", "sigma_max times the relaxation time"),
        "linearly_stable": ((), "1", "1 if every eigenvalue found has a negative real part"),
        "stability_eigenvalue_real": (("stability_eigenvalue",), "yr-1", "real part of eigenvalue"),
        "stability_eigenvalue_imag": (("stability_eigenvalue",), "yr-1", "imaginary part"),
        "stability_shift": (("stability_shift",), "yr-1", "shift of the shift-invert search"),
        "stability_radius": (
            ("stability_shift",),
            "yr-1",
            "every eigenvalue within this distance of the shift is listed",
        ),
        "stability_mode": (
            ("y", "x"),
            "1",
            "real part of the eigenvector of the leading eigenvalue, max |.| = 1",
        ),
        # distributions and shape
        "area_cells": (("node",), "1", "contributing area of interior nodes in cells, sorted"),
        "exceedance_x": (("exceedance_point",), "1", "area in cells"),
        "exceedance_p": (("exceedance_point",), "1", "exceedance probability P(A >= x)"),
        "beta": ((), "1", "fitted exceedance exponent beta"),
        "beta_x_min": ((), "1", "lower end of the fit range [cells]"),
        "beta_x_max": ((), "1", "upper end of the fit range [cells]"),
        "beta_r_squared": ((), "1", "coefficient of determination of the log-log fit"),
        "symmetry_defect": ((), "1", "||h - symmetrised h|| / ||h||"),
        "profile_y": (("profile_node",), "m", "y coordinate of the mean profile"),
        "profile_h": (("profile_node",), "m", "mean elevation profile across the domain"),
        "profile_fullness": ((), "1", "trapezoid mean of the mean profile over its maximum"),
        "profile_x0": ((), "m", "start of the x-window of the mean profile"),
        "profile_x1": ((), "m", "end of the x-window of the mean profile"),
    }
)

#: ``landvar claims``: one row per claim
CLAIMS = _fields(
    {
        name: (("claim",), "1", f"claims table: {text}")
        for name, text in {
            "id": "identifier of the claim",
            "where": "where the paper makes it",
            "statement": "the claim as the paper states it",
            "paper_value": "the value the paper gives",
            "method": "how it is measured",
            "tolerance": "tolerance of the verdict, in the measured value's units",
            "tolerance_text": "the tolerance and why",
            "corrected_statement": "what the measurement supports instead, if anything",
            "measured_value": "measured value",
            "measured_spread": "spread of the measured value over the runs (NaN: one run)",
            "n_runs": "runs measured",
            "measured": "what was measured, in words",
            "note": "caveats of the measurement",
            "verdict": "reproduced, corrected, contradicted, inconclusive or not measured",
        }.items()
    }
)

_RATE = "growth rate x l^2/D"
_LSA_RATE = f"{_RATE} of the fastest perturbation"
_STRIPE_RATE = f"{_RATE} of small perturbations of the discrete unchannelled stripe"

#: the continuum thresholds, as ``stability-lsa`` writes them and ``stability-critical`` copies
_LSA_CRITICAL = _fields(
    {
        "m": (("m",), "1", "area exponent m of the erosion term"),
        "ci_critical_lsa": (
            ("m",), "1", "critical CI of the unchannelled stripe, continuum linear theory"
        ),
        "ci_critical_lsa_coarse": (
            ("m",), "1", "ci_critical_lsa with half the collocation points"
        ),
        "ci_critical_lsa_dinf": (
            ("m",), "1", "critical CI, continuum theory with D-infinity's turning 4/pi"
        ),
        "parity_lsa_dinf": (("m",), "1", "parity of that critical mode about the divide"),
    }
)  # fmt: skip

#: ``landvar stability-lsa``: the continuum linear stability of the stripe
STABILITY_LSA = {
    **_LSA_CRITICAL,
    **_fields(
        {
            "ci": (
                ("ci",), "1", "channelization index CI = K l^(m+1) / D of the tabulated rates"
            ),
            "wavenumber_lsa": (("m",), "1", "wavenumber k l of the critical mode"),
            "wavelength_lsa": (("m",), "m", "wavelength 2 pi l / k of the critical mode"),
            "parity_lsa": (
                ("m",), "1", "parity of the critical mode about the divide (even or odd)"
            ),
            "sigma_max_lsa": (("m", "ci"), "1", _LSA_RATE),
            "sigma_max_even_lsa": (("m", "ci"), "1", f"{_LSA_RATE}, even about the divide"),
            "sigma_max_odd_lsa": (("m", "ci"), "1", f"{_LSA_RATE}, odd about the divide"),
            "wavenumber_even_lsa": (
                ("m", "ci"), "1", "wavenumber k l of the fastest even perturbation"
            ),
            "wavenumber_odd_lsa": (
                ("m", "ci"), "1", "wavenumber k l of the fastest odd perturbation"
            ),
            "wavelength_lsa_dinf": (
                ("m",), "m", "wavelength of the critical mode with D-infinity's turning"
            ),
            "sigma_max_lsa_dinf": (
                ("m", "ci"), "1", f"{_LSA_RATE}, with D-infinity's turning 4/pi"
            ),
        }
    ),
}  # fmt: skip

#: ``landvar stability-discrete``: the discrete stripe's threshold at one (m, resolution)
STABILITY_DISCRETE = _fields(
    {
        "ci": (("ci",), "1", "channelization index CI = K l^(m+1) / D of the tabulated rates"),
        "ci_critical_discrete": (
            (), "1", "critical CI of the discrete unchannelled stripe (transients)"
        ),
        "wavelength_discrete": ((), "m", "period of the fastest one-wavelength stripe at CI_cr"),
        "ci_critical_long": ((), "1", "critical CI on the stripe of --period widths"),
        "scan_wavelength": (("scan",), "m", "period of each scanned one-wavelength stripe"),
        "scan_sigma": (
            ("scan",), "1", f"{_STRIPE_RATE}, one-wavelength stripes at ci_critical_long"
        ),
        "ci_below": ((), "1", "CI of the confirming transient below CI_cr"),
        "ci_above": ((), "1", "CI of the confirming transient above CI_cr"),
        "sigma_below": ((), "1", f"{_STRIPE_RATE}, below CI_cr (must be < 0)"),
        "sigma_above": ((), "1", f"{_STRIPE_RATE}, above CI_cr (must be > 0)"),
        "sigma_discrete": (("ci",), "1", f"{_STRIPE_RATE}, extrapolated to dt -> 0"),
        "sigma_discrete_dt": (("ci",), "1", f"{_STRIPE_RATE}, with the step dt_curve"),
        "sigma_discrete_half": (("ci",), "1", f"{_STRIPE_RATE}, with the step dt_curve / 2"),
    }
)  # fmt: skip

#: ``landvar stability-critical``: CI_cr by every method, per m (and resolution)
STABILITY_CRITICAL = {
    **_LSA_CRITICAL,
    **_fields(
        {
            "cells": (("cells",), "1", "cells across the stripe of the discrete model"),
            "dx": (("cells",), "m", "node spacing of the discrete model"),
            "ci_discrete": (
                ("ci_discrete",), "1",
                "channelization index of the tabulated discrete growth rates",
            ),
            "wavelength_lsa": (("m",), "m", "wavelength of the continuum critical mode"),
            "parity_lsa": (
                ("m",), "1", "parity of the continuum critical mode about the divide"
            ),
            "wavelength_lsa_dinf": (("m",), "m", "wavelength of that critical mode"),
            "ci_critical_discrete": (
                ("m", "cells"), "1",
                "critical CI of the discrete unchannelled stripe (transients)",
            ),
            "wavelength_discrete": (
                ("m", "cells"), "m", "dominant wavelength of the growing discrete perturbation"
            ),
            "sigma_below_discrete": (
                ("m", "cells"), "1", "discrete growth rate x l^2/D just below CI_cr"
            ),
            "sigma_above_discrete": (
                ("m", "cells"), "1", "discrete growth rate x l^2/D just above CI_cr"
            ),
            "sigma_discrete": (
                ("m", "cells", "ci_discrete"), "1",
                "discrete growth rate x l^2/D, extrapolated to dt -> 0",
            ),
        }
    ),
}  # fmt: skip

#: the statistics of ``landvar.resolution.statistics.STATISTICS``: units and long name
RESOLUTION_STATISTICS = {
    "mean_elevation": ("m", "trapezoid mean elevation sum(w h) / (Lx Ly)"),
    "relief": ("m", "relief max(h) - min(h)"),
    "hypsometric_integral": ("1", "hypsometric integral (mean - min) / (max - min)"),
    "drainage_density": ("m-1", "channel length per area, D-infinity path dx / cos r per node"),
    "valley_count": ("1", "runs of channel nodes along the ring l/10 in from the edges"),
    "max_area_ratio": ("1", "largest specific catchment area a over the CI length l"),
    "beta": ("1", "exponent beta of P(a >= x) fitted over a fixed range of a in m"),
    "lattice_fraction": (
        "1", "fraction of interior cells within one cell of a divide or a valley floor"
    ),
}  # fmt: skip

#: ``landvar resolution``: one case's statistics on every grid and their dx -> 0 analysis
RESOLUTION = {
    **_fields(
        {
            "dx": (("grid",), "m", "node spacing of each grid (coarsest first)"),
            "nx": (("grid",), "1", "number of node columns of each grid"),
            "ny": (("grid",), "1", "number of node rows of each grid"),
            "converged": (("grid",), "1", "1 if the grid's steady state reached its tolerance"),
            "max_residual": (("grid",), "1", "final max|R|/U of the grid's steady state"),
            "sigma_max": (
                ("grid",), "yr-1",
                "largest real part of the linearised model's eigenvalues at the grid's steady"
                " state (NaN: not computed); > 0 is linearly unstable",
            ),
            "relaxation_time": ((), "yr", "relaxation time of the case (LEMParams)"),
            "all_converged": ((), "1", "1 if every grid's steady state reached its tolerance"),
            "reference_dx": ((), "m", "node spacing whose error against the limit is reported"),
            "channel_threshold": ((), "m", "channel nodes have a >= this"),
            "beta_x_min": ((), "m", "lower end of the exceedance fit range of a"),
            "beta_x_max": ((), "m", "upper end of the exceedance fit range of a"),
            "ring_distance": ((), "m", "distance of the valley-count ring from the edges"),
            "length": ((), "m", "distance l between the h = 0 edges used in CI"),
            "network_channel_heads": (
                ("grid",), "1", "channel heads of the D8 network (channels a > l/2)"
            ),
            "network_strahler_max": (
                ("grid",), "1", "largest Strahler order of the D8 channel network"
            ),
            "network_bifurcation_angle_mean": (
                ("grid",), "degree",
                "mean bifurcation angle over the reference grid's 5 links (the same length)",
            ),
            "network_valley_width": (
                ("grid",), "m", "concave-up area over D8 channel length: mean valley width"
            ),
            "network_channel_length": (("grid",), "m", "length of the D8 channel links"),
        }
    ),
    **_fields(
        {
            key: row
            for name, (units, text) in RESOLUTION_STATISTICS.items()
            for key, row in {
                name: (("grid",), units, text),
                f"{name}_order": ((), "1", f"observed order p of: {text}"),
                f"{name}_limit": ((), units, f"Richardson dx -> 0 limit of: {text}"),
                f"{name}_asymptotic": (
                    (), "1", f"1 if the three finest grids are in the asymptotic range: {text}"
                ),
                f"{name}_reference_error": (
                    (), "1", f"relative error of the reference grid against the limit: {text}"
                ),
            }.items()
        }
    ),
}  # fmt: skip

#: ``landvar_kind`` -> its table (parameter files hold attributes only)
FIELDS: dict[str, dict[str, Field]] = {
    "lem-params": {},
    "lem": LEM,
    "ocn-params": {},
    "ocn": OCN,
    "diagnostics": DIAGNOSTICS,
    "claims": CLAIMS,
    "stability-lsa": STABILITY_LSA,
    "stability-discrete": STABILITY_DISCRETE,
    "stability-critical": STABILITY_CRITICAL,
    "routing": ROUTING,
    "resolution": RESOLUTION,
}

#: what a file of a kind not in :data:`FIELDS` is annotated from
COMMON = {**COORDINATES, **ROUTED, "elevation": LEM["elevation"]}
