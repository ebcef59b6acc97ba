"""Statistics of one steady state in physical units, comparable between grids of different dx.

The surface is ``h`` on a regular grid of spacing ``dx`` [m] (``h[row, col]`` at
``x = col dx``, ``y = row dx``) with ``h = 0`` on the edge nodes (the outlets); the domain
between the outlet edges measures ``Lx Ly = (nx - 1)(ny - 1) dx²``. Areas are D∞
(:func:`landvar.routing.route_dinf`, :func:`landvar.routing.accumulate`): the specific
catchment area ``a = A / dx`` [m] (contour width dx, science notes §1), as
:mod:`landvar.variational.diagnose` and :mod:`landvar.variational.channels` take it.

Every statistic is defined so that it has a limit as dx -> 0 on a surface the grid resolves:

- **mean elevation** [m]: the trapezoid quadrature ``Σ w_i h_i / (Lx Ly)`` with weights dx²
  inside, dx²/2 on edge nodes and dx²/4 at corners. With ``h = 0`` on the edges this is
  ``Σ h / ((nx − 1)(ny − 1))`` and converges like the trapezoid rule, O(dx²) for smooth h
  (science notes §1; the plain node mean is biased by O(dx)).
- **relief** [m]: ``max h − min h`` (``min h = 0`` on the edges).
- **hypsometric integral** [1]: ``(mean − min) / (max − min)``, the area under the
  hypsometric curve, with the trapezoid mean above.
- **drainage density** [1/m]: channel length per domain area. Channel nodes are the interior
  nodes with ``a ≥ a_c``, ``a_c`` a threshold in metres (the same on every grid). Each channel
  node contributes the length of its D∞ flow line across its own cell: a straight line through
  the node in the flow direction, which crosses the square cell of side dx centred on the node
  over ``dx / cos r`` (``r`` in [0, π/4] the D∞ facet angle from the cardinal axis:
  dx for cardinal flow, √2 dx for diagonal flow).
- **valley count** [1]: the number of connected runs of channel nodes along the ring of nodes
  at distance ``ring_fraction · l`` from the edges (the rectangle ``k`` nodes in from every edge,
  ``k = round(ring_fraction l / dx)``), walked once around as a closed loop; a ring made only
  of channel nodes counts as one run. Any 8-connected channel crossing the ring has a node on
  it, so each valley crossing the ring is counted (adjacent valleys not separated by a
  non-channel node count once).
- **max a / l** [1]: the largest ``a`` over the interior nodes over the CI length ``l``.
- **beta** [1]: the exponent of ``P(a ≥ x) ~ x^(−β)`` over the interior nodes, fitted by
  :func:`landvar.exceedance.fit_exceedance_exponent` over a fixed range ``[x_min, x_max]`` of a
  in metres (the same on every grid, not the cell-based default range).
- **lattice fraction** [1]: the fraction of the interior cells within one cell of a divide or
  a valley floor: interior nodes whose 3 × 3 neighbourhood (Chebyshev distance ≤ 1 node, the
  node itself included) holds a divide node or a valley-floor node, over the interior nodes.
  A *divide node* is an interior node that receives no flow from any neighbour (no D∞ donor:
  flow diverges from it, ``A`` = its own cell). A *valley-floor node* is a channel node
  (``a ≥ a_c``). On a surface the grid resolves the fraction is O(dx) (a strip of three cells
  along every divide and valley line), so it measures how much of the surface is lattice-scale
  rather than converging to a property of the landscape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from landvar.exceedance import fit_exceedance_exponent
from landvar.graph import DIR_DCOL, DIR_DROW
from landvar.grid import RasterGrid, check_real, check_spacing
from landvar.routing import FlowRouting, accumulate, route_dinf

#: every statistic of :func:`steady_state_statistics`, in the order files and figures list them
STATISTICS = (
    "mean_elevation",
    "relief",
    "hypsometric_integral",
    "drainage_density",
    "valley_count",
    "max_area_ratio",
    "beta",
    "lattice_fraction",
)

#: the statistics that describe the landscape and so must converge for a grid to resolve it;
#: ``lattice_fraction`` is left out: it is O(dx) by construction (module docstring), its limit
#: is 0 whatever the landscape, and it is reported as the share of lattice-scale surface
JUDGED = STATISTICS[:-1]


@dataclass(frozen=True)
class StatisticsSettings:
    """Thresholds of the statistics, all in physical units so that they mean one thing on
    every grid.

    Attributes
    ----------
    length : float
        The CI length l [m] (distance between the two h = 0 edges that set the scale); max a is
        reported over it and the valley ring sits ``ring_fraction · l`` in from the edges.
    channel_threshold : float
        ``a_c`` [m]: channel nodes have ``a ≥ a_c``.
    beta_range : tuple of float
        ``(x_min, x_max)`` [m] of the exceedance fit, ``0 < x_min < x_max``.
    ring_fraction : float
        Distance of the valley ring from the edges over l, in (0, 0.5).
    """

    length: float
    channel_threshold: float
    beta_range: tuple[float, float]
    ring_fraction: float = 0.1

    def __post_init__(self) -> None:
        for name in ("length", "channel_threshold"):
            value = check_real(getattr(self, name), name, finite=False)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0 m, got {value!r}")
        lo, hi = (check_real(v, "beta_range", finite=False) for v in self.beta_range)
        if not (0.0 < lo < hi and math.isfinite(hi)):
            raise ValueError(
                f"beta_range must satisfy 0 < x_min < x_max [m], got {self.beta_range}"
            )
        object.__setattr__(self, "beta_range", (lo, hi))
        ring = check_real(self.ring_fraction, "ring_fraction")
        if not 0.0 < ring < 0.5:
            raise ValueError(f"ring_fraction must be in (0, 0.5), got {ring!r}")


# --------------------------------------------------------------------------- kernels


@njit(cache=True)
def _donor_counts(mask, ny, nx):
    """Number of D∞ donors of every node: how many neighbours send it any flow."""
    count = np.zeros(ny * nx, dtype=np.int64)
    for i in range(ny * nx):
        bits = mask[i]
        if bits == 0:
            continue
        row, col = i // nx, i % nx
        for d in range(8):
            if (bits >> d) & 1:
                count[(row + DIR_DROW[d]) * nx + col + DIR_DCOL[d]] += 1
    return count


# --------------------------------------------------------------------------- helpers


def _surface(elevation: ArrayLike, dx: float) -> tuple[NDArray[np.float64], RasterGrid]:
    h = np.ascontiguousarray(elevation, dtype=np.float64)
    if h.ndim != 2:
        raise ValueError(f"elevation must be a 2-D array, got {h.ndim} dimension(s)")
    grid = RasterGrid.like(h, check_spacing(dx))
    if not np.isfinite(h).all():
        raise ValueError("elevation contains NaN or infinite values")
    return h, grid


def _interior(grid: RasterGrid) -> NDArray[np.bool_]:
    return ~grid.is_outlet


def trapezoid_mean(elevation: ArrayLike, dx: float) -> float:
    """Trapezoid-weighted mean of ``elevation`` over the domain [m] (module docstring).

    Weights dx² inside, dx²/2 on edge nodes, dx²/4 at corners, over ``Lx Ly``.
    """
    h, grid = _surface(elevation, dx)
    wy = np.ones(grid.ny)
    wx = np.ones(grid.nx)
    wy[[0, -1]] = wx[[0, -1]] = 0.5
    return float(wy @ h @ wx / ((grid.ny - 1) * (grid.nx - 1)))


def channel_nodes(a: NDArray[np.float64], grid: RasterGrid, threshold: float) -> NDArray[np.bool_]:
    """Interior nodes with specific catchment area ``a ≥ threshold`` [m], shape (ny, nx)."""
    return (np.asarray(a).reshape(grid.shape) >= threshold) & _interior(grid)


def drainage_density(routing: FlowRouting, channel: NDArray[np.bool_]) -> float:
    """Channel length per domain area [1/m]: ``Σ_channel dx / cos r / (Lx Ly)``.

    ``r`` is the D∞ facet angle of each channel node (module docstring).
    """
    grid = routing.grid
    angle = routing.angle.reshape(grid.shape)[channel]
    return float(np.sum(grid.dx / np.cos(angle)) / grid.domain_area)


def ring_indices(
    shape: tuple[int, int], offset: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Rows and columns of the closed ring of nodes ``offset`` nodes in from every edge, in
    order around it (counter-clockwise from the lower-left corner, each node once)."""
    ny, nx = shape
    lo_r, hi_r, lo_c, hi_c = offset, ny - 1 - offset, offset, nx - 1 - offset
    if not (1 <= offset and lo_r < hi_r and lo_c < hi_c):
        raise ValueError(f"no ring {offset} nodes in from the edges of a {ny} x {nx} grid")
    cols_b = np.arange(lo_c, hi_c + 1)
    rows_r = np.arange(lo_r + 1, hi_r + 1)
    cols_t = np.arange(hi_c - 1, lo_c - 1, -1)
    rows_l = np.arange(hi_r - 1, lo_r, -1)
    rows = np.concatenate([np.full(cols_b.size, lo_r), rows_r, np.full(cols_t.size, hi_r), rows_l])
    cols = np.concatenate([cols_b, np.full(rows_r.size, hi_c), cols_t, np.full(rows_l.size, lo_c)])
    return rows, cols


