"""Raster grid description: shape, spacing and node status.

Arrays on a grid are indexed ``[row, col]`` with ``row`` along ``y`` and ``col`` along ``x``;
node ``(row, col)`` sits at ``x = col * dx``, ``y = row * dx`` [m]. Flat indices are
``row * nx + col`` (C order). Every edge node is an outlet held at ``h = 0``; it has no cell
area of its own (science notes §1), so the domain between the outlet edges measures
``(nx - 1) dx`` by ``(ny - 1) dx``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

MIN_NODES = 3


def check_integer(value: object, name: str, what: str = "an integer") -> int:
    """Return ``value`` as an int after checking it is an integer (a bool is not).

    Parameters
    ----------
    value : object
        The value to check.
    name : str
        The parameter's name, for the message.
    what : str
        What the value must be, for the message: ``"<name> must be <what>, got <value>"``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return int(value)


def check_real(
    value: object,
    name: str,
    *,
    positive: bool = False,
    nonneg: bool = False,
    finite: bool = True,
    what: str = "a real number",
) -> float:
    """Return ``value`` as a float after checking it is a real number (a bool is not).

    The package's number check (the parameter dataclasses and the variational functions
    call it), so that their messages read the same.

    Parameters
    ----------
    value : object
        The value to check. NaN is always refused.
    name : str
        The parameter's name, for the message.
    positive, nonneg : bool
        Also require ``> 0`` or ``>= 0``.
    finite : bool
        Refuse infinities (False lets ``±inf`` pass, for limits such as a wall time).
    what : str
        What the value must be, for the message of a value that is not a number.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    out = float(value)
    if math.isnan(out):
        raise ValueError(f"{name} is NaN")
    if finite and math.isinf(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if positive and out <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if nonneg and out < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return out


def _check_count(name: str, value: object) -> int:
    count = check_integer(value, name, "an integer number of nodes")
    if count < MIN_NODES:
        raise ValueError(f"{name} must be at least {MIN_NODES} nodes, got {value}")
    return count


def check_spacing(dx: object, name: str = "dx") -> float:
    """Return ``dx`` as a float after checking it is a finite positive number [m]."""
    value = check_real(dx, name, finite=False, what="a positive number of metres")
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be finite and > 0 m, got {dx!r}")
    return value


@dataclass(frozen=True)
class RasterGrid:
    """An ``ny`` x ``nx`` raster of square cells of side ``dx`` [m] whose edge nodes are outlets.

    Parameters
    ----------
    ny, nx : int
        Number of nodes along y (rows) and x (columns); at least 3 each.
    dx : float
        Node spacing [m].
    """

    ny: int
    nx: int
    dx: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "ny", _check_count("ny", self.ny))
        object.__setattr__(self, "nx", _check_count("nx", self.nx))
        object.__setattr__(self, "dx", check_spacing(self.dx))

    @classmethod
    def like(cls, array: NDArray, dx: float) -> RasterGrid:
        """The grid matching a 2-D array of node values with spacing ``dx`` [m]."""
        if np.ndim(array) != 2:
            raise ValueError(f"elevation must be a 2-D array, got {np.ndim(array)} dimension(s)")
        ny, nx = np.shape(array)
        return cls(ny=ny, nx=nx, dx=dx)

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return (self.ny, self.nx)

    @property
    def size(self) -> int:
        """Number of nodes."""
        return self.ny * self.nx

    @property
    def length_x(self) -> float:
        """Distance between the west and east outlet edges [m]."""
        return (self.nx - 1) * self.dx

    @property
    def length_y(self) -> float:
        """Distance between the south and north outlet edges [m]."""
        return (self.ny - 1) * self.dx

    @property
    def domain_area(self) -> float:
        """Area enclosed by the outlet edges, ``length_x * length_y`` [m^2]."""
        return self.length_x * self.length_y

    @cached_property
    def x(self) -> NDArray[np.float64]:
        """Node x coordinates [m], shape ``(nx,)``."""
        return np.arange(self.nx, dtype=np.float64) * self.dx

    @cached_property
    def y(self) -> NDArray[np.float64]:
        """Node y coordinates [m], shape ``(ny,)``."""
        return np.arange(self.ny, dtype=np.float64) * self.dx

    @cached_property
    def is_outlet(self) -> NDArray[np.bool_]:
        """True on edge nodes (outlets, ``h = 0``), shape ``(ny, nx)``."""
        mask = np.zeros(self.shape, dtype=bool)
        mask[0, :] = mask[-1, :] = mask[:, 0] = mask[:, -1] = True
        mask.flags.writeable = False
        return mask

    @cached_property
    def cell_area(self) -> NDArray[np.float64]:
        """Cell area of each node [m^2]: ``dx^2`` inside, 0 on the outlet edges."""
        area = np.full(self.shape, self.dx**2)
        area[self.is_outlet] = 0.0
        area.flags.writeable = False
        return area


def same_extent(source: RasterGrid, target: RasterGrid, rel_tol: float = 1e-9) -> bool:
    """True if both grids span the same domain (``length_x`` and ``length_y``, to ``rel_tol``)."""
    return math.isclose(source.length_x, target.length_x, rel_tol=rel_tol) and math.isclose(
        source.length_y, target.length_y, rel_tol=rel_tol
    )


def interpolate_bilinear(
    values: NDArray, source: RasterGrid, target: RasterGrid
) -> NDArray[np.float64]:
    """Node values on ``source`` interpolated bilinearly to the nodes of ``target`` [same units].

    Both grids must span the same domain (their outlet edges coincide), as in grid sequencing,
    where a steady state on a coarse grid starts the solve on a finer one. Each target node
    takes the tensor-product linear interpolant of the four source nodes of the cell holding
    it, so values at coinciding nodes are copied exactly, planes are reproduced to round-off,
    and the edges (0 on an LEM surface) stay 0. Coarsening works the same way (it samples,
    it does not average).

    Parameters
    ----------
    values : array_like, shape ``source.shape``
    source, target : RasterGrid

    Returns
    -------
    ndarray, shape ``target.shape``
    """
    values = np.asarray(values, dtype=np.float64)
    if values.shape != source.shape:
        raise ValueError(f"values have shape {values.shape}, the source grid is {source.shape}")
    if not same_extent(source, target):
        raise ValueError(
            f"the grids span different domains: {source.length_x:g} m x {source.length_y:g} m "
            f"and {target.length_x:g} m x {target.length_y:g} m"
        )

    def weights(n_source: int, n_target: int) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        # target node i sits i (n_source - 1) / (n_target - 1) source cells from the edge:
        # integer arithmetic, so that coinciding nodes get weight exactly 0
        steps = np.arange(n_target, dtype=np.int64) * (n_source - 1)
        left, rest = np.divmod(steps, n_target - 1)
        last = left == n_source - 1  # the far edge: the last cell, weight 1
        left[last], rest[last] = n_source - 2, n_target - 1
        return left, rest / (n_target - 1)

    row, wy = weights(source.ny, target.ny)
    col, wx = weights(source.nx, target.nx)
    # along x on the two source rows of every target row, then along y
    lower = values[row][:, col] * (1.0 - wx) + values[row][:, col + 1] * wx
    upper = values[row + 1][:, col] * (1.0 - wx) + values[row + 1][:, col + 1] * wx
    return lower * (1.0 - wy)[:, None] + upper * wy[:, None]
