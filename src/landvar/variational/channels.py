"""Channel networks of a steady state: Strahler orders, channel heads, bifurcation angles.

The paper (§2) says that just above the channelization threshold the surface carries "only first
order non-branched channels", that branching grows with CI, and that higher m gives "more
branched networks with wider channels and higher bifurcation angles". These measures make the
statement countable on a steady state's steepest-descent (D8) network
(:func:`landvar.variational.dual.d8_receivers`):

- **Channel nodes** are the nodes whose D8 specific catchment area ``a = A/dx`` exceeds a
  threshold ``a_c`` [m]. Along a D8 path A only grows, so the channel nodes of a network form
  a set closed downstream (every channel node drains into a channel node or an outlet). The
  pipeline's threshold is ``l/2``: on the unchannelled stripe a is the distance from the divide,
  at most l/2, so a surface without converging flow has no channel nodes at all.
- **Strahler order**: 1 at a channel head (a channel node without channel donors); below a
  confluence the largest donor order, plus one where two or more donors share it. Outlets are
  not channel nodes (they have no area of their own).
- **Bifurcation angle** of a confluence: the angle between its two largest channel donors'
  directions, each taken from the confluence to the node ``reach`` channel links up that
  donor's main stem (always following the largest channel donor); a stem shorter than ``reach``
  ends at its head. On a D8 lattice angles over one link are multiples of 45°; over five links
  they resolve ~10°.
- **Valley width** [m]: the area of the *valley zone* over the length of the channel network.
  The valley zone is the set of interior nodes where the surface is concave up, ``Δ₅h > 0``
  (5-point Laplacian): at a steady state of ``D Δh − K a^m |∇h| + U = 0`` exactly the nodes
  where channel erosion exceeds uplift and diffusion fills in, so valley sides count and
  convex hillslopes do not. The length sums each channel node's D8 link to its receiver (dx
  cardinal, √2 dx diagonal). The zone also holds the hollows above the channel heads, so the
  width is a mean over the whole network, not a cross-section.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from landvar import graph

#: links up each tributary over which a bifurcation angle is measured
ANGLE_REACH = 5

#: the pipeline's channel threshold as a fraction of the CI length l: the unchannelled stripe's
#: largest a is l/2, so a surface without converging flow has no channel nodes
CHANNEL_FRACTION = 0.5


@njit(cache=True)
def _donor_lists(receivers, channel):
    """CSR lists of each node's channel donors: (start[N + 1], donors)."""
    n = receivers.size
    count = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        r = receivers[i]
        if channel[i] and r >= 0:
            count[r + 1] += 1
    for i in range(n):
        count[i + 1] += count[i]
    fill = count[:-1].copy()
    donors = np.empty(count[n], dtype=np.int64)
    for i in range(n):
        r = receivers[i]
        if channel[i] and r >= 0:
            donors[fill[r]] = i
            fill[r] += 1
    return count, donors


@njit(cache=True)
def _strahler(receivers, channel):
    n = receivers.size
    order = np.zeros(n, dtype=np.int64)
    best = np.zeros(n, dtype=np.int64)  # largest order among a node's channel donors
    ties = np.zeros(n, dtype=np.int64)  # how many donors have it
    for i in graph.topological_order(receivers):
        if not channel[i]:
            continue
        if best[i] == 0:
            o = 1
        elif ties[i] >= 2:
            o = best[i] + 1
        else:
            o = best[i]
        order[i] = o
        r = receivers[i]
        if r >= 0 and channel[r]:
            if o > best[r]:
                best[r] = o
                ties[r] = 1
            elif o == best[r]:
                ties[r] += 1
    return order


@njit(cache=True)
def _main_stem_end(start, donors, area, node, reach):
    """The node ``reach`` channel links up from ``node`` along the largest channel donors."""
    for _ in range(reach):
        lo, hi = start[node], start[node + 1]
        if lo == hi:
            break
        up = donors[lo]
        for k in range(lo + 1, hi):
            if area[donors[k]] > area[up]:
                up = donors[k]
        node = up
    return node


