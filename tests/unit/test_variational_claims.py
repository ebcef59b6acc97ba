"""Claims registry: verdict logic on synthetic diagnostics (a claim that should fail fails)."""

import math

import numpy as np
import pytest

from landvar.resolution import STATISTICS
from landvar.variational import claims as cl
from landvar.variational.claims import (
    CONTRADICTED,
    CORRECTED,
    INCONCLUSIVE,
    NOT_MEASURED,
    PER_CASE,
    REGISTRY,
    REPRODUCED,
    evaluate,
    render_markdown,
    rows_to_records,
    verdict,
)


def lem(**kw):
    base = {
        "kind": "lem",
        "m": 0.5,
        "K": 1e-3,
        "D": 0.0,
        "U": 0.01,
        "ci": math.inf,
        "ny": 101,
        "nx": 101,
    }
    base.update(kw)
    return base


def ocn(**kw):
    base = {"kind": "ocn", "m": 0.5, "sense": "min", "ny": 100, "nx": 100}
    base.update(kw)
    return base


def verdict_of(claim_id, diags, **tol):
    rows = evaluate(diags, tolerances=tol or None)
    return {r.claim.id: r for r in rows}[claim_id]


def test_verdict_table():
    assert verdict(True, None) == REPRODUCED
    assert verdict(True, False) == REPRODUCED
    assert verdict(False, True) == CORRECTED
    assert verdict(False, False) == CONTRADICTED
    assert verdict(False, None) == CONTRADICTED
    assert verdict(None, True) == NOT_MEASURED
    assert verdict(True, None, conclusive=False) == INCONCLUSIVE
    assert verdict(False, True, conclusive=False) == INCONCLUSIVE
    assert verdict(None, None, conclusive=False) == NOT_MEASURED


def test_registry_covers_issue_claims():
    ids = {c.id for c in REGISTRY}
    assert ids >= {
        "identity-d0",
        "identity-general-dh",
        "identity-general-boundary",
        "m1-invariance",
        "second-variation-along",
        "second-variation-general",
        "dual-extremum",
        "k0-functional",
        "beta-ocn",
        "ocn-lem-similarity",
        "channelization-threshold",
        "channels-first-order-onset",
        "branching-with-ci",
        "branching-with-m",
        "fig6-relief",
        "m1-saddle",
        "fig6-flatter-profile",
        "steady-states-stable",
        "spanning-trees-local-minima",
        "ocn-gamma-regimes",
        "tendency-to-optimum",
    }
    assert len(ids) == len(REGISTRY)
    # the claims with one row per case of a study
    templates = {template.id for template, _ in PER_CASE}
    assert templates >= {"grid-resolution"} and not templates & ids
    for c in (*REGISTRY, *(template for template, _ in PER_CASE)):
        assert c.statement and c.where and c.method and c.tolerance_text
        assert (c.corrected_statement is None) == (c.corrected_tolerance is None)


def test_no_data_gives_not_measured():
    rows = evaluate([])
    assert {r.verdict for r in rows} == {NOT_MEASURED}
    assert all(math.isnan(r.measurement.value) for r in rows)


def test_identity_d0():
    good = [
        lem(residual_d0_grid=3e-9, residual_d0=0.05),
        lem(residual_d0_grid=-2e-8, residual_d0=0.04),
    ]
    assert verdict_of("identity-d0", good).verdict == REPRODUCED
    bad = good + [lem(residual_d0_grid=4e-3, residual_d0=0.1)]  # an unconverged run
    row = verdict_of("identity-d0", bad)
    assert row.verdict == CONTRADICTED and row.measurement.value == pytest.approx(4e-3)
    # D > 0 runs are not used by the D = 0 claim
    assert (
        verdict_of("identity-d0", [lem(D=0.005, ci=10.0, residual_d0_grid=0.5)]).verdict
        == NOT_MEASURED
    )


def test_ocn_energy_corrected_by_link_factor():
    runs = [lem(ocn_energy_ratio=1.08, residual_d0_grid=1e-9)]
    assert verdict_of("ocn-energy-elevation", runs).verdict == CORRECTED
    runs = [lem(ocn_energy_ratio=1.08, residual_d0_grid=1e-3)]
    assert verdict_of("ocn-energy-elevation", runs).verdict == CONTRADICTED
    runs = [lem(ocn_energy_ratio=1.0 + 1e-5, residual_d0_grid=1e-9)]
    assert verdict_of("ocn-energy-elevation", runs).verdict == REPRODUCED


def test_m1_invariance():
    def run(mean_int, mean_f, **kw):
        return lem(
            m=1.0,
            K=1e-3,
            U=0.01,
            mean_h_interior=mean_int,
            mean_h_trapezoid=mean_int,
            mean_F=mean_f,
            **kw,
        )

    # mean(h) = (U/K) mean(F): networks differ in mean F by 3 % → corrected; the value judged
    # is each run's distance from 1 (here 0.08), not the spread between them
    runs = [run(10.0 * 1.05, 1.05), run(10.0 * 1.08, 1.08)]
    row = verdict_of("m1-invariance", runs)
    assert row.verdict == CORRECTED
    assert row.measurement.value == pytest.approx(0.08, rel=1e-9)
    assert row.measurement.spread == pytest.approx(0.03 / 1.065, rel=1e-9)
    # the same mean on every network but not U/K (the D∞ grid's link factor): not the paper's
    # statement, however small the spread
    row = verdict_of("m1-invariance", [run(10.5, 1.05), run(10.5, 1.05)])
    assert row.verdict == CORRECTED and row.measurement.spread == 0.0
    # U/K on every network within the tolerance: reproduced
    assert verdict_of("m1-invariance", [run(10.0, 1.0), run(10.005, 1.0005)]).verdict == REPRODUCED
    # neither the paper's nor the grid statement: contradicted
    assert verdict_of("m1-invariance", [run(10.0, 1.05), run(11.0, 1.05)]).verdict == CONTRADICTED
    # one run cannot test invariance; runs on different grids are not pooled
    assert verdict_of("m1-invariance", [run(10.5, 1.05)]).verdict == NOT_MEASURED
    assert (
        verdict_of("m1-invariance", [run(10.5, 1.05), run(11.0, 1.1, ny=51, nx=51)]).verdict
        == NOT_MEASURED
    )


