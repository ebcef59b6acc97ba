"""One call per steady state (or network): every variational diagnostic as named numbers/arrays.

:func:`diagnose_steady_state` and :func:`diagnose_network` return flat dicts whose keys are
listed, with units and long names, in :data:`landvar.fields.DIAGNOSTICS`; :mod:`.claims` reads
lists of such dicts. Non-numeric entries (``kind``, ``sense``) are strings. Nothing here
touches files; see :mod:`.dataset` for the xarray form the CLI writes.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from landvar.exceedance import (
    default_fit_range,
    exceedance,
    fit_exceedance_exponent,
)
from landvar.grid import check_real, check_spacing
from landvar.variational import dual
from landvar.variational import second_variation as sv
from landvar.variational.channels import CHANNEL_FRACTION, channel_statistics, valley_width
from landvar.variational.facet_j2 import FacetJ2
from landvar.variational.identities import (
    check_coefficients,
    continuum_identities,
    grid_identities,
    route,
)
from landvar.variational.k0 import k0_functionals
from landvar.variational.lattice import as_field, cell_gradient, interior, trapezoid
from landvar.variational.morphology import mean_profile, profile_fullness, symmetry_defect

#: reroutes sampled by the dual test of one steady state or network
N_DUAL = 2000


#: ε of the K = 0 lines along a smooth g (every 0.05, and every 0.002 within ±0.1, where the
#: paper's minimiser lies for smooth modes) and along g = h_ss (covering its minimiser ε = −2).
K0_STEPS = np.unique(np.concatenate([np.linspace(-1.0, 1.0, 41), np.linspace(-0.1, 0.1, 101)]))
K0_SELF_STEPS = np.linspace(-3.0, 1.0, 81)


def _ci(K: float, D: float, length: float, m: float) -> float:
    if D == 0.0:
        return math.inf
    return K * length ** (m + 1.0) / D


#: Steps of the tabulated J2 lines, as fractions of each line's step scale (|η| < 1 keeps every
#: cell gradient away from 0; ±0.5 changes the most sensitive cell's gradient by half).
SV_LINE_STEPS = np.linspace(-0.5, 0.5, 21)

#: what the greedy walk to the nearest local optimum reports (dual.greedy_distance)
GREEDY_PARTS = ("moves", "changed_fraction", "rel_energy_change", "remaining")

#: the parts of the facet J2's first variation stored per variation (FacetJ2.first_variation)
FACET_PARTS = ("first", "p_sum", "angle", "defect", "norm")


def _second_variation_block(h, dx, m, K, U, seed, n_along, n_random, n_cross, n_modes) -> dict:
    out: dict[str, object] = {}
    grad = cell_gradient(h, dx)
    zero = int(np.sum(np.all(grad == 0.0, axis=0)))
    out["sv_zero_gradient_cells"] = zero
    out["j2"] = float("nan")
    if zero:
        return out  # J2 is not differentiable there (infinite for m < 1)
    out["j2"] = sv.j2_value(h, dx, m, K, U)
    p = sv.exponent_p(m)
    # J2 on the D∞ facets the steady state satisfies (facet_j2): its value and exact first
    # variations; a surface with pits has none
    try:
        facet = FacetJ2(h, dx, m, K, U)
    except ValueError:
        facet = None
    out["j2_facet"] = facet.value() if facet is not None else float("nan")
    out["j2_facet_tied_nodes"] = facet.tied_nodes if facet is not None else -1
    spec = sv.smooth_mode_spectrum(h, dx, m, K, U, n_modes, n_extreme=n_cross)
    # cross-flow family: the smooth modes at the end of the spectrum whose sign is that of
    # m − 1, i.e. the variations that most contradict the paper's sign (notes §6.1)
    wrong_end = "modes_low" if m < 1 else "modes_high"
    wrong_lam = spec["eigenvalues"][:n_cross] if m < 1 else spec["eigenvalues"][::-1][:n_cross]
    worst = 0.0
    out["sv_step"] = SV_LINE_STEPS
    for tag, gs in (
        ("along", sv.along_flow_variations(h, n_along)),
        ("random", sv.random_smooth_variations(h.shape, n_random, seed, n_modes)),
        ("cross", list(spec[wrong_end])),
    ):
        cols: dict[str, list] = {
            k: [] for k in ("full", "paper", "fd", "cross_fraction", "first", "first_d0")
        }
        cols.update(step_scale=[], line=[])
        cols.update({f"facet_{k}": [] for k in FACET_PARTS})
        for g in gs:
            a = sv.second_variation(h, g, dx, m, K, U)
            f = sv.second_variation_fd(h, g, dx, m, K, U)["value"]
            line = sv.j2_line(h, g, dx, m, K, U, SV_LINE_STEPS)
            for key in ("full", "paper", "cross_fraction"):
                cols[key].append(a[key])
            cols["fd"].append(f)
            cols["first"].append(sv.first_variation(h, g, dx, m, K, U))
            cols["first_d0"].append(p * trapezoid(g, dx))
            cols["step_scale"].append(line["step_scale"])
            cols["line"].append(line["delta"])
            parts = facet.first_variation(g) if facet is not None else {}
            for k in FACET_PARTS:
                cols[f"facet_{k}"].append(parts.get(k, float("nan")))
            worst = max(worst, abs(f - a["full"]) / abs(a["full"]))
        for key, values in cols.items():
            out[f"sv_{tag}_{key}"] = np.array(values)
    out["sv_cross_eigenvalue"] = np.asarray(wrong_lam, dtype=float)
    out["sv_eigenvalues"] = spec["eigenvalues"]
    out["sv_cross_fraction_min"] = spec["cross_fraction_min"]
    out["sv_cross_fraction_max"] = spec["cross_fraction_max"]
    out["sv_fd_max_rel_error"] = worst
    return out


def _distribution_block(area_cells: np.ndarray, shape: tuple[int, int]) -> dict:
    """Sorted interior areas [cells], their exceedance curve and β by the fixed rule."""
    out: dict[str, object] = {"area_cells": np.sort(area_cells)}
    x, p = exceedance(area_cells)
    out["exceedance_x"] = x
    out["exceedance_p"] = p
    lo, hi = default_fit_range(shape[1], shape[0])
    try:
        fit = fit_exceedance_exponent(area_cells, lo, hi)
        out.update(beta=fit.beta, beta_r_squared=fit.r_squared)
    except ValueError:  # fewer than 3 usable points (tiny or unchannelled domains)
        out.update(beta=math.nan, beta_r_squared=math.nan)
    out.update(beta_x_min=lo, beta_x_max=hi)
    return out


def _stability_block(h, dx, m, K, D, U) -> dict:
    """Leading eigenvalues of the linearised model at the steady state (lem.spectrum)."""
    from landvar.lem import LEMParams, steady_state_spectrum

    ny, nx = h.shape
    spec = steady_state_spectrum(h, LEMParams(nx=nx, ny=ny, dx=dx, m=m, K=K, D=D, U=U))
    return {
        "relaxation_time": spec.relaxation_time,
        "sigma_max": spec.sigma_max,
        "sigma_max_relaxation": spec.sigma_max * spec.relaxation_time,
        "linearly_stable": int(spec.stable),
        "stability_eigenvalue_real": spec.eigenvalues.real,
        "stability_eigenvalue_imag": spec.eigenvalues.imag,
        "stability_shift": spec.shifts,
        "stability_radius": spec.radii,
        "stability_mode": spec.mode,
    }


def _dual_block(receivers, shape, m, seed, n_dual, **kw) -> dict:
    res = dual.dual_test(receivers, shape, m, n_trials=n_dual, seed=seed, **kw)
    return {
        "dual_energy": res["energy"],
        "dual_n_valid": res["n_valid"],
        "dual_frac_increase": res["frac_increase"],
        "dual_frac_decrease": res["frac_decrease"],
        "dual_frac_increase_nonneutral": res["frac_increase_nonneutral"],
        "dual_median_rel_change": res["median_rel_change"],
        "dual_crossings_initial": res["n_crossings_initial"],
        "dual_delta": res["deltas"],
    }


def _dual_controls(receivers, shape, m, seed, n_dual) -> dict:
    """What the dual test gives on networks that are not this steady state's (the claim's
    nulls): the same network scored under m' = 2 − m (γ' = −γ, the paper's other case), and a
    seeded random spanning forest and noisy-pyramid steepest-descent network of the same grid
    (``landvar.ocn.initial``, edge nodes as outlets) scored under m. NaN where m' = 1 (every
    reroute neutral)."""
    from landvar.ocn.initial import pyramid_network, random_network

    ny, nx = shape
    out = {"dual_cross_frac_increase_nonneutral": math.nan}
    if 2.0 - m != 1.0:
        res = dual.dual_test(receivers, shape, 2.0 - m, n_trials=n_dual, seed=seed)
        out["dual_cross_frac_increase_nonneutral"] = res["frac_increase_nonneutral"]
    nets = {"": receivers}
    for name, build in (("random", random_network), ("pyramid", pyramid_network)):
        net = build(ny, nx, np.random.default_rng((seed, 0x6E756C6C)))  # "null" stream
        res = dual.dual_test(net, shape, m, n_trials=n_dual, seed=seed)
        out[f"dual_null_{name}_frac_increase_nonneutral"] = res["frac_increase_nonneutral"]
        nets[f"null_{name}_"] = net
    # every (node, direction) move, and the link-length energy Σ L A^(1−m), of the steady
    # network; the greedy walk to the nearest local optimum from it and from both nulls
    for key in GREEDY_PARTS:
        for prefix in nets:
            out[f"dual_{prefix}greedy_{key}"] = math.nan
    out["dual_exhaustive_n_valid"] = 0
    out["dual_exhaustive_frac_increase_nonneutral"] = math.nan
    out["dual_link_frac_increase_nonneutral"] = math.nan
    if m == 1.0:  # every reroute is neutral
        return out
    ex = dual.dual_test(receivers, shape, m, exhaustive=True)
    out["dual_exhaustive_n_valid"] = ex["n_valid"]
    out["dual_exhaustive_frac_increase_nonneutral"] = ex["frac_increase_nonneutral"]
    link = dual.dual_test(receivers, shape, m, n_trials=n_dual, seed=seed, link_length=True)
    out["dual_link_frac_increase_nonneutral"] = link["frac_increase_nonneutral"]
    for prefix, net in nets.items():
        walk = dual.greedy_distance(net, shape, m, seed=seed)
        for key in GREEDY_PARTS:
            out[f"dual_{prefix}greedy_{key}"] = walk[key]
    return out


def objective_trend(history: ArrayLike, m: float, physical_steps: int = 0) -> dict[str, float]:
    """Which way ``J = dx² Σ a^(1−m)`` moved along a solver's path (the paper's "tendency of
    landscapes toward an optimal state": J falls for m < 1, rises for m > 1).

    ``objective_start``/``objective_end`` [m^(3−m)]; ``objective_frac_toward``: fraction of the
    steps that changed J which moved it the predicted way; the same and the relative net change
    over the last ``physical_steps`` steps and the state before them (``objective_physical_*``,
    NaN without a physical-time phase). All NaN for m = 1 (J is the constant area) or fewer
    than two steps.
    """
    j = np.asarray(history, dtype=float).ravel()
    nan = math.nan
    out = {
        "objective_start": nan,
        "objective_end": nan,
        "objective_frac_toward": nan,
        "objective_physical_frac_toward": nan,
        "objective_physical_change": nan,
    }
    if m == 1.0 or j.size < 2:
        return out
    toward = -1.0 if m < 1.0 else 1.0

    def fraction(values):
        step = np.sign(np.diff(values))
        moving = step != 0
        return float(np.mean(step[moving] == toward)) if moving.any() else nan

    out.update(objective_start=float(j[0]), objective_end=float(j[-1]))
    out["objective_frac_toward"] = fraction(j)
    if physical_steps >= 1 and physical_steps < j.size:
        phase = j[-physical_steps - 1 :]
        out["objective_physical_frac_toward"] = fraction(phase)
        out["objective_physical_change"] = float((phase[-1] - phase[0]) / abs(phase[0]))
    return out


def diagnose_steady_state(
    elevation: ArrayLike,
    dx: float,
    m: float,
    K: float,
    D: float,
    U: float,
    *,
    length: float | None = None,
    seed: int = 0,
    n_dual: int = N_DUAL,
    n_along: int = 4,
    n_random: int = 8,
    n_cross: int = 4,
    n_modes: int = 6,
    x_window: tuple[float, float] | None = None,
    second_variation: bool = True,
    stability: bool = True,
    objective_history: ArrayLike | None = None,
    physical_steps: int = 0,
) -> dict[str, object]:
    """Every diagnostic of one LEM steady state.

    Parameters
    ----------
    elevation : array_like (ny, nx)
        Steady-state elevation [m], exactly 0 on the edge nodes.
    dx : float
        Node spacing [m].
    m, K, D, U : float
        Parameters of the run (K = 0 is the Poisson case; D = 0 the paper's variational limit).
    length : float, optional
        Distance l between the h = 0 edges used for CI [m]; default the shorter side.
    seed : int
        Seed of the random variations and reroutes.
    n_dual, n_along, n_random, n_cross, n_modes : int
        Valid reroutes of the dual test; along-flow, random smooth and cross-flow variations
        (the last: the smooth-mode eigenvectors at the end of the spectrum of sign m − 1); sine
        modes per axis of the random variations and the spectrum.
    x_window : (x0, x1), optional
        x-range [m] of the mean profile (default all interior columns).
    second_variation : bool
        Compute the second-variation block (skip it to save time on large runs). It is never
        computed for m = 1, where J2 is the constant (U/K)·area and δ²J2 ≡ 0.
    stability : bool
        Compute the leading eigenvalues of the linearised model (K > 0 and D > 0 only;
        :func:`landvar.lem.steady_state_spectrum`).
    objective_history : array_like, optional
        ``J = dx² Σ a^(1−m)`` after each step of the solver that made the state
        (``LEMResult.objective_history``): summarised as its trend (:func:`objective_trend`).
    physical_steps : int
        How many of the last steps of that history were in physical time
        (``LEMResult.transient_steps``).

    Returns
    -------
    dict
        Keys of :data:`landvar.fields.DIAGNOSTICS` that apply (K = 0 runs have the K = 0 block
        and no erosion identities; K > 0 runs the identities, second variation and dual
        blocks), plus ``kind = "lem"``.
    """
    h = as_field(elevation, "elevation")
    if h.ndim != 2:
        raise ValueError("elevation must be a 2-D array")
    dx = check_spacing(dx)
    m, K, D = check_coefficients(m, K, D, k_zero=True)
    U = check_real(U, "U", positive=True)
    if K == 0.0 and D == 0.0:
        raise ValueError("K and D cannot both be 0")
    ny, nx = h.shape
    length = (
        min(ny - 1, nx - 1) * dx if length is None else check_real(length, "length", positive=True)
    )
    out: dict[str, object] = {
        "kind": "lem",
        "m": m,
        "K": K,
        "D": D,
        "U": U,
        "dx": dx,
        "ny": ny,
        "nx": nx,
        "length": length,
        "ci": _ci(K, D, length, m),
        "seed": int(seed),
    }
    grid, routing, a = route(h, dx)
    area_cells = interior(a) / dx  # A / dx^2
    out.update(_distribution_block(area_cells.ravel(), h.shape))
    out["symmetry_defect"] = symmetry_defect(h)
    y, hbar = mean_profile(h, dx, x_window)
    out["profile_y"], out["profile_h"] = y, hbar
    out["profile_fullness"] = profile_fullness(hbar)
    x0, x1 = x_window if x_window is not None else (dx, (nx - 2) * dx)
    out["profile_x0"], out["profile_x1"] = float(x0), float(x1)
    if K == 0.0:
        g = sv.random_smooth_variations(h.shape, 1, seed, n_modes)[0]
        res = k0_functionals(h, g, dx, D, U, eps=K0_STEPS)
        # along g = h_ss itself the paper's functional is minimised at ε = −2, i.e. by −h_ss
        own = k0_functionals(h, h, dx, D, U, eps=K0_SELF_STEPS)
        # the functional's table along g (k0_*) and along h_ss itself (k0_self_*)
        along = ("eps", "J_paper", "J_corrected", "argmin_paper", "argmin_corrected")
        out.update({f"k0_self_{key}": own[key] for key in along + ("min_paper", "min_corrected")})
        more = ("dJ_paper", "dJ_corrected", "rel_min_corrected", "min_paper", "min_corrected")
        out.update({f"k0_{key}": res[key] for key in along + more + ("d2J",)})
        out.update(
            k0_J0_paper=res["value_paper_at_0"],
            k0_J0_corrected=res["value_corrected_at_0"],
            int_h=res["int_h"],
            mean_h_trapezoid=float(np.sum(h) / ((ny - 1) * (nx - 1))),
            mean_h_interior=float(np.mean(interior(h))),
        )
        return out
    gi = grid_identities(h, dx, m, K, D, U, routing=routing)
    out.update(gi)
    ci_terms = continuum_identities(h, a, dx, m, K, D, U)
    ci_terms.pop("n_area_excluded")
    out.update(ci_terms)
    out["ocn_energy_ratio"] = gi["sum_cell_h"] / (
        U / K * dx**2 * float(np.sum(interior(a) ** (1.0 - m)))
    )
    if objective_history is not None:
        out.update(objective_trend(objective_history, m, physical_steps))
    if stability and D > 0.0:
        out.update(_stability_block(h, dx, m, K, D, U))
    if second_variation and m != 1.0:  # m = 1: p = 0, J2 = (U/K)·area, δ²J2 ≡ 0
        out.update(
            _second_variation_block(h, dx, m, K, U, seed, n_along, n_random, n_cross, n_modes)
        )
    try:
        receivers = dual.d8_receivers(h, dx)
    except ValueError:  # interior pits: no steepest-descent network
        receivers = None
    # the diffusive length (science notes §7) says whether the grid resolves the valleys
    out["diffusive_length"] = (D / K) ** (1.0 / (m + 1.0))
    out["diffusive_length_cells"] = out["diffusive_length"] / dx
    if receivers is not None:
        out.update(_dual_block(receivers, h.shape, m, seed, n_dual))
        out.update(_dual_controls(receivers, h.shape, m, seed, n_dual))
        # channels: a above what an unchannelled stripe of width l reaches (l/2)
        threshold = CHANNEL_FRACTION * length
        out.update(channel_statistics(receivers, h.shape, dx, threshold))
        out.update(valley_width(h, receivers, dx, threshold))
    return out


def diagnose_network(
    receivers: ArrayLike,
    shape: tuple[int, int],
    gamma: float,
    *,
    sense: str = "min",
    seed: int = 0,
    n_dual: int = N_DUAL,
) -> dict[str, object]:
    """Diagnostics of one OCN: area distribution, exponent and the dual test.

    Areas are node counts with every node counting 1 (the authors' OCN). The exceedance uses
    the routed (interior) nodes, as for LEM runs; the dual test sums ``A^γ`` over all nodes
    including outlets, the OCN's own energy.

    Parameters
    ----------
    receivers : array_like of int
        Flat receiver index of every node, -1 on outlets.
    shape : (ny, nx)
        Lattice shape.
    gamma : float
        The OCN's exponent γ (any real); recorded with ``m = 1 − γ``, the LEM exponent it
        corresponds to.
    sense : {"min", "max"}
        Whether the OCN was minimised or maximised (recorded, used by the claims).
    seed, n_dual : int
        Seed and number of valid reroutes of the dual test.
    """
    if sense not in ("min", "max"):
        raise ValueError(f"sense must be 'min' or 'max', got {sense!r}")
    gamma = check_real(gamma, "gamma")
    shape = (int(shape[0]), int(shape[1]))
    rec = np.asarray(receivers).ravel()
    ones = np.ones(rec.size)
    area = dual.network_areas(rec, shape, ones)
    out: dict[str, object] = {
        "kind": "ocn",
        "gamma": gamma,
        "m": 1.0 - gamma,
        "sense": sense,
        "ny": shape[0],
        "nx": shape[1],
        "seed": int(seed),
    }
    out.update(_distribution_block(area[rec >= 0], shape))
    from landvar.ocn.stats import path_length_ratio, sinuosity

    out["path_length_ratio"] = path_length_ratio(rec, shape[1], shape[0])
    out["sinuosity"] = sinuosity(rec, shape[1], shape[0])
    out.update(
        _dual_block(rec, shape, 1.0 - gamma, seed, n_dual, source=ones, include_outlets=True)
    )
    return out
