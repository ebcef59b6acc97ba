"""The D = 0 functional J2 on the D∞ facets, and its exact first variation.

The steady state the LEM solves is ``K a^m s = U`` with ``s`` the slope of each node's steepest
D∞ facet (Tarboton 1997; notes §1, §3), not a cell-gradient slope. The J2 consistent with that
discretisation weights each node's facet slope by its link factor ``F = cos r + (4r/π) sin r``
(r the facet angle):

``J2_F[h] = (U/K)^(1/m) Σ_i dx² F_i s_i^p``,  p = (m − 1)/m, over the interior nodes.

At a D = 0 steady state ``(U/K)^(1/m) s^p = (U/K) a^(1−m)``, so ``J2_F = (U/K) dx² Σ F a^(1−m)``,
which is Σ cell_area·h by the exact grid identity (notes §3): J2_F *is* the objective there.

**First variation.** Hold each node's facet (valid away from facet ties) and vary h by εg. With
``s1 = (h0 − h1)/dx``, ``s2 = (h1 − h2)/dx`` (h1 the facet's cardinal and h2 its diagonal
neighbour), the D∞ drop ``Δ = h0 − (1−α)h1 − α h2`` (α = 4r/π) equals ``dx s F`` exactly, and
differentiating both forms gives, node by node,

``δ(F s^p) = p s^(p−1) Lg/dx + s^p B(r) δr``,
``B(r) = (p − 1 + 4/π) sin r + (1 − p)(4r/π) cos r``,
``δr = (s1 δs2 − s2 δs1)/s²``,

where ``Lg = g0 − Σ_k P_0k g_k`` is the D∞ drop of g with the routing of h. On a clipped facet
(r = 0 or π/4) δr = 0. The first term summed is ``p Σ_i w_i Lg_i`` with ``w_i = (U/K)^(1/m) dx
s_i^(p−1)``; at a D = 0 steady state ``w_i = A_i`` (the catchment area), and the discrete Green
identity ``Σ_i A_i Lg_i = Σ_i cell_area g_i`` (for g = 0 on the outlets; the same telescoping as
Σ cell h = Σ A Δh) makes it ``p Σ cell_area g``. So

``δJ2_F[g] = p Σ cell_area g + T[g] + p Σ_i (w_i − A_i) Lg_i``,
``T[g] = (U/K)^(1/m) dx² Σ_i s_i^p B(r_i) δr_i``,

the continuum's ``δJ2 = p ∫ g`` plus the D∞ angle term T (the grid's remainder, from the facet
angles the variation turns) plus a steady-state defect that vanishes at a D = 0 steady state.
A variation that keeps every facet angle (g = c h, say) has T = 0. Nodes with tied facets (more
than two receivers, not all of them outlets) make J2_F non-differentiable; they are counted and
the variation is NaN.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar.grid import RasterGrid, check_spacing
from landvar.routing import FlowRouting, accumulate, route_dinf
from landvar.routing.dinf import FACET_CARDINAL_OFFSET, FACET_DIAGONAL_OFFSET
from landvar.variational.identities import link_factor
from landvar.variational.lattice import as_field, boundary_mask
from landvar.variational.second_variation import exponent_p, prefactor


def angle_weight(r: ArrayLike, p: float) -> NDArray[np.float64]:
    """``B(r) = (p − 1 + 4/π) sin r + (1 − p)(4r/π) cos r``: d(F s^p)/dr at fixed D∞ drop,
    over s^p (module docstring); 0 at r = 0."""
    r = np.asarray(r, dtype=float)
    return (p - 1.0 + 4.0 / np.pi) * np.sin(r) + (1.0 - p) * (4.0 * r / np.pi) * np.cos(r)


class FacetJ2:
    """J2_F of one surface and its exact first variations, with the surface's D∞ routing held.

    Parameters
    ----------
    elevation : array_like, shape (ny, nx)
        h [m], 0 on the edge nodes (outlets), every interior facet slope > 0 (no flats).
    dx : float
        Node spacing [m].
    m, K, U : float
        Erosion exponent (> 0, ≠ 1 makes p ≠ 0), erodibility [m^(1−m)/yr], uplift [m/yr].
    routing : FlowRouting, optional
        Precomputed :func:`landvar.routing.route_dinf` of ``elevation``.
    """

    def __init__(
        self,
        elevation: ArrayLike,
        dx: float,
        m: float,
        K: float,
        U: float,
        routing: FlowRouting | None = None,
    ) -> None:
        h = as_field(elevation, "elevation")
        if h.ndim != 2:
            raise ValueError("elevation must be a 2-D array for the D-infinity J2")
        self.h = h
        self.dx = check_spacing(dx)
        self.p = exponent_p(m)
        self.c = prefactor(m, K, U)
        grid = RasterGrid.like(h, self.dx)
        self.routing = routing if routing is not None else route_dinf(h, grid)
        self.cell_area = grid.cell_area
        self.area = accumulate(self.routing, grid.cell_area).ravel()
        ny, nx = h.shape
        rows, cols = np.nonzero(~boundary_mask(h.shape))
        self.nodes = rows * nx + cols
        self.s = self.routing.slope[self.nodes]
        if self.routing.n_pits or np.any(self.s <= 0.0):
            raise ValueError(
                "J2_F needs a positive facet slope at every interior node (no pits or flats; "
                f"this surface has {self.routing.n_pits} pit node(s))"
            )
        self.r = self.routing.angle[self.nodes]
        self.F = link_factor(self.r)
        k = self.routing.facet[self.nodes].astype(np.int64)
        self.j1 = (rows + FACET_CARDINAL_OFFSET[k, 0]) * nx + cols + FACET_CARDINAL_OFFSET[k, 1]
        self.j2 = (rows + FACET_DIAGONAL_OFFSET[k, 0]) * nx + cols + FACET_DIAGONAL_OFFSET[k, 1]
        z = self.routing.surface.ravel()  # the surface routed on (h unless it had pits)
        self.s1 = (z[self.nodes] - z[self.j1]) / self.dx
        self.s2 = (z[self.j1] - z[self.j2]) / self.dx
        # strictly inside the facet: the angle moves with g; clipped (0 or π/4): it does not
        self.inside = (self.r > 0.0) & (self.r < np.pi / 4)
        # a tie between facets makes J2_F non-differentiable unless every tied receiver is an
        # outlet (g = 0 there: next to a corner, two edge neighbours at h = 0 always tie);
        # splits below 1e-9 are facets with r ~ 1e-18, the same slope to first order
        recv = self.routing.receivers[self.nodes]
        split = self.routing.proportions[self.nodes] > 1e-9
        interior_receiver = split & (recv >= 0) & ~boundary_mask(h.shape).ravel()[recv]
        self.tied_nodes = int(np.sum((split.sum(axis=1) > 2) & interior_receiver.any(axis=1)))

    def value(self) -> float:
        """``J2_F = (U/K)^(1/m) dx² Σ F s^p`` [m³]."""
        return self.c * self.dx**2 * math.fsum(self.F * self.s**self.p)

    def first_variation(self, variation: ArrayLike) -> dict[str, float]:
        """Exact ``dJ2_F[h + εg]/dε`` at ε = 0 (facets held) and its parts [m³].

        Returns
        -------
        dict
            ``first`` = δJ2_F[g]; ``p_sum`` = p Σ cell_area g (the continuum value at a D = 0
            steady state); ``angle`` = T[g]; ``defect`` = p Σ (w − A) Lg, so that
            ``first = p_sum + angle + defect`` up to round-off; ``norm`` = |p| Σ cell_area |g|,
            the scale the parts are compared with (it has no cancellation, unlike Σ g for
            variations of zero mean). All NaN where tied facets make J2_F non-differentiable.
        """
        g = as_field(variation, "variation")
        if g.shape != self.h.shape:
            raise ValueError(f"variation has shape {g.shape}, elevation has shape {self.h.shape}")
        if np.any(g[boundary_mask(g.shape)] != 0.0):
            raise ValueError("variation must vanish on the boundary nodes")
        norm = abs(self.p) * math.fsum((self.cell_area * np.abs(g)).ravel())
        if self.tied_nodes:
            nan = float("nan")
            return {"first": nan, "p_sum": nan, "angle": nan, "defect": nan, "norm": norm}
        gf = g.ravel()
        recv = self.routing.receivers[self.nodes]
        lg = gf[self.nodes] - np.sum(
            self.routing.proportions[self.nodes] * np.where(recv >= 0, gf[recv], 0.0), axis=1
        )
        ds1 = (gf[self.nodes] - gf[self.j1]) / self.dx
        ds2 = (gf[self.j1] - gf[self.j2]) / self.dx
        dr = np.where(self.inside, (self.s1 * ds2 - self.s2 * ds1) / self.s**2, 0.0)
        sp = self.s**self.p
        w = self.c * self.dx * self.s ** (self.p - 1.0)
        green = self.p * math.fsum(w * lg)
        angle = self.c * self.dx**2 * math.fsum(sp * angle_weight(self.r, self.p) * dr)
        p_sum = self.p * math.fsum((self.cell_area * g).ravel())
        defect = self.p * math.fsum((w - self.area[self.nodes]) * lg)
        return {
            "first": green + angle,
            "p_sum": p_sum,
            "angle": angle,
            "defect": defect,
            "norm": norm,
        }
