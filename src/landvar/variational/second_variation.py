"""Second variation of the D = 0 functional ``J2[h] = (U/K)^(1/m) ∫|∇h|^p``, p = (m−1)/m.

Discretisation (stated once, used everywhere here): the cell-centred gradient of
:func:`landvar.variational.lattice.cell_gradient` and one value per cell,
``J2 = (U/K)^(1/m) Σ_cells dx^d |G_c|^p`` with ``G_c`` the cell gradient of h. ``J2`` is then a
smooth function of the node values and its exact second derivative along a variation g
(``γ_c`` = cell gradient of g, vanishing on the boundary) is, cell by cell, the continuum
second variation:

``δ²J2 = (U/K)^(1/m) Σ_c dx^d p|G|^(p−2) [ |γ|² + (p−2)(G·γ)²/|G|² ]``
``     = (U/K)^(1/m) Σ_c dx^d |G|^(p−2) [ p(p−1) γ_∥² + p γ_⊥² ]``

with ``γ_∥ = Ĝ·γ`` (along the flow) and ``γ_⊥`` (across it). The paper's eq. 2nd_var_D0,
``((1−m)/m²)(U/K)^(1/m) ∫|∇g|²|∇h|^(−(m+1)/m)``, is ``p(p−1)|G|^(p−2)|γ|²``: it is exact for
variations with ∇g ∥ ∇h and differs from the full one by
``((1−m²)/m²)(U/K)^(1/m) ∫|∇h|^(−(m+1)/m) |∇g_⊥|²``. The along-flow coefficient
``p(p−1) = (1−m)/m²`` has the sign of (1 − m); the cross-flow coefficient ``p = (m−1)/m`` has the
opposite sign, so in 2-D the second variation is indefinite (notes §6.1).

The finite-difference curvature ``[J2(h+εg) − 2 J2(h) + J2(h−εg)]/ε²`` is evaluated from the
functional only (no derivative formula): the cell increments ``|G+εγ|^p − |G|^p`` are computed
as ``|G|^p expm1((p/2) log1p(t))``, ``t = (2ε G·γ + ε²|γ|²)/|G|²``, which has no cancellation, and
only cells where γ ≠ 0 enter (the others cancel exactly). The step is
``ε = η min_c |G_c|/|γ_c|`` so that no cell's gradient changes by more than a fraction η; with
Richardson extrapolation over (ε, 2ε) the truncation error is O(η⁴) and the round-off
O(1e-16/η). Measured on the closed-form disc (benchmarks/check_variational.py): relative error
6e-8, 6e-12, 9e-14, 2e-12 at η = 1e-2, 1e-3, 1e-4, 1e-5 (plain central differences: 3.6e-4,
3.6e-6, 3.6e-8, 3.6e-10). The default η = 1e-3 sits where truncation still dominates, so the
error estimate |Richardson − central| is meaningful, eight orders below the 1e-4 bar.

The steady state is **not** a critical point of J2 for free variations. The first variation is
``δJ2 = (U/K)^(1/m) p ∫|∇h|^(p−2) ∇h·∇g``; at a D = 0 steady state ``|∇h|^(p−1) = (U/K)^(−1/m) a``
(from ``K a^m |∇h| = U``), so ``δJ2 = p ∫ a ∇̂h·∇g = −p ∫ g ∇·(a ∇̂h) = p ∫ g`` by the water
equation ∇·(a∇̂h) = −1. J2 comes from the objective at its critical points with ``a`` eliminated
through the sediment equation; its own Euler–Lagrange equation is ∇·(a∇̂h) = 0, without the
rain. :func:`first_variation` evaluates the discrete δJ2 and :func:`j2_line` tabulates
``J2[h + εg] − J2[h]``, whose linear term this is; the paper's second-variation argument is about
the curvature of that line only. The J2 the D∞ steady state itself satisfies (facet slopes
and link factors) and its exact first variation are in :mod:`landvar.variational.facet_j2`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import eigh

from landvar.grid import check_real, check_spacing
from landvar.variational.lattice import as_field, boundary_mask, cell_gradient


def exponent_p(m: float) -> float:
    """``p = (m − 1)/m``, the exponent of |∇h| in J2."""
    m = check_real(m, "m", positive=True)
    return (m - 1.0) / m


def prefactor(m: float, K: float, U: float) -> float:
    """``(U/K)^(1/m)`` [m] (U/K is in m^m), so that J2 is an elevation integral [m^(d+1)]."""
    K = check_real(K, "K", positive=True)
    U = check_real(U, "U", positive=True)
    return (U / K) ** (1.0 / m)


def _gradients(elevation: ArrayLike, dx: float) -> tuple[NDArray, NDArray, float]:
    h = as_field(elevation, "elevation")
    dx = check_spacing(dx)
    G = cell_gradient(h, dx)
    return h, G, dx


def j2_value(elevation: ArrayLike, dx: float, m: float, K: float, U: float) -> float:
    """``J2 = (U/K)^(1/m) Σ_cells dx^d |G_c|^p`` [m^(d+1)].

    Raises ValueError if some cell gradient is 0 and p < 0 (J2 infinite).
    """
    h, G, dx = _gradients(elevation, dx)
    p = exponent_p(m)
    norm = np.sqrt(np.sum(G**2, axis=0))
    if p < 0 and np.any(norm == 0.0):
        raise ValueError("J2 is infinite: some cell gradient of the elevation is zero (m < 1)")
    return prefactor(m, K, U) * dx**h.ndim * math.fsum((norm**p).ravel())


def _variation_cells(h: NDArray, G: NDArray, g: ArrayLike, dx: float):
    g = as_field(g, "variation")
    if g.shape != h.shape:
        raise ValueError(f"variation has shape {g.shape}, elevation has shape {h.shape}")
    if np.any(g[boundary_mask(g.shape)] != 0.0):
        raise ValueError("variation must vanish on the boundary nodes")
    gam = cell_gradient(g, dx)
    support = np.any(gam != 0.0, axis=0)
    if not support.any():
        raise ValueError("variation has zero gradient everywhere")
    Gs = G[:, support]
    gs = gam[:, support]
    norm2 = np.sum(Gs**2, axis=0)
    if np.any(norm2 == 0.0):
        raise ValueError("the elevation's cell gradient vanishes where the variation does not")
    return Gs, gs, norm2


def _line_cells(
    elevation: ArrayLike, variation: ArrayLike, dx: float, m: float, K: float, U: float
) -> tuple[NDArray, NDArray, NDArray, float, float]:
    """What every derivative of J2 along ``variation`` starts from, after validation.

    Returns ``(Gs, gs, norm2, p, c)``: the cell gradients of h and g on the cells where g's
    gradient is nonzero, ``|Gs|²`` there, the exponent p and the factor ``(U/K)^(1/m) dx^d``.
    """
    h, G, dx = _gradients(elevation, dx)
    Gs, gs, norm2 = _variation_cells(h, G, variation, dx)
    return Gs, gs, norm2, exponent_p(m), prefactor(m, K, U) * dx**h.ndim


def second_variation(
    elevation: ArrayLike, variation: ArrayLike, dx: float, m: float, K: float, U: float
) -> dict[str, float]:
    """Analytic discrete second variation of J2 along ``variation`` and its parts.

    Parameters
    ----------
    elevation, variation : array_like, same shape (1-D or 2-D)
        h [m] and the variation g [m] (g = 0 on the boundary nodes).
    dx : float
        Node spacing [m].
    m, K, U : float
        Erosion exponent, erodibility [m^(1−m)/yr], uplift [m/yr].

    Returns
    -------
    dict
        ``full`` (the exact second derivative of the discrete J2), ``paper`` (eq. 2nd_var_D0,
        same discretisation), ``along`` and ``cross`` (full = along + cross), and
        ``cross_fraction`` = Σ|G|^(p−2)γ_⊥² / Σ|G|^(p−2)|γ|² (0 for along-flow variations);
        values in [m^(d+1) / m²] per unit ε² (J2 units over g²).
    """
    Gs, gs, norm2, p, c = _line_cells(elevation, variation, dx, m, K, U)
    base = norm2 ** (p / 2.0 - 1.0)
    par2 = np.sum(Gs * gs, axis=0) ** 2 / norm2
    tot2 = np.sum(gs**2, axis=0)
    perp2 = np.maximum(tot2 - par2, 0.0)
    along = c * p * (p - 1.0) * math.fsum(base * par2)
    cross = c * p * math.fsum(base * perp2)
    weight_all = math.fsum(base * tot2)
    return {
        "full": along + cross,
        "paper": c * p * (p - 1.0) * weight_all,
        "along": along,
        "cross": cross,
        "cross_fraction": math.fsum(base * perp2) / weight_all,
    }


def first_variation(
    elevation: ArrayLike, variation: ArrayLike, dx: float, m: float, K: float, U: float
) -> float:
    """Exact first derivative ``dJ2[h + εg]/dε`` at ε = 0 of the discrete J2 [J2 units per ε].

    ``(U/K)^(1/m) Σ_c dx^d p |G|^(p−2) G·γ``. At a D = 0 steady state it approximates ``p ∫ g``
    (module docstring), not 0.
    """
    Gs, gs, norm2, p, c = _line_cells(elevation, variation, dx, m, K, U)
    return c * p * math.fsum(norm2 ** (p / 2.0 - 1.0) * np.sum(Gs * gs, axis=0))


def _increment(Gs, gs, norm2, p, eps):
    """``Σ_c (|G + εγ|^p − |G|^p)`` without cancellation (needs ``|ε γ| < |G|`` in every cell)."""
    t = (2.0 * eps * np.sum(Gs * gs, axis=0) + eps**2 * np.sum(gs**2, axis=0)) / norm2
    return math.fsum(norm2 ** (p / 2.0) * np.expm1(0.5 * p * np.log1p(t)))


def step_scale(elevation: ArrayLike, variation: ArrayLike, dx: float) -> float:
    """``min_c |G_c| / |γ_c|`` over the cells where γ ≠ 0: the ε at which some cell gradient of
    ``h + εg`` can first vanish. Steps are given as fractions η of it."""
    h, G, dx = _gradients(elevation, dx)
    _, gs, norm2 = _variation_cells(h, G, variation, dx)
    return _step_scale(gs, norm2)


def _step_scale(gs, norm2) -> float:
    return float(np.sqrt(norm2 / np.sum(gs**2, axis=0)).min())


def j2_line(
    elevation: ArrayLike,
    variation: ArrayLike,
    dx: float,
    m: float,
    K: float,
    U: float,
    eta: ArrayLike,
) -> dict[str, object]:
    """``J2[h + εg] − J2[h]`` along a line, at ``ε = η · step_scale`` [J2 units].

    Parameters
    ----------
    eta : array_like
        Steps as fractions of :func:`step_scale`, each with ``|η| < 1`` so that no cell
        gradient vanishes (J2 stays finite and smooth for m < 1).

    Returns
    -------
    dict
        ``eps`` (the steps ε), ``step_scale``, ``delta`` (``J2[h + εg] − J2[h]``, computed cell
        by cell with expm1/log1p, so small steps keep full relative precision).
    """
    eta = np.atleast_1d(np.asarray(eta, dtype=float))
    if eta.ndim != 1 or not np.all(np.isfinite(eta)) or np.any(np.abs(eta) >= 1.0):
        raise ValueError("eta must be a 1-D array of finite steps with |eta| < 1")
    Gs, gs, norm2, p, c = _line_cells(elevation, variation, dx, m, K, U)
    scale = _step_scale(gs, norm2)
    eps = eta * scale
    delta = np.array([c * _increment(Gs, gs, norm2, p, e) for e in eps])
    return {"eps": eps, "step_scale": scale, "delta": delta}


def _second_difference(Gs, gs, norm2, p, eps):
    dot = np.sum(Gs * gs, axis=0)
    g2 = np.sum(gs**2, axis=0)
    scale = norm2 ** (p / 2.0)
    tp = (2.0 * eps * dot + eps**2 * g2) / norm2
    tm = (-2.0 * eps * dot + eps**2 * g2) / norm2
    inc = scale * (np.expm1(0.5 * p * np.log1p(tp)) + np.expm1(0.5 * p * np.log1p(tm)))
    return math.fsum(inc)


def second_variation_fd(
    elevation: ArrayLike,
    variation: ArrayLike,
    dx: float,
    m: float,
    K: float,
    U: float,
    eta: float = 1e-3,
    richardson: bool = True,
) -> dict[str, float]:
    """Finite-difference curvature ``d²J2[h + εg]/dε²`` at ε = 0 (see the module docstring).

    Parameters
    ----------
    eta : float
        Largest relative change of any cell gradient, ``ε = η min |G_c|/|γ_c|``; in (0, 0.1].
    richardson : bool
        Extrapolate the central differences at ε and 2ε (error O(η⁴) instead of O(η²)).

    Returns
    -------
    dict
        ``value`` (the curvature, same units as :func:`second_variation`), ``central`` (the
        plain central difference at ε), ``error_estimate`` (|value − central|, an upper estimate
        of the error of ``central``), ``eps`` (the step in units of g).
    """
    eta = check_real(eta, "eta", positive=True)
    if eta > 0.1:
        raise ValueError(f"eta must be <= 0.1, got {eta}")
    Gs, gs, norm2, p, c = _line_cells(elevation, variation, dx, m, K, U)
    eps = eta * _step_scale(gs, norm2)
    central = c * _second_difference(Gs, gs, norm2, p, eps) / eps**2
    if not richardson:
        return {"value": central, "central": central, "error_estimate": float("nan"), "eps": eps}
    coarse = c * _second_difference(Gs, gs, norm2, p, 2.0 * eps) / (2.0 * eps) ** 2
    value = (4.0 * central - coarse) / 3.0
    return {"value": value, "central": central, "error_estimate": abs(value - central), "eps": eps}


# --------------------------------------------------------------------------- variations


def along_flow_variations(elevation: ArrayLike, n: int = 4) -> list[NDArray[np.float64]]:
    """Variations ``g_j = φ_j(h) = max h · sin(jπ h / max h)``, j = 1..n: ∇g = φ'(h)∇h ∥ ∇h.

    They vanish where h = 0 (the boundary) and are as large as h [m].
    """
    h = as_field(elevation, "elevation")
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    top = float(np.max(h))
    if top <= 0.0:
        raise ValueError("elevation must have a positive maximum")
    return [top * np.sin(j * np.pi * h / top) for j in range(1, n + 1)]


def sine_modes(shape: tuple[int, ...], n_modes: int = 8) -> NDArray[np.float64]:
    """Lattice sine modes ``Π_k sin(q_k π i_k/(n_k − 1))``, q_k = 1..n_modes; zero on the boundary.

    Shape ``(n_modes^d, *shape)``, ordered with the last axis' wavenumber fastest.
    """
    if not isinstance(n_modes, int) or n_modes < 1:
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    axes = []
    for n in shape:
        if n_modes > n - 2:
            raise ValueError(f"n_modes = {n_modes} exceeds the {n - 2} interior nodes of an axis")
        i = np.arange(n)
        axes.append(np.sin(np.pi * np.outer(np.arange(1, n_modes + 1), i) / (n - 1)))
    if len(shape) == 1:
        out = axes[0]
    else:
        out = np.einsum("ky,lx->klyx", axes[0], axes[1]).reshape(n_modes**2, *shape)
    out[:, boundary_mask(shape)] = 0.0  # sin(π) evaluates to 1e-16, not 0
    return out


def _wavenumbers(ndim: int, n_modes: int) -> NDArray[np.float64]:
    q = np.arange(1, n_modes + 1, dtype=float)
    if ndim == 1:
        return q**2
    return np.add.outer(q**2, q**2).ravel()


def random_smooth_variations(
    shape: tuple[int, ...], n: int, seed: int, n_modes: int = 8, amplitude: float = 1.0
) -> list[NDArray[np.float64]]:
    """``n`` seeded random smooth variations: sine modes with N(0, 1)/|q|² coefficients.

    The |q|^-2 decay keeps them smooth (their gradient spectrum falls like |q|^-1). Each is
    scaled to ``max |g| = amplitude``.
    """
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    basis = sine_modes(tuple(shape), n_modes)
    rng = np.random.default_rng(int(seed))
    coef = rng.standard_normal((n, basis.shape[0])) / _wavenumbers(len(shape), n_modes)
    out = []
    for c in coef:
        g = np.tensordot(c, basis, axes=1)
        out.append(amplitude * g / np.max(np.abs(g)))
    return out


def smooth_mode_spectrum(
    elevation: ArrayLike,
    dx: float,
    m: float,
    K: float,
    U: float,
    n_modes: int = 8,
    n_extreme: int = 1,
) -> dict[str, object]:
    """Spectrum of the full second variation restricted to the smooth sine modes (Rayleigh–Ritz).

    Solves ``Q c = λ M c`` with ``Q_kl`` the second-variation bilinear form of the modes and
    ``M_kl = Σ dx^d φ_k φ_l``. Both signs among the λ mean the second variation is indefinite
    on smooth variations (no grid-scale modes involved).

    Parameters
    ----------
    n_extreme : int
        Number of eigenvectors returned at each end of the spectrum.

    Returns
    -------
    dict
        ``eigenvalues`` (ascending, [J2 units / (m² · m^d)]), ``mode_min``/``mode_max`` (the
        extreme eigenvectors as fields, max |g| = 1), ``cross_fraction_min``/``_max`` (their
        cross-flow fractions), ``modes_low`` / ``modes_high`` (the ``n_extreme`` eigenvectors of
        the lowest eigenvalues, ascending, and of the highest, descending; shape
        ``(n_extreme, *shape)``, scaled so that the largest |g| is +1) and ``n_modes``.
    """
    if not isinstance(n_extreme, int) or n_extreme < 1:
        raise ValueError(f"n_extreme must be a positive integer, got {n_extreme!r}")
    h, G, dx = _gradients(elevation, dx)
    p = exponent_p(m)
    c = prefactor(m, K, U) * dx**h.ndim
    basis = sine_modes(h.shape, n_modes)
    norm2 = np.sum(G**2, axis=0)
    if np.any(norm2 == 0.0):
        raise ValueError("the elevation's cell gradient vanishes in some cell")
    gam = np.stack([cell_gradient(b, dx) for b in basis])  # (nb, d, cells...)
    nb = gam.shape[0]
    gam = gam.reshape(nb, h.ndim, -1)
    Gf = G.reshape(h.ndim, -1)
    n2 = norm2.ravel()
    w = c * p * n2 ** (p / 2.0 - 1.0)
    par = np.einsum("kdc,dc->kc", gam, Gf) / np.sqrt(n2)
    Q = np.einsum("kdc,ldc,c->kl", gam, gam, w) + (p - 2.0) * np.einsum("kc,lc,c->kl", par, par, w)
    flat = basis.reshape(nb, -1)
    M = dx**h.ndim * flat @ flat.T
    vals, vecs = eigh(0.5 * (Q + Q.T), M)
    if n_extreme > nb:
        raise ValueError(f"n_extreme = {n_extreme} exceeds the {nb} modes")

    def field(col: int) -> NDArray[np.float64]:
        g = np.tensordot(vecs[:, col], basis, axes=1)
        return g / g.flat[np.argmax(np.abs(g))]  # max |g| = 1, taken positive (fixes the sign)

    out: dict[str, object] = {"eigenvalues": vals, "n_modes": n_modes}
    out["modes_low"] = np.stack([field(k) for k in range(n_extreme)])
    out["modes_high"] = np.stack([field(nb - 1 - k) for k in range(n_extreme)])
    for tag, g in (("min", out["modes_low"][0]), ("max", out["modes_high"][0])):
        out[f"mode_{tag}"] = g
        out[f"cross_fraction_{tag}"] = second_variation(h, g, dx, m, K, U)["cross_fraction"]
    return out
