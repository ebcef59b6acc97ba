"""Steady states of the LEM against closed forms and exact grid identities (notes §3, §5),
plus the solver's contract: determinism, limits, pits, continuation, the netCDF layout."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import dawsn

from landvar import io
from landvar.grid import RasterGrid, interpolate_bilinear
from landvar.lem import (
    LEMParams,
    SolverPolicy,
    initial_surface,
    params_from_dataset,
    solve_steady_state,
    steady_state_residual,
)
from landvar.routing import route_dinf, specific_catchment_area

D, U = 0.005, 0.01  # the paper's values [m^2/yr], [m/yr]


def _numpy_residual(h, p):
    """R = D lap(h) - K a^m S + U from the routing module's own slope and area (independent
    of the LEM kernels)."""
    grid = p.grid
    routing = route_dinf(h, grid)
    a = specific_catchment_area(h, grid.dx)
    lap = np.zeros_like(h)
    lap[1:-1, 1:-1] = (
        h[2:, 1:-1] + h[:-2, 1:-1] + h[1:-1, 2:] + h[1:-1, :-2] - 4 * h[1:-1, 1:-1]
    ) / grid.dx**2
    r = p.D * lap - p.K * a**p.m * routing.slope.reshape(grid.shape) + p.U
    r[grid.is_outlet] = 0.0
    return r, routing


# --------------------------------------------------------------------------- K = 0


def test_poisson_square_mean_elevation():
    # -lap u = 1 on the unit square has mean 0.0351442537 (series solution, notes §5), so the
    # l x l square has mean h = 0.0351442537 U l^2 / D. The 5-point Laplacian is O(dx^2): at
    # l/dx = 100 the trapezoid mean is 3.3e-4 below (measured), inside the 0.1 % asked for.
    p = LEMParams(nx=101, ny=101, dx=1.0, m=0.5, K=0.0, D=D, U=U)
    r = solve_steady_state(p)
    assert r.converged and r.steps == 1 and r.method == "newton"
    expect = 0.0351442537 * U * 100.0**2 / D
    assert r.mean_elevation == pytest.approx(expect, rel=1e-3)
    assert r.mean_elevation == pytest.approx(r.elevation.sum() / 100.0**2, rel=1e-15)
    resid, _ = _numpy_residual(r.elevation, p)
    assert np.abs(resid).max() <= p.tol * U


# --------------------------------------------------------------------------- D = 0


@pytest.fixture(scope="module", params=[0.5, 1.0, 1.5])
def d0_state(request):
    m = request.param
    # tol 1e-11: the exact identities below are then limited by the residual, ~1e-11 relative
    p = LEMParams(nx=41, ny=37, dx=2.0, m=m, K=2e-3, D=0.0, U=U, tol=1e-11, seed=3)
    return p, solve_steady_state(p)


def test_d0_balances_erosion_and_uplift_at_every_node(d0_state):
    p, r = d0_state
    assert r.converged, r.stop_reason
    assert r.method == "d0-sweep" and r.steps > 1
    resid, routing = _numpy_residual(r.elevation, p)
    # K a^m S = U to tol at every interior node. The two residuals differ by rounding only: the
    # routing's slope (sqrt of squares) and the solver's (hypot, within 1 ulp) are within 7.5u
    # (u = 2^-53, see test_lem_kernels), a^m is the same numpy power of the same areas, each
    # product rounds once and U - K a^m S is exact (Sterbenz): <= 10u U = 1.1e-15 U on any
    # machine, inside the 1e-3 tol U = 1e-14 U allowed on top of tol
    inside = ~p.grid.is_outlet
    assert np.abs(resid[inside]).max() <= p.tol * U * (1 + 1e-3)
    assert routing.n_pits == 0 and (routing.slope.reshape(p.grid.shape)[inside] > 0).all()


def test_d0_exact_grid_identity(d0_state):
    # sum cell_area h = (U/K) dx^2 sum a^(1-m) F, F = cos r + (4 r/pi) sin r (notes §3): exact
    # for any D-infinity routed surface with K a^m S = U; the residual bound 1e-11 U makes the
    # two sides agree to ~1e-11 relative, far inside the 1e-8 asked for.
    p, r = d0_state
    grid = p.grid
    routing = route_dinf(r.elevation, grid)
    angle = routing.angle.reshape(grid.shape)
    a = specific_catchment_area(r.elevation, grid.dx)
    inside = ~grid.is_outlet
    f = np.cos(angle) + (4 * angle / np.pi) * np.sin(angle)
    lhs = np.sum(grid.cell_area * r.elevation)
    rhs = (p.U / p.K) * grid.dx**2 * np.sum(a[inside] ** (1 - p.m) * f[inside])
    assert lhs == pytest.approx(rhs, rel=1e-8)
    if p.m == 1.0:
        # m = 1: a^0 = 1, so K mean(h)/U = mean(F) over the interior nodes
        assert p.K * r.elevation[inside].mean() / p.U == pytest.approx(f[inside].mean(), rel=1e-8)


# --------------------------------------------------------------------------- stripe


def _stripe_error(ny):
    """Max relative deviation of the x-averaged middle profile of a long stripe from the
    closed form (notes §5, m = 1): h = (U l^2/D) H(xi), H(xi) = int_xi^1/2 S, S(xi) =
    sqrt(2/CI) dawsn(xi sqrt(CI/2)), xi = distance from the divide / l."""
    ell, ci = 100.0, 10.0  # CI = 10: well below the stripe's threshold (~37 for m = 1)
    dx = ell / (ny - 1)
    nx = 6 * (ny - 1) + 1  # 600 m long: the short ends' influence decays over ~l
    p = LEMParams.from_ci(ci, length=ell, nx=nx, ny=ny, dx=dx, m=1.0, D=D, U=U, tol=1e-9)
    r = solve_steady_state(p)
    assert r.converged, r.stop_reason

    def big_h(xi):
        return quad(lambda s: math.sqrt(2 / ci) * dawsn(s * math.sqrt(ci / 2)), xi, 0.5)[0]

    xi = np.abs(p.grid.y - ell / 2) / ell
    ref = np.array([big_h(x) for x in xi]) * U * ell**2 / D
    middle = slice(nx // 2 - (ny - 1) // 2, nx // 2 + (ny - 1) // 2 + 1)  # x in [250, 350] m
    profile = r.elevation[:, middle].mean(axis=1)
    return np.abs(profile - ref).max() / ref.max()


def test_stripe_reproduces_the_one_dimensional_profile_to_first_order():
    # Discretisation error, derived: along a 1-D D-infinity flow line a_num = a + dx/2 (notes
    # §3, plane) and the facet slope is the one-sided difference (h_i - h_receiver)/dx, so the
    # erosion term K a S is the continuum one evaluated dx/2 downstream of the node: the error
    # is first order, O(dx/l). Divide nodes drain wholly to one side (a tie broken by the
    # noise), also an O(dx) effect. Measured: 5.2 % at l/dx = 20, 2.6 % at 40, 1.36 % at 80
    # (ratios 1.97, 1.93): err ~ 1.05 dx/l. Checked: the error at l/dx = 40 is below 3 %
    # and halves with dx (ratio in [1.7, 2.3]).
    coarse = _stripe_error(21)
    fine = _stripe_error(41)
    assert fine < 0.03
    assert 1.7 < coarse / fine < 2.3


# --------------------------------------------------------------------------- policy, seeds


def test_unchannelled_state_does_not_depend_on_the_dt_policy():
    # CI = 10 (unchannelled). Two pseudo-time policies: SER growth capped at x10 and at
    # x1.25 per step (different paths: 37 vs ~45 steps). Converged states differ by
    # dh ~ |J^-1| |R_a - R_b| <= (0.0737 l^2/D) 2 tol U (the torsion bound of the Poisson
    # part, 0.0737 = max of -lap w = 1 on the unit square) = 3 tol max(h) here; allowed
    # 10 tol max(h) (measured ~0.01 tol). Note: a different *first* dt can select another
    # discrete state (the D-infinity divide nodes are bistable; 0.2 % apart, measured), so
    # the policies here share dt_initial.
    base = dict(nx=41, ny=41, dx=2.5, m=0.5, D=D, U=U, tol=1e-10)
    a = solve_steady_state(LEMParams.from_ci(10.0, **base, dt_growth=10.0))
    b = solve_steady_state(LEMParams.from_ci(10.0, **base, dt_growth=1.25))
    assert a.converged and b.converged
    assert not np.array_equal(a.dt_history[: b.steps], b.dt_history[: a.steps])
    top = a.elevation.max()
    assert np.abs(a.elevation - b.elevation).max() <= 10 * 1e-10 * top


def test_same_params_give_identical_arrays():
    p = LEMParams.from_ci(300.0, nx=31, ny=29, dx=2.0, m=1.0, D=D, U=U, seed=12)
    a = solve_steady_state(p)
    b = solve_steady_state(p)
    assert a.converged
    assert np.array_equal(a.elevation, b.elevation)
    assert np.array_equal(a.specific_catchment_area, b.specific_catchment_area)
    assert np.array_equal(a.residual_history, b.residual_history)
    assert np.array_equal(a.dt_history, b.dt_history)
    c = solve_steady_state(p.replace(seed=13))
    assert not np.array_equal(a.elevation, c.elevation)
    # the reported residual is the residual of the state (independent evaluation)
    resid, _ = _numpy_residual(a.elevation, p)
    assert np.abs(resid).max() / U == pytest.approx(a.residual, rel=1e-6, abs=1e-12)
    np.testing.assert_allclose(
        steady_state_residual(a.elevation, p), a.residual_field, rtol=0, atol=1e-16
    )


# --------------------------------------------------------------------------- pits


def test_interior_pits_of_the_initial_surface_do_not_stall_dt():
    # 12 single-node pits 0.5 m deep and a 5 x 5 closed depression 1 m deep on top of the
    # seeded noise (1e-3 m): the routing starts on a filled copy. The pits must fill and dt
    # must keep growing into the Newton regime; the run is capped at 300 steps (measured:
    # 120 with pits, 71 without), so a stall fails the test.
    p = LEMParams.from_ci(100.0, nx=41, ny=41, dx=2.5, m=0.5, D=D, U=U, max_steps=300)
    h0 = initial_surface(p)
    rng = np.random.default_rng(11)
    h0[rng.integers(3, 38, 12), rng.integers(3, 38, 12)] = -0.5
    h0[15:20, 22:27] = -1.0
    assert route_dinf(h0, p.grid).n_pits >= 12
    r = solve_steady_state(p, initial=h0)
    assert r.converged, r.stop_reason
    assert r.routing.n_pits == 0
    assert r.dt_history.max() >= 1e6 * p.relaxation_time()
    assert (np.diff(np.log(r.dt_history[:40])) > 0).all()  # grew at every early step


@pytest.mark.slow
def test_a_frozen_area_cycle_is_left_by_the_newton_probe():
    # The frozen-area Newton steps (routing recomputed between steps) are a fixed-point map
    # that channelisation feedback can make expanding, so that it wanders instead of
    # converging. Measured on the square at m = 0.5, CI = 1e4, seed 2: without probes,
    # max|R|/U wanders between 7e-5 and 8e-3 for the last 300 of 600 steps and never comes
    # within 60x of the tolerance; with them the area-coupled Newton steps converge (216
    # steps, 3 coupled). (The case this test used before, CI = 100 from the config's seed,
    # fell into an exact 18-step cycle at ~1e-2 until the step systems were solved by
    # right-preconditioned GMRES; on that path it converges without a probe.) A run without
    # probes that came within 10x of the tolerance would fail the first half: this test then
    # stops proving anything and says so.
    p = LEMParams.from_ci(1e4, nx=101, ny=101, dx=1.0, m=0.5, D=D, U=U, seed=2)
    no_probes = SolverPolicy(probe_stall_steps=10**9)
    cycling = solve_steady_state(p.replace(max_steps=600), policy=no_probes)
    assert not cycling.converged and cycling.residual_history.min() > 10 * p.tol
    r = solve_steady_state(p.replace(max_steps=600))
    assert r.converged, r.stop_reason
    assert r.coupled_steps >= 1 and r.probes >= 1


def test_a_wandering_run_finishes_in_physical_time():
    # wander_steps = 1, no retry and stall_residual = 1e-9 (no stall, only wandering) declare
    # every Newton-regime step without a halving a wandering: the first restarts dt, the next
    # sends the run on in physical time: dt held at transient_dt
    # relaxation times until the true residual passes. It must reach the steady state the
    # plain run reaches (a smooth CI = 100 state on a small square, unique). Two states
    # whose residuals are within tol U differ by up to ~2 tol U / |sigma_min|; the slowest
    # decay time 1/|sigma_min| is the relaxation time t_r only up to an O(1) factor (a rough
    # rate estimate), hence the bound 10 tol U t_r (1.5e-4 m here; measured 2.6e-5 m).
    # (Here without the Newton finish of the phase, tested below.)
    p = LEMParams.from_ci(100.0, nx=31, ny=31, dx=1.0, m=0.5, D=D, U=U, seed=1)
    plain = solve_steady_state(p)
    wander = dict(wander_steps=1, retries=0, stall_residual=1e-9, transient_probe_residual=0)
    r = solve_steady_state(p, policy=SolverPolicy(**wander))
    assert plain.converged and plain.transient_steps == 0
    assert r.converged, r.stop_reason
    assert r.retries == 0 and r.restarts == 1 and 0 < r.transient_steps < r.steps
    held = r.dt_history[-r.transient_steps :] / p.relaxation_time()
    np.testing.assert_allclose(held, SolverPolicy().transient_dt, rtol=1e-12)
    assert np.abs(steady_state_residual(r.elevation, p)).max() <= p.tol * U
    bound = 10 * p.tol * U * p.relaxation_time()
    assert abs(r.mean_elevation - plain.mean_elevation) <= bound
    # with the phase switched off the same run restarts dt instead
    off = solve_steady_state(p, policy=SolverPolicy(**wander, transient_dt=0))
    assert off.transient_steps == 0 and off.restarts >= 2


def test_the_physical_time_phase_is_finished_by_newton_steps():
    # The run of the test above, with the phase's Newton finish: once max|R|/U is below
    # transient_probe_residual, area-coupled steps at the Newton regime's dt converge
    # quadratically where physical time converges at the rate of the slowest mode. It must
    # end on the same steady state (same bound as above), after fewer physical-time steps,
    # every one of them at transient_dt, and with the probe's steps (at the Newton dt) last.
    p = LEMParams.from_ci(100.0, nx=31, ny=31, dx=1.0, m=0.5, D=D, U=U, seed=1)
    wander = dict(wander_steps=1, retries=0, stall_residual=1e-9)
    slow = solve_steady_state(p, policy=SolverPolicy(**wander, transient_probe_residual=0))
    r = solve_steady_state(p, policy=SolverPolicy(**wander))
    assert slow.converged and r.converged, (slow.stop_reason, r.stop_reason)
    assert r.probes > slow.probes and r.coupled_steps > slow.coupled_steps
    assert 0 < r.transient_steps < slow.transient_steps
    t_r = p.relaxation_time()
    newton_dt = min(SolverPolicy().newton_at * t_r, p.dt_max)
    assert r.dt_history[-1] == newton_dt
    physical = r.dt_history[r.steps - r.transient_steps - (r.coupled_steps - slow.coupled_steps) :]
    held = physical[physical < newton_dt] / t_r
    assert held.size == r.transient_steps
    np.testing.assert_allclose(held, SolverPolicy().transient_dt, rtol=1e-12)
    assert np.abs(steady_state_residual(r.elevation, p)).max() <= p.tol * U
    assert abs(r.mean_elevation - slow.mean_elevation) <= 10 * p.tol * U * t_r


def test_a_probe_that_does_not_pay_off_is_discarded():
    # A probe is kept only if it converges or gains probe_gain; with the gain out of reach
    # (0) and a tolerance no probe can reach (1e-300: residuals floor at round-off, ~1e-15; 1e-15
    # itself was reached once the routing's summation order changed), every
    # probe must be discarded, so the run is step for step the run without probes.
    p = LEMParams.from_ci(
        1e3, nx=31, ny=31, dx=100.0 / 30, m=0.5, D=D, U=U, max_steps=150, tol=1e-300
    )
    # probe at every stalled step
    probing = solve_steady_state(p, policy=SolverPolicy(probe_gain=0.0, probe_stall_steps=1))
    plain = solve_steady_state(p, policy=SolverPolicy(probe_stall_steps=10**9))
    assert probing.probes > 10 and plain.probes == 0
    assert probing.coupled_steps == plain.coupled_steps
    assert np.array_equal(probing.residual_history, plain.residual_history)
    assert np.array_equal(probing.elevation, plain.elevation)


def test_the_forcing_term_follows_the_residual_within_its_bounds():
    # Inexact Newton: the linear tolerance is factor * max|R|/U, clipped to
    # [floor, forcing_max]; exact values, no tolerance needed.
    pol = SolverPolicy(forcing_max=0.2)
    assert pol.forcing(1e3, 1e-6, 0.1) == 0.2
    assert pol.forcing(1e-3, 1e-6, 0.1) == 0.1 * 1e-3
    assert pol.forcing(1e-9, 1e-6, 0.1) == 1e-6


class _StubState:
    """What the probe reads of a state: max|R|, a network for the (stubbed) matrix, and areas
    for the run's record (8 x 8 grid)."""

    def __init__(self, max_residual):
        self.max_residual = max_residual
        self.area = np.ones(64)
        self.am = np.ones(64)
        self.f_signed = np.zeros(4)
        self.routing = type("R", (), {"facet": np.zeros(4, dtype=np.int8)})()