def test_identity_general_forms():
    runs = [
        lem(
            D=0.005,
            ci=100.0,
            residual_grid=2e-8,
            residual_dh=3e-3,
            boundary_mismatch=1.4,
            residual_boundary_grid=0.06,
            residual_functional_G=3e-3,
            residual_functional_G_grid=-3e-8,
            weak_divide_share=0.7,
        )
    ]
    assert verdict_of("identity-general-dh", runs).verdict == REPRODUCED
    # the paper's J_G = (U/K)∫a^(1−m) + (D/K)∮a^(1−m)∂h/∂n holds in grid form: reproduced,
    # whatever the boundary flux alone does (reported in the note)
    row = verdict_of("identity-general-boundary", runs)
    assert row.verdict == REPRODUCED and row.measurement.value == pytest.approx(3e-8)
    assert "1.4" in row.measurement.note and "0.7" in row.measurement.note
    # J_G off but the Δh form holding: corrected to the Δh form
    runs[0]["residual_functional_G_grid"] = 0.02
    assert verdict_of("identity-general-boundary", runs).verdict == CORRECTED
    runs[0]["residual_grid"] = 1e-2  # not a steady state: both fail
    assert verdict_of("identity-general-dh", runs).verdict == CONTRADICTED
    assert verdict_of("identity-general-boundary", runs).verdict == CONTRADICTED
    # older diagnostics without the grid form: not measured
    runs = [lem(D=0.005, ci=1e5, m=1.0, residual_grid=1e-8, boundary_mismatch=0.01)]
    assert verdict_of("identity-general-boundary", runs).verdict == NOT_MEASURED


def sv_run(m, along, random, eig, **kw):
    along, random = np.asarray(along, float), np.asarray(random, float)
    return lem(
        m=m,
        sv_along_fd=along,
        sv_along_full=along,
        sv_along_paper=along,
        sv_random_fd=random,
        sv_random_full=random,
        sv_random_paper=2 * random,
        sv_eigenvalues=np.asarray(eig, float),
        **kw,
    )


def test_second_variation_claims():
    # m = 0.5: along-flow positive, but one random mode and the spectrum negative → corrected
    runs = [sv_run(0.5, [1.0, 2.0], [0.3, -0.1], [-1.0, 2.0])]
    row = verdict_of("second-variation-along", runs)
    assert row.verdict == REPRODUCED
    # it holds on any surface, and the table says so
    assert "an algebraic check, not evidence that steady states are extrema" in row.measurement.note
    assert verdict_of("second-variation-general", runs).verdict == CORRECTED
    # m = 1.5 with every variation negative: the paper's statement holds
    runs = [sv_run(1.5, [-1.0, -2.0], [-0.3, -0.1], [-3.0, -1.0])]
    assert verdict_of("second-variation-general", runs).verdict == REPRODUCED
    # an along-flow variation of the wrong sign: the along claim is contradicted, and the
    # general one cannot be corrected by it
    runs = [sv_run(0.5, [1.0, -2.0], [0.3, -0.1], [-1.0, 2.0])]
    assert verdict_of("second-variation-along", runs).verdict == CONTRADICTED
    assert verdict_of("second-variation-general", runs).verdict == CONTRADICTED
    # only runs with negligible diffusion count
    runs = [sv_run(0.5, [1.0, -2.0], [0.3], [1.0], D=0.005, ci=100.0)]
    assert verdict_of("second-variation-along", runs).verdict == NOT_MEASURED


def test_j2_critical_point():
    # facet first variations δJ2_F[g] with p Σ cell g (p = -1 at m = 0.5) and the scale
    # |p| Σ cell |g| = 4 for both variations
    def run(first, p_sum=(-1.0, -2.0), m=0.5):
        return dict(
            sv_run(m, [2.0, 4.0], [], [1.0]),
            sv_along_facet_first=np.asarray(first, float),
            sv_along_facet_p_sum=np.asarray(p_sum, float),
            sv_along_facet_norm=np.array([4.0, 4.0]),
            sv_along_facet_angle=np.asarray(first, float) - np.asarray(p_sum, float),
            sv_along_facet_defect=np.zeros(2),
        )  # fmt: skip

    # a critical point: δJ2 = 0 -> reproduced
    assert verdict_of("j2-critical-point", [run([0.0, 1e-9])]).verdict == REPRODUCED
    # δJ2 = p∫g up to a small angle term: normalised |δJ2| = 0.2625, 0.5 (median 0.38125);
    # the corrected functional's first variation is 0.0125 of the scale -> corrected
    row = verdict_of("j2-critical-point", [run([-1.05, -2.0])])
    assert row.verdict == CORRECTED
    assert row.measurement.value == pytest.approx(0.38125)
    # an angle term above a tenth of the scale in the median -> contradicted
    assert verdict_of("j2-critical-point", [run([-1.5, -2.5])]).verdict == CONTRADICTED
    assert verdict_of("j2-critical-point", [run([3.0, 6.0])]).verdict == CONTRADICTED
    # m = 1 runs are not second-variation runs; tied facets (NaN) are no measurement
    assert verdict_of("j2-critical-point", [run([-1.0, -2.0], m=1.0)]).verdict == NOT_MEASURED
    nan = [math.nan, math.nan]
    assert verdict_of("j2-critical-point", [run(nan, nan)]).verdict == NOT_MEASURED