@njit(cache=True)
def _angles(receivers, channel, area, nx, reach):
    start, donors = _donor_lists(receivers, channel)
    n = receivers.size
    out = np.empty(n, dtype=np.float64)
    m = 0
    for c in range(n):
        lo, hi = start[c], start[c + 1]
        if not channel[c] or hi - lo < 2:
            continue
        first, second = -1, -1  # the two largest channel donors
        for k in range(lo, hi):
            d = donors[k]
            if first < 0 or area[d] > area[first]:
                second = first
                first = d
            elif second < 0 or area[d] > area[second]:
                second = d
        e1 = _main_stem_end(start, donors, area, first, reach - 1)
        e2 = _main_stem_end(start, donors, area, second, reach - 1)
        x1, y1 = e1 % nx - c % nx, e1 // nx - c // nx
        x2, y2 = e2 % nx - c % nx, e2 // nx - c // nx
        cos = (x1 * x2 + y1 * y2) / np.sqrt((x1 * x1 + y1 * y1) * (x2 * x2 + y2 * y2))
        out[m] = np.degrees(np.arccos(min(1.0, max(-1.0, cos))))
        m += 1
    return out[:m]


def _network(receivers: ArrayLike) -> NDArray[np.int64]:
    rec = np.ascontiguousarray(receivers, dtype=np.int64).ravel()
    if rec.size and (rec.max() >= rec.size or rec.min() < -1):
        raise ValueError("receivers must be flat node indices or -1")
    if graph.topological_order(rec).size != rec.size:
        raise ValueError("receivers has a cycle")
    return rec


def channel_mask(receivers: ArrayLike, dx: float, threshold: float) -> NDArray[np.bool_]:
    """Channel nodes of a D8 network: D8 specific area ``a = A/dx > threshold`` [m].

    ``A`` counts every routed node's cell (dx²); outlets carry no area and are never channel
    nodes.
    """
    rec = _network(receivers)
    if not (dx > 0 and threshold > 0):
        raise ValueError(f"dx and threshold must be > 0, got {dx!r}, {threshold!r}")
    source = (rec >= 0).astype(np.float64)
    area = graph.accumulate_single(graph.topological_order(rec), rec, source) * dx**2
    return (area / dx > threshold) & (rec >= 0)


def strahler_orders(receivers: ArrayLike, channel: ArrayLike) -> NDArray[np.int64]:
    """Strahler order of every channel node (0 elsewhere); ``channel`` must be closed downstream.

    Raises ValueError if a channel node drains into a routed non-channel node.
    """
    rec = _network(receivers)
    ch = np.ascontiguousarray(channel, dtype=np.bool_).ravel()
    if ch.shape != rec.shape:
        raise ValueError(f"channel has {ch.size} nodes, receivers {rec.size}")
    down = rec[ch]
    if np.any((down >= 0) & ~ch[np.maximum(down, 0)] & (rec[np.maximum(down, 0)] >= 0)):
        raise ValueError("a channel node drains into a routed node that is not a channel node")
    return _strahler(rec, ch)


def bifurcation_angles(
    receivers: ArrayLike, channel: ArrayLike, nx: int, reach: int = ANGLE_REACH
) -> NDArray[np.float64]:
    """Bifurcation angle [degrees] of every confluence of the channel network (module docstring).

    Areas (node counts along the D8 network) choose the two tributaries and their main stems.
    """
    rec = _network(receivers)
    ch = np.ascontiguousarray(channel, dtype=np.bool_).ravel()
    if ch.shape != rec.shape:
        raise ValueError(f"channel has {ch.size} nodes, receivers {rec.size}")
    if isinstance(reach, bool) or not isinstance(reach, int) or reach < 1:
        raise ValueError(f"reach must be a positive integer, got {reach!r}")
    area, _ = graph.accumulate_nodes(rec)
    return _angles(rec, ch, area.astype(np.float64), int(nx), int(reach))