def _probe_with(monkeypatch, residuals, p):
    """Run solver._probe from max|R| = 1 whose coupled steps reach ``residuals`` in turn."""
    from landvar.lem import solver

    steps = iter(_StubState(r) for r in residuals)
    monkeypatch.setattr(solver, "system_matrix", lambda *a: None)
    monkeypatch.setattr(solver, "coupled_solve", lambda *a: (None, 0))
    monkeypatch.setattr(solver, "_trial", lambda *a: next(steps, None))
    linear = solver.LinearSolver()
    linear.preconditioner = lambda *a: None
    linear.lu, linear.age = "old LU", 3
    run = solver._Run(p, None, SolverPolicy())
    ops = type("O", (), {"interior": np.arange(4)})()
    out = solver._probe(_StubState(1.0), p, ops, linear, 1.0, run)
    return out, run, linear


def test_a_probe_may_climb_before_it_converges(monkeypatch):
    # Out of a stalled state the first Newton step can raise max|R| a hundredfold and the next
    # ones converge (measured on a 700 x 100 run: 3e-5 -> 2.8e-3 -> 3.9e-6 -> 2e-10); the
    # probe must keep going past the rise and keep the steps up to its best state, not those
    # after it.

    p = LEMParams.from_ci(1e3, nx=8, ny=8, dx=1.0, m=0.5, D=D, U=1.0, tol=1e-12)
    pol = SolverPolicy()
    assert pol.probe_patience >= 1 and pol.probe_rise > 100
    out, run, _ = _probe_with(monkeypatch, [100.0, 1e-2, 1e-5, 3e-5, 4e-5, 5e-5, 6e-5], p)
    assert out is not None and out.max_residual == 1e-5
    assert run.steps == 3 and run.residuals == [100.0, 1e-2, 1e-5]
    assert run.coupled_accepted == 3 and run.probes == 1


