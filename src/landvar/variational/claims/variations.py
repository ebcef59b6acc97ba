"""Measures of the variational signs: second variation, critical points, the dual test."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from landvar.variational.claims.model import (
    Claim,
    Diagnostics,
    Measurement,
)
from landvar.variational.claims.select import (
    _NEGL_SET,
    _arr,
    _e,
    _erosion,
    _finite,
    _g,
    _lem,
    _m_label,
    _none,
    _num,
    _ocn,
    negligible_diffusion,
)


def _sv_runs(diags: Diagnostics) -> list[Mapping[str, object]]:
    return [
        d
        for d in _lem(diags)
        if negligible_diffusion(d) and _num(d, "m") != 1.0 and _arr(d, "sv_along_fd").size
    ]


def _sign_counts(runs, key):
    good = total = 0
    for d in runs:
        v = _finite(_arr(d, key))
        s = np.sign(1.0 - _num(d, "m"))
        good += int(np.sum(np.sign(v) == s))
        total += v.size
    return good, total


def _fd_agreement(runs):
    worst = 0.0
    for d in runs:
        for tag in ("along", "random"):
            fd, full = _arr(d, f"sv_{tag}_fd"), _arr(d, f"sv_{tag}_full")
            if fd.size and full.size:
                worst = max(worst, float(np.max(np.abs(fd - full) / np.abs(full))))
    return worst


def measure_sv_along(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = _sv_runs(diags)
    if not runs:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET}")
    good, total = _sign_counts(runs, "sv_along_fd")
    frac = good / total if total else math.nan
    paper_dev = max(
        float(np.max(np.abs(_arr(d, "sv_along_paper") / _arr(d, "sv_along_full") - 1.0)))
        for d in runs
    )
    cross = np.concatenate([_arr(d, "sv_along_cross_fraction") for d in runs])
    cross_txt = f"{_g(cross.min())}–{_g(cross.max())}" if cross.size else "n/a"
    return Measurement(
        frac,
        None,
        len(runs),
        bool(frac >= 1.0 - claim.tolerance),
        None,
        f"{good}/{total} along-flow variations (g = φ(h)) have the sign of 1 − m "
        f"({len(runs)} run(s))",
        "an algebraic check, not evidence that steady states are extrema: along ∇h the "
        "curvature of |∇h|^p is p(p − 1)|∇h|^(p−2)(∂g/∂n)², with the sign of 1 − m on any "
        "surface, steady or not. "
        f"FD curvature vs full analytic formula: max rel. diff {_e(_fd_agreement(runs))}; "
        f"paper's eq. 2nd_var_D0 vs full, along-flow: max rel. diff {_e(paper_dev)} — on the "
        f"lattice φ(h) is along the flow only up to a cross-flow fraction {cross_txt} of its "
        "weighted gradient (cell gradients of a rough surface), which the paper's formula "
        "mis-weights",
    )


def measure_sv_general(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = _sv_runs(diags)
    if not runs:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET}")
    indefinite = 0
    ratios = []
    for d in runs:
        lam = _finite(_arr(d, "sv_eigenvalues"))
        s = np.sign(1.0 - _num(d, "m"))
        if lam.size and np.any(np.sign(lam) != s):
            indefinite += 1
        if lam.size:
            ratios.append(f"{_g(lam.min())}…{_g(lam.max())}")
    good, total = _sign_counts(runs, "sv_random_fd")
    along_good, along_total = _sign_counts(runs, "sv_along_fd")
    paper_dev = [
        float(np.median(np.abs(_arr(d, "sv_random_paper") / _arr(d, "sv_random_full") - 1.0)))
        for d in runs
        if _arr(d, "sv_random_full").size
    ]
    holds = indefinite == 0 and good == total
    wrong = 1.0 - good / total if total else math.nan
    return Measurement(
        wrong,
        None,
        len(runs),
        bool(holds) if claim.tolerance == 0.0 else bool(wrong <= claim.tolerance),
        bool(along_total and along_good == along_total),
        f"smooth-mode spectrum has both signs in {indefinite}/{len(runs)} run(s); "
        f"{total - good}/{total} random smooth modes have the sign of m − 1",
        f"spectra (λ min…max [m]): {', '.join(ratios)}; paper's formula vs full on random modes: "
        f"median rel. diff {_g(float(np.median(paper_dev))) if paper_dev else 'n/a'}",
    )


def measure_j2_critical(diags: Diagnostics, claim: Claim) -> Measurement:
    """Normalised first variation of the J2 the steady state satisfies (J2_F on the D∞ facets,
    :mod:`landvar.variational.facet_j2`): ``|δJ2_F[g]| / (|p| Σ cell |g|)`` for the along-flow
    and random variations, against 0 (the paper's critical point) and, for the corrected
    statement, ``|δJ2_F[g] − p Σ cell g| / (|p| Σ cell |g|)`` against 0 (J2_F − p∫h stationary).
    Normalising by Σ|g| keeps variations of zero mean (∫g ≈ 0) away from 0/0."""
    runs = _sv_runs(diags)
    paper, corrected, angle, defect = [], [], [], []
    for d in runs:
        for tag in ("along", "random"):
            first, p_sum = _arr(d, f"sv_{tag}_facet_first"), _arr(d, f"sv_{tag}_facet_p_sum")
            norm = _arr(d, f"sv_{tag}_facet_norm")
            if not (first.size and first.size == p_sum.size == norm.size):
                continue
            paper.append(np.abs(first) / norm)
            corrected.append(np.abs(first - p_sum) / norm)
            angle.append(np.abs(_arr(d, f"sv_{tag}_facet_angle")) / norm)
            defect.append(np.abs(_arr(d, f"sv_{tag}_facet_defect")) / norm)
    if not paper:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET} and facet first variations")
    ratio = _finite(np.concatenate(paper))
    if not ratio.size:
        return _none("every facet first variation is undefined (tied facets)")
    corr = _finite(np.concatenate(corrected))
    ang, dfc = _finite(np.concatenate(angle)), _finite(np.concatenate(defect))
    med_corr = float(np.median(corr))
    return Measurement(
        float(np.median(ratio)),
        None,
        len(runs),
        bool(ratio.max() <= claim.tolerance),
        bool(med_corr <= claim.corrected_tolerance),
        f"|δJ2_F[g]| / (|p|Σ|g|) on the D∞ facets: median {_g(float(np.median(ratio)))}, range "
        f"{_g(ratio.min())}–{_g(ratio.max())} over {ratio.size} variations ({len(runs)} "
        "run(s)): δJ2 ≠ 0",
        f"J2_F − p∫h: |δJ2_F − pΣg| / (|p|Σ|g|) median {_g(med_corr)}, max {_g(corr.max())} "
        f"(corrected statement holds on the grid if the median ≤ {_g(claim.corrected_tolerance)}); "
        f"of it the D∞ facet-angle term median {_g(float(np.median(ang)))} and the steady-state "
        f"defect (diffusion, residual) median {_g(float(np.median(dfc)))}; on the closed-form "
        "disc a = r/2 the continuum δJ2 = p∫g holds to 5e-8 (tests/unit/test_variational_sv_lines"
        ".py)",
    )


def measure_dual(diags: Diagnostics, claim: Claim) -> Measurement:
    """Fraction of energy-increasing reroutes per m, against its target (1 for m < 1, 0 for
    m > 1) and against controls that are not steady states of that m: a random spanning forest
    and a noisy-pyramid network of the same grid (scored under m), and the steady networks of
    the paper's other m scored under this m (their ``dual_cross_*``). The measurement is
    conclusive at an m only if the steady networks' mean differs from every control's by more
    than the tolerance; the verdict is contradicted if a conclusive m misses its target,
    reproduced if every m hits it conclusively, else inconclusive."""
    runs = [
        d
        for d in _lem(diags)
        if negligible_diffusion(d)
        and _num(d, "m") != 1.0
        and np.isfinite(_num(d, "dual_frac_increase_nonneutral"))
    ]
    if not runs:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET}")
    by_m: dict[float, list] = {}
    for d in runs:
        by_m.setdefault(_num(d, "m"), []).append(d)
    parts, controls_text, worst = [], [], 0.0
    hits, misses_resolved, unresolved = True, False, False
    for m, group in sorted(by_m.items()):
        fr = np.array([_num(d, "dual_frac_increase_nonneutral") for d in group])
        target = 1.0 if m < 1 else 0.0
        miss = float(np.max(np.abs(fr - target)))
        worst = max(worst, miss)
        controls = {
            "random forest": [_num(d, "dual_null_random_frac_increase_nonneutral") for d in group],
            "noisy pyramid": [_num(d, "dual_null_pyramid_frac_increase_nonneutral") for d in group],
            f"m = {_g(2.0 - m)} steady networks": [
                _num(d, "dual_cross_frac_increase_nonneutral") for d in by_m.get(2.0 - m, [])
            ],
        }
        controls = {k: _finite(v) for k, v in controls.items()}
        controls = {k: v for k, v in controls.items() if v.size}
        # the steady networks' mean must stand apart from every control's
        gap = min((abs(float(v.mean()) - float(fr.mean())) for v in controls.values()), default=0.0)
        separated = bool(controls) and gap > claim.tolerance
        hit = miss <= claim.tolerance
        hits &= hit
        misses_resolved |= separated and not hit
        unresolved |= not separated
        parts.append(f"{_m_label(m)}: {_g(fr.mean())} ± {_g(fr.std())} (n = {fr.size})")
        controls_text.append(
            f"{_m_label(m)}: "
            + ", ".join(f"{k} {_g(float(v.mean()))}" for k, v in controls.items())
            + f" ({'separated' if separated else 'not separated'} from the steady networks)"
        )
    conclusive = misses_resolved or (hits and not unresolved)
    ocn = [
        f"{_m_label(_num(d, 'm'))} {d.get('sense')}: {_g(_num(d, 'dual_frac_increase_nonneutral'))}"
        for d in _ocn(diags)
        if np.isfinite(_num(d, "dual_frac_increase_nonneutral"))
    ]
    return Measurement(
        worst,
        None,
        len(runs),
        hits,
        None,
        "fraction of reroutes increasing Σa^(1−m): " + "; ".join(parts),
        "controls (same test, networks that are not steady states of that m): "
        + "; ".join(controls_text)
        + ("; OCN networks: " + "; ".join(ocn) if ocn else "")
        + "; "
        + "; ".join(_dual_variants(group, m) for m, group in sorted(by_m.items())),
        conclusive,
    )


def _dual_variants(group, m: float) -> str:
    """Every single-link move, the link-length energy, and the greedy distance to the nearest
    local optimum (steady networks against the two nulls) of one m's runs, as text."""

    def mean(key: str) -> str:
        v = _finite([_num(d, key) for d in group])
        return _g(float(v.mean())) if v.size else "n/a"

    moves = int(sum(_num(d, "dual_exhaustive_n_valid") for d in group if np.isfinite(
        _num(d, "dual_exhaustive_n_valid"))))  # fmt: skip
    walk = ", ".join(
        f"{name} {mean(f'dual_{prefix}greedy_changed_fraction')} of links "
        f"(J {mean(f'dual_{prefix}greedy_rel_energy_change')})"
        for prefix, name in (
            ("", "steady"),
            ("null_random_", "random forest"),
            ("null_pyramid_", "noisy pyramid"),
        )
    )
    exhaustive = mean("dual_exhaustive_frac_increase_nonneutral")
    link = mean("dual_link_frac_increase_nonneutral")
    return (
        f"{_m_label(m)}: all {moves} single-link moves {exhaustive}, link-length energy "
        f"ΣL a^(1−m) {link}; greedy walk to the nearest local optimum changes {walk}; improving "
        f"moves left {mean('dual_greedy_remaining')}"
    )


def measure_m1_saddle(diags: Diagnostics, claim: Claim) -> Measurement:
    """m = 1: are the steady states saddles (reroutes of both signs) or degenerate (none)?"""
    runs = [
        d
        for d in _lem(diags)
        if negligible_diffusion(d)
        and _num(d, "m") == 1.0
        and _num(d, "dual_n_valid") > 0
        and np.isfinite(_num(d, "dual_frac_increase"))
    ]
    if not runs:
        return _none(f"no m = 1 steady states with {_NEGL_SET} and a dual test")
    up = np.array([_num(d, "dual_frac_increase") for d in runs])
    down = np.array([_num(d, "dual_frac_decrease") for d in runs])
    moves = int(sum(_num(d, "dual_n_valid") for d in runs))
    neutral = 1.0 - float(np.mean(up + down))
    both_signs = bool(np.all(up > claim.tolerance) and np.all(down > claim.tolerance))
    degenerate = bool(np.all(up == 0.0) and np.all(down == 0.0))
    return Measurement(
        neutral,
        None,
        len(runs),
        both_signs,
        degenerate,
        f"{_g(100.0 * neutral)} % of {moves} single-link reroutes leave Σa^(1−m) = Σa⁰ unchanged "
        f"({len(runs)} run(s)); increasing up to {_g(float(up.max()))}, decreasing up to "
        f"{_g(float(down.max()))}",
        "p = (m − 1)/m = 0, so J2 = (U/K)·area and δ²J2 ≡ 0 for every g: no direction of "
        "either curvature. On the D∞ grid Σh = (U/K)dx²ΣF still differs between networks "
        "through the link factor F (row m1-invariance), which a reroute of Σa⁰ does not see",
    )


def measure_spanning_trees(diags: Diagnostics, claim: Claim) -> Measurement:
    """0 < γ < 1: is every spanning tree a local minimum? Read on the dual test's seeded random
    spanning forests (one per grid and diagnostics seed, scored under γ = 1 − m of each
    steady state with 0 < m < 1). One sampled reroute that lowers J shows a forest is not a
    local minimum; sampling cannot show that one is."""
    runs = [
        d
        for d in _lem(diags)
        if 0.0 < _num(d, "m") < 1.0
        and np.isfinite(_num(d, "dual_null_random_frac_increase_nonneutral"))
    ]
    if not runs:
        return _none("no steady states with 0 < m < 1 and a dual test")
    forests: dict[tuple[float, ...], float] = {}
    for d in runs:  # runs of one grid, seed and m share their random forest
        key = (_num(d, "ny"), _num(d, "nx"), _num(d, "seed"), _num(d, "m"))
        forests[key] = _num(d, "dual_null_random_frac_increase_nonneutral")
    up = np.array(list(forests.values()))
    minima = int(np.sum(up >= 1.0 - claim.tolerance))
    return Measurement(
        float(up.min()),
        float(up.std()) if up.size > 1 else None,
        len(forests),
        minima == up.size,
        None,
        f"{minima} of {up.size} random spanning forest(s) a local minimum; the fraction of "
        f"non-neutral single-link reroutes that raise J is {_g(float(up.min()))}–"
        f"{_g(float(up.max()))} (γ = {', '.join(sorted({_g(1 - k[3]) for k in forests}))})",
        "a single-link reroute moves a node's whole flow, so its ΔJ is a difference of "
        "finite terms of either sign. In the cited sense the statement is a theorem: with the "
        "energy summed over links and a fraction ε of a node's flow split onto a new link, "
        "that link's (εA)^γ outgrows every change linear in ε (Banavar et al. 2000); no "
        "single-receiver network can test it",
    )


def measure_tendency(diags: Diagnostics, claim: Claim) -> Measurement:
    """§7: do landscapes tend toward the optimum of J = Σa^(1−m)? Judged on physical-time
    evolution only; the solver's pseudo-time path is reported but cannot decide it."""
    runs = [
        d
        for d in _lem(diags)
        if _erosion(d) and _num(d, "m") != 1.0 and np.isfinite(_num(d, "objective_start"))
    ]
    if not runs:
        return _none("no eroding m ≠ 1 steady states with the solver's objective history")
    toward = np.array([_num(d, "objective_frac_toward") for d in runs])

    def predicted(d, change):
        return change < 0 if _num(d, "m") < 1 else change > 0

    net = [predicted(d, _num(d, "objective_end") - _num(d, "objective_start")) for d in runs]
    physical = [d for d in runs if np.isfinite(_num(d, "objective_physical_change"))]
    summary = (
        f"along the solver's path J moved the predicted way (down for m < 1, up for m > 1) from "
        f"first to last step in {sum(net)} of {len(runs)} run(s); per step "
        f"{_g(float(np.nanmin(toward)))}–{_g(float(np.nanmax(toward)))} of the moving steps"
    )
    if not physical:
        return Measurement(
            float(np.mean(net)), None, len(runs), all(net), None, summary,
            "the solver's path is pseudo-time (dt grows to 1e15 yr): no physical evolution to "
            "judge the claim on; a run's physical-time phase (after a wandering retry) would be",
            conclusive=False,
        )  # fmt: skip
    ok = [predicted(d, _num(d, "objective_physical_change")) for d in physical]
    frac = [_num(d, "objective_physical_frac_toward") for d in physical]
    return Measurement(
        float(np.mean(ok)),
        None,
        len(physical),
        all(ok) and min(frac) >= claim.tolerance,
        None,
        f"physical-time phases: J moved the predicted way in {sum(ok)} of {len(physical)}, "
        f"monotone share {_g(min(frac))}–{_g(max(frac))}; " + summary,
        "judged on the physical-time phases only",
    )
