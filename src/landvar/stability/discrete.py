"""Stability of the *discrete* unchannelled stripe: the LEM's own scheme on a stripe periodic in x.

The stripe has ``ny`` rows (``ny`` even) of spacing ``dx``, width ``l = (ny − 1) dx`` between its
two outlet rows (h = 0), and ``nx`` columns that wrap: column ``nx − 1`` is the western neighbour
of column 0. Every evaluation is the LEM's: D-infinity routing (:func:`landvar.routing.
route_dinf`) of the surface padded by one ghost column on each side (copies of the opposite
edge columns, so each real node sees its true neighbours), receivers in a ghost column mapped
back to the column they copy, contributing areas accumulated on that wrapped graph, and
:func:`landvar.lem.routed_residual` (5-point Laplacian, routed facet slope, ``a = A / dx``).

**Base state.** On an x-invariant surface that falls monotonically from the two middle rows
every node drains to its cardinal neighbour away from the divide (the two facets beside that
direction tie at r = 0 and are counted once), so the areas are known and the residual is linear
in h: one sparse solve gives the base, which is then routed on itself and checked. With an even
``ny`` the divide lies between the two middle rows; with an odd one a row of divide nodes would
split its flow equally N and S, and any perturbation would send all of it one way (a jump of
the areas independent of the perturbation's size), so odd ``ny`` is refused.

**Why transients.** At the base every node drains exactly along a facet edge (r = 0): a
perturbation that lowers the diagonal neighbour on either side opens that facet, one that raises
both keeps the flow cardinal. The areas' response is therefore homogeneous of degree one but
not linear (it contains ``max(δ₊, δ₋, 0)``), and no Jacobian holds it (the frozen-facet spectrum
of :func:`landvar.lem.steady_state_spectrum` treats such nodes one-sidedly and misses the
channelling feedback). Homogeneity is what makes a growth rate well defined: a perturbation of
any small size evolves the same up to scale, so the rate of ``log‖h − h0‖`` over a long enough
window, with the perturbation renormalised whenever it has grown, is the asymptotic rate of the
discrete model. CI_cr is where that rate changes sign. Homogeneity holds in a window of sizes:
above ~1e-5 of the relief the facet slopes' quadratic terms enter, below ~1e-8 the squared
cross-slope falls under the round-off of the squared slope and the flow stays cardinal; the
default 1e-6 lies inside (the tests measure the window).

**Time stepping.** Linearly implicit Euler, ``(I − dt J0) Δh = dt R(h)`` with ``J0`` the base
state's frozen-area Jacobian (diffusion and the cardinal slopes; factorised once): the stiff
part is implicit, the area response explicit. A perturbation with zero growth rate under the
full dynamics is a fixed direction of this map for every ``dt``, so the sign of the measured
rate, and hence CI_cr, does not depend on ``dt``; only the rates' magnitudes carry an O(dt)
error.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.optimize import brentq
from scipy.sparse.linalg import splu, spsolve

from landvar.grid import RasterGrid
from landvar.lem import routed_residual
from landvar.routing import accumulate_graph, route_dinf


@dataclass(frozen=True)
class PeriodicStripe:
    """The discrete stripe: grid, model parameters and the wrapped evaluation of its residual.

    Parameters
    ----------
    ny : int
        Rows including the two outlet rows; even (see the module docstring), at least 4.
    nx : int
        Columns (periodic), at least 1.
    width : float
        ``l = (ny − 1) dx`` [m].
    m, ci : float
        Area exponent and channelization index ``CI = K l^(m+1) / D``.
    D, U : float
        Diffusivity [m²/yr] and uplift [m/yr]; ``K = CI D / l^(m+1)``.
    """

    ny: int
    nx: int
    width: float
    m: float
    ci: float
    D: float = 0.005
    U: float = 0.01
    grid: RasterGrid = field(init=False, repr=False)
    padded: RasterGrid = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.ny < 4 or self.ny % 2:
            raise ValueError(
                f"ny must be even and >= 4 (the divide between two rows), got {self.ny}"
            )
        if self.nx == 2:
            raise ValueError(f"nx must be 1 (x-invariant) or >= 3, got {self.nx}")
        for name in ("width", "m", "D", "U"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not (math.isfinite(self.ci) and self.ci >= 0):
            raise ValueError(f"ci must be finite and >= 0, got {self.ci!r}")
        dx = self.width / (self.ny - 1)
        # RasterGrid needs 3 columns: a 1-column stripe is evaluated as 3 identical ones
        object.__setattr__(self, "grid", RasterGrid(ny=self.ny, nx=max(self.nx, 3), dx=dx))
        object.__setattr__(self, "padded", RasterGrid(ny=self.ny, nx=self.grid.nx + 2, dx=dx))

    @property
    def dx(self) -> float:
        """Node spacing [m]."""
        return self.grid.dx

    @property
    def K(self) -> float:
        """Erosion coefficient ``CI D / l^(m+1)`` [m^(1−m)/yr]."""
        return self.ci * self.D / self.width ** (self.m + 1.0)

    @property
    def time_scale(self) -> float:
        """``l² / D`` [yr], the unit of the nondimensional growth rates."""
        return self.width**2 / self.D

    @cached_property
    def cells(self) -> NDArray[np.float64]:
        """Cell area of each node [m²] (0 on the outlet rows; every column is interior)."""
        area = np.full(self.grid.shape, self.dx**2)
        area[0] = area[-1] = 0.0
        area.flags.writeable = False
        return area

    @cached_property
    def _wrap(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Flat padded indices of the real nodes, and a lookup from padded flat index to
        wrapped flat index whose last entry maps "no receiver" (-1) to -1."""
        ny, nxp, nx = self.grid.ny, self.padded.nx, self.grid.nx
        rows, cols = np.divmod(np.arange(ny * nx, dtype=np.int64), nx)
        real = rows * nxp + cols + 1
        p_rows, p_cols = np.divmod(np.arange(ny * nxp, dtype=np.int64), nxp)
        lookup = np.append(p_rows * nx + (p_cols - 1) % nx, -1)
        real.flags.writeable = lookup.flags.writeable = False
        return real, lookup

    def _pad(self, field_: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate([field_[:, -1:], field_, field_[:, :1]], axis=1)

    def evaluate(self, h: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Residual [m/yr] and contributing area [m²] of a surface ``(ny, nx)`` on the wrapped grid.

        Raises ValueError if the wrapped surface has pits (it is then far from the base state).
        """
        g = self.grid
        h = self._widen(h)
        padded = self._pad(h)
        routing = route_dinf(padded, self.padded)
        if routing.n_pits:
            raise ValueError(f"the stripe surface has {routing.n_pits} pits")
        real, lookup = self._wrap
        # receivers of the real nodes, as flat indices of the wrapped grid (-1 stays -1)
        wrapped = lookup[routing.receivers[real]]
        # every receiver lies strictly below its donor, so decreasing elevation is a
        # topological order of the wrapped graph
        order = np.argsort(-h.ravel(), kind="stable")
        area = accumulate_graph(order, wrapped, routing.proportions[real], self.cells.ravel())
        area_padded = self._pad(area.reshape(g.shape))
        residual = routed_residual(
            padded, self.padded, routing, area_padded, D=self.D, K=self.K, U=self.U, m=self.m
        )[:, 1 : g.nx + 1]
        return self._narrow(residual), self._narrow(area.reshape(g.shape))

    def _widen(self, h: NDArray[np.float64]) -> NDArray[np.float64]:
        h = np.asarray(h, dtype=np.float64)
        if h.shape != (self.ny, self.nx):
            raise ValueError(f"surface has shape {h.shape}, the stripe is {(self.ny, self.nx)}")
        return np.repeat(h, 3, axis=1) if self.nx == 1 else h

    def _narrow(self, field_: NDArray[np.float64]) -> NDArray[np.float64]:
        return field_[:, : self.nx]

    def frozen_jacobian(self, area: NDArray[np.float64]) -> sp.csc_matrix:
        """Jacobian of the residual of an x-invariant, cardinally drained surface, areas frozen.

        ``D Δ_h − K a^m ∂S``: the periodic 5-point Laplacian and, for each node, the slope
        ``(h_i − h_r) / dx`` to its cardinal receiver away from the divide. Rows and columns of
        the outlet rows are identity rows (their elevation is fixed), so ``I − dt J`` keeps them.
        """
        ny, nx, dx = self.ny, self.nx, self.dx
        n = ny * nx
        idx = np.arange(n).reshape(ny, nx)
        inner = idx[1:-1].ravel()
        r = inner // nx
        c = inner % nx
        am = (np.asarray(area, dtype=np.float64).ravel()[inner] / dx) ** self.m
        lap = self.D / dx**2
        down = np.where(r < ny // 2, r - 1, r + 1)  # cardinal receiver away from the divide
        rows_, cols_, vals = [], [], []

        def add(i, j, v):
            rows_.append(i)
            cols_.append(j)
            vals.append(v)

        add(inner, inner, np.full(inner.size, -4.0 * lap) - self.K * am / dx)
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            j = idx[r + dr, (c + dc) % nx]
            keep = (r + dr >= 1) & (r + dr <= ny - 2)  # outlet neighbours are h = 0
            add(inner[keep], j[keep], np.full(int(keep.sum()), lap))
        j = idx[down, c]
        keep = (down >= 1) & (down <= ny - 2)
        add(inner[keep], j[keep], self.K * am[keep] / dx)
        jac = sp.coo_matrix(
            (np.concatenate(vals), (np.concatenate(rows_), np.concatenate(cols_))), shape=(n, n)
        )
        return jac.tocsc()

    def base_state(self) -> NDArray[np.float64]:
        """The x-invariant steady state ``(ny, nx)`` [m], routed on itself and checked.

        Raises RuntimeError if the self-routed residual exceeds ``1e-10 U`` (the surface would
        then not drain cardinally away from its divide; round-off leaves ~1e-12 U).
        """
        column = PeriodicStripe(self.ny, 1, self.width, self.m, self.ci, self.D, self.U)
        y = np.arange(self.ny) * self.dx
        # any surface falling from the divide has the base's routing and areas
        guess = (y * (self.width - y))[:, None]
        _, area = column.evaluate(guess)
        jac = column.frozen_jacobian(area)
        rhs = np.full(self.ny, -self.U)
        rhs[0] = rhs[-1] = 0.0
        jac = jac.tolil()
        jac[0, 0] = jac[self.ny - 1, self.ny - 1] = 1.0
        h = spsolve(jac.tocsc(), rhs)
        residual, _ = column.evaluate(h[:, None])
        worst = float(np.max(np.abs(residual))) / self.U
        if not worst <= 1e-10:
            raise RuntimeError(
                f"the stripe base state does not route on itself: max|R|/U = {worst:.3g}"
            )
        return np.repeat(h[:, None], self.nx, axis=1)


@dataclass(frozen=True)
class GrowthRate:
    """Asymptotic growth rate of small perturbations of the discrete base state."""

    rate: float  # nondimensional, units D / l²
    rate_early: float  # the same over the first half of the fitting window
    times: NDArray[np.float64]  # nondimensional time of each step
    log_norm: NDArray[np.float64]  # log of the perturbation's RMS (renormalisations undone)
    steps: int
    wavelength: float  # of the x-Fourier mode with most of the final perturbation's power [m]


def perturbation_growth(
    stripe: PeriodicStripe,
    *,
    t_end: float = 1.0,
    dt: float = 2e-3,
    amplitude: float = 1e-6,
    seed: int = 0,
    fit_from: float = 0.5,
) -> GrowthRate:
    """Growth rate of a seeded random perturbation of the base state, by a transient run.

    Parameters
    ----------
    t_end, dt : float
        Run length and step in units of ``l² / D``.
    amplitude : float
        RMS of the perturbation relative to the base state's maximum; it is brought back to this
        size whenever it has grown or shrunk by a factor 10 (exact, by homogeneity).
    seed : int
        Seed of the perturbation (``numpy.random.default_rng``), uniform in [−1, 1] inside.
    fit_from : float
        Fraction of the run after which ``log‖h − h0‖`` is fitted by a straight line.
    """
    h0 = stripe.base_state()
    base, area0 = stripe.evaluate(h0)
    scale = float(np.max(h0))
    size = amplitude * scale
    rng = np.random.default_rng(seed)
    v = rng.uniform(-1.0, 1.0, h0.shape)
    v[0] = v[-1] = 0.0
    v *= size / _rms(v)
    dt_phys = dt * stripe.time_scale
    step_solve = _implicit_solver(stripe, area0[:, :1], dt_phys)

    def tendency(perturbation):
        # the increment over the base's own (round-off) residual: exactly homogeneous
        residual, _ = stripe.evaluate(h0 + perturbation)
        change = residual - base
        change[0] = change[-1] = 0.0
        return change.ravel()

    steps = max(1, int(round(t_end / dt)))
    times = np.empty(steps + 1)
    log_norm = np.empty(steps + 1)
    offset = 0.0
    times[0] = 0.0
    log_norm[0] = math.log(size)
    for step in range(1, steps + 1):
        v = v + step_solve(dt_phys * tendency(v).reshape(v.shape))
        norm = _rms(v)
        times[step] = step * dt
        log_norm[step] = offset + math.log(norm)
        if not 0.1 * size <= norm <= 10.0 * size:
            offset += math.log(norm / size)
            v *= size / norm
    start = int(fit_from * steps)
    mid = (start + steps) // 2
    rate = float(np.polyfit(times[start:], log_norm[start:], 1)[0])
    early = float(np.polyfit(times[start : mid + 1], log_norm[start : mid + 1], 1)[0])
    return GrowthRate(
        rate=rate,
        rate_early=early,
        times=times,
        log_norm=log_norm,
        steps=steps,
        wavelength=dominant_wavelength(v, stripe.dx),
    )


def dominant_wavelength(v: NDArray[np.float64], dx: float) -> float:
    """Wavelength [m] of the x-Fourier mode (n ≥ 1) holding most of the power of ``v``
    ``(ny, nx)``; ``inf`` if the x-invariant part dominates or there is one column."""
    nx = v.shape[1]
    if nx < 2:
        return math.inf
    power = (np.abs(np.fft.rfft(v, axis=1)) ** 2).sum(axis=0)
    n = int(np.argmax(power))
    return math.inf if n == 0 else nx * dx / n


def _implicit_solver(
    stripe: PeriodicStripe, area_column: NDArray[np.float64], dt: float
) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """``x ↦ (I − dt J0)⁻¹ x`` for fields ``(ny, nx)``, ``J0`` the frozen Jacobian of the
    x-invariant base (:meth:`PeriodicStripe.frozen_jacobian`).

    ``J0`` commutes with shifts in x, so a real FFT along x splits it into one real tridiagonal
    system per wavenumber: the column's 1-D operator plus the x-Laplacian's eigenvalue
    ``−(4D/dx²) sin²(π n / nx)`` on the interior rows. All of them are factorised once, as one
    block-diagonal sparse matrix, and solved for the real and imaginary parts together.
    """
    ny, nx = stripe.ny, stripe.nx
    column = PeriodicStripe(ny, 1, stripe.width, stripe.m, stripe.ci, stripe.D, stripe.U)
    t = column.frozen_jacobian(area_column).tocsr()
    modes = nx // 2 + 1
    interior = np.ones(ny)
    interior[0] = interior[-1] = 0.0
    mu = -4.0 * stripe.D / stripe.dx**2 * np.sin(np.pi * np.arange(modes) / nx) ** 2
    blocks = [sp.identity(ny, format="csr") - dt * (t + sp.diags(mu_n * interior)) for mu_n in mu]
    lu = splu(
        sp.block_diag(blocks, format="csc"),
        permc_spec="NATURAL",  # tridiagonal blocks: no fill in their own order
        diag_pivot_thresh=0.0,  # I − dt J0 is a diagonally dominant M-matrix
    )

    def solve(x: NDArray[np.float64]) -> NDArray[np.float64]:
        spectrum = np.fft.rfft(x, axis=1).T.reshape(-1)  # mode-major, ny per mode
        parts = lu.solve(np.stack([spectrum.real, spectrum.imag], axis=1))
        out = (parts[:, 0] + 1j * parts[:, 1]).reshape(modes, ny).T
        return np.fft.irfft(out, n=nx, axis=1)

    return solve


def _rms(v: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean(v[1:-1] ** 2)))


def extrapolated_rate(
    stripe: PeriodicStripe, *, dt: float, t_end: float, seed: int = 0
) -> tuple[float, float, float]:
    """Growth rate [D / l²] extrapolated to dt → 0 from runs at ``dt`` and ``dt / 2``.

    The step's error in the rate is first order in dt (the area response switches facets within
    a step), so Richardson's ``2 σ(dt/2) − σ(dt)`` removes it. Returns the extrapolated rate and
    the two rates it came from.
    """
    coarse = perturbation_growth(stripe, t_end=t_end, dt=dt, seed=seed).rate
    fine = perturbation_growth(stripe, t_end=t_end, dt=dt / 2.0, seed=seed).rate
    return 2.0 * fine - coarse, coarse, fine


@dataclass(frozen=True)
class TransientSearch:
    """How a threshold search runs its transients and when it stops (the settings that
    :func:`critical_ci_discrete` and :func:`stripe_threshold` share, defaults written once).

    Parameters
    ----------
    dt, t_end : float
        Step and length of each transient, in units of ``l² / D`` (:func:`perturbation_growth`).
    seed : int
        Seed of each transient's perturbation.
    rtol : float
        Relative tolerance of CI_cr (Brent on log CI).
    margin : float
        Relative offset of the confirming transients, at ``CI_cr (1 ∓ margin)``.
    """

    dt: float
    t_end: float
    seed: int = 0
    rtol: float = 1e-3
    margin: float = 0.02

    def growth(self, stripe: PeriodicStripe) -> GrowthRate:
        """The growth rate of ``stripe`` by one transient of this search."""
        return perturbation_growth(stripe, t_end=self.t_end, dt=self.dt, seed=self.seed)


@dataclass(frozen=True)
class DiscreteThreshold:
    """CI_cr of the discrete stripe and the transients that bracket it."""

    ci: float
    below: GrowthRate  # at ci * (1 - margin): must decay
    above: GrowthRate  # at ci * (1 + margin): must grow
    margin: float
    evaluations: int

    @property
    def wavelength(self) -> float:
        """Dominant wavelength [m] of the growing perturbation just above CI_cr."""
        return self.above.wavelength


def critical_ci_discrete(
    make_stripe: Callable[[float], PeriodicStripe],
    *,
    bracket: tuple[float, float],
    search: TransientSearch,
) -> DiscreteThreshold:
    """The CI where the transient growth rate changes sign (Brent on log CI), confirmed by
    transients at ``CI_cr (1 ∓ search.margin)`` that decay and grow.

    ``make_stripe(ci)`` builds the stripe at one CI. ValueError if the rate does not change
    sign over ``bracket`` or the confirmation fails.
    """
    evaluations = 0
    margin = search.margin

    def rate(log_ci: float) -> float:
        nonlocal evaluations
        evaluations += 1
        return search.growth(make_stripe(math.exp(log_ci))).rate

    lo, hi = math.log(bracket[0]), math.log(bracket[1])
    r_lo, r_hi = rate(lo), rate(hi)
    if not (r_lo < 0.0 < r_hi):
        raise ValueError(
            f"the discrete growth rate does not change sign over CI in [{bracket[0]:g}, "
            f"{bracket[1]:g}] ({r_lo:.3g}, {r_hi:.3g})"
        )
    ci = math.exp(brentq(rate, lo, hi, xtol=search.rtol, rtol=search.rtol))
    below = search.growth(make_stripe(ci * (1 - margin)))
    above = search.growth(make_stripe(ci * (1 + margin)))
    if not (below.rate < 0.0 < above.rate):
        raise ValueError(
            f"CI_cr = {ci:.4g} is not confirmed: rates {below.rate:.3g} at "
            f"{ci * (1 - margin):.4g} and {above.rate:.3g} at {ci * (1 + margin):.4g}"
        )
    return DiscreteThreshold(ci, below, above, margin, evaluations + 2)


@dataclass(frozen=True)
class StripeThreshold:
    """CI_cr of the discrete stripe with the wavelength that sets it."""

    search: DiscreteThreshold  # on the long periodic stripe (many wavelengths at once)
    scan_columns: NDArray[np.int64]  # periods (columns) of the one-wavelength stripes scanned
    scan_rates: NDArray[np.float64]  # their growth rates at search.ci
    critical: DiscreteThreshold  # on the one-wavelength stripe of the fastest period
    columns: int  # that period [columns]
    dx: float

    @property
    def ci(self) -> float:
        return self.critical.ci

    @property
    def wavelength(self) -> float:
        """The critical wavelength [m]: the period of the fastest one-wavelength stripe."""
        return self.columns * self.dx


def stripe_threshold(
    make_stripe: Callable[[float, int], PeriodicStripe],
    *,
    columns: int,
    scan: Sequence[int],
    bracket: tuple[float, float],
    search: TransientSearch,
) -> StripeThreshold:
    """CI_cr of the discrete stripe as the minimum over wavelengths, in three steps.

    1. :func:`critical_ci_discrete` on the stripe of ``columns`` columns (``make_stripe(ci,
       nx)``), which holds the wavelengths ``columns dx / n`` at once.
    2. At that CI, the growth rate of each one-wavelength stripe of ``scan`` columns: the
       period with the largest rate is the critical wavelength, to one column. (A long stripe
       only samples k at ``2π n / L``, which can miss the fastest k; docs/stability.md gives
       the size of that error.)
    3. :func:`critical_ci_discrete` on the stripe of that period, bracketed around step 1.

    Every transient runs as ``search`` says. ValueError if the fastest period lies at an end of
    ``scan`` (widen it).
    """
    long_stripe = critical_ci_discrete(
        lambda ci: make_stripe(ci, columns), bracket=bracket, search=search
    )
    periods = np.asarray(sorted(set(int(c) for c in scan)), dtype=np.int64)
    if periods.size < 3 or periods[0] < 3:
        raise ValueError(
            f"scan needs at least 3 periods of >= 3 columns, got {[int(p) for p in periods]}"
        )
    rates = np.array([search.growth(make_stripe(long_stripe.ci, int(nx))).rate for nx in periods])
    best = int(np.argmax(rates))
    if best in (0, periods.size - 1):
        raise ValueError(
            f"the fastest one-wavelength stripe has {periods[best]} columns, an end of the "
            f"scanned {periods[0]}-{periods[-1]}: widen the scan"
        )
    nx = int(periods[best])

    # the fastest period grows at the long stripe's CI_cr, so its threshold lies a little below:
    # try a tight bracket first, the configured low end if that holds no sign change
    def on_period(ci: float) -> PeriodicStripe:
        return make_stripe(ci, nx)

    margin = search.margin
    high = long_stripe.ci * (1 + margin)
    try:
        critical = critical_ci_discrete(
            on_period, bracket=(long_stripe.ci * (1 - 4 * margin), high), search=search
        )
    except ValueError:
        critical = critical_ci_discrete(on_period, bracket=(bracket[0], high), search=search)
    dx = make_stripe(long_stripe.ci, nx).dx
    return StripeThreshold(long_stripe, periods, rates, critical, nx, dx)