def test_a_probe_that_runs_away_or_gains_too_little_is_discarded(monkeypatch):

    p = LEMParams.from_ci(1e3, nx=8, ny=8, dx=1.0, m=0.5, D=D, U=1.0, tol=1e-12)
    rise = 2 * SolverPolicy().probe_rise
    for residuals in ([rise, 1e-9], [0.5, 0.6, 0.7, 0.8, 1e-9]):
        # a rise beyond probe_rise stops it at once; a best of 0.5 (gain < 10) stops it after
        # probe_patience idle steps, before the 1e-9 that a longer probe would have found
        out, run, linear = _probe_with(monkeypatch, residuals, p)
        assert out is None and run.steps == 0 and run.probes == 1
        assert (linear.lu, linear.age) == ("old LU", 3)


def test_a_kick_perturbs_only_around_the_nodes_over_tolerance_and_is_seeded():
    # A kick adds noise in [0, perturbation * kick_growth**index) within kick_radius nodes
    # (Chebyshev distance) of each node whose residual exceeds tol * U, never on an edge; the
    # same state, seed and index give the same surface, another index another one. Exact
    # comparisons: the noise is the only change.
    from landvar.lem import solver
    from landvar.lem._state import Operators, evaluate

    p = LEMParams.from_ci(1e3, nx=41, ny=31, dx=1.0, m=0.5, D=D, U=U, seed=9)
    ops = Operators.build(p.grid)
    state = evaluate(solver.initial_surface(p).ravel(), p, ops, strict=True)
    bad = [(15, 20), (2, 2)]  # one inside, one next to the edge
    f = np.zeros(p.grid.shape)
    for r, c in bad:
        f[r, c] = 10 * p.tol * p.U
    f[5, 30] = 0.5 * p.tol * p.U  # under the tolerance: no kick around it
    state = type(state)(state.h, state.routing, state.area, state.am, state.f_signed, f.ravel())
    index = 2
    pol = SolverPolicy(kick_radius=2, kick_growth=3.0)
    kicked = solver._kick(state, p, ops, index, pol)
    dh = (kicked.h - state.h).reshape(p.grid.shape)
    rows, cols = np.indices(p.grid.shape)
    near = np.zeros(p.grid.shape, dtype=bool)
    for r, c in bad:
        near |= (abs(rows - r) <= pol.kick_radius) & (abs(cols - c) <= pol.kick_radius)
    near &= ~p.grid.is_outlet
    assert np.all(dh[~near] == 0.0)
    top = p.perturbation * pol.kick_growth**index
    assert np.all(dh[near] > 0.0) and dh.max() < top and dh.max() > 0.5 * top
    again = solver._kick(state, p, ops, index, pol)
    assert np.array_equal(again.h, kicked.h)
    other = solver._kick(state, p, ops, index + 1, pol)
    assert not np.array_equal(other.h, kicked.h)


