"""Continuum linear stability of the unchannelled stripe: growth rates and CI_cr(m).

Model, scaled by the stripe width l (lengths), ``U l² / D`` (elevations) and ``l² / D`` (time)::

    H_t = ΔH − CI α^m |∇H| + 1,      ∇·(α n) = 1,   n = −∇H / |∇H|,

with α the specific catchment area over l and CI = K l^(m+1) / D. The unchannelled steady state
depends on ξ ∈ [0, ½], the distance from the divide over l (notes §5): α0 = ξ and the slope
``S = −H0'`` solves ``S' = 1 − CI ξ^m S``, S(0) = 0 (:func:`landvar.variational.closed_forms.
stripe_profile`).

Perturbing ``H = H0 + ε η(ξ) e^{ikx + σt}``, ``α = ξ + ε β(ξ) e^{ikx + σt}``: to first order
``|∇H| = S − ε η'`` and the flow direction turns by ``n_x = −ik η / S``, so the flow equation
gives ``β' = −k² ξ η / S``; the erosion term contributes through ``α^m`` and ``|∇H|``::

    σ η = η'' − k² η + CI ξ^m η' − CI m ξ^(m−1) S β,
    β(ξ) = β(0) − k² ∫_0^ξ (s / S(s)) η(s) ds,

with η(½) = 0 on the edge. Two parities about the divide close the problem: **even** (valleys
facing valleys across the divide): η'(0) = 0 and β(0) = 0; **odd** (valleys facing ridges):
η(0) = 0, and the divide moves to ξ_d = ε η'(0) (where ∂_ξ H = 0, since S ≈ ξ near it), so
β(0) = −η'(0). Both factors ``ξ^(m−1) S ~ ξ^m`` and ``s / S → 1`` are regular at the divide.

Discretisation: Chebyshev collocation on the Gauss–Lobatto points of [0, ½] (differentiation
matrices, and a spectral cumulative-integration matrix for β), boundary conditions replacing the
end rows; the generalised eigenproblem ``A η = σ B η`` (B the identity without the boundary rows)
is solved densely. Beyond the fastest mode σ falls monotonically and is negative: the area
feedback grows like k² too, but as a Volterra (causal, downslope) operator it offsets only part of
the diffusive −k², so short waves are damped and the maximum over k is attained at finite k.

**D-infinity's turning.** D∞ sends the fraction ``r / (π/4)`` of a node's flow to the diagonal
neighbour, one cell to the side, when the flow turns by ``r`` from a cardinal direction; the
mean lateral displacement per cell is ``(4/π) r``, not ``tan r ≈ r``. So on a lattice draining
along its axes (the discrete unchannelled stripe) the area flux turns ``c = 4/π`` times as far as
the flow, at every resolution: ``β' = −c k² ξ η / S``. ``turning`` is ``c`` (1: the continuum;
:data:`DINF_TURNING`: the D∞ model's small-angle response), compared with the discrete model in
:mod:`landvar.stability.discrete`.

Dimensional values: growth rate ``σ D / l²`` [1/yr], wavelength ``2π l / k`` [m].
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.polynomial import chebyshev as cheb
from numpy.typing import NDArray
from scipy.optimize import brentq, minimize_scalar

from landvar.variational.closed_forms import stripe_profile

PARITIES = ("even", "odd")

#: small-angle ratio of D∞'s lateral area transfer to the flow's turning (module docstring)
DINF_TURNING = 4.0 / math.pi

#: collocation intervals on [0, ½] (polynomial degree); convergence is checked in the tests
DEFAULT_POINTS = 96

#: scanned wavenumbers k = 2π l / λ (nondimensional) before the maximum is refined; where the
#: rate is largest at the scan's lower end (longest waves) that end is reported
K_SCAN = np.geomspace(0.5, 400.0, 48)


@functools.lru_cache(maxsize=8)
def chebyshev_matrices(n: int) -> tuple[NDArray, NDArray, NDArray]:
    """Nodes ξ (ascending, on [0, ½]), first-derivative matrix and cumulative integral ∫_0^ξ.

    ``n + 1`` Gauss–Lobatto points ``t_j = −cos(jπ/n)`` mapped by ``ξ = (t + 1)/4``. The
    integration matrix maps values to Chebyshev coefficients (exact for degree ≤ n), integrates
    them and evaluates the antiderivative that vanishes at ξ = 0. The arrays are read-only and
    cached per ``n`` (every operator of a CI_cr search uses the same ones).
    """
    if n < 4:
        raise ValueError(f"need at least 4 collocation intervals, got {n}")
    t = -np.cos(np.pi * np.arange(n + 1) / n)
    vander = cheb.chebvander(t, n)  # values = vander @ coefficients
    to_coef = np.linalg.inv(vander)
    deriv = np.zeros((n + 1, n + 1))
    integ = np.zeros((n + 1, n + 1))
    for j in range(n + 1):
        unit = np.zeros(n + 1)
        unit[j] = 1.0
        deriv[:, j] = cheb.chebval(t, cheb.chebder(unit))
        anti = cheb.chebint(unit, lbnd=-1.0)  # antiderivative zero at t = −1 (ξ = 0)
        integ[:, j] = cheb.chebval(t, anti)
    # d/dξ = 4 d/dt and dξ = dt / 4
    out = ((t + 1.0) / 4.0, 4.0 * deriv @ to_coef, 0.25 * integ @ to_coef)
    for a in out:
        a.flags.writeable = False
    return out


@dataclass(frozen=True)
class StripeOperator:
    """Collocation of the linearised stripe problem at one (CI, m), for any k and parity."""

    ci: float
    m: float
    xi: NDArray[np.float64]
    d1: NDArray[np.float64]
    d2: NDArray[np.float64]
    integ: NDArray[np.float64]
    slope: NDArray[np.float64]  # S(ξ)
    coupling: NDArray[np.float64]  # ξ^(m−1) S(ξ), 0 at the divide
    weight: NDArray[np.float64]  # ξ / S(ξ), 1 at the divide
    turning: float = 1.0  # c: lateral area transfer per unit turning of the flow

    @classmethod
    def build(
        cls, ci: float, m: float, n: int = DEFAULT_POINTS, turning: float = 1.0
    ) -> StripeOperator:
        if not (math.isfinite(turning) and turning > 0):
            raise ValueError(f"turning must be finite and > 0, got {turning!r}")
        if not (math.isfinite(ci) and ci > 0):
            raise ValueError(f"ci must be finite and > 0, got {ci!r}")
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"m must be finite and > 0, got {m!r}")
        xi, d1, integ = chebyshev_matrices(n)
        _, slope, _ = stripe_profile(xi, ci, m)
        inner = xi > 0
        coupling = np.zeros_like(xi)
        coupling[inner] = xi[inner] ** (m - 1.0) * slope[inner]
        weight = np.ones_like(xi)
        weight[inner] = xi[inner] / slope[inner]
        return cls(ci, m, xi, d1, d1 @ d1, integ, slope, coupling, weight, turning)

    def matrices(self, k: float, parity: str) -> tuple[NDArray, NDArray]:
        """(A, B) of ``A η = σ B η`` at wavenumber ``k`` (nondimensional, k l)."""
        if parity not in PARITIES:
            raise ValueError(f"parity must be one of {PARITIES}, got {parity!r}")
        n1 = self.xi.size
        ci, m = self.ci, self.m
        eye = np.eye(n1)
        # β = β(0) − c k² Q (w η); the term −CI m ξ^(m−1) S β
        beta = -self.turning * k**2 * self.integ * self.weight[None, :]
        if parity == "odd":
            beta = beta - np.outer(np.ones(n1), self.d1[0])  # β(0) = −η'(0)
        a = (
            self.d2
            - k**2 * eye
            + ci * (self.xi**m)[:, None] * self.d1
            - ci * m * self.coupling[:, None] * beta
        )
        b = eye.copy()
        a[-1] = eye[-1]  # η(½) = 0
        b[-1] = 0.0
        a[0] = self.d1[0] if parity == "even" else eye[0]  # η'(0) = 0 or η(0) = 0
        b[0] = 0.0
        return a, b

    def eigenvalues(self, k: float, parity: str) -> NDArray[np.complex128]:
        """Finite eigenvalues σ at ``k``, largest real part first (units D / l²)."""
        a, b = self.matrices(k, parity)
        sigma = scipy.linalg.eig(a, b, right=False)
        sigma = sigma[np.isfinite(sigma)]
        return sigma[np.argsort(-sigma.real)]

    def growth_rate(self, k: float, parity: str) -> float:
        """Largest real part of σ at ``k`` [D / l²]."""
        return float(self.eigenvalues(k, parity)[0].real)


@dataclass(frozen=True)
class FastestMode:
    """The fastest-growing (or slowest-decaying) perturbation at one (CI, m)."""

    ci: float
    m: float
    sigma: float  # nondimensional growth rate [D / l²]
    k: float  # nondimensional wavenumber k l
    parity: str

    @property
    def wavelength(self) -> float:
        """Wavelength over the stripe width, 2π / k."""
        return 2.0 * math.pi / self.k


def _fastest(op: StripeOperator, parity: str) -> FastestMode:
    """max over k of one parity's growth rate: a scan of :data:`K_SCAN`, then a bounded search
    between the scan's neighbours of its best point (the maximum is smooth in k)."""
    rates = np.array([op.growth_rate(k, parity) for k in K_SCAN])
    i = int(np.argmax(rates))
    lo, hi = K_SCAN[max(i - 1, 0)], K_SCAN[min(i + 1, K_SCAN.size - 1)]
    res = minimize_scalar(
        lambda logk: -op.growth_rate(math.exp(logk), parity),
        bounds=(math.log(lo), math.log(hi)),
        method="bounded",
        options={"xatol": 1e-6},
    )
    k, sigma = math.exp(res.x), -float(res.fun)
    if sigma < rates[i]:  # the scan point itself was better (edge of the scan)
        k, sigma = float(K_SCAN[i]), float(rates[i])
    return FastestMode(op.ci, op.m, sigma, k, parity)