def test_dual_extremum():
    def run(m, frac, cross, random=0.67, pyramid=0.72):
        if m > 1:
            random, pyramid = 1.0 - random, 1.0 - pyramid
        return lem(
            m=m,
            dual_frac_increase_nonneutral=frac,
            dual_cross_frac_increase_nonneutral=cross,
            dual_null_random_frac_increase_nonneutral=random,
            dual_null_pyramid_frac_increase_nonneutral=pyramid,
        )

    # both m hit their targets and stand apart from the nulls and from each other's networks
    # (each network scored under the other m: 0.5 and 0.5)
    runs = [run(0.5, 0.99, cross=0.5), run(1.5, 0.02, cross=0.5)]
    row = verdict_of("dual-extremum", runs)
    assert row.verdict == REPRODUCED
    assert "random forest 0.67" in row.measurement.note
    # m > 1 networks are no maximum, and unlike every control: contradicted
    runs = [run(0.5, 0.99, cross=0.5), run(1.5, 0.6, cross=0.5)]
    row = verdict_of("dual-extremum", runs)
    assert row.verdict == CONTRADICTED and row.measurement.value == pytest.approx(0.6)
    # like this repository's runs: 0.91 (m = 0.5) against 1, but the m = 1.5 networks score
    # 0.84 under m = 0.5 and 0.074 vs 0.092 under m = 1.5: m = 1.5 is not separated from the
    # other m's networks, m = 0.5 is and misses its target -> contradicted
    runs = [run(0.5, 0.91, cross=0.092), run(1.5, 0.074, cross=0.84)]
    assert verdict_of("dual-extremum", runs).verdict == CONTRADICTED
    # targets hit, but a control does as well as the steady networks: inconclusive
    runs = [run(0.5, 0.99, cross=0.02), run(1.5, 0.02, cross=0.97)]
    assert verdict_of("dual-extremum", runs).verdict == INCONCLUSIVE
    # the exhaustive, link-length and greedy-walk measures are reported beside the verdict
    walk = {"dual_exhaustive_n_valid": 500, "dual_exhaustive_frac_increase_nonneutral": 0.9,
            "dual_link_frac_increase_nonneutral": 0.8, "dual_greedy_changed_fraction": 0.5,
            "dual_greedy_rel_energy_change": -0.05, "dual_greedy_remaining": 0.0,
            "dual_null_random_greedy_changed_fraction": 0.71,
            "dual_null_random_greedy_rel_energy_change": -0.18}  # fmt: skip
    runs = [dict(run(0.5, 0.91, cross=0.092), **walk), run(1.5, 0.074, cross=0.84)]
    note = verdict_of("dual-extremum", runs).measurement.note
    assert "all 500 single-link moves 0.9, link-length energy ΣL a^(1−m) 0.8" in note
    assert "steady 0.5 of links (J -0.05), random forest 0.71 of links (J -0.18)" in note
    # no controls recorded: nothing to separate from
    bare = [lem(m=0.5, dual_frac_increase_nonneutral=0.99)]
    assert verdict_of("dual-extremum", bare).verdict == INCONCLUSIVE


def test_k0_functional():
    runs = [
        lem(
            K=0.0,
            D=0.005,
            ci=0.0,
            k0_argmin_paper=-0.09,
            k0_argmin_corrected=1e-12,
            k0_rel_min_corrected=1e-13,
        )
    ]
    assert verdict_of("k0-functional", runs).verdict == CORRECTED
    runs[0]["k0_argmin_corrected"] = 0.05
    assert verdict_of("k0-functional", runs).verdict == CONTRADICTED


def power_law_areas(beta, n=20000):
    """Areas whose exceedance is x^(-beta) from x = 1: the quantiles (i / n)^(-1/beta)."""
    return np.sort((np.arange(1, n + 1) / n) ** (-1.0 / beta))


def test_beta_and_similarity():
    fig5 = dict(beta_x_min=2.0, beta_x_max=98.0)  # the fixed rule on a 100 x 100 lattice
    o = [
        ocn(beta=0.44, area_cells=power_law_areas(0.44), **fig5),
        ocn(beta=0.42, area_cells=power_law_areas(0.42), **fig5),
    ]
    row = verdict_of("beta-ocn", o)
    assert row.verdict == REPRODUCED
    assert row.measurement.value == pytest.approx(0.43) and row.measurement.spread == pytest.approx(
        0.01
    )
    # the other fit ranges are refitted from the areas: a pure power law gives the same mean β
    # on each. Tolerance 1e-3: the empirical P of 20000 quantiles is off by one sample in the
    # ~2800 above x = 98, ~1e-4 in β over the 1.3-1.7 decades of a range
    variants = cl.fit_range_betas(o)
    assert len(variants) == len(cl.FIT_RANGE_VARIANTS)
    assert [(lo, hi) for lo, hi, _ in variants] == [
        (2.0, 98.0),
        (5.0, 98.0),
        (2.0, 49.0),
        (5.0, 49.0),
    ]
    for _, _, beta in variants:
        assert beta == pytest.approx(0.43, abs=1e-3)
    assert "[5, 49]: 0.43" in row.measurement.note
    # a lattice whose fit range is under MIN_FIT_DECADES (Fig. 3's 30 x 30: [2, 28], 1.15
    # decades) is reported, not judged
    small = ocn(
        beta=0.60, area_cells=power_law_areas(0.6), ny=30, nx=30, beta_x_min=2.0, beta_x_max=28.0
    )
    row = verdict_of("beta-ocn", o + [small])
    assert row.verdict == REPRODUCED and row.measurement.n_runs == 2
    assert "30×30, β = 0.600" in row.measurement.note
    assert verdict_of("beta-ocn", [small]).verdict == NOT_MEASURED
    o_far = [ocn(beta=0.5, **fig5)]
    assert verdict_of("beta-ocn", o_far).verdict == CONTRADICTED
    # maximised OCNs do not count for γ = 0.5
    assert verdict_of("beta-ocn", [ocn(beta=0.43, sense="max", **fig5)]).verdict == NOT_MEASURED
    lem_range = dict(beta_x_min=2.0, beta_x_max=99.0)
    l_close = [lem(beta=0.45, area_cells=power_law_areas(0.45), **lem_range)]
    assert verdict_of("ocn-lem-similarity", o + l_close).verdict == REPRODUCED
    # the small lattice's OCN does not enter the comparison either
    assert verdict_of("ocn-lem-similarity", o + [small] + l_close).measurement.value == (
        pytest.approx(0.02)
    )
    l_far = [lem(beta=0.60, area_cells=power_law_areas(0.6), **lem_range)]
    row = verdict_of("ocn-lem-similarity", o + l_far)
    assert row.verdict == CONTRADICTED and row.measurement.value == pytest.approx(0.17)
    # LEM runs with diffusion are not compared (CI below the negligible-diffusion limit)
    l_diff = [lem(beta=0.45, D=0.005, ci=100.0, **lem_range)]
    assert verdict_of("ocn-lem-similarity", o + l_diff).verdict == NOT_MEASURED


