"""The control constants of the PTC steady-state solver, in one frozen dataclass.

:func:`landvar.lem.solve_steady_state` takes a :class:`SolverPolicy` (default: this module's
defaults); tests and benchmarks pass their own instead of patching module globals. The reasons
for each default, with the cases that set them, are in ``docs/solver.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields


@dataclass(frozen=True)
class SolverPolicy:
    """When the solver does what. Times are in relaxation times (``LEMParams.relaxation_time``),
    residuals in units of U (max|R|/U), counts in accepted steps.

    Pseudo-time step
        ``dt0_fraction``: first dt when ``LEMParams.dt_initial`` is 0. ``min_growth``: smallest
        factor dt grows by per accepted step (SER may ask for less while relief builds up).
        ``max_rejections``: consecutive unusable steps (non-finite, unroutable; dt quartered
        after each) before the run stops.
    Newton regime (``dt >= newton_at`` relaxation times, or ``dt_max``)
        ``coupled_residual``: below it each step first tries the area-coupled Newton step;
        ``coupled_cooldown`` frozen-area steps follow one that did not lower the RMS residual.
    Inexact linear solves
        A frozen-area step's system is solved to the relative tolerance
        ``forcing_factor * max|R|/U``, at most ``forcing_max`` (:meth:`forcing`);
        ``forcing_factor_wander`` replaces ``forcing_factor`` after a retry.
    Probes
        When the best max|R| has not halved for ``probe_stall_steps`` Newton-regime steps and
        the best state of that stretch is below ``probe_residual``, up to ``probe_steps``
        area-coupled steps run from it; they stop after ``probe_patience`` steps without a new
        best or a rise above ``probe_rise`` times the start, and are kept only if they converge
        or gain a factor ``probe_gain``.
    Stalls and wandering
        In the Newton regime, no halving of the best max|R| for ``stall_steps`` steps below
        ``stall_residual`` (a stall) or for ``wander_steps`` above it (wandering) restarts dt at
        ``restart_dt``. Each of the first ``retries`` wanderings instead starts a new attempt
        from the initial surface with ``forcing_factor_wander``. After ``kick_after`` stall
        restarts in a row that came back no better than half the best stall before, the
        surface within ``kick_radius`` nodes of each node over the tolerance gets seeded noise
        of amplitude ``perturbation * kick_growth**k`` (k = kicks so far).
    Physical time
        A wandering after the retries restarts dt once; wandering on after that, the run
        continues from its current surface in physical time:
        dt held at ``transient_dt`` relaxation times (backward Euler, areas lagged one step),
        without stall or wander handling, until the residual test passes or a limit stops
        the run. 0 restarts dt like a stall instead. Below ``transient_probe_residual`` a
        probe from the current state (at the Newton regime's dt) is tried every
        ``probe_stall_steps`` steps, or at the next step after one that paid off; 0 never.
    """

    dt0_fraction: float = 1e-2
    min_growth: float = 1.2
    max_rejections: int = 30
    newton_at: float = 1e4
    coupled_residual: float = 1e-4
    coupled_cooldown: int = 5
    forcing_factor: float = 0.1
    forcing_max: float = 0.1
    forcing_factor_wander: float = 0.01
    probe_stall_steps: int = 20
    probe_residual: float = 0.1
    probe_steps: int = 8
    probe_gain: float = 0.1
    probe_patience: int = 2
    probe_rise: float = 1e3
    stall_steps: int = 50
    stall_residual: float = 1e-3
    wander_steps: int = 200
    restart_dt: float = 1.0
    retries: int = 1
    kick_after: int = 1
    kick_radius: int = 3
    kick_growth: float = 2.0
    transient_dt: float = 0.05
    transient_probe_residual: float = 1e-4

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"SolverPolicy.{f.name} must be a number, got {value!r}")
            if f.type == "int" and not isinstance(value, int):
                raise ValueError(f"SolverPolicy.{f.name} is a count, got {value!r}")
            if not value >= 0:
                raise ValueError(f"SolverPolicy.{f.name} must be >= 0, got {value!r}")
        if self.transient_dt >= self.newton_at:
            raise ValueError(
                f"SolverPolicy.transient_dt ({self.transient_dt!r}) must lie below newton_at"
                f" ({self.newton_at!r}): the physical-time phase is not a Newton regime"
            )
        if self.min_growth < 1.0:
            raise ValueError(f"SolverPolicy.min_growth must be >= 1, got {self.min_growth!r}")

    def forcing(self, residual: float, floor: float, factor: float) -> float:
        """Relative tolerance of a frozen-area step's linear solve at max|R|/U = ``residual``.

        The inexact-Newton forcing term ``factor * residual``, clipped to
        ``[floor, forcing_max]``.
        """
        return min(self.forcing_max, max(floor, factor * residual))