def fastest_modes(
    ci: float,
    m: float,
    n: int = DEFAULT_POINTS,
    parities: tuple[str, ...] = PARITIES,
    turning: float = 1.0,
) -> dict[str, FastestMode]:
    """The fastest mode of each parity at one (CI, m), from one collocation operator."""
    op = StripeOperator.build(ci, m, n, turning)
    return {parity: _fastest(op, parity) for parity in parities}


def fastest_mode(
    ci: float,
    m: float,
    n: int = DEFAULT_POINTS,
    parities: tuple[str, ...] = PARITIES,
    turning: float = 1.0,
) -> FastestMode:
    """The fastest mode over k and the given parities (the first listed wins a tie)."""
    modes = fastest_modes(ci, m, n, parities, turning)
    return max(modes.values(), key=lambda mode: mode.sigma)


def critical_ci(
    m: float,
    n: int = DEFAULT_POINTS,
    bracket: tuple[float, float] = (1.0, 1e5),
    parities: tuple[str, ...] = PARITIES,
    rtol: float = 1e-6,
    turning: float = 1.0,
) -> FastestMode:
    """The lowest CI in ``bracket`` where the fastest mode's growth rate crosses 0, with its mode.

    The rate is evaluated at ``bracket[0]`` and then a decade higher at a time (the last point
    being ``bracket[1]``) until it is positive; Brent on log CI then finds the crossing within
    that step. Scanning up from below, rather than evaluating the far end first, keeps the
    base-state ODE away from CIs whose boundary layer makes it stiff (docs/stability.md).
    ValueError if the rate is not negative at ``bracket[0]`` or never positive up to
    ``bracket[1]``.
    """

    def rate(log_ci):
        return fastest_mode(math.exp(log_ci), m, n, parities, turning).sigma

    lo, hi = math.log(bracket[0]), math.log(bracket[1])
    r_first = rate(lo)
    up, r_up = lo, r_first
    while r_up < 0 and up < hi:
        lo = up
        up = min(up + math.log(10.0), hi)
        r_up = rate(up)
    if not (r_first < 0 < r_up):
        raise ValueError(
            f"m = {m:g}: the fastest growth rate does not change sign over CI in "
            f"[{bracket[0]:g}, {bracket[1]:g}] ({r_first:.3g} at {bracket[0]:g}, "
            f"{r_up:.3g} at {math.exp(up):g})"
        )
    log_ci = brentq(rate, lo, up, xtol=rtol, rtol=rtol)
    return fastest_mode(math.exp(log_ci), m, n, parities, turning)
