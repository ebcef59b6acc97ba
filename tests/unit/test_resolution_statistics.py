"""Physical-unit statistics (landvar.resolution.statistics) on analytic surfaces sampled at
several dx: each converges to its closed form, at the order the discretisation predicts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landvar.grid import RasterGrid
from landvar.resolution import JUDGED, STATISTICS, StatisticsSettings, richardson
from landvar.resolution.statistics import (
    channel_nodes,
    cyclic_runs,
    divide_nodes,
    drainage_density,
    ring_indices,
    steady_state_statistics,
    trapezoid_mean,
    valley_count,
)
from landvar.routing import accumulate, route_dinf

L = 100.0  # side of the square [m]
CELLS = (20, 40, 80, 160)  # cells per side: dx = 5, 2.5, 1.25, 0.625 m (exact binary fractions)


def nodes(n: int) -> tuple[np.ndarray, np.ndarray, float]:
    dx = L / n
    x = np.arange(n + 1) * dx
    X, Y = np.meshgrid(x, x)
    return X, Y, dx


def pyramid(n: int, slope: float = 0.5) -> tuple[np.ndarray, float]:
    """Square pyramid h = s (L/2 − max|x − c|, |y − c|): four planar faces, 0 on the edges."""
    X, Y, dx = nodes(n)
    return slope * (L / 2 - np.maximum(abs(X - L / 2), abs(Y - L / 2))), dx


def poisson_dome(n: int, terms: int = 2000) -> tuple[np.ndarray, float]:
    """u of −Δu = 1 on the unit square, u = 0 on the edges, scaled to the L × L square
    (h = L² u(x/L, y/L)): u = x(1 − x)/2 − Σ_{k odd} 4 sin(kπx) cosh(kπ(y − ½)) /
    (π³k³ cosh(kπ/2)). Truncated after ``terms`` odd k: ≤ Σ_{k > 2·terms} 4/(π³k³) ≈ 2e-9 of
    L² near the edges, exponentially less inside; edges set to 0 exactly."""
    X, Y, dx = nodes(n)
    x, y = X[0] / L, Y[:, 0] / L
    k = np.arange(1, 2 * terms, 2, dtype=float)
    sines = np.sin(np.pi * np.outer(x, k))  # (nx, K)
    # cosh(kπ(y − ½)) / cosh(kπ/2) without overflow
    ratio = np.exp(np.pi * np.outer(np.abs(y - 0.5) - 0.5, k)) * (
        (1 + np.exp(-2 * np.pi * np.outer(np.abs(y - 0.5), k))) / (1 + np.exp(-np.pi * k))
    )
    u = x * (1 - x) / 2 - (ratio * (4 / (np.pi**3 * k**3))) @ sines.T  # (ny, nx)
    u[0, :] = u[-1, :] = u[:, 0] = u[:, -1] = 0.0
    return L**2 * u, dx


def poisson_mean() -> float:
    """Mean of u on the unit square: 1/12 − Σ_{k odd} 16 tanh(kπ/2) / (π⁵ k⁵) (science notes
    §5: 0.0351442537)."""
    k = np.arange(1, 4001, 2, dtype=float)
    return 1 / 12 - float(np.sum(16 * np.tanh(k * np.pi / 2) / (np.pi**5 * k**5)))


def poisson_centre() -> float:
    """u(½, ½) = 1/8 − Σ_{k odd} 4 sin(kπ/2) / (π³ k³ cosh(kπ/2))."""
    k = np.arange(1, 201, 2, dtype=float)
    return 1 / 8 - float(
        np.sum(4 * np.sin(k * np.pi / 2) / (np.pi**3 * k**3 * np.cosh(k * np.pi / 2)))
    )


def valley(n: int, alpha: float = 0.2, beta: float = 2e-5) -> tuple[np.ndarray, float]:
    """Two planes meeting in a straight valley along y = L/2 that drains west to x = 0:
    h = α|y − L/2| + βx. Hillslope a stays near L/2 (distance to the divide at the north and
    south edges); every valley node collects a whole strip of both hillslopes, a ≳ L. The
    hillslope flow lines drift west by β/α per metre, (L/2) β/α = 5 mm over a hillslope: less
    than any cell here, so even the easternmost valley node collects a full strip."""
    X, Y, dx = nodes(n)
    return alpha * np.abs(Y - L / 2) + beta * X, dx


def routed(h: np.ndarray, dx: float):
    grid = RasterGrid.like(h, dx)
    routing = route_dinf(h, grid)
    a = (accumulate(routing, grid.cell_area) / dx).reshape(grid.shape)
    return grid, routing, a


def finest_three(values: dict[int, float]):
    cells = CELLS[-3:]
    return richardson([L / n for n in cells], [values[n] for n in cells])


# ----------------------------------------------------------------------------- mean elevation


def test_mean_elevation_pyramid_converges_at_second_order():
    # trapezoid rule on a piecewise-linear surface whose kinks lie on cell diagonals: the error
    # is C dx² exactly here; the order is a root find, so 1e-6 on p and the limit
    means = {n: trapezoid_mean(*pyramid(n)) for n in CELLS}
    result = finest_three(means)
    assert result.asymptotic
    assert result.order == pytest.approx(2.0, abs=1e-6)
    assert result.limit == pytest.approx(0.5 * L / 6, rel=1e-9)  # volume / base = s L/6
    # and the value itself approaches it: 1 m is within 0.1 % (dx²/L² scale)
    assert abs(means[CELLS[-1]] / (0.5 * L / 6) - 1) < 1e-3


def test_mean_elevation_poisson_converges_at_second_order():
    # smooth inside, but u ~ r² log r at the corners: the trapezoid error is O(dx² log dx),
    # so the observed order from dx = 2.5, 1.25, 0.625 m is near 2, not exactly 2. 0.15 on p
    # separates second order from first (and from 3); the Richardson limit is 1e-5 of the
    # value: the next error term (dx² / log) is ~1e-6 of it at these dx
    means = {n: trapezoid_mean(*poisson_dome(n)) for n in CELLS}
    result = finest_three(means)
    exact = L**2 * poisson_mean()
    assert poisson_mean() == pytest.approx(0.0351442537, abs=1e-10)
    assert result.asymptotic
    assert result.order == pytest.approx(2.0, abs=0.15)
    assert result.limit == pytest.approx(exact, rel=1e-5)
    # the plain node mean would be off by O(dx): the trapezoid mean is not
    h, dx = poisson_dome(CELLS[0])
    assert abs(trapezoid_mean(h, dx) / exact - 1) < abs(h.mean() / exact - 1) / 10


# ----------------------------------------------------------------------------- relief, max a / l


def test_relief_and_hypsometry_closed_forms():
    settings = StatisticsSettings(length=L, channel_threshold=0.75 * L, beta_range=(10.0, 40.0))
    for n in CELLS:
        stats = steady_state_statistics(*pyramid(n), settings)
        # apex on a node: relief exact to rounding at every dx
        assert stats["relief"] == pytest.approx(0.5 * L / 2, rel=1e-14)
        dome = steady_state_statistics(*poisson_dome(n), settings)
        # centre on a node: the sampled maximum is the series value (truncation ~1e-12)
        assert dome["relief"] == pytest.approx(L**2 * poisson_centre(), rel=1e-9)
    # hypsometric integral of the pyramid: mean / max = (s L/6) / (s L/2) = 1/3 in the limit
    his = {n: steady_state_statistics(*pyramid(n), settings)["hypsometric_integral"] for n in CELLS}
    result = finest_three(his)
    assert result.asymptotic and result.limit == pytest.approx(1 / 3, rel=1e-9)


def test_max_area_over_length_pyramid():
    # each face drains perpendicular to its edge (cardinal flow, D∞ exact on planes:
    # a = a_true + dx/2); the largest a sits next to an edge's midpoint, a_true = L/2 − dx,
    # so max a / l = 1/2 − dx/(2L) + O(dx) ridge effects: first order towards 1/2
    settings = StatisticsSettings(length=L, channel_threshold=0.75 * L, beta_range=(10.0, 40.0))
    ratios = {n: steady_state_statistics(*pyramid(n), settings)["max_area_ratio"] for n in CELLS}
    result = finest_three(ratios)
    assert result.asymptotic
    assert result.order == pytest.approx(1.0, abs=1e-6)
    assert result.limit == pytest.approx(0.5, rel=1e-9)
    assert all(r < 0.5 for r in ratios.values())  # from below, every grid


# ----------------------------------------------------------------------------- channels


def test_drainage_density_straight_valley():
    # every valley node (columns 1 .. n−1, flow due west: r = 0, length dx) and nothing else
    # is a channel at a_c = 0.75 L, so the density is (n − 1) dx / L² = (L − dx)/L² exactly
    for n in CELLS:
        h, dx = valley(n)
        grid, routing, a = routed(h, dx)
        channel = channel_nodes(a, grid, 0.75 * L)
        expected = np.zeros(grid.shape, dtype=bool)
        expected[n // 2, 1:-1] = True
        np.testing.assert_array_equal(channel, expected)
        assert drainage_density(routing, channel) == pytest.approx((L - dx) / L**2, rel=1e-12)
    densities = {}
    for n in CELLS:
        grid, routing, a = routed(*valley(n))
        densities[n] = drainage_density(routing, channel_nodes(a, grid, 0.75 * L))
    result = finest_three(densities)
    assert result.asymptotic
    assert result.limit == pytest.approx(1 / L, rel=1e-9)  # one valley of length L per L²
    assert result.order == pytest.approx(1.0, abs=1e-6)


def test_drainage_density_counts_diagonal_length():
    # a valley along the diagonal y = x draining to the corner (0, 0): each of its nodes
    # routes diagonally (r = π/4) and crosses its cell over √2 dx
    for n in (20, 40):
        X, Y, dx = nodes(n)
        h = 0.2 * np.abs(Y - X) + 0.002 * (X + Y)
        grid, routing, _ = routed(h, dx)
        diagonal = np.eye(n + 1, dtype=bool) & ~grid.is_outlet
        assert np.allclose(routing.angle.reshape(grid.shape)[diagonal], np.pi / 4)
        expected = math.sqrt(2) * dx * (n - 1) / L**2
        assert drainage_density(routing, diagonal) == pytest.approx(expected, rel=1e-12)


def test_valley_count_straight_valley():
    # the valley crosses the ring l/10 in from the edges twice (west and east sides), at every dx
    for n in CELLS:
        grid, _, a = routed(*valley(n))
        channel = channel_nodes(a, grid, 0.75 * L)
        assert valley_count(channel, grid.dx, L / 10) == 2


def test_ring_and_runs():
    rows, cols = ring_indices((7, 9), 2)
    # the rectangle of rows 2..4, columns 2..6: 2 (5 + 3) − 4 nodes, each once, neighbours in turn
    assert len(set(zip(rows.tolist(), cols.tolist(), strict=True))) == rows.size == 12
    steps = np.maximum(abs(np.diff(np.r_[rows, rows[0]])), abs(np.diff(np.r_[cols, cols[0]])))
    assert np.all(steps == 1)
    assert set(rows) == {2, 3, 4} and set(cols) == {2, 3, 4, 5, 6}
    assert cyclic_runs([True, False, True, True, False]) == 2
    assert cyclic_runs([True, False, False, True]) == 1  # wraps around
    assert cyclic_runs([True] * 4) == 1 and cyclic_runs([False] * 4) == 0
    with pytest.raises(ValueError, match="no ring"):
        ring_indices((7, 9), 3)


def test_lattice_fraction_pyramid_divides():
    # the pyramid's divide nodes are its diagonal ridges and apex (ridge nodes drain to both
    # faces and receive from neither); within one node of them: |i − j| ≤ 2 or
    # |i + j − n| ≤ 2, counted exactly over the interior nodes
    settings = StatisticsSettings(length=L, channel_threshold=0.75 * L, beta_range=(10.0, 40.0))
    for n in (20, 40):
        h, dx = pyramid(n)
        grid, routing, _ = routed(h, dx)
        i, j = np.indices(grid.shape)
        interior = ~grid.is_outlet
        ridge = ((i == j) | (i + j == n)) & interior
        np.testing.assert_array_equal(divide_nodes(routing), ridge)
        near = ((abs(i - j) <= 2) | (abs(i + j - n) <= 2)) & interior
        expected = near.sum() / interior.sum()
        stats = steady_state_statistics(h, dx, settings)
        assert stats["lattice_fraction"] == pytest.approx(expected, rel=1e-14)


# ----------------------------------------------------------------------------- the whole set


def test_statistics_names_and_checks():
    settings = StatisticsSettings(length=L, channel_threshold=0.75 * L, beta_range=(10.0, 40.0))
    stats = steady_state_statistics(*pyramid(20), settings)
    assert tuple(stats) == STATISTICS
    assert set(JUDGED) < set(STATISTICS) and "lattice_fraction" not in JUDGED
    h, dx = valley(20)  # not 0 on the edges
    with pytest.raises(ValueError, match="0 on the edge"):
        steady_state_statistics(h, dx, settings)
    with pytest.raises(ValueError, match="beta_range"):
        StatisticsSettings(length=L, channel_threshold=1.0, beta_range=(5.0, 2.0))
    with pytest.raises(ValueError, match="channel_threshold"):
        StatisticsSettings(length=L, channel_threshold=-1.0, beta_range=(1.0, 2.0))


def test_beta_fixed_range_in_metres_pyramid():
    # continuum: a face of the pyramid has a = distance to the ridge along the flow, and the
    # area with a ≥ x is (1 − 2x/L)² of the square; its β is the fixed-rule OLS slope over the
    # same 20 log-spaced points of [10, 40] m. The grid's P(a ≥ x) is a step function of node
    # fractions with a shifted by dx/2, so its β scatters about that value by O(dx/x_min) with
    # either sign (measured: at most 0.022 from dx = 5 to 0.3125 m); 0.035 (2 %) is the bound
    # on every grid, i.e. the fixed range in metres gives one β whatever the grid
    settings = StatisticsSettings(length=L, channel_threshold=0.75 * L, beta_range=(10.0, 40.0))
    x = np.geomspace(10.0, 40.0, 20)
    continuum = -np.polyfit(np.log10(x), 2 * np.log10(1 - 2 * x / L), 1)[0]
    for n in CELLS + (320,):
        beta = steady_state_statistics(*pyramid(n), settings)["beta"]
        assert beta == pytest.approx(continuum, abs=0.035), n