def test_channelization_threshold():
    def run(ci, max_a, m=1.0):
        # a = A/dx with dx = 0.5 m: max_a [m] is 2 * max area in cells; l = 100 m
        cells = np.array([1.0, 3.0, 2.0 * max_a])
        return lem(m=m, D=0.005, ci=ci, dx=0.5, length=100.0, area_cells=cells, symmetry_defect=0.0)

    good = [run(10.0, 50.0), run(100.0, 700.0), run(1e3, 2000.0)]
    row = verdict_of("channelization-threshold", good)
    assert row.verdict == REPRODUCED and "unchannelled at CI 10; channelled at CI 100, 1e+03" in (
        row.measurement.summary
    )
    bad = [run(10.0, 50.0), run(100.0, 700.0), run(1e3, 60.0)]  # smooth again above threshold
    assert verdict_of("channelization-threshold", bad).verdict == CONTRADICTED
    one_class = [run(10.0, 50.0), run(20.0, 99.0)]
    assert verdict_of("channelization-threshold", one_class).verdict == NOT_MEASURED


def test_fig6_profile():
    def run(ci, full, seed=0, relief=10.0):
        profile = np.array([0.0, relief, 0.0])
        return lem(
            D=0.005, ci=ci, ny=101, nx=701, length=100.0, profile_fullness=full,
            profile_h=profile, seed=seed,
        )  # fmt: skip

    def shape(runs):
        return verdict_of("fig6-flatter-profile", runs)

    # two seeds per CI, each step beyond twice the seed spread (0.01): resolved
    rising = [run(ci, f + e, seed) for ci, f in ((10, 0.6), (100, 0.7), (1e3, 0.8))
              for seed, e in ((1, -0.005), (2, 0.005))]  # fmt: skip
    assert shape(rising).verdict == REPRODUCED
    falling = [run(ci, f + e, seed) for ci, f in ((10, 0.6), (100, 0.7), (1e3, 0.65))
               for seed, e in ((1, -0.005), (2, 0.005))]  # fmt: skip
    assert shape(falling).verdict == CONTRADICTED
    # a step within the seed spread (0.2) cannot be told from seed-to-seed variation
    noisy = [run(ci, f + e, seed) for ci, f in ((10, 0.6), (100, 0.7))
             for seed, e in ((1, -0.1), (2, 0.1))]  # fmt: skip
    assert shape(noisy).verdict == INCONCLUSIVE
    # one seed per CI: the spread is unknown, whatever the trend
    row = shape([run(10, 0.6), run(100, 0.7), run(1e3, 0.8)])
    assert row.verdict == INCONCLUSIVE and "(1 seed)" in row.measurement.summary
    # the null: the 1-D unchannelled profile, which gets more peaked with CI
    assert "Null, the 1-D unchannelled profile" in row.measurement.note
    # relief is a claim of its own
    relief = [run(10, 0.6, relief=30.0), run(100, 0.7, relief=20.0), run(1e3, 0.5, relief=5.0)]
    row = verdict_of("fig6-relief", relief)
    assert row.verdict == REPRODUCED and "(U l²/D)·H(0)" in row.measurement.note
    relief[2] = run(1e3, 0.5, relief=25.0)
    assert verdict_of("fig6-relief", relief).verdict == CONTRADICTED
    # square domains are not Fig. 6
    square = [
        lem(D=0.005, ci=10, profile_fullness=0.6, profile_h=np.ones(3)),
        lem(D=0.005, ci=100, profile_fullness=0.7, profile_h=np.ones(3)),
    ]
    assert shape(square).verdict == NOT_MEASURED
    assert verdict_of("fig6-relief", square).verdict == NOT_MEASURED


