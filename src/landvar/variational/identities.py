"""The paper's integral identities for steady states, in continuum and exact grid forms.

Continuum forms (paper §4 and §6, notes §5), evaluated with :mod:`.lattice` quadrature:

- D = 0:           ``∫h = (U/K) ∫a^(1−m)``
- Δh form (D ≥ 0): ``∫h = (U/K) ∫a^(1−m) + (D/K) ∫a^(1−m) Δh``
- boundary form:   ``(U/K) ∫a^(1−m) + (D/K) ∮a^(1−m) ∂h/∂n`` (eq. functional_G_C_2), which the
  paper obtains from ``J_G = ∫h − (D/K) ∫h Δa^(1−m)`` (eq. functional_G) by integrating by parts.

Their relation on the lattice, proved by summation by parts (see :mod:`.lattice`): with the
interior-node Laplacian and the one-sided boundary derivative,
``Σ_int dx^d (a^(1−m) Δh − h Δa^(1−m)) = ∮ a^(1−m) ∂h/∂n`` holds to round-off when h = 0 on the
boundary. So the boundary form equals ``J_G`` only when ``∫h Δa^(1−m)`` is read in that
(summed-by-parts, weak) sense; as a pointwise integral it diverges at divides where a → 0
(notes §6.3). The boundary form is **not** ``∫h``: it misses
``(D/K) ∫h Δa^(1−m) = −(D/K) ∫∇h·∇a^(1−m)``, a term as large as the diffusion term itself.

Exact grid forms (notes §3), D∞ routing, interior nodes only (they are the nodes that erode):

- ``Σ cell_area·h = Σ A_i Δh_i`` with ``Δh_i = h_i − Σ_k P_ik h_k``, for **any** routed surface
  with h = 0 on the outlets (round-off);
- ``Δh_i = s_i dx F_i``, ``F = cos r + (4r/π) sin r`` ∈ [1, √2] (round-off; the link factor);
- at a discrete steady state ``U + D Δ₅h − K a^m s = 0``:
  ``Σ cell_area·h = (dx²/K) Σ F a^(1−m) (U + D Δ₅h)``. Its residual equals
  ``−(dx²/K) Σ F a^(1−m) R_i`` exactly, R the residual of the discrete steady-state equation.

The continuum forms evaluated with the D∞ ``a`` are only consistent, not exact: the trapezoid
rule and the one-sided boundary derivative are O(dx) near the outlets, D∞ puts a cell's whole
area at its downslope face (``a_num ≈ a(x) + dx/2`` along a flow line), and oblique flow makes
``a_num`` differ from the continuum ``a`` by a direction-dependent factor that the link factor F
compensates only in the exact grid form. Measured magnitudes are in the tests and the report.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar.grid import RasterGrid, check_real, check_spacing
from landvar.routing import FlowRouting, accumulate, route_dinf
from landvar.variational.lattice import (
    as_field,
    boundary_flux,
    boundary_mask,
    interior,
    laplacian_interior,
    trapezoid,
)


def check_exponent(m: object) -> float:
    """The erosion exponent ``m`` (> 0) after validation."""
    return check_real(m, "m", positive=True)


def check_coefficients(
    m: object, K: object, D: object, *, k_zero: bool = False
) -> tuple[float, float, float]:
    """``(m, K, D)`` after validation: m > 0, D >= 0 and K > 0 (K >= 0 with ``k_zero``)."""
    K = check_real(K, "K", nonneg=True) if k_zero else check_real(K, "K", positive=True)
    return check_exponent(m), K, check_real(D, "D", nonneg=True)


def area_power(a: NDArray, m: float) -> tuple[NDArray[np.float64], int]:
    """``a^(1−m)`` with the convention for ``a = 0`` (only outlets can have it).

    For m < 1 the value is 0, for m = 1 it is 1 (``a^0``); for m > 1 it would be infinite and
    the node is left out (value 0). Returns the array and the number of nodes left out.
    """
    if np.any(a < 0.0):
        raise ValueError("specific catchment area a must be >= 0")
    dry = a == 0.0
    out = np.zeros_like(a)
    out[~dry] = a[~dry] ** (1.0 - m)
    if m == 1.0:
        out[dry] = 1.0
        return out, 0
    return out, int(dry.sum()) if m > 1.0 else 0


def _check_boundary_zero(h: NDArray) -> None:
    if np.any(h[boundary_mask(h.shape)] != 0.0):
        raise ValueError("elevation must be exactly 0 on the boundary (outlet) nodes")


def continuum_identities(
    elevation: ArrayLike,
    a: ArrayLike,
    dx: float,
    m: float,
    K: float,
    D: float,
    U: float,
) -> dict[str, float]:
    """Terms and relative residuals of the continuum identities on a 1-D or 2-D lattice.

    Parameters
    ----------
    elevation : array_like
        Steady-state elevation h [m] on the node lattice, 0 on the boundary nodes.
    a : array_like
        Specific catchment area [m] at the same nodes (> 0 inside; boundary nodes carry their
        inflow, possibly 0). Analytic or from D∞ (``accumulate(...)/dx``).
    dx : float
        Node spacing [m].
    m, K, D, U : float
        Erosion exponent, erodibility [m^(1−m)/yr] (> 0), diffusivity [m²/yr] (≥ 0), uplift
        [m/yr] (> 0).

    Returns
    -------
    dict
        ``int_h`` = ∫h, ``uplift_term`` = (U/K)∫a^(1−m), ``diffusion_term`` =
        (D/K)∫a^(1−m)Δh (interior nodes), ``boundary_term`` = (D/K)∮a^(1−m)∂h/∂n,
        ``weak_term`` = (D/K)∫hΔa^(1−m) (interior nodes, 3/5-point Laplacian of nodal a^(1−m)),
        ``functional_G`` = ∫h − weak_term; all in [m^(d+1)] (m³ in 2-D, m² per unit width in
        1-D). Signed relative residuals: ``residual_d0`` = (∫h − uplift)/∫h,
        ``residual_dh`` = (∫h − uplift − diffusion)/∫h, ``residual_boundary`` =
        (∫h − uplift − boundary)/∫h, ``residual_functional_G`` =
        (J_G − uplift − boundary)/(uplift + boundary). ``n_area_excluded`` counts boundary
        nodes with a = 0 left out of ∫a^(1−m) when m > 1.
    """
    h = as_field(elevation, "elevation")
    a = as_field(a, "a")
    if a.shape != h.shape:
        raise ValueError(f"a has shape {a.shape}, elevation has shape {h.shape}")
    dx = check_spacing(dx)
    m, K, D = check_coefficients(m, K, D)
    U = check_real(U, "U", positive=True)
    _check_boundary_zero(h)
    if np.any(interior(a) <= 0.0):
        raise ValueError("a must be > 0 at every interior node")
    f, excluded = area_power(a, m)
    w = dx**h.ndim
    int_h = trapezoid(h, dx)
    uplift = U / K * trapezoid(f, dx)
    lap_h = laplacian_interior(h, dx)
    lap_f = laplacian_interior(f, dx)
    diffusion = D / K * w * float(np.sum(interior(f) * lap_h))
    boundary = D / K * boundary_flux(f, h, dx)
    weak = D / K * w * float(np.sum(interior(h) * lap_f))
    functional_g = int_h - weak
    return {
        "int_h": int_h,
        "uplift_term": uplift,
        "diffusion_term": diffusion,
        "boundary_term": boundary,
        "weak_term": weak,
        "functional_G": functional_g,
        "residual_d0": (int_h - uplift) / int_h,
        "residual_dh": (int_h - uplift - diffusion) / int_h,
        "residual_boundary": (int_h - uplift - boundary) / int_h,
        "residual_functional_G": (functional_g - uplift - boundary) / (uplift + boundary),
        "n_area_excluded": excluded,
    }


def link_factor(angle: ArrayLike) -> NDArray[np.float64]:
    """``F = cos r + (4 r/π) sin r`` for the D∞ facet angle ``r`` ∈ [0, π/4] (notes §3)."""
    r = np.asarray(angle, dtype=float)
    return np.cos(r) + (4.0 * r / np.pi) * np.sin(r)


def route(elevation: NDArray, dx: float) -> tuple[RasterGrid, FlowRouting, NDArray]:
    """Grid, D∞ routing and specific catchment area a = A/dx [m] of a 2-D surface."""
    grid = RasterGrid.like(elevation, dx)
    routing = route_dinf(elevation, grid)
    a = accumulate(routing, grid.cell_area) / grid.dx
    return grid, routing, a


def dinf_drop(elevation: NDArray, routing: FlowRouting) -> NDArray[np.float64]:
    """``Δh_i = h_i − Σ_k P_ik h_k`` [m] at every node (0 on outlets), on the routed surface."""
    z = routing.surface.ravel()
    recv = routing.receivers
    zr = np.where(recv >= 0, z[np.maximum(recv, 0)], 0.0)
    drop = z - np.sum(routing.proportions * zr, axis=1)
    drop[routing.facet < 0] = 0.0
    return drop.reshape(elevation.shape)


def grid_identities(
    elevation: ArrayLike,
    dx: float,
    m: float,
    K: float,
    D: float,
    U: float | ArrayLike,
    routing: FlowRouting | None = None,
) -> dict[str, float]:
    """Exact grid identities of a D∞-routed 2-D surface and the steady-state residual.

    Parameters
    ----------
    elevation : array_like, shape (ny, nx)
        Elevation h [m], 0 on the edge nodes (outlets).
    dx : float
        Node spacing [m].
    m, K, D : float
        Erosion exponent, erodibility [m^(1−m)/yr] (> 0) and diffusivity [m²/yr] (≥ 0).
    U : float or array_like (ny, nx)
        Uplift [m/yr] (> 0); an array gives a per-node uplift (used to build exact discrete
        steady states out of arbitrary surfaces in tests).
    routing : FlowRouting, optional
        Precomputed :func:`landvar.routing.route_dinf` of ``elevation``.

    Returns
    -------
    dict
        ``sum_cell_h`` = Σ cell_area·h [m³]; ``sum_area_drop`` = Σ A Δh [m³];
        ``sum_slope_link`` = dx² Σ a s F [m³]; ``uplift_term_grid`` =
        (dx²/K) Σ F a^(1−m) U [m³]; ``diffusion_term_grid`` = (D dx²/K) Σ F a^(1−m) Δ₅h [m³];
        ``boundary_term_grid`` = (D/K) ∮ a^(1−m) ∂h/∂n [m³] (the paper's boundary flux with the
        edge nodes' a and the second-order one-sided derivative);
        ``diffusion_share_abs`` = (D dx²/K) Σ F a^(1−m) |Δ₅h| / Σ cell_area·h (the diffusion
        term without cancellation between ridges and valleys); relative residuals
        ``residual_dinf`` (Σcell h vs Σ A Δh), ``residual_link``
        (Σ A Δh vs dx² Σ a s F), ``residual_d0_grid`` (vs the uplift term only),
        ``residual_grid`` (vs uplift + diffusion), ``residual_boundary_grid`` (vs uplift +
        boundary), ``boundary_mismatch`` = |boundary − diffusion| / max(|boundary|, |diffusion|)
        (whether the boundary flux alone replaces the interior diffusion term; NaN for D = 0);
        the paper's eq. functional_G_C_2 in exact grid form: ``weak_term_grid`` =
        (D dx²/K) Σ h Δ₅f with f = F a^(1−m) inside and a^(1−m) on the edge nodes [m³],
        ``functional_G_grid`` = Σ cell_area·h − weak [m³], ``boundary_link_grid`` =
        (D/K) ∮ f (h_b − h_1)/dx [m³] and ``residual_functional_G_grid`` =
        (J_G − uplift − boundary_link) / Σ cell_area·h (summation by parts: as exact as
        ``residual_grid``), ``weak_divide_share`` = the share of Σ|h Δ₅f| on nodes with
        a < 2 dx (where Δa^(1−m) diverges as dx → 0); ``residual_predicted`` =
        −(dx²/K) Σ F a^(1−m) R / Σcell h (equals ``residual_grid``); ``steady_residual`` =
        max|R| / max U with ``R = U + D Δ₅h − K a^m s``; ``mean_F``; ``mean_h_interior`` =
        Σ h / N_interior [m]; ``mean_h_trapezoid`` = Σ h / ((nx−1)(ny−1)) [m]; ``n_pits`` of
        the routing.
    """
    h = as_field(elevation, "elevation")
    if h.ndim != 2:
        raise ValueError("elevation must be a 2-D array for the D-infinity grid identities")
    dx = check_spacing(dx)
    m, K, D = check_coefficients(m, K, D)
    u = np.asarray(U, dtype=float)
    if u.ndim == 0:
        u = np.full(h.shape, check_real(float(u), "U", positive=True))
    elif u.shape != h.shape or not np.all(np.isfinite(u)) or np.any(u <= 0.0):
        raise ValueError("U must be a positive number or a positive finite array like elevation")
    _check_boundary_zero(h)
    grid = RasterGrid.like(h, dx)
    if routing is None:
        routing = route_dinf(h, grid)
    area = accumulate(routing, grid.cell_area)
    a = area / dx
    drop = dinf_drop(h, routing)
    s = routing.slope.reshape(h.shape)
    F = link_factor(routing.angle).reshape(h.shape)
    ai, si, Fi, hi, ui = (interior(x) for x in (a, s, F, h, u))
    fi = ai ** (1.0 - m)
    lap = laplacian_interior(h, dx)
    R = ui + D * lap - K * ai**m * si
    sum_cell_h = float(np.sum(grid.cell_area * h))
    sum_area_drop = float(np.sum(area * drop))
    sum_slope_link = dx**2 * float(np.sum(ai * si * Fi))
    uplift = dx**2 / K * float(np.sum(Fi * fi * ui))
    diffusion = D * dx**2 / K * float(np.sum(Fi * fi * lap))
    # the same with |Δ₅h|: how much of Σh diffusion supports or removes anywhere (the signed
    # term can cancel between ridges and valleys while diffusion matters locally)
    diffusion_abs = D * dx**2 / K * float(np.sum(Fi * fi * np.abs(lap)))
    f_all, _ = area_power(a, m)
    boundary = D / K * boundary_flux(f_all, h, dx, order=2)
    # the paper's J_G = ∫h − (D/K)∫hΔa^(1−m) in the grid's exact form: weight f = F a^(1−m)
    # inside (the identity's), the edge nodes' a^(1−m) outside; summation by parts of the
    # 5-point Laplacian with h = 0 on the edges is exact with the first-order boundary flux
    f_green = f_all.copy()
    f_green[1:-1, 1:-1] = Fi * fi
    h_lap_f = interior(h) * laplacian_interior(f_green, dx)
    weak = D * dx**2 / K * float(np.sum(h_lap_f))
    functional_g = sum_cell_h - weak
    boundary_link = D / K * boundary_flux(f_green, h, dx, order=1)
    divide = ai < 2.0 * dx  # specific area below two cells: the divide nodes
    total_weak = float(np.sum(np.abs(h_lap_f)))
    both = max(abs(boundary), abs(diffusion))
    predicted = -(dx**2) / K * float(np.sum(Fi * fi * R))
    return {
        "sum_cell_h": sum_cell_h,
        "sum_area_drop": sum_area_drop,
        "sum_slope_link": sum_slope_link,
        "uplift_term_grid": uplift,
        "diffusion_term_grid": diffusion,
        "boundary_term_grid": boundary,
        "residual_dinf": (sum_cell_h - sum_area_drop) / sum_cell_h,
        "residual_link": (sum_area_drop - sum_slope_link) / sum_cell_h,
        "residual_d0_grid": (sum_cell_h - uplift) / sum_cell_h,
        "diffusion_share_abs": diffusion_abs / sum_cell_h,
        "residual_grid": (sum_cell_h - uplift - diffusion) / sum_cell_h,
        "residual_boundary_grid": (sum_cell_h - uplift - boundary) / sum_cell_h,
        "boundary_mismatch": abs(boundary - diffusion) / both if both > 0 else float("nan"),
        "weak_term_grid": weak,
        "functional_G_grid": functional_g,
        "boundary_link_grid": boundary_link,
        "residual_functional_G_grid": (functional_g - uplift - boundary_link) / sum_cell_h,
        "weak_divide_share": (
            float(np.sum(np.abs(h_lap_f[divide]))) / total_weak if total_weak > 0 else float("nan")
        ),
        "residual_predicted": predicted / sum_cell_h,
        "steady_residual": float(np.max(np.abs(R)) / np.max(ui)),
        "mean_F": float(np.mean(Fi)),
        "mean_h_interior": float(np.mean(hi)),
        "mean_h_trapezoid": float(np.sum(h) / ((h.shape[0] - 1) * (h.shape[1] - 1))),
        "n_pits": int(routing.n_pits),
    }
