"""The discrete stripe (landvar.stability.discrete): its base state against the 1-D discrete
equations and the LEM's own residual, its wrapped evaluation against the LEM on a tiled long
domain, and its transient growth rates against closed forms and the continuum theory."""

import math

import numpy as np
import pytest

from landvar.lem import LEMParams, steady_state_residual
from landvar.stability import critical_ci
from landvar.stability.continuum import DINF_TURNING
from landvar.stability.discrete import (
    PeriodicStripe,
    TransientSearch,
    critical_ci_discrete,
    dominant_wavelength,
    perturbation_growth,
)

WIDTH = 100.0


def _one_dimensional_base(ny, ci, m, D=0.005, U=0.01):
    """The x-invariant discrete steady state written out by hand: every node drains to its
    cardinal neighbour away from the divide (between rows ny/2 - 1 and ny/2), a = dx times the
    number of rows from the divide to the node (itself included), slope (h_i - h_r) / dx."""
    dx = WIDTH / (ny - 1)
    K = ci * D / WIDTH ** (m + 1)
    half = ny // 2
    a = np.zeros((ny, ny))
    rhs = np.zeros(ny)
    a[0, 0] = a[-1, -1] = 1.0
    for j in range(1, ny - 1):
        down, rows = (j - 1, half - j) if j < half else (j + 1, j - half + 1)
        am = (rows * dx) ** m
        a[j, j - 1] += D / dx**2
        a[j, j + 1] += D / dx**2
        a[j, j] += -2 * D / dx**2 - K * am / dx
        a[j, down] += K * am / dx
        rhs[j] = -U
    return np.linalg.solve(a, rhs)


@pytest.mark.parametrize("ci,m", [(0.0, 1.0), (20.0, 0.5), (35.0, 1.5)])
def test_base_state_solves_the_one_dimensional_discrete_equations(ci, m):
    # two solves of the same 40 x 40 linear system: they agree to round-off (rtol 1e-12)
    stripe = PeriodicStripe(40, 5, WIDTH, m, ci)
    base = stripe.base_state()
    assert base.shape == (40, 5)
    assert np.all(base == base[:, :1])  # x-invariant
    np.testing.assert_allclose(base[:, 0], _one_dimensional_base(40, ci, m), rtol=1e-12)


def test_base_state_is_a_steady_state_of_the_lem_on_a_long_domain():
    # Tiled along x onto the LEM's own (non-periodic) grid, the base is steady in every column
    # the short edges do not reach: columns 0 and nx-1 are outlets, columns 1 and nx-2 drain
    # into them; from column 2 inwards routing, areas and the Laplacian are the stripe's. The
    # self-routed residual is round-off (~1e-12 U), bounded by 1e-10 U.
    stripe = PeriodicStripe(30, 1, WIDTH, 1.0, 25.0)
    column = stripe.base_state()[:, 0]
    nx = 40
    params = LEMParams(nx=nx, ny=30, dx=stripe.dx, m=1.0, K=stripe.K, D=stripe.D, U=stripe.U)
    tiled = np.repeat(column[:, None], nx, axis=1)
    tiled[:, 0] = tiled[:, -1] = 0.0
    residual = steady_state_residual(tiled, params)
    assert np.max(np.abs(residual[:, 2:-2])) <= 1e-10 * stripe.U
    assert np.max(np.abs(residual[:, 1])) > 1e-3 * stripe.U  # the end columns are not steady


def test_wrapped_evaluation_is_the_lem_on_a_tiled_long_domain():
    # A surface periodic in x (base plus a seeded perturbation of 1 % of its relief), tiled
    # five times onto the LEM's non-periodic grid: in the middle tile the LEM's residual is the
    # wrapped one, since no flow path reaches from the ends across two tiles (the perturbation
    # turns the flow by at most a few cells). Same operations, other summation order: 1e-9 U.
    stripe = PeriodicStripe(24, 12, WIDTH, 1.0, 30.0)
    base = stripe.base_state()
    rng = np.random.default_rng(3)
    h = (
        base
        + 0.01
        * base.max()
        * rng.uniform(-1, 1, base.shape)
        * np.sin(np.linspace(0, np.pi, 24))[:, None]
    )
    h[0] = h[-1] = 0.0
    wrapped, area = stripe.evaluate(h)
    tiles = 5
    long = np.concatenate([np.zeros((24, 1)), np.tile(h, (1, tiles)), np.zeros((24, 1))], 1)
    params = LEMParams(
        nx=long.shape[1], ny=24, dx=stripe.dx, m=1.0, K=stripe.K, D=stripe.D, U=stripe.U
    )
    lem = steady_state_residual(long, params)
    middle = slice(1 + 2 * 12, 1 + 3 * 12)
    np.testing.assert_allclose(lem[:, middle], wrapped, rtol=0, atol=1e-9 * stripe.U)
    assert np.max(np.abs(wrapped)) > 1e-2 * stripe.U  # the check is not vacuous


def test_without_erosion_the_rate_is_the_discrete_laplacian_under_implicit_euler():
    # K = 0: the step is exact linear implicit Euler, so the slowest (x-invariant) mode of the
    # discrete Laplacian, λ = -4 (ny-1)² sin²(π / (2 (ny-1))) l²/D, decays per step by
    # 1 / (1 - dt λ). The next mode decays ≥ 3x faster: over the fitted window [0.5, 1] its
    # share is e^-15, so the fitted rate is exact to ~1e-6 (bound 1e-5 relative).
    ny, dt = 30, 5e-3
    growth = perturbation_growth(PeriodicStripe(ny, 8, WIDTH, 1.0, 0.0), t_end=1.0, dt=dt)
    lam = -4 * (ny - 1) ** 2 * math.sin(math.pi / (2 * (ny - 1))) ** 2
    assert growth.rate == pytest.approx(-math.log(1 - dt * lam) / dt, rel=1e-5)
    assert growth.rate == pytest.approx(growth.rate_early, rel=1e-5)