def test_unchannelled_fullness_null():
    # CI = 0: H = (1/4 - xi^2)/2, mean over [0, 1/2] 1/12, H(0) = 1/8: fullness 2/3 exactly;
    # the trapezoid rule on 2001 nodes is within (1/2000)^2 / 6 ~ 4e-8 of it
    assert cl.unchannelled_fullness(0.0, 0.5) == pytest.approx(2.0 / 3.0, abs=1e-7)
    assert cl.unchannelled_profile(0.0, 1.0)[1] == pytest.approx(0.125, rel=1e-12)
    # erosion steepens the flanks near the edges first: more peaked with CI, for every m, and
    # lower
    for m in (0.5, 1.0, 1.5):
        profiles = [cl.unchannelled_profile(ci, m) for ci in (10.0, 100.0, 1000.0)]
        full, relief = zip(*profiles, strict=True)
        assert full[0] > full[1] > full[2]
        assert relief[0] > relief[1] > relief[2]


def test_stability_counts_unstable_steady_states_by_grid():
    def run(ci, rate, ny=101, nx=101):
        t_r = 2000.0
        return lem(
            D=0.005, ci=ci, ny=ny, nx=nx, relaxation_time=t_r, sigma_max=rate / t_r,
            sigma_max_relaxation=rate, stability_radius=np.array([2.5, 12.5]) / t_r,
            stability_shift=np.array([0.0, 10.0]) / t_r,
        )  # fmt: skip

    ok = [run(10, -1.2), run(1e3, -0.4), run(100, -0.9, ny=101, nx=701)]
    row = verdict_of("steady-states-stable", ok)
    assert row.verdict == REPRODUCED and row.measurement.value == 0
    assert "101×101: 2 of 2 linearly stable" in row.measurement.summary
    assert "101×701: 1 of 1" in row.measurement.summary
    assert "at least 12.5/t_r" in row.measurement.note
    assert "nearest 0, 10 per relaxation time" in row.measurement.note
    bad = [*ok, run(1e3, 12.6, ny=201, nx=201)]
    row = verdict_of("steady-states-stable", bad)
    assert row.verdict == CONTRADICTED and row.measurement.value == 1
    assert "201×201: 0 of 1" in row.measurement.summary
    assert "unstable: m = 0.5, CI 1e+03 on 201×201 (σ_max·t_r = 12.6)" in row.measurement.note
    # D = 0 runs and runs without a stability block are not counted
    assert verdict_of("steady-states-stable", [lem(sigma_max=1.0)]).verdict == NOT_MEASURED


def test_tolerance_override_changes_verdict():
    runs = [lem(residual_d0_grid=3e-6)]
    assert verdict_of("identity-d0", runs).verdict == REPRODUCED
    assert verdict_of("identity-d0", runs, **{"identity-d0": 1e-7}).verdict == CONTRADICTED
    with pytest.raises(ValueError, match="unknown claims"):
        evaluate(runs, tolerances={"no-such-claim": 1.0})


def test_markdown_and_records():
    runs = [lem(residual_d0_grid=3e-9, residual_d0=0.05, ocn_energy_ratio=1.05)]
    rows = evaluate(runs)
    md = render_markdown(rows)
    lines = md.splitlines()
    assert lines[0] == "| Claim | Paper | Measured | Tolerance | Verdict |"
    table = [ln for ln in lines if ln.startswith("| **")]
    assert len(table) == len(REGISTRY) + len(PER_CASE)  # a study without cases: one row
    for ln in table:  # five cells each: pipes inside cells are escaped
        assert ln.replace("\\|", "").count("|") == 6
    assert "**reproduced**" in md and "**corrected**" in md and "**not measured**" in md
    recs = rows_to_records(rows)
    assert [r["id"] for r in recs] == [c.id for c in REGISTRY] + [t.id for t, _ in PER_CASE]
    assert recs[0]["verdict"] == REPRODUCED and recs[0]["measured_value"] == pytest.approx(3e-9)


def test_measure_functions_are_in_module():
    # every registry entry's measure lives in the claims module (no lambdas hiding values)
    for c in REGISTRY:
        assert c.measure.__module__.startswith(cl.__name__ + ".")


def test_negligible_diffusion_is_measured_not_a_ci_threshold():
    # the share of Σh that diffusion supports is the grid identity's diffusion term taken
    # without cancellation (diffusion_share_abs), not the signed D = 0 residual
    assert cl.negligible_diffusion(lem(D=0.0))
    # like m = 1.5 at CI = 1e5: diffusion carries ~80 % of Σh, so the D = 0 theory does not apply
    assert not cl.negligible_diffusion(lem(D=0.005, ci=1e5, diffusion_share_abs=0.78))
    # like m = 0.5 at CI = 1e5: ~2 %, it does, whatever the CI
    assert cl.negligible_diffusion(lem(D=0.005, ci=1e5, diffusion_share_abs=0.02))
    # like m = 0.5 at CI = 50: the signed share cancels to −1.7 %, the absolute one is 33 %
    assert not cl.negligible_diffusion(
        lem(D=0.005, ci=50.0, residual_d0_grid=-0.017, diffusion_share_abs=0.33)
    )
    share = cl.NEGLIGIBLE_DIFFUSION_SHARE
    assert cl.negligible_diffusion(lem(D=0.005, diffusion_share_abs=share))
    assert not cl.negligible_diffusion(lem(D=0.005, diffusion_share_abs=share * 1.001))
    # no measurement, or no erosion: not selected
    assert not cl.negligible_diffusion(lem(D=0.005, ci=1e5))
    assert not cl.negligible_diffusion(lem(K=0.0, D=0.005, diffusion_share_abs=0.0))
    # the claims that compare with the D = 0 theory follow the measured selection
    fig5 = dict(beta_x_min=2.0, beta_x_max=98.0)
    o = [ocn(beta=0.43, area_cells=power_law_areas(0.43), **fig5)]
    near = dict(beta=0.44, area_cells=power_law_areas(0.44), beta_x_min=2.0, beta_x_max=99.0)
    low_share = lem(D=0.005, ci=1e4, diffusion_share_abs=0.011, **near)
    assert verdict_of("ocn-lem-similarity", o + [low_share]).verdict == REPRODUCED
    high_share = lem(D=0.005, ci=1e5, diffusion_share_abs=0.43, **near)
    assert verdict_of("ocn-lem-similarity", o + [high_share]).verdict == NOT_MEASURED