def cyclic_runs(flags: ArrayLike) -> int:
    """Number of maximal runs of True in a cyclic sequence (all True: one run)."""
    b = np.asarray(flags, dtype=bool)
    if b.size and b.all():
        return 1
    return int(np.count_nonzero(b & ~np.roll(b, 1)))


def valley_count(channel: NDArray[np.bool_], dx: float, distance: float) -> int:
    """Connected runs of channel nodes along the ring ``distance`` [m] in from the edges."""
    offset = int(round(distance / dx))
    rows, cols = ring_indices(channel.shape, offset)
    return cyclic_runs(channel[rows, cols])


def divide_nodes(routing: FlowRouting) -> NDArray[np.bool_]:
    """Interior nodes with no D∞ donor (module docstring), shape (ny, nx)."""
    grid = routing.grid
    donors = _donor_counts(routing.receiver_mask, grid.ny, grid.nx).reshape(grid.shape)
    return (donors == 0) & _interior(grid)


def lattice_fraction(marked: NDArray[np.bool_]) -> float:
    """Fraction of the interior nodes within one node (3 × 3 neighbourhood) of a marked node."""
    ny, nx = marked.shape
    pad = np.pad(marked, 1)
    near = np.zeros((ny, nx), dtype=bool)
    for dr in range(3):
        for dc in range(3):
            near |= pad[dr : dr + ny, dc : dc + nx]
    return float(np.count_nonzero(near[1:-1, 1:-1]) / ((ny - 2) * (nx - 2)))


