"""Continuum linear stability of the stripe (landvar.stability.continuum) against closed forms,
an independent finite-difference discretisation and refinement of the collocation."""

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.special import dawsn

from landvar.stability import StripeOperator, critical_ci, fastest_mode
from landvar.stability.continuum import DINF_TURNING, chebyshev_matrices
from landvar.variational.closed_forms import stripe_profile


def test_chebyshev_matrices_are_exact_on_polynomials():
    # degree <= n is represented exactly; only round-off (~1e-13 of the values) remains
    xi, d1, integ = chebyshev_matrices(12)
    assert xi[0] == 0.0 and xi[-1] == pytest.approx(0.5, abs=1e-15)
    np.testing.assert_allclose(d1 @ xi**7, 7 * xi**6, atol=1e-11)
    np.testing.assert_allclose(integ @ xi**7, xi**8 / 8, atol=1e-14)
    np.testing.assert_allclose(integ @ np.ones_like(xi), xi, atol=1e-15)


def test_base_state_is_the_dawson_slope_for_m1():
    # notes §5: m = 1 gives S = sqrt(2/CI) dawsn(ξ sqrt(CI/2)); the ODE is solved to rtol 1e-13
    for ci in (10.0, 37.0, 300.0):
        op = StripeOperator.build(ci, 1.0, 40)
        exact = math.sqrt(2 / ci) * dawsn(op.xi * math.sqrt(ci / 2))
        np.testing.assert_allclose(op.slope, exact, rtol=1e-11, atol=1e-15)
        assert op.weight[0] == 1.0 and op.coupling[0] == 0.0


@pytest.mark.parametrize("parity,mode", [("even", 1.0), ("odd", 2.0)])
def test_without_erosion_the_rates_are_pure_diffusion(parity, mode):
    # CI -> 0: σ η = η'' − k² η with η(½) = 0 and η'(0) = 0 (even: cos πξ) or η(0) = 0
    # (odd: sin 2πξ), so σ = −(mode π)² − k². CI = 1e-10 shifts σ by O(1e-10).
    op = StripeOperator.build(1e-10, 0.5, 40)
    for k in (0.5, 5.0, 50.0):
        assert op.growth_rate(k, parity) == pytest.approx(-((mode * math.pi) ** 2) - k**2, rel=1e-8)


def _finite_difference_rate(ci, m, k, parity, n, turning=1.0):
    """Same equations on a uniform grid: 2nd-order central differences, trapezoid β."""
    h = 0.5 / n
    xi = np.arange(n + 1) * h
    _, s, _ = stripe_profile(xi, ci, m)
    w = np.ones_like(xi)
    w[1:] = xi[1:] / s[1:]
    g = np.zeros_like(xi)
    g[1:] = xi[1:] ** (m - 1) * s[1:]
    size = n + 1
    d1 = np.zeros((size, size))
    d2 = np.zeros((size, size))
    for j in range(1, n):
        d1[j, j - 1], d1[j, j + 1] = -1 / (2 * h), 1 / (2 * h)
        d2[j, j - 1], d2[j, j], d2[j, j + 1] = 1 / h**2, -2 / h**2, 1 / h**2
    # η'(0) by the one-sided 2nd-order difference; even parity uses the ghost η_{-1} = η_1
    d1[0, :3] = np.array([-3.0, 4.0, -1.0]) / (2 * h)
    d2[0, 0], d2[0, 1] = -2 / h**2, 2 / h**2
    trap = np.zeros((size, size))
    for j in range(1, size):
        trap[j, : j + 1] = h
        trap[j, 0] = trap[j, j] = h / 2
    beta = -turning * k**2 * trap * w[None, :]
    if parity == "odd":
        beta = beta - np.outer(np.ones(size), d1[0])
    a = d2 - k**2 * np.eye(size) + ci * (xi**m)[:, None] * d1 - ci * m * g[:, None] * beta
    b = np.eye(size)
    keep = np.arange(1, n) if parity == "odd" else np.arange(0, n)  # Dirichlet rows removed
    sigma = scipy.linalg.eigvals(a[np.ix_(keep, keep)], b[np.ix_(keep, keep)])
    return float(np.max(sigma.real))