def test_m1_saddle_or_degenerate():
    def run(up, down, **kw):
        fields = dict(m=1.0, dual_n_valid=2000, dual_frac_increase=up, dual_frac_decrease=down)
        return lem(**{**fields, **kw})

    # every reroute neutral (Σa⁰ is the node count): degenerate, the corrected statement
    row = verdict_of("m1-saddle", [run(0.0, 0.0), run(0.0, 0.0)])
    assert row.verdict == CORRECTED and row.measurement.value == 1.0
    assert "100 % of 4000" in row.measurement.summary
    # moves of both signs in every run: the paper's saddle
    assert verdict_of("m1-saddle", [run(0.3, 0.2), run(0.1, 0.4)]).verdict == REPRODUCED
    # one sign only: neither a saddle nor degenerate
    assert verdict_of("m1-saddle", [run(0.5, 0.0)]).verdict == CONTRADICTED
    # m ≠ 1 and runs with diffusion are not used
    assert verdict_of("m1-saddle", [run(0.0, 0.0, m=0.5)]).verdict == NOT_MEASURED
    assert verdict_of("m1-saddle", [run(0.0, 0.0, D=0.005, ci=100.0)]).verdict == NOT_MEASURED


def test_spanning_trees_local_minima():
    def run(frac, m=0.5, seed=0, ny=101):
        return lem(m=m, seed=seed, ny=ny, dual_null_random_frac_increase_nonneutral=frac)

    # one forest per (grid, seed, m): the runs that share it count once
    row = verdict_of("spanning-trees-local-minima", [run(0.65), run(0.65), run(0.7, seed=1)])
    assert row.verdict == CONTRADICTED and row.measurement.n_runs == 2
    assert row.measurement.value == pytest.approx(0.65)
    assert "0 of 2" in row.measurement.summary
    # every sampled reroute raises J on every forest: what the paper says
    row = verdict_of("spanning-trees-local-minima", [run(1.0), run(1.0, ny=51)])
    assert row.verdict == REPRODUCED
    # one forest with a lowering reroute is enough to contradict
    assert verdict_of("spanning-trees-local-minima", [run(1.0), run(0.999, seed=3)]).verdict == (
        CONTRADICTED
    )
    # m >= 1 is not the claim's range, m = 1.5 forests are ignored
    assert verdict_of("spanning-trees-local-minima", [run(0.2, m=1.5)]).verdict == NOT_MEASURED


def test_ocn_gamma_regimes():
    def net(gamma, sense, sinuosity, ratio=1.3, beta=0.5, n=100):
        return ocn(
            gamma=gamma, m=1 - gamma, sense=sense, sinuosity=sinuosity,
            path_length_ratio=ratio, beta=beta, ny=n, nx=n,
        )  # fmt: skip

    trees = [net(0.5, "min", 1.4, beta=0.50), net(0.5, "min", 1.5, beta=0.52)]
    good = trees + [
        net(1.5, "min", 1.05, ratio=1.04, n=30),
        net(-0.5, "min", 3.2, n=30),
        net(-0.5, "max", 1.5, beta=0.49),
    ]
    row = verdict_of("ocn-gamma-regimes", good)
    assert row.verdict == REPRODUCED, row.measurement.summary
    assert "Δβ = -0.020 on 100×100" in row.measurement.summary
    # each regime can fail on its own
    for bad in (
        net(1.5, "min", 1.2, ratio=1.2, n=30),  # not shortest
        net(-0.5, "min", 2.0, n=30),  # 2.0 < 1.5 x 1.5: not a spiral
        net(-0.5, "max", 2.0),  # too sinuous for a tree
        net(-0.5, "max", 1.45, beta=0.60),  # β off the trees'
    ):
        diags = [d for d in good if (d["gamma"], d["sense"]) != (bad["gamma"], bad["sense"])]
        assert verdict_of("ocn-gamma-regimes", diags + [bad]).verdict == CONTRADICTED, bad
    # a regime missing from the runs: inconclusive; no trees at all: not measured
    assert verdict_of("ocn-gamma-regimes", good[:4]).verdict == INCONCLUSIVE
    assert verdict_of("ocn-gamma-regimes", good[2:]).verdict == NOT_MEASURED


def test_tendency_to_optimum():
    def run(m, start, end, frac=0.8, phys=math.nan, phys_frac=math.nan):
        return lem(
            m=m, D=0.005, objective_start=start, objective_end=end, objective_frac_toward=frac,
            objective_physical_change=phys, objective_physical_frac_toward=phys_frac,
        )  # fmt: skip

    # only the solver's pseudo-time path: reported, not judged
    row = verdict_of("tendency-to-optimum", [run(0.5, 10.0, 8.0), run(1.5, 5.0, 4.0)])
    assert row.verdict == INCONCLUSIVE and "1 of 2 run(s)" in row.measurement.summary
    # physical-time phases decide: falling for m < 1 and rising for m > 1, monotone enough
    ok = [run(0.5, 10, 8, phys=-0.01, phys_frac=0.95), run(1.5, 5, 6, phys=0.02, phys_frac=1.0)]
    assert verdict_of("tendency-to-optimum", ok).verdict == REPRODUCED
    wrong = [run(0.5, 10, 8, phys=+0.01, phys_frac=0.95)]
    assert verdict_of("tendency-to-optimum", wrong).verdict == CONTRADICTED
    ragged = [run(0.5, 10, 8, phys=-0.01, phys_frac=0.6)]
    assert verdict_of("tendency-to-optimum", ragged).verdict == CONTRADICTED
    # m = 1 (J is the area) and K = 0 runs do not count
    assert verdict_of("tendency-to-optimum", [run(1.0, 1, 1)]).verdict == NOT_MEASURED


