"""D-infinity routing and catchment area against analytic and independent results.

Round-off tolerances: the accumulation adds at most N terms of size <= total area, each with
relative rounding 1.1e-16, so on the grids here (N <= 1.7e3 nodes on any path) the relative
error is below ~1e-13; 1e-12 is therefore a strict round-off bound, not a modelling tolerance.
"""

from __future__ import annotations

import functools
import math
import operator
from decimal import Decimal, localcontext

import numpy as np
import pytest

from landvar.grid import RasterGrid
from landvar.routing import (
    accumulate,
    accumulate_graph,
    contributing_area,
    fill_depressions,
    route_dinf,
    specific_catchment_area,
    upstream_fraction,
)

ROUNDOFF = 1e-12

# The 8 symmetries of the square as (forward, inverse) array maps.
SYMMETRIES = {
    "identity": (lambda a: a, lambda a: a),
    "rot90": (lambda a: np.rot90(a, 1), lambda a: np.rot90(a, -1)),
    "rot180": (lambda a: np.rot90(a, 2), lambda a: np.rot90(a, 2)),
    "rot270": (lambda a: np.rot90(a, 3), lambda a: np.rot90(a, -3)),
    "transpose": (lambda a: a.T, lambda a: a.T),
    "antitranspose": (lambda a: np.rot90(a, 2).T, lambda a: np.rot90(a.T, 2)),
    "flip_rows": (np.flipud, np.flipud),
    "flip_cols": (np.fliplr, np.fliplr),
}


def _plane(theta_deg: float, n: int, dx: float) -> np.ndarray:
    """Plane descending in direction theta (from +x, counter-clockwise), indexed [row=y, col=x]."""
    t = math.radians(theta_deg)
    y, x = np.mgrid[0:n, 0:n].astype(float) * dx
    return -(x * math.cos(t) + y * math.sin(t))


# ----------------------------------------------------------------------------- planes