@pytest.mark.parametrize(
    "ci,m,k,parity,turning",
    [
        (37.0, 1.0, 14.5, "odd", 1.0),
        (100.0, 0.5, 30.0, "even", 1.0),
        (60.0, 1.5, 12.0, "odd", 1.0),
        (28.0, 1.0, 13.0, "even", DINF_TURNING),
    ],
)
def test_collocation_matches_an_independent_finite_difference_solve(ci, m, k, parity, turning):
    # Richardson-extrapolated 2nd-order FD (n = 200, 400) against collocation with 96 points.
    # What remains after extrapolation is the FD's higher-order error: 2e-8, 1.4e-8 and 5e-7
    # of the rate scale max(|σ|, π²) for the first three cases (measured); 1e-5 is 20x the
    # largest. The last case checks that the turning factor enters both the same way.
    coarse = _finite_difference_rate(ci, m, k, parity, 200, turning)
    fine = _finite_difference_rate(ci, m, k, parity, 400, turning)
    extrapolated = fine + (fine - coarse) / 3
    spectral = StripeOperator.build(ci, m, turning=turning).growth_rate(k, parity)
    assert abs(spectral - extrapolated) <= 1e-5 * max(abs(spectral), math.pi**2)


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_growth_rate_converges_under_refinement(m):
    # spectral convergence: 48 -> 96 -> 144 points change σ by < 1e-7 relative (measured
    # ~1e-8 for m = 0.5, where ξ^m is not smooth at the divide, and ~1e-12 for m = 1.5)
    rates = [StripeOperator.build(100.0, m, n).growth_rate(25.0, "odd") for n in (48, 96, 144)]
    assert abs(rates[1] - rates[2]) <= 1e-7 * abs(rates[2])
    assert abs(rates[0] - rates[2]) <= 1e-6 * abs(rates[2])


def test_short_waves_are_damped():
    # beyond the fastest mode the rate falls monotonically and is negative: diffusion (−k²)
    # wins over the area feedback at short wavelengths, so max_k σ is attained at finite k
    op = StripeOperator.build(100.0, 1.0, 96)
    best = fastest_mode(100.0, 1.0, 96)
    ks = best.k * np.array([3.0, 6.0, 12.0, 24.0])
    rates = np.array([op.growth_rate(k, best.parity) for k in ks])
    assert best.sigma > 0 and np.all(rates < 0) and np.all(np.diff(rates) < 0)
    assert np.all(rates / ks**2 > -1.0 - 1e-9)  # never more damped than diffusion alone


def test_critical_ci_is_where_the_fastest_rate_vanishes():
    found = critical_ci(1.0, n=48, rtol=1e-8)
    assert abs(found.sigma) <= 1e-5
    assert (
        fastest_mode(found.ci * 0.99, 1.0, 48).sigma
        < 0
        < fastest_mode(found.ci * 1.01, 1.0, 48).sigma
    )
    # the search scans up a decade at a time: where the bracket ends does not move the root
    # beyond Brent's tolerance (1e-8 relative on log CI, so ~4e-8 relative on CI ~ 37)
    for bracket in ((1.0, 1e3), (3.0, 1e5), (20.0, 60.0)):
        other = critical_ci(1.0, n=48, rtol=1e-8, bracket=bracket)
        assert abs(other.ci - found.ci) <= 1e-6 * found.ci, bracket
    with pytest.raises(ValueError, match="does not change sign"):
        critical_ci(1.0, n=24, bracket=(1.0, 5.0))
    with pytest.raises(ValueError, match="does not change sign"):
        critical_ci(1.0, n=24, bracket=(50.0, 1e3))  # positive at the low end already
    with pytest.raises(ValueError, match="parity"):
        StripeOperator.build(10.0, 1.0, 24).growth_rate(1.0, "both")


def test_the_dinf_turning_factor_is_the_routing_small_angle_response():
    # A plane draining at angle r from due south: D∞ sends r / (π/4) of each node's flow to the
    # south-east diagonal, one cell to the side, so the mean lateral step per row is (4/π) r
    # where the flow itself moves tan r. The ratio tends to DINF_TURNING as r -> 0; at
    # r = 1e-3 the two differ by r²/3 relative (tan r = r + r³/3).
    from landvar.grid import RasterGrid
    from landvar.routing import route_dinf

    for r in (1e-3, 1e-2):
        y, x = np.mgrid[0:9, 0:9].astype(float)
        z = 100.0 + math.cos(r) * y - math.sin(r) * x  # falls towards -y and +x
        routing = route_dinf(z, RasterGrid(9, 9, 1.0))
        i = 4 * 9 + 4
        lateral = sum(
            p
            for j, p in zip(routing.receivers[i], routing.proportions[i], strict=True)
            if j >= 0 and j % 9 != 4
        )
        assert lateral / math.tan(r) == pytest.approx(DINF_TURNING, rel=r**2)


def test_turning_strengthens_the_area_feedback_only():
    # at k -> 0 the feedback vanishes (it is proportional to k²), so any turning gives the same
    # rate there; at the critical wavenumber a stronger turning destabilises
    op1 = StripeOperator.build(30.0, 1.0, 48)
    op2 = StripeOperator.build(30.0, 1.0, 48, turning=DINF_TURNING)
    assert op2.growth_rate(1e-4, "even") == pytest.approx(op1.growth_rate(1e-4, "even"), rel=1e-7)
    assert op2.growth_rate(13.0, "even") > op1.growth_rate(13.0, "even")
    with pytest.raises(ValueError, match="turning"):
        StripeOperator.build(30.0, 1.0, 48, turning=0.0)
