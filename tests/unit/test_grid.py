"""RasterGrid: shape, coordinates, outlet edges, cell areas, validation."""

import numpy as np
import pytest

from landvar.grid import RasterGrid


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
