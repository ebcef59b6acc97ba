"""landvar.lem.evolve: the physical-time evolution, against an explicit fine-step reference."""

import numpy as np
import pytest

from landvar.lem import LEMParams, SolverPolicy, evolve, solve_steady_state, steady_state_residual


def _params(**changes):
    base = dict(nx=21, ny=21, dx=1.0, m=0.5, D=0.005, U=0.01, seed=3, max_steps=10_000)
    base.update(changes)
    return LEMParams.from_ci(10.0, **base)


def _dome(p):
    """A smooth positive surface with h = 0 on the edges (no pits, one divide)."""
    y, x = np.mgrid[0 : p.ny, 0 : p.nx].astype(float)
    lx, ly = (p.nx - 1), (p.ny - 1)
    # asymmetric in x and y: on a surface symmetric about a midline, facets tie along it and
    # round-off picks the side, so the explicit reference itself stops converging in dt
    tilt = 1.0 + 0.1 * x / lx + 0.07 * y / ly
    return 2.0 * np.sin(np.pi * x / lx) * np.sin(np.pi * y / ly) * tilt


def _explicit(p, h, t_end, steps):
    """Forward Euler with the residual routed on each surface: a reference independent of the
    implicit step (same discrete right-hand side, no linear solves)."""
    h = h.copy()
    dt = t_end / steps
    for _ in range(steps):
        h += dt * steady_state_residual(h, p)
    return h


def test_evolve_is_first_order_in_dt_against_a_fine_explicit_reference():
    p0 = _params()
    tr = p0.relaxation_time()
    t_end = 0.4 * tr
    h0 = _dome(p0)
    # explicit step 2e-4 relaxation times (~0.5 yr): first-order itself, its error is ~2 % of
    # the implicit run's at dt = 0.01 relaxation times, and it is stable (diffusion needs
    # dt < dx^2 / (4 D) = 50 yr; erosion dt < dx / (K a^m) > 100 yr here)
    ref = _explicit(p0, h0, t_end, 2000)
    errors = []
    for steps in (20, 40):
        r = evolve(p0.replace(max_steps=steps), h0, t_end / steps)
        assert r.steps == steps and not r.converged
        assert r.time == pytest.approx(t_end, rel=1e-12)
        errors.append(float(np.abs(r.elevation - ref).max()))
    # backward Euler with lagged areas is first-order: halving dt halves the error (1.6-2.5
    # allows the second-order terms at these dt and the reference's own error, ~2 % of e[1])
    ratio = errors[0] / errors[1]
    assert 1.6 < ratio < 2.5, (errors, ratio)
    # and the error is small against the change of the surface over the run
    assert errors[1] < 0.02 * float(np.abs(ref - h0).max())


def test_evolve_reaches_the_steady_state_and_stops_there():
    p = _params(max_steps=4000)
    steady = solve_steady_state(p)
    assert steady.converged
    start = steady.elevation * 1.02  # a 2 % uplifted copy relaxes back
    seen = []
    r = evolve(p, start, 0.05 * p.relaxation_time(), observe=lambda h: seen.append(h.copy()))
    assert r.converged and "tol" in r.stop_reason
    assert len(seen) == r.steps == r.transient_steps
    np.testing.assert_array_equal(seen[-1].reshape(p.grid.shape), r.elevation)
    # two surfaces passing the test differ by at most ~tol * U * t_r (the slowest mode's
    # rate is ~1/t_r); 10x that for the mean
    gap = abs(r.elevation.mean() - steady.elevation.mean())
    assert gap < 10 * p.tol * p.U * p.relaxation_time()


@pytest.mark.parametrize(
    ("changes", "dt", "message"),
    [
        ({"K": 0.0}, 10.0, "K > 0 and D > 0"),
        ({}, 0.0, "positive number"),
        ({}, -5.0, "positive number"),
        ({}, float("nan"), "positive number"),
        ({}, 1e12, "newton_at"),
    ],
)
def test_evolve_rejects_what_it_cannot_follow(changes, dt, message):
    p = _params()
    if changes:
        p = LEMParams(nx=21, ny=21, dx=1.0, m=0.5, D=0.005, U=0.01, **changes)
    with pytest.raises(ValueError, match=message):
        evolve(p, np.zeros(p.grid.shape), dt)


def test_policy_default_of_the_physical_phase_is_a_valid_evolve_step():
    p = _params(max_steps=3)
    dt = SolverPolicy().transient_dt * p.relaxation_time()
    assert evolve(p, _dome(p), dt).steps == 3
