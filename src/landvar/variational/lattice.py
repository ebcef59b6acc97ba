"""Discrete operators on the node lattice, shared by every variational diagnostic.

A field is a 1-D profile or a 2-D raster (indexed ``[row, col]``) of node values with spacing
``dx`` [m]. The first and last node along every axis are boundary nodes (outlets, ``h = 0``).

Three discretisations are used, each for a stated reason:

- **Trapezoid rule on the node lattice** for domain integrals ``∫ f``: weight ``dx^d`` inside,
  halved on every boundary face (``dx^d / 2`` on edges, ``dx^d / 4`` on corners). It is
  second-order for smooth ``f`` and, for ``h = 0`` on the boundary, equals
  ``Σ cell_area · h`` exactly.
- **The 5-point (3-point in 1-D) Laplacian** at interior nodes, the operator the LEM uses, with
  a one-sided outward normal derivative ``(f_b − f_in)/dx`` on boundary faces. With these two the
  discrete Green identity ``Σ_int dx^d (f Δh − h Δf) = ∮ f ∂h/∂n`` holds *exactly* whenever
  ``h = 0`` on the boundary (summation by parts), which is what makes the boundary form of the
  paper's general-D identity checkable on a grid.
- **Cell-centred gradients** from the ``2^d`` corner nodes of each cell (the mean of the edge
  differences), integrated with one value per cell (weight ``dx^d``). The discrete functional
  ``Σ_cells dx^d f(∇h_c)`` is then a smooth function of the node values whose exact second
  derivative has the same form as the continuum second variation, cell by cell.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def as_field(values: ArrayLike, name: str = "elevation", min_nodes: int = 3) -> NDArray:
    """``values`` as a finite float64 1-D or 2-D array with at least ``min_nodes`` per axis."""
    arr = np.asarray(values)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a real numeric array, got dtype {arr.dtype}")
    if arr.ndim not in (1, 2):
        raise ValueError(f"{name} must be a 1-D or 2-D array, got {arr.ndim} dimension(s)")
    if min(arr.shape) < min_nodes:
        raise ValueError(f"{name} must have at least {min_nodes} nodes per axis, got {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def interior(field: NDArray) -> NDArray:
    """View of the interior nodes (every axis without its first and last node)."""
    return field[(slice(1, -1),) * field.ndim]


def boundary_mask(shape: tuple[int, ...]) -> NDArray[np.bool_]:
    """True on boundary nodes (first/last node along any axis)."""
    mask = np.ones(shape, dtype=bool)
    mask[(slice(1, -1),) * len(shape)] = False
    return mask


def trapezoid_weights(shape: tuple[int, ...], dx: float) -> NDArray[np.float64]:
    """Trapezoid quadrature weights of the node lattice [m^d]; they sum to the domain measure."""
    w = np.ones(())
    for n in shape:
        w1 = np.full(n, dx)
        w1[0] = w1[-1] = 0.5 * dx
        w = np.multiply.outer(w, w1)
    return w


def trapezoid(field: NDArray, dx: float) -> float:
    """``∫ f`` by the trapezoid rule on the node lattice [units of f · m^d]."""
    return float(np.sum(trapezoid_weights(field.shape, dx) * field))


def laplacian_interior(h: NDArray, dx: float) -> NDArray[np.float64]:
    """5-point (2-D) or 3-point (1-D) Laplacian at the interior nodes [units of h / m^2].

    Returns an array of the interior's shape (``n - 2`` along every axis).
    """
    core = interior(h)
    out = np.zeros_like(core)
    for axis in range(h.ndim):
        lo = [slice(1, -1)] * h.ndim
        hi = [slice(1, -1)] * h.ndim
        lo[axis] = slice(0, -2)
        hi[axis] = slice(2, None)
        out += h[tuple(lo)] + h[tuple(hi)] - 2.0 * core
    return out / dx**2


def boundary_flux(f: NDArray, h: NDArray, dx: float, order: int = 1) -> float:
    """``∮ f ∂h/∂n`` with a one-sided outward normal derivative at the boundary nodes.

    ``order = 1``: ``(h_b − h_1)/dx`` — the derivative that makes the discrete Green identity
    exact. ``order = 2``: ``(3 h_b − 4 h_1 + h_2)/(2 dx)``, second order for smooth h. ``h_1``,
    ``h_2`` are the next nodes inwards along the normal. Each face contributes
    ``Σ_face w_face f_b ∂h/∂n`` with ``w_face`` the trapezoid weights along the face (1 in 1-D,
    ``dx`` with halved corners in 2-D). Units: [f · h / m · m^(d-1)].
    """
    if order not in (1, 2):
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    total = 0.0
    for axis in range(h.ndim):
        other = tuple(n for k, n in enumerate(h.shape) if k != axis)
        w_face = trapezoid_weights(other, dx) if other else np.ones(())
        for b, step in ((0, 1), (-1, -1)):
            fb = np.take(f, b, axis=axis)
            hb = np.take(h, b, axis=axis)
            h1 = np.take(h, b + step, axis=axis)
            if order == 1:
                dn = (hb - h1) / dx
            else:
                dn = (3.0 * hb - 4.0 * h1 + np.take(h, b + 2 * step, axis=axis)) / (2.0 * dx)
            total += float(np.sum(w_face * fb * dn))
    return total


def cell_gradient(h: NDArray, dx: float) -> NDArray[np.float64]:
    """Cell-centred gradient from the corner nodes, shape ``(d, *cells)`` [units of h / m].

    Component ``k`` is the difference along axis ``k`` averaged over the other axes' two corner
    nodes; in 2-D that is ``∂h/∂row = (h10 − h00 + h11 − h01) / (2 dx)`` and
    ``∂h/∂col = (h01 − h00 + h11 − h10) / (2 dx)``. It is exact for bilinear ``h`` and
    second-order at the cell centre for smooth ``h``.
    """
    comps = []
    for axis in range(h.ndim):
        g = np.diff(h, axis=axis) / dx
        for other in range(h.ndim):
            if other != axis:
                lo = [slice(None)] * h.ndim
                hi = [slice(None)] * h.ndim
                lo[other] = slice(0, -1)
                hi[other] = slice(1, None)
                g = 0.5 * (g[tuple(lo)] + g[tuple(hi)])
        comps.append(g)
    return np.stack(comps)


def link_differences(h: NDArray) -> list[NDArray[np.float64]]:
    """Differences ``h_j − h_i`` along every lattice link, one array per axis [units of h]."""
    return [np.diff(h, axis=axis) for axis in range(h.ndim)]
