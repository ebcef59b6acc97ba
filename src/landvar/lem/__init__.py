"""Steady states of the detachment-limited landscape evolution model with D-infinity areas.

``dh/dt = D lap(h) - K a^m S(h) + U`` on a :class:`~landvar.grid.RasterGrid` with ``h = 0`` on
the edge nodes; ``a`` is the D-infinity specific catchment area [m] (``landvar.routing``),
``S`` the slope of the routed D-infinity facet, ``lap`` the 5-point Laplacian. A run converges
when the residual of the steady-state equation satisfies ``max|R| <= tol * U``.

>>> from landvar.lem import LEMParams, solve_steady_state
>>> p = LEMParams(nx=11, ny=11, dx=1.0, m=0.5, K=0.0, D=0.01, U=0.01)   # K = 0: Poisson
>>> r = solve_steady_state(p)
>>> r.converged, r.steps
(True, 1)
"""

from typing import TYPE_CHECKING

from landvar._lazy import attach

# The public names are imported from their modules on first use (PEP 562, landvar._lazy):
# `landvar lem-params` needs LEMParams only, and importing the solver with it (numba, scipy)
# would slow every parameter job. The block below never runs; it names each public object's
# module for type checkers, for attach, and for the import closure that hashes a command's
# code (landvar.sources), which follows `from landvar.lem import X` to X's module.
if TYPE_CHECKING:
    from landvar.lem.params import LEMParams
    from landvar.lem.policy import SolverPolicy
    from landvar.lem.recurrence import Recurrence, TrajectorySketch
    from landvar.lem.result import LEMResult, params_from_dataset
    from landvar.lem.solver import (
        evolve,
        initial_surface,
        routed_residual,
        solve_steady_state,
        steady_state_residual,
    )
    from landvar.lem.spectrum import Spectrum, steady_state_spectrum

__getattr__, __dir__, __all__ = attach(__name__, __file__)