# --------------------------------------------------------------------------- contract


def test_limits_give_unconverged_results_with_a_reason():
    p = LEMParams.from_ci(1e3, nx=21, ny=21, dx=5.0, m=0.5, D=D, U=U, max_steps=3)
    r = solve_steady_state(p)
    assert not r.converged and r.steps == 3 and "max_steps=3" in r.stop_reason
    assert r.residual > p.tol
    r = solve_steady_state(p.replace(max_steps=100, max_wall_time=1e-9))
    assert not r.converged and "wall-time" in r.stop_reason
    q = LEMParams(nx=21, ny=21, dx=5.0, m=0.5, K=1e-3, D=0.0, U=U, max_steps=2)
    r = solve_steady_state(q)
    assert not r.converged and "sweep limit" in r.stop_reason


def test_continuation_from_a_steady_state_and_bad_initial():
    p = LEMParams.from_ci(100.0, nx=21, ny=25, dx=4.0, m=1.5, D=D, U=U)
    first = solve_steady_state(p)
    again = solve_steady_state(p, initial=first.elevation)
    assert again.converged and again.steps == 0
    assert np.array_equal(again.elevation, first.elevation)
    nearby = solve_steady_state(p.replace(K=p.K * 1.05), initial=first.elevation)
    assert nearby.converged and nearby.steps < first.steps
    with pytest.raises(ValueError, match="initial has shape"):
        solve_steady_state(p, initial=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="initial contains NaN"):
        solve_steady_state(p, initial=np.full(p.grid.shape, np.nan))
    with pytest.raises(ValueError, match="params must be a LEMParams"):
        solve_steady_state({"nx": 3})


