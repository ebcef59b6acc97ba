"""K = 0 (no erosion): which functional does the Poisson steady state ``D Δh + U = 0`` minimise?

Paper eq. functional_K0: ``J_paper[h] = ∫ h + (D/2U)|∇h|²``. Its first variation is
``∫ g (1 − (D/U) Δh)`` (the paper's appendix writes ``1 + (D/U)Δh``, a sign slip in the
integration by parts), so its Euler–Lagrange equation is ``D Δh = U``: it is minimised by
``−h_ss``, and at ``h_ss`` its first variation is ``2 ∫ g ≠ 0``. The steady state minimises
``J_corr[h] = ∫ (D/2U)|∇h|² − h`` (notes §6.2), with minimum value ``−½ ∫ h_ss``.

Discretisation: ``∫|∇h|²`` is the link sum ``dx^(d−2) Σ_links (h_j − h_i)²`` (each lattice link
carries dx^d of area and the difference quotient over dx), and ``∫h`` the trapezoid rule. Its
gradient with respect to an interior node is ``−dx^d Δ₅h``, so the discrete ``J_corr`` is
minimised *exactly* by the discrete Poisson solution with the 5-point Laplacian, the operator
the LEM uses. Both functionals are exactly quadratic in ε along ``h + εg``:
``J(ε) = J(0) + J1 ε + ½ J2 ε²`` with ``J2 = (D/U) ∫|∇g|²`` for both.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from landvar.grid import check_real, check_spacing
from landvar.variational.lattice import as_field, boundary_mask, link_differences, trapezoid


def solve_poisson(shape: tuple[int, ...], dx: float, D: float, U: float) -> NDArray[np.float64]:
    """Discrete ``D Δh + U = 0`` (5/3-point Laplacian), h = 0 on the boundary [m].

    Direct sparse solve (SuperLU); for the 101 x 101 square this takes ~0.1 s.
    """
    dx = check_spacing(dx)
    D = check_real(D, "D", positive=True)
    U = check_real(U, "U", positive=True)
    shape = tuple(int(n) for n in shape)
    if len(shape) not in (1, 2) or min(shape) < 3:
        raise ValueError(f"shape must be 1-D or 2-D with at least 3 nodes per axis, got {shape}")
    inner = [n - 2 for n in shape]
    ops = [sp.diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(n, n)) for n in inner]
    if len(inner) == 1:
        lap = ops[0]
    else:
        lap = sp.kronsum(ops[1], ops[0])  # x (last axis) fastest, C order
    lap = (lap / dx**2).tocsc()
    rhs = np.full(lap.shape[0], -U / D)
    h = np.zeros(shape)
    h[(slice(1, -1),) * len(shape)] = spla.spsolve(lap, rhs).reshape(inner)
    return h


def dirichlet_energy(h: NDArray, dx: float) -> float:
    """``∫|∇h|²`` as the link sum ``dx^(d−2) Σ_links (h_j − h_i)²`` [units of h² · m^(d−2)]."""
    return dx ** (h.ndim - 2) * float(sum(np.sum(d**2) for d in link_differences(h)))


def k0_functionals(
    elevation: ArrayLike,
    variation: ArrayLike,
    dx: float,
    D: float,
    U: float,
    eps: ArrayLike | None = None,
) -> dict[str, object]:
    """Both K = 0 functionals along ``h_ss + ε g``.

    Parameters
    ----------
    elevation : array_like (1-D or 2-D)
        The K = 0 steady state h_ss [m] (0 on the boundary).
    variation : array_like
        g [m], 0 on the boundary; it is rescaled to ``max|g| = max h_ss`` so ε is
        dimensionless.
    dx, D, U : float
        Spacing [m], diffusivity [m²/yr], uplift [m/yr].
    eps : array_like, optional
        ε values at which to tabulate the functionals (default 41 points in [−1, 1]).

    Returns
    -------
    dict
        ``eps``, ``J_paper``, ``J_corrected`` (arrays, [m^(d+1)]); for each functional the
        first variation at ε = 0 (``dJ_paper``, ``dJ_corrected``), the common second variation
        ``d2J`` = (D/U)∫|∇g|² > 0, the minimisers along the line ``argmin_paper`` and
        ``argmin_corrected`` (dimensionless ε*: 0 means h_ss is the minimiser), the minima
        ``min_paper``, ``min_corrected``, the values at ε = 0, ``half_int_h`` = −½∫h_ss and
        ``rel_min_corrected`` = (min_corrected + ½∫h_ss)/(½∫h_ss); ``int_g``, ``int_h``.
    """
    h = as_field(elevation, "elevation")
    g = as_field(variation, "variation")
    if g.shape != h.shape:
        raise ValueError(f"variation has shape {g.shape}, elevation has shape {h.shape}")
    dx = check_spacing(dx)
    D = check_real(D, "D", positive=True)
    U = check_real(U, "U", positive=True)
    bnd = boundary_mask(h.shape)
    if np.any(h[bnd] != 0.0) or np.any(g[bnd] != 0.0):
        raise ValueError("elevation and variation must vanish on the boundary nodes")
    if not np.any(g):
        raise ValueError("variation is zero")
    g = g * (np.max(np.abs(h)) / np.max(np.abs(g)))
    e = np.linspace(-1.0, 1.0, 41) if eps is None else np.asarray(eps, dtype=float)
    c = D / (2.0 * U)
    int_h = trapezoid(h, dx)
    int_g = trapezoid(g, dx)
    e_hh = dirichlet_energy(h, dx)
    e_gg = dirichlet_energy(g, dx)
    links = zip(link_differences(h), link_differences(g), strict=True)
    e_hg = dx ** (h.ndim - 2) * float(sum(np.sum(a * b) for a, b in links))
    # exact quadratics: E(h+εg) = e_hh + 2ε e_hg + ε² e_gg
    j2 = 2.0 * c * e_gg
    j1_paper = int_g + 2.0 * c * e_hg
    j1_corr = 2.0 * c * e_hg - int_g
    j0_paper = int_h + c * e_hh
    j0_corr = c * e_hh - int_h
    star_paper = -j1_paper / j2
    star_corr = -j1_corr / j2
    min_corr = j0_corr + j1_corr * star_corr + 0.5 * j2 * star_corr**2
    return {
        "eps": e,
        "J_paper": j0_paper + j1_paper * e + 0.5 * j2 * e**2,
        "J_corrected": j0_corr + j1_corr * e + 0.5 * j2 * e**2,
        "dJ_paper": j1_paper,
        "dJ_corrected": j1_corr,
        "d2J": j2,
        "argmin_paper": star_paper,
        "argmin_corrected": star_corr,
        "min_paper": j0_paper + j1_paper * star_paper + 0.5 * j2 * star_paper**2,
        "min_corrected": min_corr,
        "value_paper_at_0": j0_paper,
        "value_corrected_at_0": j0_corr,
        "half_int_h": -0.5 * int_h,
        "rel_min_corrected": (min_corr + 0.5 * int_h) / (0.5 * int_h),
        "int_g": int_g,
        "int_h": int_h,
    }
