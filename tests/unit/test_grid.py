"""RasterGrid: shape, coordinates, outlet edges, cell areas, validation."""

import numpy as np
import pytest

from landvar.grid import (
    RasterGrid,
    check_integer,
    check_real,
    interpolate_bilinear,
    same_extent,
)


def test_geometry_and_status() -> None:
    g = RasterGrid(ny=4, nx=6, dx=2.0)
    assert g.shape == (4, 6) and g.size == 24
    np.testing.assert_array_equal(g.x, [0, 2, 4, 6, 8, 10])
    np.testing.assert_array_equal(g.y, [0, 2, 4, 6])
    assert g.length_x == 10.0 and g.length_y == 6.0 and g.domain_area == 60.0
    assert g.is_outlet.sum() == 2 * 6 + 2 * 2
    assert not g.is_outlet[1:-1, 1:-1].any()
    assert g.cell_area.sum() == 2 * 4 * 4.0
    with pytest.raises(ValueError):
        g.cell_area[1, 1] = 0.0  # read-only: shared by every caller


def test_like_and_frozen() -> None:
    g = RasterGrid.like(np.zeros((3, 5)), 1.5)
    assert (g.ny, g.nx, g.dx) == (3, 5, 1.5)
    with pytest.raises(AttributeError):
        g.dx = 2.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"ny": 2, "nx": 5, "dx": 1.0}, "ny"),
        ({"ny": 5, "nx": 2, "dx": 1.0}, "nx"),
        ({"ny": 5.0, "nx": 5, "dx": 1.0}, "ny"),
        ({"ny": 5, "nx": 5, "dx": 0.0}, "dx"),
        ({"ny": 5, "nx": 5, "dx": float("inf")}, "dx"),
        ({"ny": 5, "nx": 5, "dx": "1"}, "dx"),
    ],
)
def test_bad_grid_names_the_argument(kwargs, name) -> None:
    with pytest.raises(ValueError, match=name):
        RasterGrid(**kwargs)


@pytest.mark.parametrize(
    ("value", "kwargs", "message"),
    [
        (True, {}, "x must be a real number, got True"),
        ("1", {}, "x must be a real number, got '1'"),
        (float("nan"), {"finite": False}, "x is NaN"),
        (float("inf"), {}, "x must be finite, got inf"),
        (0.0, {"positive": True}, "x must be > 0, got 0.0"),
        (-1, {"nonneg": True}, "x must be >= 0, got -1"),
    ],
)
def test_check_real_refuses_with_the_name_and_the_value(value, kwargs, message) -> None:
    with pytest.raises(ValueError, match=f"^{message}$"):
        check_real(value, "x", **kwargs)


def test_check_real_and_check_integer_accept() -> None:
    assert check_real(3, "x") == 3.0 and type(check_real(3, "x")) is float
    assert check_real(np.float32(0.5), "x", positive=True) == 0.5
    assert check_real(float("inf"), "x", finite=False, positive=True) == float("inf")
    assert check_real(0.0, "x", nonneg=True) == 0.0
    assert check_integer(np.int64(4), "n") == 4 and type(check_integer(4, "n")) is int
    for bad in (True, 4.0, "4"):
        with pytest.raises(ValueError, match="^n must be an integer, got "):
            check_integer(bad, "n")


# --------------------------------------------------------------------------- interpolation


def _bilinear_field(grid: RasterGrid) -> np.ndarray:
    y, x = np.meshgrid(grid.y, grid.x, indexing="ij")
    return 3.0 + 2.0 * x - 1.5 * y + 0.25 * x * y


@pytest.mark.parametrize(
    ("source", "target"),
    [
        (RasterGrid(ny=11, nx=21, dx=0.5), RasterGrid(ny=41, nx=81, dx=0.125)),  # x4
        (RasterGrid(ny=4, nx=5, dx=1.0), RasterGrid(ny=7, nx=9, dx=0.5)),  # x2
        (RasterGrid(ny=7, nx=10, dx=1.0), RasterGrid(ny=3, nx=4, dx=3.0)),  # coarsening
        (RasterGrid(ny=13, nx=13, dx=1.0), RasterGrid(ny=5, nx=5, dx=3.0)),  # coarsening
        (RasterGrid(ny=6, nx=6, dx=1.0), RasterGrid(ny=9, nx=9, dx=5 / 8)),  # not nested
    ],
)
def test_bilinear_interpolation_is_exact_on_bilinear_fields(source, target) -> None:
    """x, y and xy are in the interpolant's space: reproduced to round-off (a few ulps of the
    field's magnitude, ~40 here: 64 eps covers the four products and sums), and nodes that
    coincide with source nodes copy them bit for bit (weights exactly 0 or 1)."""
    out = interpolate_bilinear(_bilinear_field(source), source, target)
    exact = _bilinear_field(target)
    assert out.shape == target.shape
    assert np.max(np.abs(out - exact)) <= 64 * np.finfo(float).eps * np.max(np.abs(exact))
    ys = np.isclose(np.mod(target.y / source.dx + 0.5, 1.0), 0.5, rtol=0, atol=1e-12)
    xs = np.isclose(np.mod(target.x / source.dx + 0.5, 1.0), 0.5, rtol=0, atol=1e-12)
    rows = np.rint(target.y[ys] / source.dx).astype(int)
    cols = np.rint(target.x[xs] / source.dx).astype(int)
    np.testing.assert_array_equal(out[np.ix_(ys, xs)], _bilinear_field(source)[np.ix_(rows, cols)])


def test_bilinear_interpolation_is_piecewise_linear_between_source_nodes() -> None:
    """A single bump (1 at one source node, 0 elsewhere) becomes the tensor-product hat
    function: 1 - |d| along each axis, in source cells; the edges of an LEM surface (0) stay 0.
    """
    source = RasterGrid(ny=5, nx=5, dx=1.0)
    target = RasterGrid(ny=17, nx=17, dx=0.25)
    bump = np.zeros(source.shape)
    bump[2, 1] = 1.0
    out = interpolate_bilinear(bump, source, target)
    hat_y = np.clip(1.0 - np.abs(target.y - 2.0), 0.0, None)
    hat_x = np.clip(1.0 - np.abs(target.x - 1.0), 0.0, None)
    np.testing.assert_array_equal(out, np.outer(hat_y, hat_x))
    assert np.all(out[target.is_outlet] == 0.0)


def test_bilinear_interpolation_refuses_other_domains_and_shapes() -> None:
    source = RasterGrid(ny=11, nx=11, dx=1.0)
    with pytest.raises(ValueError, match="span different domains: 10 m x 10 m and 20 m x 20 m"):
        interpolate_bilinear(np.zeros(source.shape), source, RasterGrid(ny=21, nx=21, dx=1.0))
    with pytest.raises(ValueError, match=r"values have shape \(3, 3\)"):
        interpolate_bilinear(np.zeros((3, 3)), source, RasterGrid(ny=21, nx=21, dx=0.5))
    assert same_extent(source, RasterGrid(ny=41, nx=41, dx=0.25))
    assert not same_extent(source, RasterGrid(ny=41, nx=21, dx=0.25))
