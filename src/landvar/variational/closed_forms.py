"""Closed-form and quasi-closed-form steady states used to test the diagnostics (notes §5).

All functions are pure; lengths in metres, U in m/yr, K in m^(1−m)/yr, D in m^2/yr.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import quad, solve_ivp

from landvar.grid import check_real


def stripe_d0_elevation(s: ArrayLike, L: float, m: float, U: float, K: float) -> NDArray:
    """D = 0 half-stripe steady state ``h(s)``, ``s`` = distance from the divide (a = s) [m].

    ``K s^m |h'| = U``, ``h(L) = 0``: ``h = (U/K)(L^(1−m) − s^(1−m))/(1−m)``, or
    ``(U/K) ln(L/s)`` for m = 1.
    """
    s = np.asarray(s, dtype=float)
    m = check_real(m, "m", positive=True)
    if m == 1.0:
        with np.errstate(divide="ignore"):
            return (U / K) * np.log(L / s)
    return (U / K) * (L ** (1.0 - m) - s ** (1.0 - m)) / (1.0 - m)


def stripe_profile(xi: ArrayLike, ci: float, m: float) -> tuple[NDArray, NDArray, NDArray]:
    """Unchannelled stripe profile (notes §5): ``H'' + CI ξ^m H' + 1 = 0``, H'(0) = 0, H(½) = 0.

    ``ξ`` is the distance from the divide over the stripe width l (``a = l ξ``), and the
    dimensional profile is ``h = (U l² / D) H``. Solved as ``S' = 1 − CI ξ^m S`` (S = −H', the
    slope) with ``S(0) = 0`` and ``H(ξ) = ∫_ξ^½ S`` by an 8th-order Runge–Kutta (DOP853) with
    rtol 1e-13, evaluated at the requested points (no interpolation).

    Returns
    -------
    H, S, H2 : arrays like ``xi``
        ``H``, the slope ``S = −H'`` and the curvature ``H'' = CI ξ^m S − 1``.
    """
    xi = np.asarray(xi, dtype=float)
    ci = check_real(ci, "ci", nonneg=True)
    m = check_real(m, "m", positive=True)
    if xi.size and (xi.min() < 0.0 or xi.max() > 0.5):
        raise ValueError("xi must lie in [0, 1/2]")

    def rhs(t, y):
        return [1.0 - ci * t**m * y[0], y[0]]

    pts = np.unique(np.concatenate([xi.ravel(), [0.5]]))
    sol = solve_ivp(
        rhs, (0.0, 0.5), [0.0, 0.0], method="DOP853", t_eval=pts, rtol=1e-13, atol=1e-16
    )
    if not sol.success:
        raise RuntimeError(f"stripe ODE failed: {sol.message}")
    idx = np.searchsorted(pts, xi)
    S = sol.y[0][idx]
    G = sol.y[1]
    H = G[-1] - G[idx]
    return H, S, ci * xi**m * S - 1.0


def disc_d0_slope(r: ArrayLike, m: float, U: float, K: float) -> NDArray:
    """|∇h| of the D = 0 radial steady state on a disc (a = r/2): ``(U/K)(r/2)^(−m)`` [m/m]."""
    return (U / K) * (np.asarray(r, dtype=float) / 2.0) ** (-m)


def disc_d0_elevation(r: ArrayLike, R: float, m: float, U: float, K: float) -> NDArray:
    """D = 0 radial steady state on a disc of radius R with h(R) = 0 and a = r/2 [m].

    ``h = (U/K) 2^m (R^(1−m) − r^(1−m))/(1−m)``, or ``(U/K) 2 ln(R/r)`` for m = 1. Defined for
    every r > 0 (negative beyond R), so it can be sampled on a square lattice around the disc.
    """
    r = np.asarray(r, dtype=float)
    if m == 1.0:
        return (U / K) * 2.0 * np.log(R / r)
    return (U / K) * 2.0**m * (R ** (1.0 - m) - r ** (1.0 - m)) / (1.0 - m)


#: Inner and outer radius [m] of the annulus carrying the disc's test variations.
ANNULUS = (0.3, 0.8)


def annulus_bump(r: ArrayLike) -> tuple[NDArray, NDArray]:
    """Radial profile ``b = sin⁴(π t)``, ``t = (r − r1)/(r2 − r1)`` on :data:`ANNULUS`, and ``b'``.

    Zero with its first three derivatives at both radii, zero outside.
    """
    r1, r2 = ANNULUS
    t = np.clip((np.asarray(r, dtype=float) - r1) / (r2 - r1), 0.0, 1.0)
    b = np.sin(np.pi * t) ** 4
    db = 4.0 * np.sin(np.pi * t) ** 3 * np.cos(np.pi * t) * np.pi / (r2 - r1)
    return b, db


def disc_d0_variation_case(
    n: int, m: float, k: int, U: float, K: float
) -> tuple[NDArray, NDArray, float]:
    """The D = 0 disc steady state and a variation of it, sampled on an n x n lattice.

    The lattice spans [−1, 1]² m around the unit disc (:func:`disc_d0_elevation` with R = 1;
    the centre node, where r = 0, is evaluated at r = dx/10). The variation is
    ``g = b(r) cos(kθ)`` with ``b`` from :func:`annulus_bump`: k = 0 is along the flow
    (∇g ∥ ∇h), large k mostly across it. Both fields are 0 on the lattice's edges.

    Returns
    -------
    h, g : arrays (n, n) [m]
    dx : float
        Node spacing [m].
    """
    x = np.linspace(-1.0, 1.0, n)
    dx = float(x[1] - x[0])
    X, Y = np.meshgrid(x, x)
    r = np.hypot(X, Y)
    h = disc_d0_elevation(np.where(r == 0, dx / 10, r), 1.0, m, U, K)
    g = annulus_bump(r)[0] * np.cos(k * np.arctan2(Y, X))
    for f in (h, g):
        f[0, :] = f[-1, :] = f[:, 0] = f[:, -1] = 0.0
    return h, g, dx


def disc_d0_second_variation(m: float, k: int, U: float, K: float, paper: bool = False) -> float:
    """Continuum second variation of J2 at the D = 0 disc for ``g = b(r) cos(kθ)``.

    ``∫∫ (U/K)^(1/m) |∇h|^(p−2) [p(p−1) b'² + c p k² b²/r²] cos²(kθ) dA`` with
    ``p = (m − 1)/m`` and ``c = 1`` (the full second variation: across the flow it is ``p``,
    not ``p(p−1)``) or ``c = p − 1`` (``paper``: the paper's form, ``p(p−1)|∇g|²``). The angle
    integrates to 2π for k = 0 and π otherwise; the radius by adaptive quadrature (rtol 1e-12).
    """
    p = (m - 1.0) / m
    pref = (U / K) ** (1.0 / m)
    cross = p * (p - 1.0) if paper else p

    def integrand(s):
        b, db = annulus_bump(s)
        w = disc_d0_slope(s, m, U, K) ** (p - 2.0) * s
        return pref * (p * (p - 1.0) * db**2 + cross * k**2 * b**2 / s**2) * w

    angular = 2.0 * np.pi if k == 0 else np.pi
    r1, r2 = ANNULUS
    return angular * quad(integrand, r1, r2, limit=200, epsabs=0, epsrel=1e-12)[0]


def poisson_square_mean(n_terms: int = 2001) -> float:
    """Mean of u on the unit square with ``−Δu = 1``, u = 0 on the edges (series solution).

    ``mean u = (64/π⁶) Σ_{j,k odd} 1 / (j² k² (j² + k²))``; 2001 terms per index give 1e-11.
    """
    j = np.arange(1, n_terms + 1, 2, dtype=float)
    jj, kk = np.meshgrid(j, j, indexing="ij")
    return float(64.0 / np.pi**6 * np.sum(1.0 / (jj**2 * kk**2 * (jj**2 + kk**2))))
