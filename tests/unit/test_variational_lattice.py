"""Lattice operators and closed forms used by the variational diagnostics."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import dawsn

from landvar.grid import check_real
from landvar.variational import closed_forms as cf
from landvar.variational import lattice as lat


def test_trapezoid_exact_for_bilinear_and_domain_measure():
    # The trapezoid rule integrates bilinear functions exactly: round-off only (1e-12).
    y = np.linspace(0.0, 3.0, 7)
    x = np.linspace(0.0, 5.0, 11)
    f = 2.0 + np.outer(y, np.ones_like(x)) + 3.0 * np.outer(y, x)
    exact = 2.0 * 15.0 + 0.5 * 9.0 * 5.0 + 3.0 * 4.5 * 12.5
    assert lat.trapezoid(f, 0.5) == pytest.approx(exact, rel=1e-12)
    assert lat.trapezoid_weights((7, 11), 0.5).sum() == pytest.approx(15.0, rel=1e-14)


def test_laplacian_and_gradient_exact_for_quadratics():
    # 5-point Laplacian and corner-averaged cell gradients are exact for quadratics/bilinears.
    dx = 0.25
    r, c = np.meshgrid(np.arange(9) * dx, np.arange(13) * dx, indexing="ij")
    h = 1.5 * r**2 - 0.5 * c**2 + 2.0 * r * c
    np.testing.assert_allclose(lat.laplacian_interior(h, dx), 2.0, rtol=1e-12)
    g = 3.0 * r - 2.0 * c + 0.7 * r * c
    grad = lat.cell_gradient(g, dx)
    rc = r[:-1, :-1] + dx / 2
    cc = c[:-1, :-1] + dx / 2
    np.testing.assert_allclose(grad[0], 3.0 + 0.7 * cc, rtol=1e-12)
    np.testing.assert_allclose(grad[1], -2.0 + 0.7 * rc, rtol=1e-12)


@pytest.mark.parametrize("shape", [(17,), (11, 14)])
def test_discrete_green_identity_is_exact(shape):
    # Summation by parts: Σ_int dx^d (f Δh − h Δf) = ∮ f ∂h/∂n when h = 0 on the boundary,
    # for arbitrary f. Round-off only (1e-12 relative to the terms' size).
    rng = np.random.default_rng(4)
    h = rng.random(shape)
    h[lat.boundary_mask(shape)] = 0.0
    f = rng.random(shape) + 0.5
    dx = 0.3
    w = dx ** len(shape)
    lhs = w * np.sum(lat.interior(f) * lat.laplacian_interior(h, dx)) - w * np.sum(
        lat.interior(h) * lat.laplacian_interior(f, dx)
    )
    rhs = lat.boundary_flux(f, h, dx)
    scale = w * np.sum(np.abs(lat.interior(f) * lat.laplacian_interior(h, dx)))
    assert abs(lhs - rhs) <= 1e-12 * scale


def test_boundary_flux_orders():
    # order 2 is exact for quadratics, order 1 is not (error dx·h''/2 per unit boundary)
    y = np.linspace(0.0, 2.0, 21)
    h = y * (2.0 - y)  # h'(0) = 2, h'(2) = −2: outward derivatives −2 and −2
    f = np.ones_like(y)
    assert lat.boundary_flux(f, h, 0.1, order=2) == pytest.approx(-4.0, rel=1e-12)
    assert lat.boundary_flux(f, h, 0.1, order=1) == pytest.approx(-4.0 + 2 * 0.1, rel=1e-12)
    with pytest.raises(ValueError, match="order"):
        lat.boundary_flux(f, h, 0.1, order=3)


def test_field_validation_names_parameter():
    with pytest.raises(ValueError, match="elevation"):
        lat.as_field(np.zeros((2, 5)))
    with pytest.raises(ValueError, match="NaN"):
        lat.as_field(np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="K"):
        check_real(-1.0, "K", positive=True)


def test_stripe_profile_matches_dawson_for_m1():
    # notes §5: m = 1 slope S = sqrt(2/CI) dawsn(ξ sqrt(CI/2)); the ODE is solved at rtol 1e-13.
    xi = np.linspace(0.0, 0.5, 51)
    for ci in (5.0, 50.0, 500.0):
        H, S, H2 = cf.stripe_profile(xi, ci, 1.0)
        np.testing.assert_allclose(S, np.sqrt(2 / ci) * dawsn(xi * np.sqrt(ci / 2)), atol=1e-12)
        assert H[-1] == 0.0
        # H(ξ) = ∫_ξ^½ S with the analytic S (adaptive quadrature at 1e-13): agree to 1e-11
        exact_s = lambda t, c=ci: np.sqrt(2 / c) * dawsn(t * np.sqrt(c / 2))  # noqa: E731
        for k in (0, 10, 25, 40):
            ref = quad(exact_s, xi[k], 0.5, epsabs=1e-14, epsrel=1e-13)[0]
            assert H[k] == pytest.approx(ref, abs=1e-11)
    # H'' returned equals −dS/dξ: second-order central differences on 4001 points (m = 0.5,
    # where ξ^m is not smooth at 0, so the first points are left out); FD error ~1e-6.
    fine = np.linspace(0.0, 0.5, 4001)
    _, S, H2 = cf.stripe_profile(fine, 20.0, 0.5)
    dS = np.gradient(S, fine)
    np.testing.assert_allclose(-dS[20:-1], H2[20:-1], atol=1e-5)


def test_stripe_profile_ci0_is_parabola():
    # CI = 0: H = (1/4 − ξ²)/2 exactly (pure diffusion); the integrator is accurate to 1e-13.
    xi = np.linspace(0.0, 0.5, 21)
    H, S, _ = cf.stripe_profile(xi, 0.0, 0.5)
    np.testing.assert_allclose(H, (0.25 - xi**2) / 2, atol=1e-13)
    np.testing.assert_allclose(S, xi, atol=1e-13)


def test_poisson_series_value():
    # notes §5: mean u = 0.0351442537 on the unit square; 2001 terms converge to ~3e-12.
    assert cf.poisson_square_mean() == pytest.approx(0.0351442537, abs=1e-10)


def test_disc_elevation_slope_consistent():
    # |h'| of the closed form equals (U/K)(r/2)^(-m): FD check to 1e-7 (central, step 1e-5).
    r = np.linspace(0.2, 0.9, 8)
    for m in (0.5, 1.0, 1.5):
        dh = (
            cf.disc_d0_elevation(r + 1e-5, 1.0, m, 0.01, 1e-3)
            - cf.disc_d0_elevation(r - 1e-5, 1.0, m, 0.01, 1e-3)
        ) / 2e-5
        np.testing.assert_allclose(-dh, cf.disc_d0_slope(r, m, 0.01, 1e-3), rtol=1e-7)
        assert cf.disc_d0_elevation(1.0, 1.0, m, 0.01, 1e-3) == pytest.approx(0.0, abs=1e-12)