def test_grid_sequencing_starts_from_the_interpolated_coarse_state():
    """initial_grid: a coarse steady state, interpolated bilinearly, starts the finer solve."""
    coarse = LEMParams.from_ci(100.0, nx=11, ny=13, dx=10.0, m=1.5, D=D, U=U)
    fine = coarse.replace(nx=21, ny=25, dx=5.0)
    start = solve_steady_state(coarse)
    assert start.converged
    seq = solve_steady_state(fine, initial=start.elevation, initial_grid=coarse.grid)
    assert seq.converged
    # the same as passing the interpolated surface on the fine grid itself
    refined = interpolate_bilinear(start.elevation, coarse.grid, fine.grid)
    same = solve_steady_state(fine, initial=refined)
    np.testing.assert_array_equal(seq.elevation, same.elevation)
    assert seq.steps == same.steps
    # the fine grid's own grid as initial_grid is plain continuation
    again = solve_steady_state(fine, initial=seq.elevation, initial_grid=fine.grid)
    assert again.steps == 0
    with pytest.raises(ValueError, match="initial_grid .* needs the same domain"):
        solve_steady_state(fine, initial=np.zeros((7, 7)), initial_grid=RasterGrid(7, 7, 5.0))
    with pytest.raises(ValueError, match=r"initial has shape \(13, 11\), initial_grid"):
        solve_steady_state(fine, initial=start.elevation, initial_grid=fine.grid)
    with pytest.raises(ValueError, match="give initial too"):
        solve_steady_state(fine, initial_grid=coarse.grid)
    with pytest.raises(ValueError, match="initial_grid must be a RasterGrid"):
        solve_steady_state(fine, initial=start.elevation, initial_grid=(13, 11))


