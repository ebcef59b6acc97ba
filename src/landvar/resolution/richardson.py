"""Observed order of convergence and the Richardson estimate of the dx -> 0 limit.

Model: on grids fine enough to be in the asymptotic range, a statistic behaves like
``f(dx) = f0 + C dx^p``. From the three finest grids ``h1 > h2 > h3`` with values
``f1, f2, f3`` the differences ``e21 = f1 − f2 = C (h1^p − h2^p)`` and
``e32 = f2 − f3 = C (h2^p − h3^p)`` give

    e21 / e32 = g(p) = (h1^p − h2^p) / (h2^p − h3^p),

which is ``r^p`` for a constant refinement ratio ``r = h1/h2 = h2/h3`` and is solved for ``p``
numerically otherwise (``g`` is increasing in ``p``; Brent's method). Then
``C = e32 / (h2^p − h3^p)`` and ``f0 = f3 − C h3^p``.

The sequence is **not in the asymptotic range** (no limit is reported) when

- the two differences have opposite signs (the values oscillate), or one of them vanishes while
  the other does not (no power law through the three points);
- the observed ``p`` lies outside :data:`ORDER_RANGE` = [0.5, 3]. Above 3 the differences
  shrink faster than any error term of the pipeline's discretisation (at most second order:
  the 5-point Laplacian, trapezoid quadrature; D∞ areas are first order) can explain: the
  error terms cancel by coincidence, and extrapolating with that ``p`` would be trusting the
  cancellation. Below 0.5 the extrapolation multiplies the finest difference by
  ``1/(r^p − 1) ≥ 2.4`` (``r = 2``): the limit would be more extrapolation than data, and a
  sequence converging that slowly is not shown to converge by three grids.

Values unchanged on the three finest grids (both differences within round-off,
:data:`UNCHANGED_RTOL`) are converged: the limit is the finest value and ``p`` is undefined (NaN).
Grids coarser than the three finest do not enter the estimate.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

#: plausible observed orders (module docstring)
ORDER_RANGE = (0.5, 3.0)

#: both differences below this fraction of the largest |value|: the values are unchanged
UNCHANGED_RTOL = 1e-12

#: search interval of the observed order when it is outside the plausible range (reported)
_ORDER_SEARCH = (-20.0, 20.0)


@dataclass(frozen=True)
class Convergence:
    """The convergence of one statistic over a sequence of grids.

    Attributes
    ----------
    order : float
        Observed order p from the three finest grids (NaN when the values are unchanged or no
        power law fits them).
    limit : float
        Richardson estimate of the dx -> 0 limit, in the statistic's units; NaN unless
        ``asymptotic``.
    asymptotic : bool
        True when the three finest grids are in the asymptotic range (module docstring).
    reason : str
        Why not, in words (empty when asymptotic); ``"unchanged"`` for converged values.
    """

    order: float
    limit: float
    asymptotic: bool
    reason: str


def _g(p: float, h1: float, h2: float, h3: float) -> float:
    if p == 0.0:
        return math.log(h1 / h2) / math.log(h2 / h3)
    return (h1**p - h2**p) / (h2**p - h3**p)


def _order(ratio: float, h1: float, h2: float, h3: float) -> float:
    """The p with g(p) = ratio in the search interval, or NaN when it is not bracketed."""
    lo, hi = _ORDER_SEARCH
    f_lo, f_hi = _g(lo, h1, h2, h3) - ratio, _g(hi, h1, h2, h3) - ratio
    if not (f_lo < 0.0 < f_hi):
        return math.nan
    from scipy.optimize import brentq  # here, not at import: scipy.optimize costs ~1 s to load

    return float(brentq(lambda p: _g(p, h1, h2, h3) - ratio, lo, hi, xtol=1e-14, rtol=1e-14))


def _sequence(dx: Sequence[float], values: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    h = np.asarray(dx, dtype=float).ravel()
    f = np.asarray(values, dtype=float).ravel()
    if h.size != f.size:
        raise ValueError(f"{h.size} grid spacings but {f.size} values")
    if h.size < 3:
        raise ValueError(f"need values on at least 3 grids, got {h.size}")
    if not (np.all(np.isfinite(h)) and np.all(h > 0)):
        raise ValueError(f"grid spacings must be finite and > 0, got {h.tolist()}")
    if np.unique(h).size != h.size:
        raise ValueError(f"grid spacings must be distinct, got {h.tolist()}")
    order = np.argsort(h)[::-1]  # coarsest first
    return h[order], f[order]


def richardson(
    dx: Sequence[float], values: Sequence[float], order_range: tuple[float, float] = ORDER_RANGE
) -> Convergence:
    """Observed order and dx -> 0 limit of ``values`` on the grids ``dx`` (module docstring).

    Parameters
    ----------
    dx : sequence of float
        Grid spacings [m], at least three, distinct, in any order.
    values : sequence of float
        The statistic on each grid (same order as ``dx``); a NaN value gives a non-asymptotic
        result.
    order_range : (float, float)
        Plausible observed orders (default :data:`ORDER_RANGE`).

    Returns
    -------
    Convergence
    """
    h, f = _sequence(dx, values)
    (h1, h2, h3), (f1, f2, f3) = h[-3:], f[-3:]
    if not np.all(np.isfinite(f[-3:])):
        return Convergence(math.nan, math.nan, False, "a value on the three finest grids is NaN")
    e21, e32 = f1 - f2, f2 - f3
    scale = max(abs(f1), abs(f2), abs(f3))
    small = UNCHANGED_RTOL * scale
    if abs(e21) <= small and abs(e32) <= small:
        return Convergence(math.nan, float(f3), True, "unchanged")
    if abs(e21) <= small or abs(e32) <= small:
        return Convergence(
            math.nan, math.nan, False, "one difference vanishes and the other does not"
        )
    if (e21 > 0) != (e32 > 0):
        return Convergence(math.nan, math.nan, False, "the differences change sign")
    p = _order(e21 / e32, h1, h2, h3)
    lo, hi = order_range
    if not (lo <= p <= hi):  # also NaN
        text = "not found" if math.isnan(p) else f"{p:.3g}"
        return Convergence(p, math.nan, False, f"observed order {text} outside [{lo:g}, {hi:g}]")
    c = e32 / (h2**p - h3**p)
    return Convergence(p, float(f3 - c * h3**p), True, "")


def reference_error(
    dx: Sequence[float], values: Sequence[float], at: float, convergence: Convergence
) -> float:
    """Relative error ``|f(at) − f0| / |f0|`` of the grid of spacing ``at`` [m] against the
    limit ``f0`` of ``convergence``; NaN when there is no limit, infinite when ``f0 = 0`` and
    ``f(at) ≠ 0``.

    Raises
    ------
    ValueError
        If ``at`` is not one of ``dx`` (to 1e-9 relative).
    """
    h = np.asarray(dx, dtype=float).ravel()
    f = np.asarray(values, dtype=float).ravel()
    match = np.flatnonzero(np.isclose(h, at, rtol=1e-9, atol=0.0))
    if match.size != 1:
        raise ValueError(f"dx = {at:g} m is not one of the grids {h.tolist()}")
    if not convergence.asymptotic:
        return math.nan
    value, limit = float(f[match[0]]), convergence.limit
    if limit == 0.0:
        return 0.0 if value == 0.0 else math.inf
    return abs(value - limit) / abs(limit)


def analyse(
    dx: Sequence[float],
    values: Mapping[str, Sequence[float]],
    reference_dx: float,
    order_range: tuple[float, float] = ORDER_RANGE,
) -> dict[str, tuple[Convergence, float]]:
    """:func:`richardson` and :func:`reference_error` of every statistic of one case.

    Parameters
    ----------
    dx : sequence of float
        Grid spacings [m].
    values : mapping of str to sequence of float
        Statistic name -> its value on each grid (same order as ``dx``).
    reference_dx : float
        The grid whose error against the limit is reported [m] (one of ``dx``).

    Returns
    -------
    dict
        Statistic name -> (its Convergence, the reference grid's relative error).
    """
    out = {}
    for name, series in values.items():
        result = richardson(dx, series, order_range)
        out[name] = (result, reference_error(dx, series, reference_dx, result))
    return out
