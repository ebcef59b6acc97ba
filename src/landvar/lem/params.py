"""Parameters of a landscape-evolution steady-state run.

The model is ``dh/dt = D lap(h) - K a^m S(h) + U`` on a :class:`~landvar.grid.RasterGrid` whose
edge nodes are held at ``h = 0`` (science notes §1). Units: lengths in m, time in years.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field

from landvar.grid import RasterGrid, check_real


def _integer(name: str, value: object) -> int:
    # integral floats (as netCDF attributes may come back) are accepted, others are not
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real) and math.isfinite(float(value)) and value == int(value):
        return int(value)
    raise ValueError(f"{name} must be an integer, got {value!r}")


@dataclass(frozen=True)
class LEMParams:
    """Parameters of :func:`landvar.lem.solve_steady_state`.

    Parameters
    ----------
    nx, ny : int
        Nodes along x (columns) and y (rows), at least 3 each; the edge nodes are outlets.
    dx : float
        Node spacing [m].
    m : float
        Exponent of the specific catchment area in the erosion term, > 0.
    K : float
        Erosion coefficient [m^(1-m) yr^-1], >= 0 (0: pure diffusion, the Poisson problem).
    D : float
        Soil diffusivity [m^2 yr^-1], >= 0 (0: the paper's variational limit, ``K a^m S = U``).
        ``K`` and ``D`` may not both be 0.
    U : float
        Uplift rate [m yr^-1], > 0.
    seed : int
        Seed of the initial random perturbation (numpy ``default_rng``), >= 0.
    perturbation : float
        Amplitude [m] of the uniform random initial perturbation ``U(0, perturbation)`` of the
        interior nodes, >= 0.
    tol : float
        Convergence tolerance: the run has converged when ``max|R| <= tol * U``, with ``R`` the
        steady-state residual of the unsplit discrete equation [m yr^-1]; in (0, 1).
    max_steps : int
        Maximum number of solver steps (pseudo-time steps, or fixed-point sweeps for D = 0).
    max_wall_time : float
        Wall-time limit of one run [s].
    dt_initial : float
        First pseudo-time step [yr]; 0 chooses ``SolverPolicy.dt0_fraction`` (1e-2) of the
        relaxation time (:meth:`relaxation_time`), or dt_max when K = 0 (a linear problem).
    dt_growth : float
        Largest factor by which the pseudo-time step may grow from one step to the next, > 1.
    dt_max : float
        Largest pseudo-time step [yr]; at the default 1e15 the last steps are Newton steps.
    """

    nx: int
    ny: int
    dx: float
    m: float
    K: float
    D: float
    U: float
    seed: int = 0
    perturbation: float = 1e-3
    tol: float = 1e-6
    max_steps: int = 2000
    max_wall_time: float = 3600.0
    dt_initial: float = 0.0
    dt_growth: float = 10.0
    dt_max: float = 1e15
    grid: RasterGrid = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("nx", "ny", "seed", "max_steps"):
            object.__setattr__(self, name, _integer(name, getattr(self, name)))
        # infinities pass here (limits such as max_wall_time may be infinite); the bounds of
        # each field are checked below
        names = ("dx", "m", "K", "D", "U", "perturbation", "tol", "max_wall_time")
        for name in (*names, "dt_initial", "dt_growth", "dt_max"):
            object.__setattr__(self, name, check_real(getattr(self, name), name, finite=False))
        if self.nx < 3:
            raise ValueError(f"nx must be at least 3 nodes, got {self.nx}")
        if self.ny < 3:
            raise ValueError(f"ny must be at least 3 nodes, got {self.ny}")
        checks = [
            ("dx", math.isfinite(self.dx) and self.dx > 0, "finite and > 0 m"),
            ("m", math.isfinite(self.m) and self.m > 0, "finite and > 0"),
            ("K", math.isfinite(self.K) and self.K >= 0, "finite and >= 0"),
            ("D", math.isfinite(self.D) and self.D >= 0, "finite and >= 0"),
            ("U", math.isfinite(self.U) and self.U > 0, "finite and > 0"),
            ("seed", self.seed >= 0, ">= 0"),
            ("perturbation", math.isfinite(self.perturbation) and self.perturbation >= 0, ">= 0"),
            ("tol", 0 < self.tol < 1, "in (0, 1)"),
            ("max_steps", self.max_steps >= 1, ">= 1"),
            ("max_wall_time", self.max_wall_time > 0, "> 0 s"),
            ("dt_initial", math.isfinite(self.dt_initial) and self.dt_initial >= 0, ">= 0 yr"),
            ("dt_growth", math.isfinite(self.dt_growth) and self.dt_growth > 1, "> 1"),
            ("dt_max", self.dt_max > 0, "> 0 yr"),
        ]
        for name, ok, rule in checks:
            if not ok:
                raise ValueError(f"{name} must be {rule}, got {getattr(self, name)!r}")
        if self.K == 0 and self.D == 0:
            raise ValueError("K and D are both 0: nothing balances the uplift U")
        object.__setattr__(self, "grid", RasterGrid(ny=self.ny, nx=self.nx, dx=self.dx))

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_ci(cls, ci: float, length: float | None = None, **fields: object) -> LEMParams:
        """Parameters with ``K = ci * D / length^(m+1)`` (channelization index, notes §1).

        Parameters
        ----------
        ci : float
            Channelization index ``CI = K l^(m+1) / D``, >= 0.
        length : float, optional
            ``l`` [m], the distance between the two h = 0 edges that set the scale (the square's
            side, the stripe's width). Default: the shorter of ``(nx-1) dx`` and ``(ny-1) dx``.
        **fields
            All other fields of :class:`LEMParams` except ``K``; ``D`` must be > 0.
        """
        if "K" in fields:
            raise ValueError("K is set by ci; do not pass both")
        ci = check_real(ci, "ci", finite=False)
        if not (math.isfinite(ci) and ci >= 0):
            raise ValueError(f"ci must be finite and >= 0, got {ci!r}")
        for name in ("nx", "ny", "dx", "m", "D"):
            if name not in fields:
                raise ValueError(f"from_ci needs {name}")
        D = check_real(fields["D"], "D", finite=False)
        if not (math.isfinite(D) and D > 0):
            raise ValueError(f"D must be finite and > 0 when K is set from ci, got {D!r}")
        m = check_real(fields["m"], "m", finite=False)
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"m must be finite and > 0, got {m!r}")
        if length is None:
            nx = _integer("nx", fields["nx"])
            ny = _integer("ny", fields["ny"])
            length = (min(nx, ny) - 1) * check_real(fields["dx"], "dx", finite=False)
        length = check_real(length, "length", finite=False)
        if not (math.isfinite(length) and length > 0):
            raise ValueError(f"length must be finite and > 0 m, got {length!r}")
        return cls(K=ci * D / length ** (m + 1), **fields)  # type: ignore[arg-type]

    @classmethod
    def from_dict(cls, values: Mapping[str, object]) -> LEMParams:
        """Parameters from a mapping (e.g. the ``param_*`` attributes of a file); unknown keys
        are an error naming them."""
        names = {f.name for f in dataclasses.fields(cls) if f.init}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"unknown LEM parameter(s): {', '.join(unknown)}")
        missing = sorted(n for n in ("nx", "ny", "dx", "m", "K", "D", "U") if n not in values)
        if missing:
            raise ValueError(f"missing LEM parameter(s): {', '.join(missing)}")
        return cls(**values)  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, object]:
        """The fields as a plain dict (for ``landvar.io.attach_parameters``)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}

    def replace(self, **changes: object) -> LEMParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ derived

    @property
    def length(self) -> float:
        """Distance between the closer pair of h = 0 edges [m] (the ``l`` of CI by default)."""
        return min(self.grid.length_x, self.grid.length_y)

    def ci(self, length: float | None = None) -> float:
        """Channelization index ``K l^(m+1) / D`` (inf when D = 0)."""
        ell = self.length if length is None else float(length)
        return math.inf if self.D == 0 else self.K * ell ** (self.m + 1) / self.D

    def relaxation_time(self) -> float:
        """Rough time scale [yr] on which the surface relaxes to steady state.

        The inverse of the sum of the diffusive rate ``2 pi^2 D / l^2`` (slowest mode of the
        Laplacian on an l x l square) and the erosive rate ``K l^(m-1)`` (``K a^m S ~ K l^m h/l``).
        Only used to choose the first pseudo-time step.
        """
        ell = self.length
        rate = 2.0 * math.pi**2 * self.D / ell**2 + self.K * ell ** (self.m - 1.0)
        return 1.0 / rate