def test_progress_callback_sees_every_step():
    p = LEMParams.from_ci(10.0, nx=21, ny=21, dx=5.0, m=1.0, D=D, U=U)
    calls = []
    r = solve_steady_state(p, progress=lambda **kw: calls.append(kw))
    assert [c["step"] for c in calls[:-1]] == list(range(1, r.steps + 1))
    assert calls[-1]["final"] is True and calls[-1]["residual"] == r.residual
    assert all({"step", "t", "dt", "residual"} <= set(c) for c in calls)


def test_dataset_round_trip(tmp_path):
    p = LEMParams.from_ci(100.0, nx=21, ny=17, dx=5.0, m=0.5, D=D, U=U, seed=4)
    r = solve_steady_state(p)
    ds = r.to_dataset()
    assert ds["elevation"].dims == ("y", "x")
    np.testing.assert_array_equal(ds["x"].values, p.grid.x)
    path = io.write_dataset(ds, tmp_path / "lem.nc", kind="lem")
    back = io.read_dataset(path, kind="lem")
    np.testing.assert_array_equal(back["elevation"].values, r.elevation)
    np.testing.assert_array_equal(back["residual_history"].values, r.residual_history)
    assert int(back["converged"]) == 1 and int(back["steps"]) == r.steps
    assert params_from_dataset(back) == p
    assert back.attrs["stop_reason"] == r.stop_reason
    assert back["elevation"].attrs["units"] == "m"