def channel_statistics(
    receivers: ArrayLike,
    shape: tuple[int, int],
    dx: float,
    threshold: float,
    reach: int = ANGLE_REACH,
) -> dict[str, float]:
    """Counts of one network's channels at ``threshold`` [m] (module docstring), bifurcation
    angles over ``reach`` links.

    Returns
    -------
    dict
        ``channel_threshold`` [m], ``channel_nodes``, ``channel_heads``, ``strahler_max``,
        ``confluences``, ``bifurcation_angle_mean`` and ``bifurcation_angle_median`` [degrees]
        (NaN without a confluence).
    """
    ny, nx = int(shape[0]), int(shape[1])
    if isinstance(reach, bool) or not isinstance(reach, int) or reach < 1:
        raise ValueError(f"reach must be a positive integer, got {reach!r}")
    if np.size(receivers) != ny * nx:
        raise ValueError(f"receivers has {np.size(receivers)} nodes, shape {shape} needs {ny * nx}")
    rec = _network(receivers)  # validated once; the kernels below take it as it is
    ch = channel_mask(rec, dx, threshold)
    orders = _strahler(rec, ch)  # the mask is closed downstream by construction
    has_donor = np.zeros(rec.size, dtype=bool)
    has_donor[rec[ch & (rec >= 0)]] = True
    area, _ = graph.accumulate_nodes(rec)
    angles = _angles(rec, ch, area.astype(np.float64), nx, reach)
    nan = float("nan")
    return {
        "channel_threshold": float(threshold),
        "channel_nodes": int(ch.sum()),
        "channel_heads": int(np.sum(ch & ~has_donor)),
        "strahler_max": int(orders.max()) if orders.size else 0,
        "confluences": int(angles.size),
        "bifurcation_angle_mean": float(angles.mean()) if angles.size else nan,
        "bifurcation_angle_median": float(np.median(angles)) if angles.size else nan,
    }


def valley_width(
    elevation: ArrayLike, receivers: ArrayLike, dx: float, threshold: float
) -> dict[str, float]:
    """Mean valley width [m] of a surface's channel network (module docstring).

    Parameters
    ----------
    elevation : array_like (ny, nx)
        The surface [m]; edge nodes are outlets and never in the valley zone.
    receivers : array_like
        Its D8 network (flat node indices, -1 at outlets), as for :func:`channel_mask`.
    dx : float
        Grid spacing [m].
    threshold : float
        Channel threshold on the D8 specific area ``a = A/dx`` [m].

    Returns
    -------
    dict
        ``valley_area`` [m²] (concave-up interior nodes × dx²), ``channel_length`` [m] and
        ``valley_width`` = their ratio [m] (NaN without channel nodes).
    """
    h = np.asarray(elevation, dtype=np.float64)
    if h.ndim != 2 or min(h.shape) < 3:
        raise ValueError(f"elevation must be 2-D with at least 3 x 3 nodes, got {h.shape}")
    rec = _network(receivers)
    if rec.size != h.size:
        raise ValueError(f"receivers has {rec.size} nodes, elevation {h.size}")
    nx = h.shape[1]
    lap = h[2:, 1:-1] + h[:-2, 1:-1] + h[1:-1, 2:] + h[1:-1, :-2] - 4.0 * h[1:-1, 1:-1]
    area = float(np.count_nonzero(lap > 0.0)) * dx * dx
    nodes = np.flatnonzero(channel_mask(rec, dx, threshold))
    down = rec[nodes]  # a channel node always has a receiver (outlets are not channel nodes)
    diagonal = (nodes % nx != down % nx) & (nodes // nx != down // nx)
    length = float(np.sum(np.where(diagonal, math.sqrt(2.0), 1.0))) * dx
    return {
        "valley_area": area,
        "channel_length": length,
        "valley_width": area / length if length > 0 else float("nan"),
    }