def test_growth_rate_is_homogeneous_in_the_perturbation_size():
    # The area response is homogeneous of degree one near the base: the rate must not depend
    # on the amplitude. Measured on this stripe (σ ≈ 19): 1e-4 of the relief gives 2.5 % less
    # (the facet slopes' quadratic terms), 1e-9 a third less (the squared cross-slope falls
    # under the squared slope's round-off and the flow stays cardinal); 1e-6 (the default) and
    # 1e-7 agree to 2e-5. Bound: 1e-3 relative.
    stripe = PeriodicStripe(30, 58, WIDTH, 1.0, 32.0)
    rates = [
        perturbation_growth(stripe, t_end=0.6, dt=5e-3, amplitude=a).rate for a in (1e-6, 1e-7)
    ]
    assert rates[0] > 0  # above the threshold: the feedback is there to be measured
    assert rates[1] == pytest.approx(rates[0], rel=1e-3)


def test_threshold_does_not_depend_on_the_step():
    # A direction of zero growth is a fixed point of the linearly implicit step for every dt,
    # so CI_cr moves only through the finite run (the next mode's decay within t_end): halving
    # dt changes it by < 0.5 % (measured 0.05-0.4 % on the default grids).
    def stripe(ci):
        return PeriodicStripe(30, 58, WIDTH, 1.0, ci)

    found = [
        critical_ci_discrete(
            stripe, bracket=(15.0, 45.0), search=TransientSearch(dt=dt, t_end=0.8, rtol=1e-4)
        ).ci
        for dt in (1e-2, 5e-3)
    ]
    assert found[0] == pytest.approx(found[1], rel=5e-3)


def test_discrete_threshold_approaches_the_dinf_continuum_theory():
    # The physics this module exists for: the discrete stripe channelizes near the continuum
    # threshold with D∞'s 4/π turning (27.80 for m = 1), ~25 % below the continuum's 36.93.
    # At 29 cells (dx = 3.4 m) the lattice still lowers it by ~4 % (measured 26.6; 27.0 at
    # 39 cells, 27.5 at 99, 27.8 at 199): within 8 % of the D∞ theory, and > 20 % below the
    # continuum's. The confirming transients decay below and grow above.
    dinf = critical_ci(1.0, n=32, bracket=(10.0, 60.0), turning=DINF_TURNING).ci
    continuum = critical_ci(1.0, n=32, bracket=(10.0, 60.0)).ci

    def stripe(ci):
        return PeriodicStripe(30, 58, WIDTH, 1.0, ci)

    found = critical_ci_discrete(
        stripe, bracket=(15.0, 45.0), search=TransientSearch(dt=1e-2, t_end=0.8, rtol=1e-3)
    )
    assert found.ci == pytest.approx(dinf, rel=0.08)
    assert found.ci < 0.8 * continuum
    assert found.below.rate < 0 < found.above.rate
    assert 0.25 * WIDTH < found.wavelength < 0.7 * WIDTH


def test_dominant_wavelength_of_a_sampled_mode():
    x = np.arange(40) * 0.5
    v = np.outer(np.ones(6), np.cos(2 * np.pi * x / 5.0)) + 0.1
    assert dominant_wavelength(v, 0.5) == pytest.approx(5.0)
    assert dominant_wavelength(np.ones((6, 40)), 0.5) == math.inf


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(ny=41), "even"),
        (dict(nx=2), "nx must be 1"),
        (dict(ci=-1.0), "ci must be"),
        (dict(width=0.0), "width must be"),
    ],
)
def test_bad_stripes_are_refused(kwargs, match):
    args = dict(ny=40, nx=5, width=WIDTH, m=1.0, ci=10.0) | kwargs
    with pytest.raises(ValueError, match=match):
        PeriodicStripe(**args)


def test_a_bracket_without_a_sign_change_is_refused():
    with pytest.raises(ValueError, match="does not change sign"):
        critical_ci_discrete(
            lambda ci: PeriodicStripe(20, 38, WIDTH, 1.0, ci),
            bracket=(2.0, 5.0),
            search=TransientSearch(dt=1e-2, t_end=0.4),
        )


def test_fourier_step_solver_matches_the_sparse_solve_of_the_whole_field():
    # brute force: (I - dt J0) built on the whole periodic field and solved by sparse LU; the
    # FFT-split solve must give the same field to round-off (1e-12 of its scale)
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    from landvar.stability.discrete import _implicit_solver

    for nx in (7, 8):
        stripe = PeriodicStripe(16, nx, WIDTH, 1.0, 30.0)
        _, area = stripe.evaluate(stripe.base_state())
        dt = 3e-3 * stripe.time_scale
        rhs = np.random.default_rng(nx).uniform(-1, 1, (16, nx))
        rhs[0] = rhs[-1] = 0.0
        full = sp.identity(16 * nx, format="csc") - dt * stripe.frozen_jacobian(area)
        expected = spsolve(full.tocsc(), rhs.ravel()).reshape(16, nx)
        got = _implicit_solver(stripe, area[:, :1], dt)(rhs)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
