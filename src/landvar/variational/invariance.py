"""m = 1: is the mean elevation of a D = 0 steady state independent of its network?

Continuum (paper §4.3): ``∫h = (U/K) ∫a^0 = (U/K) A_s``, so ``K mean(h)/U = 1`` for every
network. On the D∞ grid the exact statement is ``Σ_int h = (U/K) Σ_int F`` (notes §5), i.e.
``K mean_int(h)/U = mean_int(F)`` with the link factor F ∈ [1, √2] of each node's facet, which
does depend on the network. This module computes both statistics over several steady states.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from landvar.grid import check_real, check_spacing
from landvar.variational.identities import link_factor, route
from landvar.variational.lattice import as_field, interior


def invariance_statistics(
    mean_trapezoid: ArrayLike, mean_interior: ArrayLike, mean_F: ArrayLike, U: float, K: float
) -> dict[str, object]:
    """Statistics of per-state means (see :func:`mean_elevation_statistics`) for given U and K.

    Parameters
    ----------
    mean_trapezoid, mean_interior : array_like
        Σh/((nx−1)(ny−1)) and Σh/N_int of each state [m].
    mean_F : array_like
        Mean link factor of the interior nodes of each state.
    U, K : float
        Uplift [m/yr] and erodibility [1/yr].
    """
    U = check_real(U, "U", positive=True)
    K = check_real(K, "K", positive=True)
    trap = np.atleast_1d(np.asarray(mean_trapezoid, dtype=float))
    inner = np.atleast_1d(np.asarray(mean_interior, dtype=float))
    f = np.atleast_1d(np.asarray(mean_F, dtype=float))
    if not (trap.size == inner.size == f.size) or trap.size < 1:
        raise ValueError("mean_trapezoid, mean_interior and mean_F need one value per state")
    out: dict[str, object] = {
        "n_states": int(trap.size),
        "mean_trapezoid": trap,
        "mean_interior": inner,
        "mean_F": f,
        "ratio_trapezoid": K * trap / U,
        "ratio_interior": K * inner / U,
        "ratio_grid": K * inner / (U * f),
    }
    for key in ("ratio_trapezoid", "ratio_interior", "ratio_grid", "mean_F"):
        v = out[key]
        out[f"{key}_mean"] = float(np.mean(v))
        out[f"{key}_std"] = float(np.std(v))
        out[f"{key}_spread"] = float((np.max(v) - np.min(v)) / np.mean(v))
    return out


def mean_elevation_statistics(
    elevations: Sequence[ArrayLike], dx: float, U: float, K: float
) -> dict[str, object]:
    """Mean-elevation statistics of several steady states (e.g. seeds → different networks).

    Parameters
    ----------
    elevations : sequence of 2-D arrays
        Steady states [m] on grids of the same spacing (0 on the edges).
    dx, U, K : float
        Spacing [m], uplift [m/yr], erodibility [1/yr for m = 1].

    Returns
    -------
    dict
        Per state (arrays): ``mean_trapezoid`` = Σh/((nx−1)(ny−1)) [m] (continuum mean),
        ``mean_interior`` = Σh/N_int [m], ``mean_F`` (interior), ``ratio_trapezoid`` =
        K mean_trapezoid / U, ``ratio_interior`` = K mean_interior / U, ``ratio_grid`` =
        K mean_interior / (U mean_F) (exactly 1 at an exact discrete steady state). Across
        states: ``*_mean``, ``*_std`` (ddof 0) and ``*_spread`` = (max − min)/mean for
        ``ratio_trapezoid``, ``ratio_interior``, ``ratio_grid`` and ``mean_F``; ``n_states``.
    """
    dx = check_spacing(dx)
    if len(elevations) < 1:
        raise ValueError("elevations must contain at least one steady state")
    trap, inner, meanf = [], [], []
    for k, e in enumerate(elevations):
        h = as_field(e, f"elevations[{k}]")
        if h.ndim != 2:
            raise ValueError(f"elevations[{k}] must be 2-D")
        _, routing, _ = route(h, dx)
        F = link_factor(routing.angle).reshape(h.shape)
        trap.append(float(np.sum(h) / ((h.shape[0] - 1) * (h.shape[1] - 1))))
        inner.append(float(np.mean(interior(h))))
        meanf.append(float(np.mean(interior(F))))
    return invariance_statistics(trap, inner, meanf, U, K)
