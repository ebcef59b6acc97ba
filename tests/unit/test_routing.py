"""D-infinity routing and catchment area against analytic and independent results.

Round-off tolerances: the accumulation adds at most N terms of size <= total area, each with
relative rounding 1.1e-16, so on the grids here (N <= 1.7e3 nodes on any path) the relative
error is below ~1e-13; 1e-12 is therefore a strict round-off bound, not a modelling tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from landvar.grid import RasterGrid
from landvar.routing import (
    accumulate,
    contributing_area,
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


def test_branch_free_arctangent_matches_numpy() -> None:
    """The kernel's own atan(y/x), 0 <= y <= x (used for facet angles), is within 1e-15 of numpy.

    1e-15 relative (a few ulps) keeps the flow proportions three orders of magnitude inside the
    round-off tolerance of the area tests. Ratios are sampled on [0, 1], at the reduction
    boundary tan(pi/8), with x spanning 1e-300 to 1e300 (slopes of any size: one division
    must not under- or overflow where two did not).
    """
    from landvar.routing._kernels import TAN_EIGHTH_PI, _atan_ratio

    ratio = np.concatenate(
        [np.linspace(0.0, 1.0, 20001), [TAN_EIGHTH_PI, np.nextafter(TAN_EIGHTH_PI, 1), 1e-300]]
    )
    for scale in (1.0, 1e-300, 3.7e-5, 1e300):
        y = ratio * scale
        got = np.array([_atan_ratio(v, scale) for v in y])
        ref = np.arctan2(y, scale)
        assert got[0] == 0.0
        np.testing.assert_allclose(got, ref, rtol=1e-15, atol=0)
