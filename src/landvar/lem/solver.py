"""Steady states of ``dh/dt = D lap(h) - K a^m S(h) + U`` (h = 0 on the edges).

Every solver here ends on one test: ``max|R| <= tol * U`` for the residual ``R`` of the
*unsplit* steady-state equation, evaluated with the routing of the state itself (D-infinity
facets and areas recomputed from it; ``_kernels.residual``). Nothing else counts as converged.

``K > 0, D > 0``: pseudo-transient continuation (PTC), one :class:`_Attempt` at a time.

1. **Step.** Backward Euler on the coupled equation, ``(I/dt - J) delta = F(h)``, with ``J``
   the sparse Jacobian of ``F`` with the routing (facets and areas) frozen and the routing
   recomputed after the step. The linear system is solved inexactly (GMRES, right-
   preconditioned by the LU of an earlier step, to the forcing tolerance of
   :meth:`SolverPolicy.forcing`; a fresh LU when that fails). At large dt the step is a
   fixed-point iteration over the routing (solve for h with the previous areas), not Newton.
2. **dt.** Switched evolution relaxation, ``dt * ||F_old|| / ||F_new||`` (RMS), growing by at
   least ``min_growth`` and at most ``dt_growth`` per step, up to ``dt_max``. A step is
   rejected only if unusable (non-finite or unroutable; dt is then quartered), never for
   raising the residual: the areas jump where a facet switches, and refusing such steps pins
   a run on the switch.
3. **Newton regime** (dt beyond ``newton_at`` relaxation times). Near the end each step first
   tries the *area-coupled* Newton step (its Jacobian also holds the areas' dependence on h
   through the facet split; ``_state.coupled_solve``), kept if it lowers the RMS residual.
4. **Progress watch** (:class:`_Watch`: the best max|R| and when it last halved). A stalled
   stretch triggers, in this order of residual: a *probe* (a few area-coupled Newton steps from
   its best state, kept only if they pay off, else the run is as before); a *stall restart*
   of dt at ``restart_dt`` (the surface moves on physically); after futile restarts a seeded
   *kick* of the surface around the nodes over the tolerance (a sliding mode: no root on
   either side of a facet switch); and, if the run wanders far from convergence, a *retry*:
   a new attempt from the initial surface with tighter linear solves.
5. **Physical time.** If the retry wanders too, dt restarts once; if it wanders on after that,
   the run goes on from its current surface with
   dt held at ``transient_dt`` relaxation times: backward Euler with the areas lagged one
   step, which follows the landscape's own evolution towards a steady state it would reach
   (the large-dt iteration can settle on unstable ones, or on none). Once that evolution is
   within ``transient_probe_residual`` of a steady state, probes (area-coupled Newton steps
   at the Newton regime's dt) finish it: physical time converges only linearly.

``K = 0``: the Poisson problem is linear and its Jacobian exact: the same iteration with
``dt = dt_max`` from the first step (one Newton step). ``D = 0``: ``K a^m S = U`` is solved node
by node from the outlets up with the routing of the previous sweep, sweeps repeated with the
routing recomputed until the residual test passes.

Pits: the PTC steps use the *signed* slope of the routed facet (so that pits fill), the test
the physical slope ``max(s, 0)``; a zero of the signed residual has no pits (there F >= U > 0),
so both residuals have the same zeros. Steady states at high CI are not unique: the one reached
depends on the seed and the path, and both are part of its provenance. Why each mechanism
exists, with the cases that showed it, is in ``docs/solver.md``.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.ndimage import binary_dilation

from landvar.grid import RasterGrid, interpolate_bilinear, same_extent
from landvar.lem import _kernels
from landvar.lem._state import (
    LinearSolver,
    Operators,
    State,
    coupled_solve,
    evaluate,
    system_matrix,
)
from landvar.lem.params import LEMParams
from landvar.lem.policy import SolverPolicy
from landvar.lem.result import LEMResult
from landvar.routing import FlowRouting
from landvar.routing.dinf import FACET_CARDINAL_OFFSET, FACET_DIAGONAL_OFFSET

#: Separates the kicks' random stream from the initial surface's.
KICK_STREAM = 0x6B69636B

ProgressCallback = Callable[..., None]

log = logging.getLogger(__name__)


def initial_surface(params: LEMParams) -> NDArray[np.float64]:
    """The seeded initial surface: ``perturbation * U(0, 1)`` inside, 0 on the edges [m]."""
    rng = np.random.default_rng(params.seed)
    h = params.perturbation * rng.random(params.grid.shape)
    h[params.grid.is_outlet] = 0.0
    return h


def _initial(
    params: LEMParams, initial: ArrayLike | None, initial_grid: RasterGrid | None = None
) -> NDArray[np.float64]:
    if initial is None:
        if initial_grid is not None:
            raise ValueError("initial_grid is the grid of initial: give initial too")
        return initial_surface(params).ravel()
    if initial_grid is not None and not isinstance(initial_grid, RasterGrid):
        raise ValueError(f"initial_grid must be a RasterGrid, got {type(initial_grid).__name__}")
    arr = np.asarray(initial)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"initial must be a real numeric array, got dtype {arr.dtype}")
    grid = params.grid if initial_grid is None else initial_grid
    if arr.shape != grid.shape:
        which = "the grid" if initial_grid is None else "initial_grid"
        raise ValueError(f"initial has shape {arr.shape}, {which} (ny, nx) is {grid.shape}")
    h = np.array(arr, dtype=np.float64)
    if not np.isfinite(h).all():
        raise ValueError("initial contains NaN or infinite values")
    if grid != params.grid:
        if not same_extent(grid, params.grid):
            raise ValueError(
                f"initial_grid spans {grid.length_x:g} m x {grid.length_y:g} m, the run's grid "
                f"{params.grid.length_x:g} m x {params.grid.length_y:g} m: grid sequencing "
                "needs the same domain"
            )
        h = interpolate_bilinear(h, grid, params.grid)
    h[params.grid.is_outlet] = 0.0
    return h.ravel()


def steady_state_residual(elevation: ArrayLike, params: LEMParams) -> NDArray[np.float64]:
    """Residual ``R = D lap(h) - K a^m S + U`` [m/yr] of a surface, routed on itself.

    ``S`` is the physical (>= 0) slope of the routed facet evaluated on ``elevation``; ``R`` is 0
    on the edge nodes. This is the quantity the convergence test bounds by ``tol * U``.
    """
    h = _initial(params, elevation)
    state = evaluate(h, params, Operators.build(params.grid), strict=True)
    return state.f.reshape(params.grid.shape)


def routed_residual(
    elevation: ArrayLike,
    grid: RasterGrid,
    routing: FlowRouting,
    area: ArrayLike,
    *,
    D: float,
    K: float,
    U: float,
    m: float,
    signed: bool = False,
) -> NDArray[np.float64]:
    """Residual ``D lap(h) - K a^m S + U`` [m/yr] with a given routing and contributing area.

    The same discrete operator as :func:`steady_state_residual` (5-point Laplacian, the slope of
    each node's routed facet, ``a = A / dx``), for callers that route or accumulate differently
    (e.g. a grid that wraps, :mod:`landvar.stability.discrete`). ``routing`` supplies the facets
    on ``grid``; ``area`` [m^2] is the contributing area of every node. 0 on edge nodes.
    """
    h = np.ascontiguousarray(elevation, dtype=np.float64).ravel()
    am = (np.ascontiguousarray(area, dtype=np.float64).ravel() / grid.dx) ** m
    nx = grid.nx
    fc = FACET_CARDINAL_OFFSET.astype(np.int64)
    fd = FACET_DIAGONAL_OFFSET.astype(np.int64)
    off_c = np.ascontiguousarray(fc[:, 0] * nx + fc[:, 1])
    off_d = np.ascontiguousarray(fd[:, 0] * nx + fd[:, 1])
    out = _kernels.residual(
        h, grid.ny, nx, grid.dx, D, K, U, am, routing.facet, off_c, off_d, signed
    )
    return out.reshape(grid.shape)


class _Run:
    """What outlives an attempt: histories, counters, limits, progress reports."""

    def __init__(
        self,
        params: LEMParams,
        progress: ProgressCallback | None,
        policy: SolverPolicy,
        observe: Callable[[NDArray[np.float64]], None] | None = None,
    ) -> None:
        self.params = params
        self.policy = policy
        self.progress = progress
        self.observe = observe  # sees each accepted surface (flat, read-only use)
        self.start = time.monotonic()
        self.residuals: list[float] = []
        self.dts: list[float] = []
        self.objectives: list[float] = []  # J = dx² Σ a^(1−m) over the interior, per step
        self._inside = ~params.grid.is_outlet.ravel()
        self.time = 0.0
        self.steps = 0
        self.rejected = 0
        self.coupled_accepted = 0
        self.restarts = 0
        self.probes = 0
        self.kicks = 0
        self.retries = 0
        self.transient_steps = 0
        self.linears: list[LinearSolver] = []  # one per attempt

    def record(self, state: State, dt: float) -> None:
        residual = state.max_residual / self.params.U
        self.residuals.append(residual)
        self.dts.append(dt)
        # a^(1−m) = a / a^m, with the a^m the state already holds (no second power per node)
        dx, inside = self.params.grid.dx, self._inside
        a = state.area[inside] / dx
        self.objectives.append(dx**2 * float(np.sum(a / state.am[inside])))
        self.steps += 1
        if self.observe is not None:
            self.observe(state.h)
        if self.progress is not None:
            self.progress(step=self.steps, t=self.time, dt=dt, residual=residual)

    def limit_reason(self) -> str | None:
        """Why the run must stop now (step or wall-time limit), or None."""
        p = self.params
        if self.steps >= p.max_steps:
            return f"step limit max_steps={p.max_steps} reached"
        if time.monotonic() - self.start > p.max_wall_time:
            return f"wall-time limit max_wall_time={p.max_wall_time:g} s reached"
        return None

    def result(self, state: State, converged: bool, reason: str, method: str) -> LEMResult:
        p = self.params
        grid = p.grid
        wall = time.monotonic() - self.start
        if self.progress is not None:
            self.progress(
                step=self.steps,
                t=self.time,
                dt=self.dts[-1] if self.dts else 0.0,
                residual=state.max_residual / p.U,
                final=True,
            )
        return LEMResult(
            params=p,
            elevation=state.h.reshape(grid.shape).copy(),
            contributing_area=state.area.reshape(grid.shape).copy(),
            specific_catchment_area=(state.area / grid.dx).reshape(grid.shape),
            routing=state.routing,
            residual=state.max_residual / p.U,
            residual_field=state.f.reshape(grid.shape).copy(),
            residual_history=np.array(self.residuals),
            dt_history=np.array(self.dts),
            objective_history=np.array(self.objectives),
            time=self.time,
            converged=converged,
            steps=self.steps,
            rejected_steps=self.rejected,
            stop_reason=reason,
            method=method,
            wall_time=wall,
            coupled_steps=self.coupled_accepted,
            restarts=self.restarts,
            probes=self.probes,
            kicks=self.kicks,
            retries=self.retries,
            transient_steps=self.transient_steps,
            factorizations=sum(linear.factorizations for linear in self.linears),
        )


class _Watch:
    """Progress of max|R|: the best value and the step at which it last halved.

    ``see(value, step, hold=True)`` counts as progress whatever the value (used outside the
    Newton regime, where stalls are not judged).
    """

    def __init__(self, value: float, step: int) -> None:
        self.best = value
        self.since = step

    def see(self, value: float, step: int, hold: bool = False) -> bool:
        """Record ``value`` at ``step``; True if it is progress (the best halved, or ``hold``)."""
        if hold or value <= 0.5 * self.best:
            self.best = min(self.best, value)
            self.since = step
            return True
        return False

    def idle(self, step: int) -> int:
        """Steps since the last progress."""
        return step - self.since


#: What ends an attempt's iteration.
_CONVERGED, _STOPPED, _WANDERING = "converged", "stopped", "wandering"


class _Attempt:
    """One PTC iteration from a surface (the initial one, or with ``transient`` the surface
    a wandering run reached, stepped in physical time); constructing it is its reset.

    ``iterate()`` runs it until it converges, must stop (limits, repeated unusable steps), or
    wanders while the run may still retry; ``state`` and ``reason`` then say where and why.
    """

    def __init__(
        self,
        run: _Run,
        ops: Operators,
        h0: NDArray[np.float64],
        forcing: float,
        transient: bool = False,
        newton_finish: bool = True,
    ):
        p, pol = run.params, run.policy
        self.run, self.p, self.pol, self.ops = run, p, pol, ops
        self.forcing = forcing
        # a physical-time attempt holds dt at a fraction of the relaxation time throughout
        self.transient = transient
        self.dt_cap = pol.transient_dt * p.relaxation_time() if transient else p.dt_max
        if transient:
            self.dt = self.dt_cap
        elif p.dt_initial > 0:
            self.dt = p.dt_initial
        elif p.K == 0:
            self.dt = p.dt_max  # linear problem, exact Jacobian: Newton from the start
        else:
            self.dt = min(pol.dt0_fraction * p.relaxation_time(), p.dt_max)
        self.newton_dt = min(pol.newton_at * p.relaxation_time(), p.dt_max)
        self.state = evaluate(h0, p, ops, strict=True)
        self.linear = LinearSolver()
        run.linears.append(self.linear)
        self.rejections = 0
        self.cooldown = 0  # frozen-area steps before the next coupled try
        value = self.state.max_residual
        self.stall = _Watch(value, run.steps)  # stall restarts, wandering
        self.probe_watch = _Watch(value, run.steps)
        self.window = self.state  # best state since the probe watch last progressed
        self.restart_best, self.futile = math.inf, 0  # restarts that came back no better
        self.wander_restarted = False  # a dt restart out of wandering was tried
        # physical time: area-coupled probes once close to a steady state (None: never)
        self.finish_tried: float | None = -math.inf if transient and newton_finish else None
        self.reason = ""

    @property
    def converged(self) -> bool:
        return self.state.max_residual <= self.p.tol * self.p.U

    def iterate(self) -> str:
        run = self.run
        while True:
            reason = run.limit_reason()
            if reason:
                return self._end(_STOPPED, reason)
            new = self._step()
            if new is None:
                run.rejected += 1
                self.rejections += 1
                if self.rejections >= self.pol.max_rejections:
                    reason = (
                        f"{self.pol.max_rejections} consecutive failed steps at dt={self.dt:.3g} yr"
                    )
                    return self._end(_STOPPED, reason)
                self.dt *= 0.25
                continue
            self._accept(new)
            if self.converged:
                return self._end(_CONVERGED, f"max|R|/U <= tol={self.p.tol:g}")
            if self.transient:
                self._finish_by_newton()
                if self.converged:
                    return self._end(_CONVERGED, f"max|R|/U <= tol={self.p.tol:g}")
                continue
            newton = self.dt >= self.newton_dt
            self._probe_if_stalled(newton)
            if self.converged:
                return self._end(_CONVERGED, f"max|R|/U <= tol={self.p.tol:g}")
            if self._stalled(newton) == _WANDERING:
                return self._end(_WANDERING, "wandering")

    def _end(self, outcome: str, reason: str) -> str:
        self.reason = reason
        return outcome

    def _step(self) -> State | None:
        """The next state: the area-coupled step if due and it pays, else the frozen-area one."""
        p, pol, ops, state = self.p, self.pol, self.ops, self.state
        mat = system_matrix(state, p, ops, 1.0 / self.dt)
        rhs = state.f_signed[ops.interior]
        coupled_due = (
            p.K > 0
            and self.dt >= self.newton_dt
            and self.cooldown == 0
            and state.max_residual <= pol.coupled_residual * p.U
        )
        if coupled_due:
            lu = self.linear.preconditioner(mat)
            new = _trial(state, coupled_solve(state, p, ops, mat, lu, rhs)[0], p, ops)
            if new is not None and new.rms_signed < state.rms_signed:
                self.run.coupled_accepted += 1
                return new
            self.cooldown = pol.coupled_cooldown
        else:
            self.cooldown = max(self.cooldown - 1, 0)
        eta = pol.forcing(state.max_residual / p.U, self.linear.rtol, self.forcing)
        return _trial(state, self.linear.solve(mat, rhs, eta), p, ops)

    def _accept(self, new: State) -> None:
        p = self.p
        self.rejections = 0
        self.run.time += self.dt
        old = self.state
        ratio = old.rms_signed / new.rms_signed if new.rms_signed > 0 else p.dt_growth
        self.state = new
        self.run.record(new, self.dt)
        self.run.transient_steps += self.transient
        growth = min(max(ratio, self.pol.min_growth), p.dt_growth)
        self.dt = min(self.dt * growth, self.dt_cap)

    def _probe_if_stalled(self, newton: bool) -> None:
        """Probe from the best state of a stalled Newton-regime stretch (in a cycle the
        current state may be its worst phase)."""
        p, pol, run = self.p, self.pol, self.run
        value = self.state.max_residual
        if value < self.window.max_residual:
            self.window = self.state
        if self.probe_watch.see(value, run.steps, hold=not newton):
            self.window = self.state
            return
        if not (
            p.K > 0
            and self.probe_watch.idle(run.steps) >= pol.probe_stall_steps
            and self.window.max_residual <= pol.probe_residual * p.U
        ):
            return
        self.probe_watch.since = run.steps
        probed = _probe(self.window, p, self.ops, self.linear, self.dt, run)
        self.window = self.state
        if probed is not None:
            self.state = probed
            self.probe_watch.best = min(self.probe_watch.best, probed.max_residual)

    def _finish_by_newton(self) -> None:
        """In physical time, below ``transient_probe_residual``: area-coupled Newton steps from
        the current state (a probe at the Newton regime's dt), at most once every
        ``probe_stall_steps`` steps unless the last one paid off.

        Physical time converges on a stable steady state linearly, at the rate of its slowest
        mode; from close to that state Newton converges quadratically to the same one, and a
        probe that does not pay off leaves the run as it was.
        """
        p, pol, run = self.p, self.pol, self.run
        if (
            self.finish_tried is None
            or self.state.max_residual > pol.transient_probe_residual * p.U
        ):
            return
        if run.steps - self.finish_tried < pol.probe_stall_steps:
            return
        self.finish_tried = run.steps
        probed = _probe(self.state, p, self.ops, self.linear, self.newton_dt, run)
        if probed is not None:
            self.state = probed
            self.finish_tried = -math.inf  # it paid: the next step may probe again

    def _stalled(self, newton: bool) -> str | None:
        """Restart dt (and kick) after a stall; report wandering if the run may retry."""
        p, pol, run = self.p, self.pol, self.run
        value = self.state.max_residual
        endgame = newton and value <= pol.stall_residual * p.U
        patience = pol.stall_steps if endgame else pol.wander_steps
        if self.stall.see(value, run.steps, hold=not newton):
            return None
        if self.stall.idle(run.steps) < patience:
            return None
        if not endgame:
            # retries first; after them one dt restart, and a run that wanders on after it
            # goes on in physical time (_solve_ptc)
            if run.retries < pol.retries or (pol.transient_dt > 0 and self.wander_restarted):
                return _WANDERING
            self.wander_restarted = True
        run.restarts += 1
        if endgame:  # did the restarts come back to a stall no better than before?
            self.futile = self.futile + 1 if value > 0.5 * self.restart_best else 0
            self.restart_best = min(self.restart_best, value)
            if self.futile >= pol.kick_after:
                kicked = _kick(self.state, p, self.ops, run.kicks, pol)
                if kicked is not None:
                    self.state, self.futile = kicked, 0
                    run.kicks += 1
        log.debug("stalled at max|R|/U=%.3g: dt restarts", self.state.max_residual / p.U)
        self.dt = min(pol.restart_dt * p.relaxation_time(), self.dt)
        self.stall = _Watch(self.state.max_residual, run.steps)
        return None


def _solve_ptc(params: LEMParams, h0: NDArray[np.float64], run: _Run) -> LEMResult:
    p, pol = params, run.policy
    ops = Operators.build(p.grid)
    method = "newton" if p.K == 0 else "ptc"
    attempt = _Attempt(run, ops, h0, pol.forcing_factor)
    if attempt.converged:
        return run.result(
            attempt.state, True, "initial state already satisfies the tolerance", method
        )
    while True:
        outcome = attempt.iterate()
        if outcome != _WANDERING:
            return run.result(attempt.state, outcome == _CONVERGED, attempt.reason, method)
        if run.retries < pol.retries:
            log.info(
                "wandering at max|R|/U=%.3g after %d steps: starting again from the initial "
                "surface with forcing factor %g",
                attempt.state.max_residual / p.U, run.steps, pol.forcing_factor_wander,
            )  # fmt: skip
            run.retries += 1
            run.time = 0.0
            attempt = _Attempt(run, ops, h0, pol.forcing_factor_wander)
            continue
        log.info(
            "wandering after a retry and a restart at max|R|/U=%.3g after %d steps: continuing "
            "in physical time, "
            "dt = %g relaxation times",
            attempt.state.max_residual / p.U, run.steps, pol.transient_dt,
        )  # fmt: skip
        attempt = _Attempt(run, ops, attempt.state.h, pol.forcing_factor_wander, transient=True)


def _kick(
    state: State, p: LEMParams, ops: Operators, index: int, policy: SolverPolicy
) -> State | None:
    """``state`` with seeded noise added around the nodes whose residual exceeds the tolerance
    (within ``policy.kick_radius`` nodes, Chebyshev distance), or None if unusable.

    The noise is uniform in [0, ``p.perturbation * policy.kick_growth**index``) [m] and comes
    from ``default_rng((p.seed, KICK_STREAM, index))``: the same run kicks the same way, and a
    kick is part of the state's history like the initial noise.
    """
    grid = p.grid
    bad = (np.abs(state.f) > p.tol * p.U).reshape(grid.shape)
    width = 2 * policy.kick_radius + 1
    near = binary_dilation(bad, structure=np.ones((width, width), dtype=bool))
    near &= ~grid.is_outlet
    rng = np.random.default_rng((p.seed, KICK_STREAM, index))
    h = state.h.copy()
    noise = p.perturbation * policy.kick_growth**index * rng.random(grid.size)
    flat = near.ravel()
    h[flat] += noise[flat]
    log.debug(
        "kick %d: %d nodes around %d over tolerance", index + 1, int(flat.sum()), int(bad.sum())
    )
    return evaluate(h, p, ops)


def _probe(
    state: State, p: LEMParams, ops: Operators, linear: LinearSolver, dt: float, run: _Run
) -> State | None:
    """Up to ``probe_steps`` area-coupled Newton steps from ``state``, kept only if they pay.

    The steps need not lower the residual one by one (out of a stall the first often raises
    max|R| a hundredfold as a facet flips, and the next converge quadratically). The probe stops
    at an unusable step, after ``probe_patience`` steps without a new best, or above
    ``probe_rise`` times the start. The steps up to the best state are kept (and recorded as
    steps of the run) if it reaches the tolerance or gains ``probe_gain``; otherwise the run,
    LU included, is exactly as if the probe never happened.
    """
    pol = run.policy
    trail = []
    current = state
    best, best_at, idle = state.max_residual, 0, 0
    saved = (linear.lu, linear.age)  # restored if the probe is discarded
    tol_abs = p.tol * p.U
    for _ in range(pol.probe_steps):
        mat = system_matrix(current, p, ops, 1.0 / dt)
        lu = linear.preconditioner(mat)
        rhs = current.f_signed[ops.interior]
        new = _trial(current, coupled_solve(current, p, ops, mat, lu, rhs)[0], p, ops)
        if new is None or new.max_residual > pol.probe_rise * state.max_residual:
            break
        trail.append(new)
        current = new
        if new.max_residual < best:
            best, best_at, idle = new.max_residual, len(trail), 0
        else:
            idle += 1
        if best <= tol_abs or idle >= pol.probe_patience:
            break
    run.probes += 1
    if not best_at or not (best <= tol_abs or best <= pol.probe_gain * state.max_residual):
        log.debug("probe from max|R|/U=%.3g discarded", state.max_residual / p.U)
        linear.lu, linear.age = saved
        return None
    trail = trail[:best_at]
    log.debug(
        "probe: max|R|/U %.3g -> %.3g in %d coupled steps",
        state.max_residual / p.U, best / p.U, len(trail),
    )  # fmt: skip
    for step in trail:
        run.time += dt
        run.coupled_accepted += 1
        run.record(step, dt)
    return trail[-1]


def _trial(state: State, delta: NDArray[np.float64], p: LEMParams, ops: Operators) -> State | None:
    """The state after the step ``delta`` on the unknowns, or None if it is unusable."""
    if not np.isfinite(delta).all():
        return None
    h = state.h.copy()
    h[ops.interior] += delta
    return evaluate(h, p, ops)


def _solve_d0(params: LEMParams, h0: NDArray[np.float64], run: _Run) -> LEMResult:
    p = params
    grid = p.grid
    ops = Operators.build(grid)
    state = evaluate(h0, p, ops, strict=True)
    tol_abs = p.tol * p.U
    method = "d0-sweep"
    if state.max_residual <= tol_abs:
        return run.result(state, True, "initial state already satisfies the tolerance", method)
    while True:
        reason = run.limit_reason()
        if reason:
            return run.result(state, False, reason.replace("step limit", "sweep limit"), method)
        h = state.h.copy()
        _kernels.d0_sweep(
            h, state.routing.order, state.routing.facet, state.am, grid.ny, grid.nx, grid.dx,
            p.K, p.U, ops.off_c, ops.off_d,
        )  # fmt: skip
        new = evaluate(h, p, ops)
        if new is None:
            reason = "a sweep produced a surface that cannot be routed"
            return run.result(state, False, reason, method)
        state = new
        run.record(state, math.inf)
        if state.max_residual <= tol_abs:
            return run.result(state, True, f"max|R|/U <= tol={p.tol:g}", method)


def solve_steady_state(
    params: LEMParams,
    initial: ArrayLike | None = None,
    progress: ProgressCallback | None = None,
    initial_grid: RasterGrid | None = None,
    policy: SolverPolicy | None = None,
) -> LEMResult:
    """Steady state of the LEM on ``params.grid``; see the module docstring for the method.

    Parameters
    ----------
    params : LEMParams
        Model, grid and solver parameters.
    initial : array_like, shape (ny, nx), optional
        Initial surface [m] (e.g. an earlier steady state, for continuation); edge values are
        set to 0. Default: the seeded random perturbation of :func:`initial_surface`.
    progress : callable, optional
        Called after every accepted step as ``progress(step=, t=, dt=, residual=)`` (residual =
        max|R|/U; dt = inf for D = 0 sweeps) and once
        more at the end with ``final=True``.
    initial_grid : RasterGrid, optional
        The grid ``initial`` lives on, if not ``params.grid`` (grid sequencing: e.g. the
        steady state of a coarser grid over the same domain). ``initial`` is interpolated
        bilinearly to ``params.grid`` (:func:`landvar.grid.interpolate_bilinear`) before the
        solve.
    policy : SolverPolicy, optional
        The PTC's control constants (default: ``SolverPolicy()``).

    Returns
    -------
    LEMResult
        ``converged`` says whether ``max|R| <= tol * U`` was reached; if not, ``stop_reason``
        says why (step or wall-time limit, repeated step rejection).
    """
    if not isinstance(params, LEMParams):
        raise ValueError(f"params must be a LEMParams, got {type(params).__name__}")
    if policy is None:
        policy = SolverPolicy()
    elif not isinstance(policy, SolverPolicy):
        raise ValueError(f"policy must be a SolverPolicy, got {type(policy).__name__}")
    h0 = _initial(params, initial, initial_grid)
    run = _Run(params, progress, policy)
    if params.D == 0:
        return _solve_d0(params, h0, run)
    return _solve_ptc(params, h0, run)


def evolve(
    params: LEMParams,
    initial: ArrayLike,
    dt: float,
    progress: ProgressCallback | None = None,
    observe: Callable[[NDArray[np.float64]], None] | None = None,
    initial_grid: RasterGrid | None = None,
) -> LEMResult:
    """The landscape's evolution in physical time from ``initial``, at a fixed step ``dt``.

    The step is the one of the solver's physical-time phase (module docstring, item 5):
    backward Euler on ``dh/dt = D lap h - K a^m S + U`` with the facets and areas of the
    previous surface (lagged one step, so first-order accurate in dt), the routing
    recomputed after every step, the linear systems solved as in the PTC. It runs until
    ``params.max_steps`` steps or ``params.max_wall_time`` have passed, or the steady-state
    test ``max|R| <= tol * U`` passes.

    Parameters
    ----------
    params : LEMParams
        Model, grid and limits (``max_steps`` is the number of steps to take); ``K, D > 0``.
    initial : array_like, shape (ny, nx)
        Surface at t = 0 [m]; edge values are set to 0.
    dt : float
        Time step [yr], > 0 and below the Newton regime of :class:`SolverPolicy`.
    progress : callable, optional
        As for :func:`solve_steady_state`.
    observe : callable, optional
        Called after every step with the new surface (flat, node order of ``params.grid``);
        it must not modify it (copy what it keeps).
    initial_grid : RasterGrid, optional
        The grid ``initial`` lives on, if not ``params.grid`` (bilinear interpolation).

    Returns
    -------
    LEMResult
        The surface at the end; ``time`` the time evolved [yr], ``residual_history`` and
        ``dt_history`` per step, ``converged`` whether it ended at a steady state.
    """
    if not isinstance(params, LEMParams):
        raise ValueError(f"params must be a LEMParams, got {type(params).__name__}")
    if params.K == 0 or params.D == 0:
        raise ValueError("evolve needs K > 0 and D > 0 (K = 0 or D = 0 have no transient here)")
    fraction = float(dt) / params.relaxation_time()
    if not (math.isfinite(fraction) and fraction > 0):
        raise ValueError(f"dt must be a positive number of years, got {dt!r}")
    policy = SolverPolicy(transient_dt=fraction)  # validates dt against the Newton regime
    run = _Run(params, progress, policy, observe)
    ops = Operators.build(params.grid)
    h0 = _initial(params, initial, initial_grid)
    # every step is a physical one: no Newton finish
    attempt = _Attempt(
        run, ops, h0, policy.forcing_factor_wander, transient=True, newton_finish=False
    )
    if attempt.converged:
        return run.result(
            attempt.state, True, "initial state already satisfies the tolerance", "ptc"
        )
    outcome = attempt.iterate()
    return run.result(attempt.state, outcome == _CONVERGED, attempt.reason, "ptc")
