"""Statistics of drainage networks: path lengths, network checks, and the exceedance fit.

The exceedance exponent is fitted by :func:`landvar.exceedance.fit_exceedance_exponent`, the
single fixed procedure shared with the LEM diagnostics (re-exported here for OCN users).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar import graph
from landvar.exceedance import (  # noqa: F401  (re-exported)
    FIT_POINTS,
    ExceedanceFit,
    default_fit_range,
    fit_exceedance_exponent,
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
    return graph.path_lengths(np.ascontiguousarray(receivers, dtype=np.int64))


def path_length_ratio(receivers: ArrayLike, nx: int, ny: int) -> float:
    """Mean path length over mean distance to the perimeter, interior nodes (>= 1; 1 = shortest).

    Both in D8 steps, so a network of shortest paths has exactly 1.
    """
    inner = interior_mask(nx, ny)
    length = path_lengths(receivers)[inner]
    if np.any(length < 0):
        raise ValueError("receivers contain a cycle")
    return float(length.mean() / distance_to_boundary(nx, ny)[inner].mean())


def sinuosity(receivers: ArrayLike, nx: int, ny: int) -> float:
    """Mean over interior nodes of path length / D8 distance to the node's own outlet (>= 1).

    Both in D8 steps (the distance is max(|drow|, |dcol|)), so 1 means every path is a
    shortest path to where it ends; spirals wind far above 1.
    """
    rec = np.ascontiguousarray(receivers, dtype=np.int64)
    inner = interior_mask(nx, ny)
    length = graph.path_lengths(rec)[inner]
    end = graph.outlets(rec)[inner]
    if np.any(length < 0) or np.any(end < 0):
        raise ValueError("receivers contain a cycle")
    node = np.flatnonzero(inner)
    reach = np.maximum(np.abs(node // nx - end // nx), np.abs(node % nx - end % nx))
    return float(np.mean(length / reach))


def areas(receivers: ArrayLike) -> NDArray[np.int64]:
    """Drainage area of every node in node counts (own node included)."""
    area, done = graph.accumulate_nodes(np.ascontiguousarray(receivers, dtype=np.int64))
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
        "not_draining": int(np.sum(graph.path_lengths(safe) < 0)),
        "crossings": int(graph.count_crossings(safe, ny, nx)),
    }
