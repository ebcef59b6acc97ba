"""D-infinity flow routing and catchment areas (Tarboton 1997), public API.

Conventions (science notes §1, §3):

- Each interior node drains along the steepest of its 8 triangular facets, spanned by a
  cardinal neighbour ``e1`` and a diagonal neighbour ``e2``: ``s1 = (e0 - e1)/dx``,
  ``s2 = (e1 - e2)/dx``, ``r = atan2(s2, s1)``, ``s = hypot(s1, s2)``; ``r < 0`` is clipped to 0
  (``s = s1``), ``r > pi/4`` to ``pi/4`` (``s = (e0 - e2)/(sqrt(2) dx)``). The cardinal receiver
  gets ``1 - r/(pi/4)``, the diagonal receiver ``r/(pi/4)``.
- A clipped facet's slope is the slope along one of its edges, so the steepest facet is the
  largest of 16 candidates: the 8 facet edges (each shared by two facets, counted once) and the
  8 strict facet interiors. Exact ties between candidates (which only symmetric surfaces
  produce) split the flow equally between them; this keeps results invariant under the 8
  symmetries of the square. Such nodes may have more than two receivers, so ``receivers`` has
  as many columns as the most demanding node needs (two on any surface without exact ties, and
  on any surface with pits, where the first steepest candidate wins).
- Edge nodes are outlets: they receive but do not route, and have no cell area.
- **The graph.** Each node's receivers are stored as one byte, :attr:`FlowRouting.receiver_mask`
  (bit ``d`` set for flow to the neighbour in direction ``d``, 0 E ... 7 SE, counter-clockwise);
  :attr:`FlowRouting.receivers` lists the same receivers as flat indices in increasing ``d``,
  expanded from the mask when first read. The topological order is Kahn's algorithm on that
  graph (in-degrees counted from the neighbours' masks, then sources first, each node queued
  once its last donor is done): O(N), no sorting. :func:`accumulate` walks it once.
- **Pits and flats.** An interior node with no downslope facet would trap flow. When there is
  any, routing is computed on a *copy* of the surface filled by Priority-Flood + epsilon from
  the edges (Barnes et al. 2014): every depression is raised to its spill level and given the
  smallest representable gradient (one ``nextafter`` step per node, at least 1e-150 m) towards
  its spill point, so all flow reaches an outlet. The input elevation is never modified.
  :attr:`FlowRouting.surface` is the surface actually routed on, :attr:`FlowRouting.n_pits`
  counts the interior nodes that had no downslope facet and :attr:`FlowRouting.n_raised` the
  nodes the fill raised. Slopes, angles and proportions are those of the routed surface (the
  facet slope is ~0 on filled nodes).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar.grid import RasterGrid
from landvar.routing import _kernels

# facet k -> (drow, dcol) of its cardinal and diagonal neighbour; see _kernels for the table
FACET_CARDINAL_OFFSET = np.stack(
    [_kernels.DIR_DROW[_kernels.FACET_CARDINAL], _kernels.DIR_DCOL[_kernels.FACET_CARDINAL]], 1
)
FACET_DIAGONAL_OFFSET = np.stack(
    [_kernels.DIR_DROW[_kernels.FACET_DIAGONAL], _kernels.DIR_DCOL[_kernels.FACET_DIAGONAL]], 1
)
# flow direction of facet k is FACET_BASE[k] + FACET_SIGN[k] * r (radians from +x, CCW)
FACET_BASE = np.array([0.0, 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 2.0]) * np.pi
FACET_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


@dataclass(frozen=True, eq=False)
class FlowRouting:
    """D-infinity routing of one surface on one grid.

    Attributes
    ----------
    grid : RasterGrid
        The grid routed on.
    receivers : int64 array, shape (N, w)
        Flat indices of each node's receivers in increasing direction ``d`` (see
        ``receiver_mask``), ``-1`` where there is none (``w = 2`` unless exact facet ties need
        more). Expanded from ``receiver_mask`` on first access (a cached property: the routing
        kernels only need the mask, so code that never reads ``receivers`` never pays for it;
        ~25 ms at 2048 x 2048).
    proportions : float64 array, shape (N, w)
        Fraction of the node's flow sent to each receiver (same columns as ``receivers``); rows
        sum to 1 for routed nodes.
    slope : float64 array, shape (N,)
        Slope of the steepest facet [m/m]; 0 on outlets.
    angle : float64 array, shape (N,)
        Facet angle ``r`` in ``[0, pi/4]`` [rad] of the steepest facet (first of tied ones).
    facet : int8 array, shape (N,)
        Index 0..7 of the steepest facet, ``-1`` on outlets.
    order : int32 array, shape (N,)
        Topological order: every donor comes before all its receivers. Flat node indices, int32
        (half the memory traffic of int64 for the order's writers and readers) unless the grid
        has 2**31 nodes or more, then int64.
    receiver_mask : uint8 array, shape (N,)
        Receiver directions: bit ``d`` is set if the node sends flow to its neighbour in
        direction ``d`` (0 E, 1 NE, 2 N, 3 NW, 4 W, 5 SW, 6 S, 7 SE). Receivers are listed in
        increasing ``d``, so the ``c``-th set bit is the direction of ``receivers[:, c]``.
    surface : float64 array, shape (ny, nx)
        Surface actually routed on (the input, or its pit-filled copy) [m].
    n_pits : int
        Interior nodes of the input with no downslope facet (pits and flats) that were resolved.
    n_raised : int
        Nodes the pit fill raised (0 when there were no pits).
    """

    grid: RasterGrid
    proportions: NDArray[np.float64]
    slope: NDArray[np.float64]
    angle: NDArray[np.float64]
    facet: NDArray[np.int8]
    order: NDArray[np.int32] | NDArray[np.int64]
    receiver_mask: NDArray[np.uint8]
    surface: NDArray[np.float64]
    n_pits: int
    n_raised: int

    @cached_property
    def receivers(self) -> NDArray[np.int64]:
        """Flat receiver indices, shape (N, w), -1 padding (see the class docstring)."""
        out = np.empty(self.proportions.shape, dtype=np.int64)
        _kernels.receivers_from_mask(self.receiver_mask, self.grid.nx, out.reshape(-1))
        return out

    @cached_property
    def direction(self) -> NDArray[np.float64]:
        """Flow direction of each routed node [rad, counter-clockwise from +x]; NaN on outlets."""
        out = np.full(self.grid.size, np.nan)
        routed = self.facet >= 0
        k = self.facet[routed]
        out[routed] = FACET_BASE[k] + FACET_SIGN[k] * self.angle[routed]
        return np.mod(out, 2 * np.pi)


NOT_FINITE = "elevation contains NaN or infinite values"


def _as_elevation(elevation: ArrayLike, check_finite: bool = True) -> NDArray[np.float64]:
    arr = np.asarray(elevation)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"elevation must be a real numeric array, got dtype {arr.dtype}")
    if arr.ndim != 2:
        raise ValueError(f"elevation must be a 2-D array, got {arr.ndim} dimension(s)")
    if min(arr.shape) < 3:
        raise ValueError(f"elevation must be at least 3 x 3 nodes, got shape {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    # route_dinf leaves this check to the facet kernel, which reads every value anyway
    if check_finite and not np.isfinite(arr).all():
        raise ValueError(NOT_FINITE)
    return arr


def _facets(z: NDArray[np.float64], grid: RasterGrid, split_ties: bool = True):
    n = grid.size
    # Uninitialised on purpose: the kernel writes every entry (one pass over memory, not two).
    # Allocated here rather than in the kernel: numpy puts large arrays on huge pages, which
    # the graph kernels' scattered accesses want (fewer TLB misses: the accumulation was 13 %
    # faster with a numpy-allocated output than with one allocated inside numba).
    proportions = np.empty((n, 2))
    slope = np.empty(n)
    angle = np.empty(n)
    facet = np.empty(n, dtype=np.int8)
    mask = np.empty(n, dtype=np.uint8)
    flat = z.ravel()
    pits, need, bad = _kernels.dinf_facets(
        flat,
        grid.ny,
        grid.nx,
        grid.dx,
        split_ties,
        proportions.reshape(-1),
        slope,
        angle,
        facet,
        mask,
    )
    if bad:
        raise ValueError(NOT_FINITE)
    if need > 2:  # exact ties with more than two receivers (symmetric surfaces only)
        wide = np.zeros((n, int(need)))
        wide[:, :2] = proportions
        _kernels.dinf_ties(flat, grid.ny, grid.nx, mask, wide)
        proportions = wide
    return proportions, slope, angle, facet, mask, int(pits)


def route_dinf(elevation: ArrayLike, grid: RasterGrid) -> FlowRouting:
    """Route flow over ``elevation`` by D-infinity; see the module docstring for conventions.

    Parameters
    ----------
    elevation : array_like, shape (ny, nx)
        Surface elevation [m], indexed ``[row, col]``.
    grid : RasterGrid
        Grid of the same shape.

    Returns
    -------
    FlowRouting

    Raises
    ------
    ValueError
        If ``elevation`` is not a finite real 2-D array of the grid's shape.
    """
    if not isinstance(grid, RasterGrid):
        raise ValueError(f"grid must be a landvar.grid.RasterGrid, got {type(grid).__name__}")
    z = _as_elevation(elevation, check_finite=False)  # checked by the facet pass
    if z.shape != grid.shape:
        raise ValueError(f"elevation has shape {z.shape}, grid has shape {grid.shape}")
    proportions, slope, angle, facet, mask, n_pits = _facets(z, grid)
    surface, n_raised = z, 0
    if n_pits:
        filled, n_raised = _kernels.priority_flood_epsilon(z.ravel(), grid.ny, grid.nx)
        surface = filled.reshape(grid.shape)
        # Filled flats are full of exact ties that mean nothing physically: take the first
        # steepest facet there (the fill's own tie-breaking is not symmetric anyway).
        proportions, slope, angle, facet, mask, left = _facets(surface, grid, False)
        if left:  # cannot happen: every filled node has a strictly lower 8-neighbour
            raise RuntimeError(f"{left} pits remain after Priority-Flood; please report this")
    # one slot of scratch for the kernel; int32 indices while they fit
    order = np.empty(grid.size + 1, dtype=np.int32 if grid.size < 2**31 - 1 else np.int64)
    if _kernels.topological_order(mask, grid.ny, grid.nx, order) != grid.size:
        # cannot happen: receivers are strictly lower
        raise RuntimeError("the receiver graph has a cycle; please report this")
    return FlowRouting(
        grid=grid,
        proportions=proportions,
        slope=slope,
        angle=angle,
        facet=facet,
        order=order[: grid.size],
        receiver_mask=mask,
        surface=surface,
        n_pits=n_pits,
        n_raised=int(n_raised),
    )


def fill_depressions(elevation: ArrayLike) -> NDArray[np.float64]:
    """Fill every depression so that each interior node drains to the perimeter.

    Priority-Flood + epsilon (Barnes et al. 2014) from the perimeter nodes, 8-connected: a
    depression is raised to its spill level and given the smallest representable gradient
    (``nextafter`` steps, at least 1e-150 m) towards its spill point, so that every interior
    node has a strictly lower 8-neighbour on a path to the perimeter. Nodes that already have
    one keep their elevation exactly. This is the fill :func:`route_dinf` applies to surfaces
    with pits.

    Parameters
    ----------
    elevation : array_like, shape (ny, nx)
        Finite elevations [m], at least 3 x 3 nodes.

    Returns
    -------
    numpy.ndarray, shape (ny, nx)
        The filled copy.
    """
    z = _as_elevation(elevation, check_finite=True)
    filled, _ = _kernels.priority_flood_epsilon(z.ravel(), z.shape[0], z.shape[1])
    return filled.reshape(z.shape)


def accumulate_graph(
    order: ArrayLike, receivers: ArrayLike, proportions: ArrayLike, source: ArrayLike
) -> NDArray[np.float64]:
    """Accumulate ``source`` down any flow graph: ``A_i = source_i + sum_j P_ji A_j``.

    For graphs that :func:`route_dinf` does not build itself (e.g. a grid that wraps).

    Parameters
    ----------
    order : int array, shape (N,)
        Every node once, each before all of its receivers (e.g. by decreasing elevation).
    receivers : int array, shape (N, w)
        Flat receiver indices, ``-1`` after the last one of a node.
    proportions : float array, shape (N, w)
        Fraction of the node's flow sent to each receiver.
    source : float array, shape (N,)
        Local contribution of each node.
    """
    rec = np.ascontiguousarray(receivers, dtype=np.int64)
    prop = np.ascontiguousarray(proportions, dtype=np.float64)
    src = np.ascontiguousarray(source, dtype=np.float64).ravel()
    idx = np.ascontiguousarray(order, dtype=np.int64).ravel()
    n = src.size
    if rec.ndim != 2 or rec.shape[0] != n or prop.shape != rec.shape:
        raise ValueError(
            f"receivers {rec.shape} and proportions {prop.shape} must both be (N, w), N = {n}"
        )
    # a permutation of 0..n-1: in range, and each node counted once; O(n), not a sort, since
    # the periodic stripe calls this on every evaluation of its residual
    in_range = idx.size == n and (n == 0 or (idx.min() >= 0 and idx.max() < n))
    if not in_range or np.any(np.bincount(idx, minlength=n) != 1):
        raise ValueError("order must list every node exactly once")
    if rec.size and (rec.max() >= n or rec.min() < -1):
        raise ValueError(f"receivers must be flat indices in [0, {n}) or -1")
    return _kernels.accumulate_kernel(idx, rec, prop, src)


def accumulate(routing: FlowRouting, source: ArrayLike) -> NDArray[np.float64]:
    """Accumulate ``source`` down the network: ``A_i = source_i + sum_j P_ji A_j``.

    Parameters
    ----------
    routing : FlowRouting
        Result of :func:`route_dinf`.
    source : array_like, shape (ny, nx) or (N,)
        Local contribution of each node (e.g. cell area [m^2]).

    Returns
    -------
    numpy.ndarray
        Accumulated values, same shape as ``source``.
    """
    src = np.asarray(source)
    if src.dtype.kind not in "iuf":
        raise ValueError(f"source must be a real numeric array, got dtype {src.dtype}")
    if src.size != routing.grid.size or src.ndim not in (1, 2):
        raise ValueError(f"source has shape {src.shape}, grid has shape {routing.grid.shape}")
    if src.ndim == 2 and src.shape != routing.grid.shape:
        raise ValueError(f"source has shape {src.shape}, grid has shape {routing.grid.shape}")
    flat = np.ascontiguousarray(src, dtype=np.float64).ravel()
    # N + 1 entries, the last a sink for absent receivers; allocated by numpy (huge pages)
    out = np.empty(flat.size + 1)
    _kernels.accumulate_mask(
        routing.order,
        routing.receiver_mask,
        routing.grid.nx,
        routing.proportions.reshape(-1),
        flat,
        out,
    )
    return out[: flat.size].reshape(src.shape)


def upstream_fraction(routing: FlowRouting, target: ArrayLike) -> NDArray[np.float64]:
    """Fraction of each node's flow that passes through the ``target`` nodes (D-infinity).

    ``sum(cell_area * upstream_fraction(routing, target))`` is the area draining through the
    target, e.g. the catchment of one contour segment.

    Parameters
    ----------
    routing : FlowRouting
        Result of :func:`route_dinf`.
    target : bool array_like, shape (ny, nx)
        Nodes whose catchment is wanted.

    Returns
    -------
    numpy.ndarray, shape (ny, nx)
        Values in [0, 1]; 1 on the target.
    """
    mask = np.asarray(target)
    if mask.dtype != np.bool_ or mask.shape != routing.grid.shape:
        raise ValueError(f"target must be a boolean array of shape {routing.grid.shape}")
    out = _kernels.upstream_fraction_kernel(
        routing.order, routing.receivers, routing.proportions, np.ascontiguousarray(mask).ravel()
    )
    return out.reshape(routing.grid.shape)


def _grid_for(elevation: ArrayLike, dx: float) -> tuple[NDArray[np.float64], RasterGrid]:
    if isinstance(dx, bool) or not isinstance(dx, numbers.Real):
        raise ValueError(f"dx must be a positive number of metres, got {dx!r}")
    z = _as_elevation(elevation, check_finite=False)  # route_dinf checks it
    return z, RasterGrid.like(z, dx)


def contributing_area(elevation: ArrayLike, dx: float) -> NDArray[np.float64]:
    """D-infinity contributing area ``A`` [m^2] of every node, own cell included.

    Edge nodes are outlets with no cell area of their own; their value is the area flowing in.

    Parameters
    ----------
    elevation : array_like, shape (ny, nx)
        Surface elevation [m].
    dx : float
        Node spacing [m].
    """
    z, grid = _grid_for(elevation, dx)
    return accumulate(route_dinf(z, grid), grid.cell_area)


def specific_catchment_area(elevation: ArrayLike, dx: float) -> NDArray[np.float64]:
    """D-infinity specific catchment area ``a = A / dx`` [m] (contour width ``dx``, TauDEM)."""
    z, grid = _grid_for(elevation, dx)
    return accumulate(route_dinf(z, grid), grid.cell_area) / grid.dx
