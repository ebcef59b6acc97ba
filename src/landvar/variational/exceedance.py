"""Exceedance probability ``P(a ≥ x)`` and its power-law exponent, with one fixed fit rule.

Fit rule (automatic, identical for every run, never tuned to a target value):

1. The sample is the positive values given (the caller passes interior nodes: every one has
   at least its own cell, so ``x_min`` is one cell).
2. The fit range is ``[10 x_min, x_max / 10]``: the first decade is left out because there the
   lattice dominates (P jumps at whole numbers of cells and D∞ splits flow over neighbours),
   the last decade below the largest area because the finite domain cuts the distribution
   off there (the largest basins are bounded by the domain). At least half a decade must
   remain, else the fit is refused.
3. ``P`` is read at log-spaced abscissae, 10 per decade, each moved to the smallest sample value
   ≥ it (so both coordinates are exact points of the empirical curve and duplicates are
   dropped); ``log10 P = c − β log10 x`` is fitted by ordinary least squares.

The slope's standard error from the regression is reported but the points of an empirical
exceedance curve are not independent, so the spread over seeds is the honest uncertainty.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Decades left out at each end of the range (see the module docstring).
LOWER_DECADES = 1.0
UPPER_DECADES = 1.0
POINTS_PER_DECADE = 10
MIN_RANGE_DECADES = 0.5


def _sample(values: ArrayLike) -> NDArray[np.float64]:
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError("values must be a non-empty finite array")
    v = v[v > 0.0]
    if v.size == 0:
        raise ValueError("values must contain positive entries")
    return np.sort(v)


def exceedance(values: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Distinct positive values x and ``P(a ≥ x)`` (empirical, ties counted once).

    Returns ``(x, P)`` with x ascending and ``P[0] = 1``.
    """
    v = _sample(values)
    x, first = np.unique(v, return_index=True)
    return x, (v.size - first) / v.size


@dataclass(frozen=True)
class ExceedanceFit:
    """Power-law fit ``P(a ≥ x) ≈ C x^(−β)`` over ``[x_lo, x_hi]``."""

    beta: float
    intercept: float  # log10 C
    stderr: float
    x_lo: float
    x_hi: float
    n_points: int
    r2: float


def fit_exceedance_exponent(values: ArrayLike) -> ExceedanceFit:
    """Fit β by the fixed rule of the module docstring.

    Parameters
    ----------
    values : array_like
        Areas (any unit: the rule is scale-free), e.g. a of interior nodes [m] or OCN node counts.

    Raises
    ------
    ValueError
        If fewer than ``MIN_RANGE_DECADES`` remain between the cuts, or fewer than 3 points.
    """
    v = _sample(values)
    x_lo = v[0] * 10.0**LOWER_DECADES
    x_hi = v[-1] / 10.0**UPPER_DECADES
    if x_hi <= x_lo or np.log10(x_hi / x_lo) < MIN_RANGE_DECADES:
        raise ValueError(
            f"the sample spans {np.log10(v[-1] / v[0]):.2f} decades; the fit needs "
            f"{LOWER_DECADES + UPPER_DECADES + MIN_RANGE_DECADES:.1f}"
        )
    n = int(np.floor(np.log10(x_hi / x_lo) * POINTS_PER_DECADE + 1e-9)) + 1
    targets = x_lo * 10.0 ** (np.arange(n) / POINTS_PER_DECADE)
    idx = np.unique(np.searchsorted(v, targets, side="left"))
    idx = idx[idx < v.size]
    xs = v[idx]
    keep = xs <= x_hi
    idx, xs = idx[keep], xs[keep]
    # P(a >= v[k]) with ties: index of the first occurrence of the value
    first = np.searchsorted(v, xs, side="left")
    ps = (v.size - first) / v.size
    if xs.size < 3:
        raise ValueError("fewer than 3 distinct points in the fit range")
    lx, lp = np.log10(xs), np.log10(ps)
    A = np.vstack([np.ones_like(lx), lx]).T
    coef, res, _, _ = np.linalg.lstsq(A, lp, rcond=None)
    pred = A @ coef
    ss_res = float(np.sum((lp - pred) ** 2))
    ss_tot = float(np.sum((lp - lp.mean()) ** 2))
    dof = max(xs.size - 2, 1)
    stderr = float(np.sqrt(ss_res / dof / np.sum((lx - lx.mean()) ** 2)))
    return ExceedanceFit(
        beta=float(-coef[1]),
        intercept=float(coef[0]),
        stderr=stderr,
        x_lo=float(x_lo),
        x_hi=float(x_hi),
        n_points=int(xs.size),
        r2=1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan"),
    )
