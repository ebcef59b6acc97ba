"""J2 along lines h + εg: first variation, tabulated lines, extreme smooth modes (figure S2).

Closed form: the D = 0 radial steady state on the unit disc (a = r/2, |h'| = (U/K)(r/2)^(−m)),
where the first variation of J2 is p ∫g (p = (m − 1)/m): the water equation ∇·(a∇̂h) = −1
makes the steady state *not* a critical point of J2. Variation: a sin⁴ bump on the annulus
0.3 ≤ r ≤ 0.8 with an angular modulation, so that it is neither along nor across the flow.
"""

import numpy as np
import pytest

from landvar.variational import closed_forms as cf
from landvar.variational import second_variation as sv
from landvar.variational.diagnose import SV_LINE_STEPS, diagnose_steady_state
from landvar.variational.k0 import k0_functionals, solve_poisson
from landvar.variational.lattice import trapezoid

U, K = 0.01, 1e-3
R1, R2 = 0.3, 0.8


def disc(n, m):
    x = np.linspace(-1.0, 1.0, n)
    dx = x[1] - x[0]
    X, Y = np.meshgrid(x, x)
    r = np.hypot(X, Y)
    h = cf.disc_d0_elevation(np.where(r == 0, dx / 10, r), 1.0, m, U, K)
    t = np.clip((r - R1) / (R2 - R1), 0.0, 1.0)
    g = np.sin(np.pi * t) ** 4 * (1.0 + 0.5 * np.cos(3 * np.arctan2(Y, X)))
    for f in (h, g):
        f[0, :] = f[-1, :] = f[:, 0] = f[:, -1] = 0.0
    return h, g, dx


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_first_variation_is_p_int_g_at_the_d0_steady_state(m):
    # Continuum: δJ2 = p ∫g ≠ 0. The cell-gradient J2 and the trapezoid ∫g agree with it to
    # 5.0e-8 (m = 0.5) and 3.2e-8 (m = 1.5) at 101², 3.1e-9 / 2.0e-9 at 201² (measured; the
    # error falls 16× per halving of dx). Asserted: 1e-6 at 101² and a ratio > 8.
    p = (m - 1) / m
    errs = []
    for n in (101, 201):
        h, g, dx = disc(n, m)
        first = sv.first_variation(h, g, dx, m, K, U)
        errs.append(abs(first / (p * trapezoid(g, dx)) - 1))
    assert errs[0] < 1e-6
    assert errs[0] / errs[1] > 8
    # independent path: central difference of the functional itself at ε = 1e-4 (truncation
    # O(ε²), measured 2.2e-9 / 2.7e-10); asserted 1e-7
    h, g, dx = disc(101, m)
    eps = 1e-4
    fd = (sv.j2_value(h + eps * g, dx, m, K, U) - sv.j2_value(h - eps * g, dx, m, K, U)) / (2 * eps)
    assert fd == pytest.approx(sv.first_variation(h, g, dx, m, K, U), rel=1e-7)


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_j2_line_equals_brute_force_and_its_taylor_expansion(m):
    h, g, dx = disc(101, m)
    eta = np.array([-0.5, -0.1, -0.01, 0.01, 0.1, 0.5])
    line = sv.j2_line(h, g, dx, m, K, U, eta)
    assert line["step_scale"] == pytest.approx(sv.step_scale(h, g, dx), rel=1e-15)
    np.testing.assert_allclose(line["eps"], eta * line["step_scale"], rtol=1e-15)
    # brute force J2(h + εg) − J2(h): cancellation costs 1e-16 · J2/|ΔJ2| ≤ 1e-16 · 7.3e3
    # here (measured agreement 4e-13 at worst); asserted 1e-11
    j0 = sv.j2_value(h, dx, m, K, U)
    brute = np.array([sv.j2_value(h + e * g, dx, m, K, U) - j0 for e in line["eps"]])
    np.testing.assert_allclose(line["delta"], brute, rtol=1e-11)
    # Taylor: the even part is ½ δ²J2 ε² and the odd part ε δJ2, both to O(η²): measured
    # relative errors 4.6e-5 / 1.5e-5 (even) and 4.7e-5 / 1.1e-5 (odd) at η = 1e-2, falling 4×
    # per halving of η (asserted: < 1e-3 at η = 1e-2, ratio in [3.5, 4.5])
    full = sv.second_variation(h, g, dx, m, K, U)["full"]
    first = sv.first_variation(h, g, dx, m, K, U)
    errs = []
    for et in (1e-2, 5e-3):
        lo, hi = sv.j2_line(h, g, dx, m, K, U, [-et, et])["delta"]
        e = et * line["step_scale"]
        even, odd = 0.5 * (hi + lo), 0.5 * (hi - lo) / e
        assert abs(odd / first - 1) < 1e-3
        errs.append(abs(even / (0.5 * full * e**2) - 1))
    assert errs[0] < 1e-3
    assert 3.5 < errs[0] / errs[1] < 4.5