def beta_fixed_range(
    a: NDArray[np.float64], grid: RasterGrid, x_range: tuple[float, float]
) -> float:
    """β of ``P(a ≥ x)`` over the interior nodes, fitted over ``x_range`` [m]; NaN when the
    range holds fewer than three usable points (landvar.exceedance)."""
    sample = np.asarray(a).reshape(grid.shape)[_interior(grid)]
    try:
        fit = fit_exceedance_exponent(sample, x_range[0], x_range[1], unit=grid.dx)
    except ValueError:
        return math.nan
    return fit.beta


# --------------------------------------------------------------------------- all of them


def steady_state_statistics(
    elevation: ArrayLike, dx: float, settings: StatisticsSettings
) -> dict[str, float]:
    """Every statistic of :data:`STATISTICS` for one surface (module docstring).

    Parameters
    ----------
    elevation : array_like, shape (ny, nx)
        Elevation h [m], 0 on the edge nodes.
    dx : float
        Node spacing [m].
    settings : StatisticsSettings
        Thresholds in metres.

    Returns
    -------
    dict
        Statistic name -> value (units in the module docstring).

    Raises
    ------
    ValueError
        If h is not finite, not 0 on the edges, or the grid holds no valley ring.
    """
    h, grid = _surface(elevation, dx)
    if np.any(h[grid.is_outlet] != 0.0):
        raise ValueError("elevation must be 0 on the edge nodes (the outlets)")
    routing = route_dinf(h, grid)
    a = (accumulate(routing, grid.cell_area) / grid.dx).reshape(grid.shape)
    channel = channel_nodes(a, grid, settings.channel_threshold)
    mean = trapezoid_mean(h, grid.dx)
    low, high = float(h.min()), float(h.max())
    relief = high - low
    marked = channel | divide_nodes(routing)
    return {
        "mean_elevation": mean,
        "relief": relief,
        "hypsometric_integral": (mean - low) / relief if relief > 0 else math.nan,
        "drainage_density": drainage_density(routing, channel),
        "valley_count": float(
            valley_count(channel, grid.dx, settings.ring_fraction * settings.length)
        ),
        "max_area_ratio": float(a[_interior(grid)].max() / settings.length),
        "beta": beta_fixed_range(a, grid, settings.beta_range),
        "lattice_fraction": lattice_fraction(marked),
    }
