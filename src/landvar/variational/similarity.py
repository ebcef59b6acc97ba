"""Two-sample comparison of area distributions (OCN ↔ LEM, paper §5, Fig. 5).

The paper's claim is that both give "a very similar power distribution for small a", distorted
by finite size at large a. The statistic chosen here is the **difference of the fitted
exceedance exponents** ``Δβ = β_LEM − β_OCN``, each fitted by the one rule of
:mod:`.exceedance`: it measures exactly the property claimed (the power law), it is immune to the
lattice's discreteness at one cell (integer node counts on D8 versus fractional D∞ areas),
which the fit range starts above, and it needs only scalars per run, so spreads over seeds are
cheap. A secondary statistic is the two-sample Kolmogorov–Smirnov distance of log a restricted
to the common fit range (the conditional distributions there); its p-value is not reported,
because areas along one network are strongly dependent and the KS null distribution does not
apply.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from landvar.exceedance import fit_exceedance_exponent


def ks_distance(sample1: ArrayLike, sample2: ArrayLike, x_lo: float, x_hi: float) -> float:
    """Two-sample KS distance of the conditional distributions of a on ``[x_lo, x_hi]``.


    ``sup_x |F1(x) − F2(x)|`` over the union of both samples' values in the range, F the
    empirical CDF of each sample restricted to the range. Scale-invariant, so equal for log a.
    """
    a = np.sort(np.asarray(sample1, dtype=float).ravel())
    b = np.sort(np.asarray(sample2, dtype=float).ravel())
    a = a[(a >= x_lo) & (a <= x_hi)]
    b = b[(b >= x_lo) & (b <= x_hi)]
    if a.size == 0 or b.size == 0:
        raise ValueError("a sample has no values in the common range")
    pts = np.concatenate([a, b])
    fa = np.searchsorted(a, pts, side="right") / a.size
    fb = np.searchsorted(b, pts, side="right") / b.size
    return float(np.max(np.abs(fa - fb)))


def compare_area_distributions(
    lem_areas: ArrayLike, ocn_areas: ArrayLike, x_min: float, x_max: float
) -> dict[str, float]:
    """Δβ and the KS distance of two area samples on one fit range (same units, e.g. cells).

    Parameters
    ----------
    lem_areas, ocn_areas : array_like
        Interior-node areas of the two runs.
    x_min, x_max : float
        The common fit range (:func:`landvar.variational.exceedance.default_fit_range`).

    Returns
    -------
    dict
        ``beta_lem``, ``beta_ocn``, ``delta_beta`` = β_LEM − β_OCN and ``ks_distance`` on
        ``[x_min, x_max]``.
    """
    f1 = fit_exceedance_exponent(lem_areas, x_min, x_max)
    f2 = fit_exceedance_exponent(ocn_areas, x_min, x_max)
    return {
        "beta_lem": f1.beta,
        "beta_ocn": f2.beta,
        "delta_beta": f1.beta - f2.beta,
        "ks_distance": ks_distance(lem_areas, ocn_areas, x_min, x_max),
    }
