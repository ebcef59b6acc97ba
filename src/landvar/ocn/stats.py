"""Statistics of drainage networks: exceedance exponent, path lengths, network checks.

The exceedance fit is shared with the OCN/LEM comparison (issue 5), so its procedure is fixed
here once and applied unchanged to every run:

1. the sample is the drainage area of every **interior** node (outlets hold basin totals, not
   network points), as node counts ``A`` or as specific area ``a = A dx`` [m];
2. the empirical exceedance ``P(x) = #{values >= x} / n``;
3. the fit range is ``[2 dx, (min(nx, ny) - 2) dx]`` (:func:`default_fit_range`): from just
   above the single-node sources (``A = 1``, the lattice cut-off) to the interior side length,
   below the finite-size cut-off (the largest basins hold a fair fraction of all nodes, far
   more than one side length, so the power-law range is not yet bent there);
4. ``P`` is evaluated at 20 log-spaced points spanning the range; if every value is an integer
   multiple of the unit (node counts), the points are rounded up to the next such multiple,
   where the empirical step function is exact;
5. ordinary least squares of ``log10 P`` on ``log10 x``; ``beta = -slope``.

The range depends only on the lattice size, never on the data, and nothing is tuned towards the
0.43 of the literature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar.ocn import _kernels

#: Number of log-spaced evaluation points of the exceedance fit.
FIT_POINTS = 20


@dataclass(frozen=True)
class ExceedanceFit:
    """Result of :func:`fit_exceedance_exponent`.

    Attributes
    ----------
    beta : float
        Exponent of ``P(X >= x) ~ x**-beta``.
    x_min, x_max : float
        Fit range (units of the sample).
    n_points : int
        Distinct evaluation points used.
    intercept : float
        ``log10 P`` at ``x = 1`` of the fitted line.
    r_squared : float
        Coefficient of determination of the log-log fit.
    """

    beta: float
    x_min: float
    x_max: float
    n_points: int
    intercept: float
    r_squared: float


def default_fit_range(nx: int, ny: int, dx: float = 1.0) -> tuple[float, float]:
    """Fit range ``(2 dx, (min(nx, ny) - 2) dx)`` of the exceedance exponent (module doc)."""
    side = min(int(nx), int(ny)) - 2
    if side <= 2:
        raise ValueError(f"lattice {nx} x {ny} is too small for an exceedance fit")
    return 2.0 * dx, side * dx


def exceedance(values: ArrayLike, x: ArrayLike) -> NDArray[np.float64]:
    """Empirical ``P(values >= x)`` at each ``x``."""
    v = np.sort(np.asarray(values, dtype=np.float64).ravel())
    xs = np.asarray(x, dtype=np.float64)
    return (v.size - np.searchsorted(v, xs, side="left")) / v.size


def fit_exceedance_exponent(
    values: ArrayLike, x_min: float, x_max: float, unit: float = 1.0
) -> ExceedanceFit:
    """Fit ``P(X >= x) ~ x**-beta`` by the fixed procedure of the module docstring.

    Parameters
    ----------
    values : array_like
        Positive sample (e.g. interior-node areas in nodes, or ``a`` in m).
    x_min, x_max : float
        Fit range, normally :func:`default_fit_range`.
    unit : float
        Quantum of discrete samples (1 node, or ``dx`` for ``a = A dx``) used to snap the
        evaluation points when every value is a multiple of it.

    Raises
    ------
    ValueError
        If the sample is empty or non-positive, the range is not ``0 < x_min < x_max``, or
        fewer than 3 distinct points with ``P > 0`` remain.
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ValueError("values must be a non-empty array of finite positive numbers")
    if not (0 < x_min < x_max) or not np.isfinite(x_max):
        raise ValueError(f"fit range must satisfy 0 < x_min < x_max, got ({x_min}, {x_max})")
    if not unit > 0:
        raise ValueError(f"unit must be > 0, got {unit}")
    x = np.geomspace(x_min, x_max, FIT_POINTS)
    q = v / unit
    if np.all(q == np.round(q)):
        # snap to the support of the discrete sample (tiny slack: geomspace end rounding)
        x = np.unique(np.ceil(x / unit - 1e-9)) * unit
    p = exceedance(v, x)
    keep = p > 0
    x, p = x[keep], p[keep]
    if x.size < 3:
        raise ValueError(f"only {x.size} usable points in the fit range ({x_min}, {x_max})")
    lx, lp = np.log10(x), np.log10(p)
    slope, intercept = np.polyfit(lx, lp, 1)
    resid = lp - (slope * lx + intercept)
    ss_tot = float(np.sum((lp - lp.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss_tot if ss_tot > 0 else 1.0
    return ExceedanceFit(
        beta=float(-slope),
        x_min=float(x_min),
        x_max=float(x_max),
        n_points=int(x.size),
        intercept=float(intercept),
        r_squared=r2,
    )


# --------------------------------------------------------------------------- network geometry


def interior_mask(nx: int, ny: int) -> NDArray[np.bool_]:
    """Flat boolean mask of the interior (non-perimeter) nodes."""
    m = np.zeros((ny, nx), dtype=bool)
    m[1:-1, 1:-1] = True
    return m.ravel()


def distance_to_boundary(nx: int, ny: int) -> NDArray[np.int64]:
    """Fewest D8 steps from each node to the perimeter: ``min(row, col, ny-1-row, nx-1-col)``."""
    rows = np.arange(ny)[:, None]
    cols = np.arange(nx)[None, :]
    d = np.minimum(np.minimum(rows, ny - 1 - rows), np.minimum(cols, nx - 1 - cols))
    return d.astype(np.int64).ravel()


def path_lengths(receivers: ArrayLike) -> NDArray[np.int64]:
    """Links from each node down to its outlet (0 at outlets, -1 on or above a cycle)."""
    return _kernels.path_lengths(np.ascontiguousarray(receivers, dtype=np.int64))


def path_length_ratio(receivers: ArrayLike, nx: int, ny: int) -> float:
    """Mean path length over mean distance to the perimeter, interior nodes (>= 1; 1 = shortest).

    Both in D8 steps, so a network of shortest paths has exactly 1.
    """
    inner = interior_mask(nx, ny)
    length = path_lengths(receivers)[inner]
    if np.any(length < 0):
        raise ValueError("receivers contain a cycle")
    return float(length.mean() / distance_to_boundary(nx, ny)[inner].mean())


def areas(receivers: ArrayLike) -> NDArray[np.int64]:
    """Drainage area of every node in node counts (own node included)."""
    area, done = _kernels.accumulate_nodes(np.ascontiguousarray(receivers, dtype=np.int64))
    if done != area.size:
        raise ValueError("receivers contain a cycle")
    return area


def network_defects(receivers: ArrayLike, nx: int, ny: int) -> dict[str, int]:
    """Counts of violations of the OCN invariants (all zero for a valid network).

    Keys: ``outlet_with_receiver``, ``interior_without_receiver``, ``not_neighbour`` (receiver
    not one of the 8 neighbours), ``not_draining`` (nodes on or above a cycle) and
    ``crossings`` (2 x 2 blocks with both diagonals linked).
    """
    rec = np.ascontiguousarray(receivers, dtype=np.int64)
    if rec.shape != (nx * ny,):
        raise ValueError(f"receivers must have shape ({nx * ny},), got {rec.shape}")
    inner = interior_mask(nx, ny)
    idx = np.arange(nx * ny)
    has = rec >= 0
    row, col = idx // nx, idx % nx
    rrow, rcol = np.where(has, rec // nx, row), np.where(has, rec % nx, col)
    near = (np.abs(rrow - row) <= 1) & (np.abs(rcol - col) <= 1) & (rec != idx)
    bad_range = has & ((rec >= nx * ny) | ~near)
    safe = np.where(bad_range, -1, rec)
    return {
        "outlet_with_receiver": int(np.sum(has & ~inner)),
        "interior_without_receiver": int(np.sum(~has & inner)),
        "not_neighbour": int(np.sum(bad_range)),
        "not_draining": int(np.sum(_kernels.path_lengths(safe) < 0)),
        "crossings": int(_kernels.count_crossings(safe, nx, ny)),
    }