def test_objective_trend():
    from landvar.variational.diagnose import objective_trend

    out = objective_trend([5.0, 4.0, 4.0, 4.5, 3.0], 0.5, physical_steps=2)
    assert out["objective_start"] == 5.0 and out["objective_end"] == 3.0
    assert out["objective_frac_toward"] == pytest.approx(2 / 3)  # the flat step does not count
    # the phase is the last 2 steps and the state before them: 4.0 -> 4.5 -> 3.0
    assert out["objective_physical_frac_toward"] == 0.5
    assert out["objective_physical_change"] == pytest.approx(-0.25)
    assert objective_trend([5.0, 6.0], 1.5)["objective_frac_toward"] == 1.0
    assert math.isnan(objective_trend([5.0, 6.0], 1.0)["objective_start"])
    assert math.isnan(objective_trend([5.0, 6.0], 0.5)["objective_physical_change"])


def channel_run(m, ci, heads, order, angle, cells=5.0, confluences=None, width=None):
    """A diffusive steady state with channel statistics; ``cells`` = ℓ_D / dx; the valley
    width [m] rises with m unless given."""
    return lem(
        m=m, ci=ci, D=0.005, dx=1.0, length=100.0, diffusive_length_cells=cells,
        channel_nodes=10 * heads, channel_heads=heads, strahler_max=order,
        confluences=heads - 1 if confluences is None else confluences,
        bifurcation_angle_mean=angle, valley_width=2.0 * m if width is None else width,
    )  # fmt: skip


def study(
    m, ci, heads, angles, widths, converged=(1, 1, 1), sigma=(-1.0, -1.0, np.nan), orders=(3, 3, 4)
):
    """A grid-convergence record (dx 1, 0.5, 0.25 m) with its network statistics per grid
    (its judged statistics not in the asymptotic range: its own row is inconclusive)."""
    judged = {}
    for name in STATISTICS:
        judged[name] = np.array([1.2, 1.1, 1.05])
        judged[f"{name}_asymptotic"] = np.array(0)
        judged[f"{name}_reason"] = "the differences change sign"
    return judged | {
        "reference_dx": np.array(1.0), "relaxation_time": np.array(2000.0),
        "length": np.array(100.0),
        "kind": "resolution", "case": f"square_m{m:g}_ci{ci:g}", "m": np.float64(m),
        "ci": np.float64(ci), "dx": np.array([1.0, 0.5, 0.25]),
        "converged": np.array(converged), "sigma_max": np.array(sigma, dtype=float),
        "network_channel_heads": np.array(heads, dtype=float),
        "network_bifurcation_angle_mean": np.array(angles, dtype=float),
        "network_valley_width": np.array(widths, dtype=float),
        "network_strahler_max": np.array(orders, dtype=float),
    }  # fmt: skip


def lsa(crit):
    """A stability-lsa record with the continuum CI_cr per m (m = 1 left out: row
    ci-critical-m1 then has nothing to measure and needs none of the other fields)."""
    ms = sorted(crit)
    return {"kind": "stability-lsa", "m": np.array(ms, dtype=float),
            "ci_critical_lsa": np.array([crit[m] for m in ms])}  # fmt: skip


def test_channels_first_order_onset():
    crit = lsa({0.5: 30.0, 1.5: 28.0})
    # just above CI_cr (30 < 50 <= 60): one head, order 1, no confluence -> reproduced
    runs = [channel_run(0.5, 50.0, 1, 1, np.nan, confluences=0), crit]
    assert verdict_of("channels-first-order-onset", runs).verdict == REPRODUCED
    # a confluence there: contradicted
    runs = [channel_run(0.5, 50.0, 3, 2, 40.0), crit]
    assert verdict_of("channels-first-order-onset", runs).verdict == CONTRADICTED
    # only runs far above (CI 100 > 2 · 28) or unresolved: not measured, and the note says why
    runs = [channel_run(1.5, 100.0, 3, 2, 40.0), channel_run(1.5, 50.0, 3, 2, 40.0, cells=1.0)]
    row = verdict_of("channels-first-order-onset", runs + [crit])
    assert row.verdict == NOT_MEASURED and "no resolved channelled" in row.measurement.summary
    assert verdict_of("channels-first-order-onset", runs).verdict == NOT_MEASURED  # no CI_cr


def test_branching_with_ci():
    series = [channel_run(1.0, 100.0, 15, 2, 55.0), channel_run(1.0, 1e3, 48, 3, 84.0)]
    assert verdict_of("branching-with-ci", series).verdict == REPRODUCED
    fewer = [channel_run(1.0, 100.0, 15, 2, 55.0), channel_run(1.0, 1e3, 12, 3, 84.0)]
    assert verdict_of("branching-with-ci", fewer).verdict == CONTRADICTED
    # the second run is unresolved (ℓ_D one cell): nothing to compare -> inconclusive
    coarse = [channel_run(1.0, 100.0, 15, 2, 55.0), channel_run(1.0, 1e4, 44, 3, 90.0, cells=1.0)]
    row = verdict_of("branching-with-ci", coarse)
    assert row.verdict == INCONCLUSIVE and "(unresolved)" in row.measurement.summary