@pytest.mark.parametrize("m", [0.5, 0.8, 1.5, 2.0])
def test_full_over_paper_is_linear_in_the_cross_fraction(m):
    # With f⊥ the weighted cross-flow fraction, the exact second variation is
    # |paper| · sign(1 − m) · (1 − (m + 1) f⊥) (the line figure S2 draws): an identity of the
    # discrete formulas, to round-off, for any surface and variation.
    h, g, dx = disc(61, m)
    for gg in [g, *sv.random_smooth_variations(h.shape, 3, seed=5)]:
        a = sv.second_variation(h, gg, dx, m, K, U)
        expected = np.sign(1 - m) * (1 - (m + 1) * a["cross_fraction"])
        assert a["full"] / abs(a["paper"]) == pytest.approx(expected, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_extreme_smooth_modes(m):
    h, _, dx = disc(61, m)
    spec = sv.smooth_mode_spectrum(h, dx, m, K, U, n_modes=5, n_extreme=3)
    lam = spec["eigenvalues"]
    assert spec["modes_low"].shape == spec["modes_high"].shape == (3, *h.shape)
    np.testing.assert_array_equal(spec["modes_low"][0], spec["mode_min"])
    np.testing.assert_array_equal(spec["modes_high"][0], spec["mode_max"])
    for k in range(3):
        for g, target in ((spec["modes_low"][k], lam[k]), (spec["modes_high"][k], lam[-1 - k])):
            assert g.flat[np.argmax(np.abs(g))] == 1.0  # sign fixed: largest |g| is +1
            # Rayleigh quotient of an eigenvector is its eigenvalue (round-off: 1e-9)
            q = sv.second_variation(h, g, dx, m, K, U)["full"] / (dx**2 * np.sum(g**2))
            assert q == pytest.approx(target, rel=1e-9)


def test_validation():
    h, g, dx = disc(21, 0.5)
    with pytest.raises(ValueError, match="eta"):
        sv.j2_line(h, g, dx, 0.5, K, U, [0.0, 1.0])
    with pytest.raises(ValueError, match="n_extreme"):
        sv.smooth_mode_spectrum(h, dx, 0.5, K, U, n_modes=3, n_extreme=0)
    with pytest.raises(ValueError, match="n_extreme"):
        sv.smooth_mode_spectrum(h, dx, 0.5, K, U, n_modes=2, n_extreme=5)
    with pytest.raises(ValueError, match="boundary"):
        bad = g.copy()
        bad[0, 3] = 1.0
        sv.first_variation(h, bad, dx, 0.5, K, U)


def test_k0_paper_functional_is_minimised_by_minus_h_along_h():
    # Along (1 + ε) h_ss: J_corr = (1 + ε)² I/2 − (1 + ε) I and J_paper = (1 + ε) I +
    # (1 + ε)² I/2 (since (D/U)∫|∇h_ss|² = ∫h_ss = I for the discrete Poisson solution), so
    # ε*_corr = 0, ε*_paper = −2 and both minima are −I/2, to the sparse solve's round-off
    # (asserted 1e-9).
    n, dx, D = 41, 2.5, 0.005
    h = solve_poisson((n, n), dx, D, U)
    r = k0_functionals(h, h, dx, D, U, eps=np.linspace(-3, 1, 81))
    assert r["argmin_paper"] == pytest.approx(-2.0, abs=1e-9)
    assert abs(r["argmin_corrected"]) < 1e-9
    for key in ("min_paper", "min_corrected"):
        assert r[key] == pytest.approx(-0.5 * r["int_h"], rel=1e-9)


def pit_free_surface(ny, nx, seed):
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    d = np.minimum.reduce([i, j, ny - 1 - i, nx - 1 - j]).astype(float)
    return d + 0.9 * rng.random((ny, nx)) * (d > 0)


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_diagnose_stores_the_three_families_lines_and_dual_deltas(m):
    h = pit_free_surface(31, 31, 1)
    d = diagnose_steady_state(h, 1.0, m, 1e-3, 0.0, 0.01, n_dual=300, n_random=3, n_cross=2)
    n = SV_LINE_STEPS.size
    np.testing.assert_array_equal(d["sv_step"], SV_LINE_STEPS)
    for tag, count in (("along", 4), ("random", 3), ("cross", 2)):
        assert d[f"sv_{tag}_line"].shape == (count, n)
        assert np.all(d[f"sv_{tag}_line"][:, n // 2] == 0.0)  # η = 0
        # FD curvature equals the exact one for every family (Richardson: ~1e-11 measured)
        np.testing.assert_allclose(d[f"sv_{tag}_fd"], d[f"sv_{tag}_full"], rtol=1e-8)
        assert np.all(d[f"sv_{tag}_step_scale"] > 0)
    # the cross-flow family is the end of the spectrum with the sign of m − 1
    lam = d["sv_eigenvalues"]
    expected = lam[:2] if m < 1 else lam[::-1][:2]
    np.testing.assert_array_equal(d["sv_cross_eigenvalue"], expected)
    # the stored deltas are the dual test's: their signs give its fractions
    delta = d["dual_delta"]
    assert delta.size == d["dual_n_valid"] == 300
    assert np.mean(delta > 0) == d["dual_frac_increase"]
    assert np.mean(delta < 0) == d["dual_frac_decrease"]