@pytest.mark.parametrize(
    "field, value",
    [
        ("min_growth", 0.9),
        ("stall_steps", -1),
        ("probe_gain", float("nan")),
        ("retries", True),
        ("kick_after", 1.5),
        ("transient_dt", 1e5),
    ],
)
def test_a_bad_policy_is_refused_with_its_field_named(field, value):
    with pytest.raises(ValueError, match=f"SolverPolicy.{field}"):
        SolverPolicy(**{field: value})


def test_solve_steady_state_refuses_a_policy_of_the_wrong_type():
    p = LEMParams(nx=11, ny=11, dx=1.0, m=0.5, K=0.0, D=D, U=U)
    with pytest.raises(ValueError, match="policy must be a SolverPolicy"):
        solve_steady_state(p, policy={"min_growth": 1.5})


def test_the_injected_policy_sets_the_dt_growth():
    # dt grows by max(SER ratio, min_growth), at most dt_growth, per accepted step: with
    # min_growth = dt_growth the early dt history is exactly geometric (ratios equal to
    # within the rounding of one product, 2 ulps)
    p = LEMParams.from_ci(100.0, nx=21, ny=21, dx=5.0, m=0.5, D=D, U=U, max_steps=10)
    p = p.replace(dt_growth=1.7)
    r = solve_steady_state(p, policy=SolverPolicy(min_growth=1.7))
    ratios = r.dt_history[1:] / r.dt_history[:-1]
    assert r.steps == 10 and np.allclose(ratios, 1.7, rtol=4.5e-16, atol=0)
    default = solve_steady_state(p)
    assert not np.allclose(default.dt_history[1:] / default.dt_history[:-1], 1.7)