def test_branching_with_m():
    # angles rise with m but heads fall (as on this repository's square at CI = 100): the
    # paper's statement fails, the corrected one (angles only) holds
    runs = [
        channel_run(m, 100.0, h, 2, a) for m, h, a in ((0.5, 20, 27), (1.0, 15, 55), (1.5, 10, 94))
    ]
    assert verdict_of("branching-with-m", runs).verdict == CORRECTED
    runs = [channel_run(m, 100.0, h, 2, a) for m, h, a in ((0.5, 10, 27), (1.5, 20, 94))]
    assert verdict_of("branching-with-m", runs).verdict == REPRODUCED
    runs = [channel_run(m, 100.0, h, 2, a) for m, h, a in ((0.5, 10, 94), (1.5, 20, 27))]
    assert verdict_of("branching-with-m", runs).verdict == CONTRADICTED
    # one m per CI: nothing to compare
    assert verdict_of("branching-with-m", runs[:1]).verdict == NOT_MEASURED
    # more heads and higher angles with m but narrower valleys ("wider channels" fails): the
    # corrected statement (angles) holds
    runs = [
        channel_run(m, 100.0, h, 2, a, width=w)
        for m, h, a, w in ((0.5, 10, 27, 8.0), (1.5, 20, 94, 4.9))
    ]
    row = verdict_of("branching-with-m", runs)
    assert row.verdict == CORRECTED and "valley width False" in row.measurement.note


def test_branching_with_m_reads_the_grid_convergence_study():
    # m = 1 and 1.5 at CI 1e3 on three grids: heads and widths fall, angles rise -> corrected,
    # from the study alone (no default run to compare)
    m1 = study(1.0, 1e3, [48, 70, 83], [83.5, 92.7, 88.2], [3.9, 3.0, 2.6])
    m15 = study(1.5, 1e3, [25, 28, 45], [93.7, 101.2, 91.9], [2.2, 1.7, 1.5])
    row = verdict_of("branching-with-m", [m1, m15])
    assert row.verdict == CORRECTED and row.measurement.value == 3.0
    assert "dx 0.25 m: m = 1 83 heads, 88.2°, 2.6 m, m = 1.5 45 heads" in row.measurement.summary
    # a grid whose angle trend reverses is skipped when it did not converge or is unstable
    bad = dict(m15, network_bifurcation_angle_mean=np.array([93.7, 80.0, 91.9]))
    assert verdict_of("branching-with-m", [m1, bad]).verdict == CONTRADICTED
    for skipped in ({"converged": np.array([1, 0, 1])}, {"sigma_max": np.array([-1.0, 2.0, 0])}):
        row = verdict_of("branching-with-m", [m1, dict(bad, **skipped)])
        assert row.verdict == CORRECTED and row.measurement.value == 2.0
    # one case per CI: nothing to compare
    assert verdict_of("branching-with-m", [m1]).verdict == NOT_MEASURED
    # a grid that does not resolve the valleys is left out as for the default runs: m = 0.5 at
    # CI 1e3 has ℓ_D = 1 m, one cell at dx = 1 m (reversed angles there would contradict)
    m05 = study(0.5, 1e3, [50, 60, 70], [99.0, 60.0, 60.0], [5.6, 4.0, 3.0])
    row = verdict_of("branching-with-m", [m05, m1, m15])
    assert row.verdict == CORRECTED and row.measurement.value == 3.0
    assert "dx 1 m: m = 1 48 heads" in row.measurement.summary
    assert "m = 0.5 50 heads" not in row.measurement.summary


def test_branching_averages_seeds_and_skips_undefined_angles():
    # three seeds per CI (replicates): the seeds' mean heads are compared, not seed against seed
    series = [channel_run(0.5, ci, h, o, 30.0) for ci, h, o in
              ((100.0, 133, 2), (100.0, 143, 2), (100.0, 136, 2),
               (1e3, 357, 3), (1e3, 365, 3), (1e3, 350, 3))]  # fmt: skip
    assert verdict_of("branching-with-ci", series).verdict == REPRODUCED
    # m = 0.5 without a confluence (angle undefined) is left out of the angle comparison only
    runs = [channel_run(0.5, 50.0, 4, 1, np.nan, confluences=0),
            channel_run(1.0, 50.0, 8, 2, 67.5)]  # fmt: skip
    assert verdict_of("branching-with-m", runs).verdict == REPRODUCED
    # several seeds of one m at a CI are not a comparison across m
    same_m = [channel_run(0.5, 10.0, 10, 1, np.nan) for _ in range(3)]
    assert verdict_of("branching-with-m", same_m).verdict == NOT_MEASURED


def test_branching_with_ci_reads_the_grid_convergence_study():
    # m = 1.5 at CI 1e3 and 1e4 on three grids (this repository's full study): heads rise at
    # every dx, orders do not fall -> reproduced from the study alone
    low = study(1.5, 1e3, [25, 28, 45], [93.7, 101.2, 91.9], [2.2, 1.7, 1.5])
    high = study(1.5, 1e4, [42, 99, 162], [92.5, 105.5, 92.1], [2.4, 1.3, 0.9])
    row = verdict_of("branching-with-ci", [low, high])
    assert row.verdict == REPRODUCED and row.measurement.value == 3.0
    assert "study m = 1.5 dx 0.25 m: CI 1e+03: 45 heads, order 4" in row.measurement.summary
    # fewer heads at the higher CI on one grid: contradicted, unless that grid is unstable
    fewer = dict(high, network_channel_heads=np.array([42.0, 20.0, 162.0]))
    assert verdict_of("branching-with-ci", [low, fewer]).verdict == CONTRADICTED
    unstable = dict(fewer, sigma_max=np.array([-1.0, 0.5, np.nan]))
    assert verdict_of("branching-with-ci", [low, unstable]).measurement.value == 2.0
    assert verdict_of("branching-with-ci", [low, unstable]).verdict == REPRODUCED
