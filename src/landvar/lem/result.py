"""Result of a steady-state run and its in-memory dataset (metadata: ``landvar.fields.LEM``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from landvar import io
from landvar.lem.params import LEMParams
from landvar.routing import FlowRouting


@dataclass(frozen=True, eq=False)
class LEMResult:
    """Outcome of :func:`landvar.lem.solve_steady_state`.

    Attributes
    ----------
    params : LEMParams
        The parameters of the run.
    elevation : float64 array (ny, nx)
        Final surface h [m] (0 on the edges).
    contributing_area, specific_catchment_area : float64 arrays (ny, nx)
        D-infinity area A [m^2] and a = A/dx [m] of the final surface.
    routing : FlowRouting
        Routing of the final surface.
    residual : float
        Final ``max|R| / U`` [1].
    residual_field : float64 array (ny, nx)
        Final residual R [m/yr] (physical slope, routing of the final surface).
    residual_history, dt_history : float64 arrays (steps,)
        ``max|R|/U`` and the pseudo-time step [yr] of each accepted step (dt = inf for D = 0).
    objective_history : float64 array (steps,)
        ``J = dx² Σ a^(1−m)`` over the interior nodes after each accepted step [m^(3−m)]: the
        D = 0 objective along the solver's path (the physical-time phase is its last
        ``transient_steps`` entries).
    time : float
        Pseudo-time reached [yr] (0 for D = 0); not a physical evolution time once dt grows.
    converged : bool
        Whether ``residual <= tol``.
    steps, rejected_steps : int
        Accepted and rejected steps.
    stop_reason : str
        Why the run stopped.
    method : str
        ``"ptc"``, ``"newton"`` (K = 0) or ``"d0-sweep"`` (D = 0).
    wall_time : float
        Wall time of the run [s].
    coupled_steps : int
        Accepted steps that used the area-coupled Jacobian.
    factorizations : int
        Sparse LU factorisations made.
    restarts : int
        Times a stalled Newton regime restarted dt at the relaxation time.
    probes : int
        Newton probes tried (runs of area-coupled steps after a stall; kept only if they paid
        off, then counted in ``coupled_steps``).
    retries : int
        Times the run started again from its initial surface with tighter linear solves
        after its iteration wandered (histories and steps include every attempt).
    kicks : int
        Times a stall that restarts could not leave was perturbed (seeded noise around the
        nodes over the tolerance; see ``landvar.lem.solver``).
    transient_steps : int
        Accepted steps of the physical-time phase (dt held at a fraction of the relaxation
        time, after the retries also wandered); 0 if the run never needed it.
    """

    params: LEMParams
    elevation: NDArray[np.float64]
    contributing_area: NDArray[np.float64]
    specific_catchment_area: NDArray[np.float64]
    routing: FlowRouting
    residual: float
    residual_field: NDArray[np.float64]
    residual_history: NDArray[np.float64]
    dt_history: NDArray[np.float64]
    objective_history: NDArray[np.float64]
    time: float
    converged: bool
    steps: int
    rejected_steps: int
    stop_reason: str
    method: str
    wall_time: float
    coupled_steps: int = 0
    factorizations: int = 0
    restarts: int = 0
    probes: int = 0
    kicks: int = 0
    retries: int = 0
    transient_steps: int = 0

    @property
    def mean_elevation(self) -> float:
        """Trapezoid mean elevation ``sum(h) / ((nx-1)(ny-1))`` [m] (notes §1; h = 0 on edges)."""
        grid = self.params.grid
        return float(self.elevation.sum() / ((grid.nx - 1) * (grid.ny - 1)))

    def to_dataset(self) -> xr.Dataset:
        """The result as an :class:`xarray.Dataset` for :func:`landvar.io.write_dataset`.

        Fields have dims ``("y", "x")`` with coordinates in m; the parameters are attached as
        ``param_*`` attributes; solver outcome in attributes ``stop_reason``, ``solver_method``,
        ``rejected_steps``, ``channelization_index`` (with l the closer pair of edges).
        Wall time is not stored, so identical runs give identical files.
        """
        grid = self.params.grid
        routing = self.routing
        yx = ("y", "x")
        ds = xr.Dataset(
            {
                "elevation": (yx, self.elevation),
                "contributing_area": (yx, self.contributing_area),
                "specific_catchment_area": (yx, self.specific_catchment_area),
                "facet_slope": (yx, routing.slope.reshape(grid.shape)),
                "facet_angle": (yx, routing.angle.reshape(grid.shape)),
                "steady_state_residual": (yx, self.residual_field),
                "residual_history": (("step",), self.residual_history),
                "dt_history": (("step",), self.dt_history),
                "objective_history": (("step",), self.objective_history),
                "max_residual": ((), self.residual),
                "converged": ((), np.int8(self.converged)),
                "steps": ((), np.int64(self.steps)),
                "pseudo_time": ((), self.time),
                "mean_elevation": ((), self.mean_elevation),
            },
            coords={"x": ("x", grid.x), "y": ("y", grid.y)},
        )
        ds["step"] = ("step", np.arange(1, self.steps + 1, dtype=np.int64))
        ds.attrs.update(
            stop_reason=self.stop_reason,
            solver_method=self.method,
            rejected_steps=int(self.rejected_steps),
            coupled_steps=int(self.coupled_steps),
            restarts=int(self.restarts),
            probes=int(self.probes),
            kicks=int(self.kicks),
            retries=int(self.retries),
            transient_steps=int(self.transient_steps),
            channelization_index=float(self.params.ci()),
        )
        return io.attach_parameters(ds, self.params.to_dict())


def params_from_dataset(ds: xr.Dataset) -> LEMParams:
    """The :class:`LEMParams` recorded in a dataset's ``param_*`` attributes."""
    return LEMParams.from_dict(io.read_parameters(ds))