@pytest.mark.parametrize("theta", [0.0, 10.0, 22.5, 30.0, 45.0])
@pytest.mark.parametrize("symmetry", list(SYMMETRIES))
def test_plane_matches_exact_discrete_solution(theta: float, symmetry: str) -> None:
    """Plane flowing at theta (and its 8 images): a = a_true max(|cos|,|sin|) + dx/2 exactly.

    In the canonical octant (flow between E and NE), node (row, col) with row >= col only
    receives from nodes whose own upstream lies inside the domain, and a_true -- the flow-line
    length from the upslope edge of the area-carrying cells, x = dx/2 -- is (x - dx/2)/cos theta.
    The relation is exact, so the tolerance is round-off.
    """
    n, dx = 23, 2.0
    forward, inverse = SYMMETRIES[symmetry]
    # Direction of the image plane: apply the symmetry to a unit vector drawn as an array.
    canonical = _plane(theta, n, dx)
    image = forward(canonical)
    # Rebuild the image plane from its own direction (not by moving array entries), so the
    # formula is tested on a plane constructed at the transformed angle.
    gy, gx = np.gradient(-image, dx)
    angle = math.degrees(math.atan2(gy[n // 2, n // 2], gx[n // 2, n // 2]))
    plane = _plane(angle, n, dx)
    a = inverse(specific_catchment_area(plane, dx))

    t = math.radians(theta)
    rows, cols = np.mgrid[0:n, 0:n]
    x = cols * dx
    a_true = (x - dx / 2) / math.cos(t)
    expected = a_true * max(abs(math.cos(t)), abs(math.sin(t))) + dx / 2
    mask = (rows >= cols) & (cols >= 1) & (cols <= n - 2) & (rows <= n - 2)
    np.testing.assert_allclose(a[mask], expected[mask], rtol=ROUNDOFF)


def test_plane_flow_direction_and_facet_angle() -> None:
    """The routed direction of a plane is its steepest-descent direction (to round-off)."""
    n, dx = 9, 1.0
    grid = RasterGrid(n, n, dx)
    for theta in (0.0, 10.0, 22.5, 30.0, 45.0, 100.0, 200.0, 300.0):
        routing = route_dinf(_plane(theta, n, dx), grid)
        inner = ~grid.is_outlet.ravel()
        got = routing.direction[inner]
        diff = np.angle(np.exp(1j * (got - math.radians(theta))))
        assert np.abs(diff).max() < 1e-12
        np.testing.assert_allclose(routing.slope[inner], 1.0, rtol=1e-12)


# ----------------------------------------------------------------------------- cone


def test_outward_cone_ring_means() -> None:
    """Cone z = -r: ring means of a / (max(|cos|,|sin|) r/2) approach 1 (notes §3).

    Tolerance 2.5 %: the half-cell offset dx/2 of the plane formula relative to r/2 is dx/r,
    i.e. 2.5 % at r = 40; D-infinity's dispersion is smaller than that (measured <= 1 %).
    """
    n, c = 201, 100
    rows, cols = np.mgrid[0:n, 0:n].astype(float)
    r = np.hypot(rows - c, cols - c)
    a = specific_catchment_area(-r, 1.0)
    phi = np.arctan2(rows - c, cols - c)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = a / (np.maximum(np.abs(np.cos(phi)), np.abs(np.sin(phi))) * r / 2)
    for lo in range(40, 100, 10):
        ring = (r >= lo) & (r < lo + 10)
        assert abs(ratio[ring].mean() - 1.0) < 0.025, (lo, ratio[ring].mean())


# ----------------------------------------------------------------------------- symmetry


def _cone(n: int) -> np.ndarray:
    c = (n - 1) / 2
    rows, cols = np.mgrid[0:n, 0:n].astype(float)
    return -np.hypot(rows - c, cols - c)


def _pyramid(n: int) -> np.ndarray:
    c = (n - 1) / 2
    rows, cols = np.mgrid[0:n, 0:n].astype(float)
    return -np.maximum(np.abs(rows - c), np.abs(cols - c))


@pytest.mark.parametrize("shape", ["cone", "pyramid"])
@pytest.mark.parametrize("n", [20, 21])
@pytest.mark.parametrize("symmetry", list(SYMMETRIES))
def test_symmetries_of_the_square(shape: str, n: int, symmetry: str) -> None:
    """Transformed input gives the transformed output, for odd and even sizes (round-off)."""
    z = _cone(n) if shape == "cone" else _pyramid(n)
    forward, _ = SYMMETRIES[symmetry]
    a = specific_catchment_area(z, 1.0)
    a_image = specific_catchment_area(np.ascontiguousarray(forward(z)), 1.0)
    np.testing.assert_allclose(a_image, forward(a), rtol=ROUNDOFF, atol=ROUNDOFF * a.max())
    # The fields must also be fully symmetric themselves (z is invariant under every map).
    np.testing.assert_allclose(forward(a), a, rtol=ROUNDOFF, atol=ROUNDOFF * a.max())


def test_ties_split_equally_on_pyramid_apex() -> None:
    """The apex of an odd pyramid ties four cardinal facets: a quarter of its cell to each."""
    z = _pyramid(7)
    routing = route_dinf(z, RasterGrid(7, 7, 1.0))
    apex = 3 * 7 + 3
    got = sorted(
        (int(r), float(p))
        for r, p in zip(routing.receivers[apex], routing.proportions[apex], strict=True)
        if r >= 0
    )
    assert got == [(apex - 7, 0.25), (apex - 1, 0.25), (apex + 1, 0.25), (apex + 7, 0.25)]


# ----------------------------------------------------------------------------- identities


def _pit_free_surface(rng: np.random.Generator, ny: int, nx: int, scale: float = 1.0) -> np.ndarray:
    """A rough random surface with h = 0 on the edges and no interior pits.

    Random noise on a dome, then the routing's own pit fill (independently checked below):
    the filled copy is pit-free by construction (scaling it afterwards could undo the one-ulp
    gradients of filled flats, hence ``scale`` is applied before).
    """
    rows, cols = np.mgrid[0:ny, 0:nx].astype(float)
    dome = np.sin(np.pi * rows / (ny - 1)) * np.sin(np.pi * cols / (nx - 1))
    z = scale * (5 * dome + rng.random((ny, nx)))
    z[0, :] = z[-1, :] = z[:, 0] = z[:, -1] = 0.0
    return route_dinf(z, RasterGrid(ny, nx, 1.0)).surface.copy()


def _dinf_drop(routing, h: np.ndarray) -> np.ndarray:
    flat = h.ravel()
    rec = routing.receivers
    neighbours = np.where(rec >= 0, flat[np.maximum(rec, 0)], 0.0)
    return flat - (routing.proportions * neighbours).sum(axis=1)


@pytest.mark.parametrize("seed", range(6))
def test_exact_discrete_identity(seed: int) -> None:
    """sum cell_area h = sum A (h_i - sum_k P_ik h_k), the grid form of int a|grad h| = int h."""
    rng = np.random.default_rng(seed)
    ny, nx, dx = rng.integers(8, 40, size=2).tolist() + [float(rng.uniform(0.5, 3.0))]
    h = _pit_free_surface(rng, ny, nx, scale=dx)
    grid = RasterGrid(ny, nx, dx)
    routing = route_dinf(h, grid)
    assert routing.n_pits == 0
    area = accumulate(routing, grid.cell_area).ravel()
    drop = _dinf_drop(routing, h)
    lhs = float((grid.cell_area * h).sum())
    rhs = float((area * drop)[~grid.is_outlet.ravel()].sum())
    assert abs(lhs - rhs) <= ROUNDOFF * abs(lhs)
    # ... and the drop equals s dx F with F = cos r + (4 r / pi) sin r in [1, sqrt 2].
    inner = ~grid.is_outlet.ravel()
    r = routing.angle[inner]
    f = np.cos(r) + (4 * r / np.pi) * np.sin(r)
    # F(0) = 1 exactly (C99 Annex F: cos 0 = 1, sin 0 = 0) and F grows to F(pi/4) = sqrt 2, where
    # 4r/pi = 1 exactly for r = fl(pi)/4. With numpy's cos and sin within k ulps, u = 2^-53, the
    # computed F exceeds F(r) by at most (2k + 1.9)u (cos, sin < 1: ulp <= u; 4r/pi and the
    # product: u/2 each, the former times sin r <= 0.71; the sum: u) and falls below it by at
    # most (k + 1)u: for the 4 ulps of numpy's AVX-512 paths, 9.9u and 5u, inside
    # fl(sqrt 2) + 1e-15 = sqrt 2 + 10.9u and 1 - 1e-15 = 1 - 9u.
    assert f.min() >= 1.0 - 1e-15 and f.max() <= math.sqrt(2) + 1e-15
    np.testing.assert_allclose(drop[inner], routing.slope[inner] * dx * f, rtol=1e-10, atol=0)


@pytest.mark.parametrize("seed", range(4))
def test_conservation_order_and_proportions(seed: int) -> None:
    """Outlets receive all cell area; the order puts donors first; no cycles; rows sum to 1."""
    rng = np.random.default_rng(100 + seed)
    ny, nx = rng.integers(5, 60, size=2)
    z = rng.normal(size=(ny, nx))  # raw noise: full of pits and ridges
    grid = RasterGrid(int(ny), int(nx), 1.5)
    routing = route_dinf(z, grid)
    area = accumulate(routing, grid.cell_area)
    total = grid.cell_area.sum()
    assert abs(area[grid.is_outlet].sum() - total) <= ROUNDOFF * total
    assert sorted(routing.order.tolist()) == list(range(grid.size))
    position = np.empty(grid.size, dtype=np.int64)
    position[routing.order] = np.arange(grid.size)
    for k in range(routing.receivers.shape[1]):
        donors = np.nonzero(routing.receivers[:, k] >= 0)[0]
        assert (position[donors] < position[routing.receivers[donors, k]]).all()
    inner = ~grid.is_outlet.ravel()
    np.testing.assert_allclose(routing.proportions[inner].sum(axis=1), 1.0, rtol=1e-15)
    assert (routing.receivers[~inner] == -1).all()


def test_order_is_int32_and_the_int64_kernel_path_agrees() -> None:
    """Orders are int32 below 2**31 nodes; the int64 path (larger grids) gives the same order."""
    from landvar.routing import _kernels

    rng = np.random.default_rng(11)
    z = rng.normal(size=(23, 31))
    grid = RasterGrid(23, 31, 1.0)
    routing = route_dinf(z, grid)
    assert routing.order.dtype == np.int32
    wide = np.empty(grid.size + 1, dtype=np.int64)
    mask = routing.receiver_mask
    assert _kernels.topological_order(mask, grid.ny, grid.nx, wide) == grid.size
    np.testing.assert_array_equal(wide[: grid.size], routing.order)


# ----------------------------------------------------------------------------- pits


def _spill_levels(z: np.ndarray) -> np.ndarray:
    """Independent depression fill (Planchon & Darboux 2001 iteration, no epsilon, 8-connected)."""
    w = np.full_like(z, np.inf)
    edge = np.zeros(z.shape, dtype=bool)
    edge[0, :] = edge[-1, :] = edge[:, 0] = edge[:, -1] = True
    w[edge] = z[edge]
    ny, nx = z.shape
    changed = True
    while changed:
        changed = False
        for i in range(1, ny - 1):
            for j in range(1, nx - 1):
                low = min(w[i + di, j + dj] for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj)
                new = max(z[i, j], low)
                if new < w[i, j]:
                    w[i, j] = new
                    changed = True
    return w


@pytest.mark.parametrize("seed", range(3))
def test_pits_are_routed_to_outlets_without_touching_the_input(seed: int) -> None:
    rng = np.random.default_rng(seed)
    z = rng.random((12, 15))
    before = z.copy()
    grid = RasterGrid(12, 15, 1.0)
    routing = route_dinf(z, grid)
    np.testing.assert_array_equal(z, before)
    assert routing.n_pits > 0 and routing.n_raised >= routing.n_pits
    # The routed surface is the spill-level fill plus at most a few ulps per node of path.
    spill = _spill_levels(z)
    assert (routing.surface >= z).all()
    np.testing.assert_allclose(routing.surface, spill, rtol=0, atol=1e-12)
    assert route_dinf(routing.surface, grid).n_pits == 0
    area = accumulate(routing, grid.cell_area)
    assert abs(area[grid.is_outlet].sum() - grid.cell_area.sum()) < 1e-9


# ----------------------------------------------------------------------------- reference


def _reference_dinf(z: np.ndarray, dx: float) -> np.ndarray:
    """Plain-Python Tarboton D-infinity with atan2/hypot, and accumulation by elevation sort.

    Written independently of the kernels (facet slopes by atan2/hypot, not squared slopes;
    order by descending elevation instead of Kahn's algorithm); exact ties split equally, the
    convention of landvar.routing.
    """
    ny, nx = z.shape
    facets = [
        ((0, 1), (1, 1)),
        ((1, 0), (1, 1)),
        ((1, 0), (1, -1)),
        ((0, -1), (1, -1)),
        ((0, -1), (-1, -1)),
        ((-1, 0), (-1, -1)),
        ((-1, 0), (-1, 1)),
        ((0, 1), (-1, 1)),
    ]
    links: dict[tuple[int, int], list[tuple[tuple[int, int], float]]] = {}
    for i in range(1, ny - 1):
        for j in range(1, nx - 1):
            candidates = []
            for (c1, c2), (d1, d2) in facets:
                e0, e1, e2 = z[i, j], z[i + c1, j + c2], z[i + d1, j + d2]
                s1, s2 = (e0 - e1) / dx, (e1 - e2) / dx
                r = math.atan2(s2, s1)
                s = math.hypot(s1, s2)
                if r < 0:
                    r, s = 0.0, s1
                elif r > math.pi / 4:
                    r, s = math.pi / 4, (e0 - e2) / (math.sqrt(2) * dx)
                candidates.append((s, r, (i + c1, j + c2), (i + d1, j + d2)))
            steepest = max(c[0] for c in candidates)
            assert steepest > 0, "reference needs a pit-free surface"
            # Exact ties (next to the h = 0 edges, e.g. at corners) share the flow equally.
            tied = [c for c in candidates if c[0] == steepest]
            links[(i, j)] = []
            for _, r, card, diag in tied:
                p = r / (math.pi / 4)
                links[(i, j)] += [(card, (1 - p) / len(tied)), (diag, p / len(tied))]
    area = np.where(np.pad(np.ones((ny - 2, nx - 2)), 1) > 0, dx * dx, 0.0)
    for flat in np.argsort(-z, axis=None, kind="stable"):
        node = divmod(int(flat), nx)
        for target, p in links.get(node, []):
            area[target] += p * area[node]
    return area


@pytest.mark.parametrize("seed", range(25))
def test_agrees_with_plain_python_reference(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    ny, nx = (int(v) for v in rng.integers(4, 14, size=2))
    dx = float(rng.uniform(0.3, 4.0))
    z = _pit_free_surface(rng, ny, nx)
    np.testing.assert_allclose(
        contributing_area(z, dx), _reference_dinf(z, dx), rtol=ROUNDOFF, atol=0
    )


def test_specific_catchment_area_is_area_over_dx() -> None:
    rng = np.random.default_rng(7)
    z = _pit_free_surface(rng, 10, 11)
    np.testing.assert_allclose(
        specific_catchment_area(z, 2.5), contributing_area(z, 2.5) / 2.5, rtol=1e-15
    )


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("elevation", "dx", "name"),
    [
        (np.full((5, 5), np.nan), 1.0, "elevation"),
        (np.zeros(25), 1.0, "elevation"),
        (np.zeros((5, 5, 2)), 1.0, "elevation"),
        (np.zeros((2, 5)), 1.0, "elevation"),
        (np.array([["a"] * 4] * 4), 1.0, "elevation"),
        (np.zeros((5, 5)), 0.0, "dx"),
        (np.zeros((5, 5)), -1.0, "dx"),
        (np.zeros((5, 5)), float("nan"), "dx"),
        (np.zeros((5, 5)), "1", "dx"),
    ],
)
def test_bad_input_names_the_argument(elevation, dx, name: str) -> None:
    for func in (contributing_area, specific_catchment_area):
        with pytest.raises(ValueError, match=name):
            func(elevation, dx)


def test_route_dinf_rejects_mismatched_grid() -> None:
    with pytest.raises(ValueError, match="shape"):
        route_dinf(np.zeros((5, 6)), RasterGrid(5, 5, 1.0))
    with pytest.raises(ValueError, match="grid"):
        route_dinf(np.zeros((5, 5)), "grid")  # type: ignore[arg-type]
    routing = route_dinf(np.zeros((5, 5)), RasterGrid(5, 5, 1.0))
    with pytest.raises(ValueError, match="source"):
        accumulate(routing, np.zeros((4, 4)))


@pytest.mark.parametrize("seed", range(3))
def test_upstream_fraction_integrates_to_the_area_through_a_node(seed: int) -> None:
    """sum_i cell_area_i f_i(j) = A_j exactly: both count the area whose flow passes node j."""
    rng = np.random.default_rng(50 + seed)
    z = _pit_free_surface(rng, 15, 18)
    grid = RasterGrid(15, 18, 1.0)
    routing = route_dinf(z, grid)
    area = accumulate(routing, grid.cell_area)
    for flat in rng.choice(np.nonzero(~grid.is_outlet.ravel())[0], size=5, replace=False):
        target = np.zeros(grid.shape, dtype=bool)
        target.flat[flat] = True
        frac = upstream_fraction(routing, target)
        assert frac.min() >= 0.0 and frac.max() <= 1.0 + 1e-15
        assert abs((grid.cell_area * frac).sum() - area.flat[flat]) <= ROUNDOFF * area.flat[flat]
    everything = upstream_fraction(routing, grid.is_outlet.copy())
    np.testing.assert_allclose(everything, 1.0, rtol=1e-13)


# ----------------------------------------------------------------------------- arctangent

# Exact reference for the kernel's arctangent: decimal arithmetic at 40 significant digits
# (Python's standard library), the same on every machine. atan q (0 <= q <= 1) is
# atan c + atan((q - c)/(1 + q c)) with c = j/256 the nearest table point, so |w| <= 1/512 in
# the Taylor series; the table by three halvings atan q = 2 atan(q/(1 + sqrt(1 + q^2))), after
# which q <= tan(pi/32), and the series.
_DIGITS = 40
_PI = Decimal("3.14159265358979323846264338327950288419716939937510")
_STEPS = 256


def _atan_series(w: Decimal, odd: tuple[Decimal, ...]) -> Decimal:
    """w - w^3/3 + w^5/5 - ... up to the term in w^(2K+1), K = len(odd), odd = (1/3, 1/5, ...)."""
    w2 = w * w
    acc = Decimal(0)
    for c in reversed(odd):
        acc = c - w2 * acc
    return w - w * w2 * acc


@functools.cache
def _atan_table() -> tuple[tuple[Decimal, ...], tuple[Decimal, ...]]:
    with localcontext() as ctx:
        ctx.prec = _DIGITS
        odd = tuple(Decimal(1) / (2 * k + 1) for k in range(1, 31))
        table = []
        for j in range(_STEPS + 1):
            q = Decimal(j) / _STEPS
            for _ in range(3):
                q = q / (1 + (1 + q * q).sqrt())
            table.append(8 * _atan_series(q, odd))  # first term omitted < tan(pi/32)^63 ~ 1e-64
        return odd, tuple(table)


def _decimal_atan(q: Decimal) -> Decimal:
    """atan q, 0 <= q <= 1, to ~1e-39 relative; call inside a context of _DIGITS digits."""
    odd, table = _atan_table()
    j = int(q * _STEPS + Decimal("0.5"))
    c = Decimal(j) / _STEPS
    # |w| <= 1/512: the first term omitted after seven is below 2^-144 |w|
    return table[j] + _atan_series((q - c) / (1 + q * c), odd[:7])


def test_decimal_arctangent_reference() -> None:
    """The exact reference: known arctangents to 35 digits (pi from its decimal expansion).

    atan 1 = pi/4, atan(1/sqrt 3) = pi/6, atan(2 - sqrt 3) = pi/12, atan(sqrt 2 - 1) = pi/8 (the
    kernel's reduction boundary), Machin's 4 atan(1/5) - atan(1/239) = pi/4, and
    atan(1e-300) = 1e-300 (to 1e-600 relative).
    """
    with localcontext() as ctx:
        ctx.prec = _DIGITS
        root2, root3 = Decimal(2).sqrt(), Decimal(3).sqrt()
        cases = [(Decimal(1), _PI / 4), (1 / root3, _PI / 6), (2 - root3, _PI / 12)]
        cases += [(root2 - 1, _PI / 8), (Decimal(1e-300), Decimal(1e-300))]
        for q, exact in cases:
            assert abs(_decimal_atan(q) - exact) <= Decimal("1e-35") * exact
        machin = 4 * _decimal_atan(Decimal(1) / 5) - _decimal_atan(Decimal(1) / 239)
        assert abs(machin - _PI / 4) <= Decimal("1e-35")


def _fit_error_bound(coef: np.ndarray, zmax: Decimal, pieces: int = 100) -> Decimal:
    """Upper bound on |P(z) - f(z)|/f(z) for 0 <= z <= zmax < 0.2 (call in a decimal context).

    P(z) = sum_k c_k z^k (the kernel's coefficients, degree 11), f(z) = atan(sqrt z)/sqrt z =
    sum_k (-1)^k z^k/(2k + 1) = F(z) + R(z): F its first 48 terms, |R| <= zmax^48/97 (alternating,
    decreasing terms). On each piece |z - z0| <= h, P - F = sum_j d_j (z - z0)^j exactly, d_j
    the Taylor coefficients at z0; the terms j >= 12 are F's alone and below
    h^12/(25 (1 - z0 - h)^13) in sum (C(k, j) <= C(k, 12) C(k - 12, j - 12), 2k + 1 >= 25).
    f decreases with |f'| <= 1/3, so f >= F(z0) - h/3 - |R| on the piece.
    """
    n = 48
    c = [Decimal(float(v)) for v in coef]
    deg = len(c) - 1
    series = [Decimal((-1) ** k) / (2 * k + 1) for k in range(n)]
    # Taylor coefficient j at z0 of sum_k a_k z^k: sum_(k >= j) C(k, j) a_k z0^(k - j)
    f_taylor = [[math.comb(k, j) * series[k] for k in range(j, n)] for j in range(deg + 1)]
    p_taylor = [[math.comb(k, j) * c[k] for k in range(j, deg + 1)] for j in range(deg + 1)]
    h = zmax / (2 * pieces)
    rest = zmax**n / (2 * n + 1)
    worst = Decimal(0)
    for i in range(pieces):
        z0 = (2 * i + 1) * h
        powers = [Decimal(1)]
        for _ in range(n - 1):
            powers.append(powers[-1] * z0)
        diff = Decimal(0)
        for j in range(deg + 1):
            d_j = sum(map(operator.mul, p_taylor[j], powers)) - sum(
                map(operator.mul, f_taylor[j], powers)
            )
            diff += abs(d_j) * h**j
        tail = h ** (deg + 1) / ((2 * deg + 3) * (1 - z0 - h) ** (deg + 2))
        f_min = sum(map(operator.mul, series, powers)) - h / 3 - rest
        worst = max(worst, (diff + tail + rest) / f_min)
    return worst


def _horner_error_bound(coef: np.ndarray, zmax: Decimal) -> Decimal:
    """Bound on |p - P(z)| for the kernel's Horner value p at a float 0 <= z <= zmax.

    Step k rounds z p_(k+1) and the sum with c_k: e_k <= s_k + u (M_k + s_k) with
    s_k = zmax e_(k+1) + u zmax (M_(k+1) + e_(k+1)) and M_k = sum_(j >= k) |c_j| zmax^(j - k)
    >= |P_k| (a fused multiply-add rounds once, within the same bound).
    """
    u = Decimal(2) ** -53
    c = [abs(Decimal(float(v))) for v in coef]
    n = len(c) - 1
    size = [sum(c[j] * zmax ** (j - k) for j in range(k, n + 1)) for k in range(n + 1)]
    e = Decimal(0)
    for k in range(n - 1, -1, -1):
        s = zmax * e + u * zmax * (size[k + 1] + e)
        e = s + u * (size[k] + s)
    return e


def test_frozen_arctangent_coefficients_are_the_documented_fit() -> None:
    """ATAN_COEF is the polynomial _atan_coefficients fits (refit here, on this machine's numpy).

    Compared as values of P on [0, tan^2(pi/8)], not coefficient by coefficient: the monomial
    coefficients of a degree-11 fit move by up to ~60 % (the highest orders) when the fitted
    arctan values move by 2 ulps, while the polynomial's values move by at most 8u (u = 2^-53;
    200 refits with random +-2-ulp perturbations of the data, the spread of numpy's arctan
    between CPUs). 32u allows 4x that. Fits of degree 9-12 all approximate atan to within a
    few u, so this does not pin the degree; it fails for a fit of degree <= 8 (235u) or of
    another function or interval, i.e. when the literals stop being what the kernel says.
    """
    from landvar.routing._kernels import ATAN_COEF, _atan_coefficients

    zmax = np.tan(np.pi / 8) ** 2
    z = np.linspace(0.0, zmax, 5001)
    frozen = np.polynomial.Polynomial(ATAN_COEF)(z)
    refit = np.polynomial.Polynomial(_atan_coefficients())(z)
    assert np.max(np.abs(refit - frozen) / frozen) <= 32 * 2.0**-53


def test_branch_free_arctangent_is_within_its_derived_error_bound() -> None:
    """The kernel's atan(y/x), 0 <= y <= x (facet angles), against the exact value.

    Reference: 40-digit decimal atan of the float64 y and x actually passed (no CPU, libm or SIMD
    path enters it). Error bound, u = 2^-53, from the kernel's steps (each term is computed here
    from the kernel's own constants; the values quoted are this fit's):

    - t = y/x: one rounding, u; t = (y - x)/(y + x): three, 3u (y - x is exact by Sterbenz only
      for y >= x/2, i.e. |t| <= 1/3, not at the worst case |t| = tan(pi/8)). A relative error d
      of t moves atan t by d |t|/(1 + t^2) <= d atan|t|.
    - z = t*t: u; f(z) = atan(sqrt z)/sqrt z has |f'| <= 1/3, so u_z = u zmax/(3 f(zmax)) = 0.06u,
      with zmax = tan^2(pi/8) (1 + 2^-40) (the rounded branch test y > fl(tan(pi/8)) x lets |t|
      exceed tan(pi/8) by a few u).
    - eps_p = max |P - f|/f on [0, zmax], the odd polynomial t P(t^2) of ATAN_COEF: enclosed by
      Taylor expansions of P - f in decimal arithmetic (_fit_error_bound): 8.0u, this fit's
      c_0 being 1 + 4 ulp.
    - eps_H, Horner's rounding for 0 <= z <= zmax: running bound (_horner_error_bound) over
      min P >= f(zmax)(1 - eps_p): 1.27u (with or without FMA contraction).
    - t * p: u. Above tan(pi/8), + QUARTER_PI = fl(pi)/4, off by q = 0.28u, and that addition's
      rounding, u of the result v. This bound grows with |t|; at |t| = tan(pi/8),
      atan|t| = v = pi/8 and |t|/(1 + t^2) = sqrt(2)/4.

    Relative error: below tan(pi/8) u + u_z + eps_p + eps_H + u = 11.3u; above it
    u + q/(pi/8) + (u_z + eps_p + eps_H + u) + 3u (sqrt(2)/4)/(pi/8) = 14.7u (first order as
    written; the products computed below keep the higher-order terms). As |v| < 2^53 ulp(v), a
    relative error d is < d/u ulps (ulp: math.ulp = np.spacing of the correctly rounded value).
    Measured here: 8.8 and 5.6 ulps (relative 9.7u and 7.0u). The bound assumes normal t; y = 0
    gives exactly 0. Samples: ratios on [0, 1], the reduction boundary tan(pi/8) and its
    neighbour, a tiny ratio, with x from 1e-300 to 1e300 (one division must not under- or
    overflow where two did not).
    """
    from landvar.routing._kernels import ATAN_COEF, QUARTER_PI, TAN_EIGHTH_PI, _atan_ratio

    with localcontext() as ctx:
        ctx.prec = _DIGITS
        u = Decimal(2) ** -53
        tan8 = Decimal(2).sqrt() - 1  # tan(pi/8)
        # premise of zmax: the branch constant (numpy's tan of fl(pi)/8) is within 2^-45 of it
        assert abs(Decimal(TAN_EIGHTH_PI) / tan8 - 1) <= Decimal(2) ** -45
        zmax = tan8 * tan8 * (1 + Decimal(2) ** -40)
        t_max = zmax.sqrt()
        f_zmax = _decimal_atan(t_max) / t_max
        eps_p = _fit_error_bound(ATAN_COEF, zmax)
        # the frozen fit's quality, a premise of the kernel's accuracy (8.0u enclosed)
        assert eps_p <= 16 * u
        eps_h = _horner_error_bound(ATAN_COEF, zmax) / (f_zmax * (1 - eps_p))
        u_z = u * zmax / (3 * f_zmax)
        q = abs(Decimal(QUARTER_PI) - _PI / 4)
        # relative error of t * p against atan(t) for the rounded t: z, fit, Horner, product
        poly = (1 + u_z) * (1 + eps_p) * (1 + eps_h) * (1 + u) - 1
        # (1 + 7u): 1/(1 + t^2) at the rounded t instead of t
        small = (1 + u * (1 + 7 * u)) * (1 + poly) - 1
        alpha = _decimal_atan(t_max)
        v = _PI / 4 - alpha
        tau = (3 * u + 4 * u * u) * (1 + 7 * u) * t_max / (1 + t_max * t_max)
        big = (u * v + (1 + u) * (q + (alpha + tau) * poly + tau)) / v
        bound = {False: small, True: big}

        ratio = np.concatenate(
            [np.linspace(0.0, 1.0, 20001), [TAN_EIGHTH_PI, np.nextafter(TAN_EIGHTH_PI, 1), 1e-300]]
        )
        worst_rel = {False: Decimal(0), True: Decimal(0)}
        worst_ulps = {False: 0.0, True: 0.0}
        for scale in (1.0, 1e-300, 3.7e-5, 1e300):
            y = ratio * scale
            above = (y > TAN_EIGHTH_PI * scale).tolist()  # the kernel's own branch test
            x = Decimal(scale)
            for yi, b in zip(y.tolist(), above, strict=True):
                got = _atan_ratio(yi, scale)
                if yi == 0.0:
                    assert got == 0.0 and math.copysign(1.0, got) == 1.0
                    continue
                exact = _decimal_atan(Decimal(yi) / x)
                err = abs(Decimal(got) - exact)
                worst_rel[b] = max(worst_rel[b], err / exact)
                worst_ulps[b] = max(worst_ulps[b], float(err) / math.ulp(float(exact)))
        for b in (False, True):
            assert worst_ulps[b] > 0.0  # both branches sampled
            assert worst_rel[b] <= bound[b], (b, float(worst_rel[b] / u), float(bound[b] / u))
            assert worst_ulps[b] <= float(bound[b] / u), (b, worst_ulps[b], float(bound[b] / u))


def test_fill_depressions_leaves_no_pit_and_keeps_draining_nodes():
    rows, cols = np.mgrid[0:12, 0:15]
    # a pyramid (every node has a lower neighbour towards the nearest edge) with one pit
    z = np.minimum(np.minimum(rows, 11 - rows), np.minimum(cols, 14 - cols)).astype(float)
    z[5, 6] = -1.0
    filled = fill_depressions(z)
    interior = np.zeros(z.shape, dtype=bool)
    interior[1:-1, 1:-1] = True
    lowest = np.full(z.shape, np.inf)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr or dc:
                shifted = np.roll(np.roll(filled, dr, axis=0), dc, axis=1)
                lowest[interior] = np.minimum(lowest[interior], shifted[interior])
    assert np.all(lowest[interior] < filled[interior])  # every node has a lower neighbour
    assert np.all(filled >= z) and filled[5, 6] >= 0.0
    # a node that already drained before the fill keeps its exact elevation
    assert np.sum(filled != z) == 1
    with pytest.raises(ValueError, match="finite"):
        fill_depressions(np.where(interior, np.nan, 0.0))


def test_accumulate_graph_sums_down_a_given_order_and_refuses_a_bad_one() -> None:
    # a chain 0 -> 1 -> 2, node 3 sending 3/4 to 1 and 1/4 to 2: A = (1, 2.75, 4, 1)
    rec = np.array([[1, -1], [2, -1], [-1, -1], [1, 2]])
    prop = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.75, 0.25]])
    area = accumulate_graph([3, 0, 1, 2], rec, prop, np.ones(4))
    np.testing.assert_array_equal(area, [1.0, 2.75, 4.0, 1.0])  # exact in binary
    for bad in ([0, 1, 2], [0, 1, 1, 2], [0, 1, 2, 4], [-1, 0, 1, 2], [3, 0, 1, 2, 2]):
        with pytest.raises(ValueError, match="order must list every node exactly once"):
            accumulate_graph(bad, rec, prop, np.ones(4))
