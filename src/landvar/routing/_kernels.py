"""numba kernels for D-infinity routing (Tarboton 1997). Plain arrays in, plain arrays out.

Node ``i = row * nx + col``; "north" is ``row + 1``. Facet ``k`` (0..7, counter-clockwise from
east) is spanned by a cardinal neighbour ``e1`` and a diagonal neighbour ``e2``:

====  ========  ========  ==========================
k     cardinal  diagonal  flow direction (from +x)
====  ========  ========  ==========================
0     E         NE        r
1     N         NE        pi/2 - r
2     N         NW        pi/2 + r
3     W         NW        pi - r
4     W         SW        pi + r
5     S         SW        3 pi/2 - r
6     S         SE        3 pi/2 + r
7     E         SE        2 pi - r
====  ========  ========  ==========================

The eight neighbours are numbered by direction ``d`` (0 E, 1 NE, 2 N, 3 NW, 4 W, 5 SW, 6 S, 7 SE);
receivers of a node are always listed in increasing ``d``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

QUARTER_PI = np.pi / 4.0

# direction d -> (drow, dcol)
DIR_DROW = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
DIR_DCOL = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
# facet k -> direction of its cardinal and diagonal neighbour
FACET_CARDINAL = np.array([0, 2, 2, 4, 4, 6, 6, 0], dtype=np.int64)
FACET_DIAGONAL = np.array([1, 1, 3, 3, 5, 5, 7, 7], dtype=np.int64)


@njit(cache=True, inline="always")
def _facet_sq(e0: float, e1: float, e2: float) -> tuple[float, int]:
    """Squared facet slope times dx^2 and clipping case of the facet (e0, e1, e2).

    With drops d1 = e0 - e1 and d2 = e1 - e2: case 0 is r < 0 clipped to 0 (cardinal only,
    slope d1), case 1 is 0 <= r <= pi/4 (slope hypot(d1, d2)), case 2 is r > pi/4 clipped to
    pi/4 (diagonal only, slope (e0 - e2)/sqrt(2)). The diagonal drop is computed as e0 - e2,
    not d1 + d2, whose rounding can hide a one-ulp drop (e.g. on pit-filled flats). A
    non-positive slope returns -1.
    """
    d1 = e0 - e1
    d2 = e1 - e2
    if d2 < 0.0:
        if d1 > 0.0:
            return d1 * d1, 0
        return -1.0, 0
    if d2 > d1:
        t = e0 - e2
        if t > 0.0:
            return 0.5 * t * t, 2
        return -1.0, 2
    if d1 > 0.0:
        return d1 * d1 + d2 * d2, 1
    return -1.0, 1


@njit(cache=True, parallel=True)
def dinf_facets(z, ny, nx, dx, split_ties, width, receivers, proportions, slope, angle, facet):
    """Steepest D-infinity facet of every interior node, written into the output arrays.

    With ``split_ties``, exact ties between facets (symmetric surfaces) split the flow equally
    between the tied facets, so the result commutes with the symmetries of the square; without,
    the first steepest facet wins (at most two receivers).

    Parameters
    ----------
    z : float64[ny*nx]
        Elevation [m] (flat).
    width : int
        Number of receiver columns in ``receivers``/``proportions``.
    receivers, proportions : int64[N, width], float64[N, width]
        Receiver indices and flow fractions; must arrive filled with -1 and 0 (edge nodes and
        pits are not written).
    slope, angle : float64[N]
        Steepest facet slope [1] and its facet angle r [rad]; must arrive filled with 0.
    facet : int8[N]
        Index of the steepest facet (first of tied ones); must arrive filled with -1.

    Returns
    -------
    (int, int)
        Number of interior nodes without any downslope facet (pits and flats), and the largest
        number of receivers any node needs (if larger than ``width`` the call must be repeated
        with a wider output).
    """
    off = np.empty(8, dtype=np.int64)
    for d in range(8):
        off[d] = DIR_DROW[d] * nx + DIR_DCOL[d]
    pits_row = np.zeros(ny, dtype=np.int64)
    need_row = np.zeros(ny, dtype=np.int64)
    for row in prange(1, ny - 1):
        tied = np.empty(8, dtype=np.int64)
        weight = np.empty(8, dtype=np.float64)
        for col in range(1, nx - 1):
            i = row * nx + col
            e0 = z[i]
            best = 0.0
            ntie = 0
            for k in range(8):
                e1 = z[i + off[FACET_CARDINAL[k]]]
                e2 = z[i + off[FACET_DIAGONAL[k]]]
                sq, _ = _facet_sq(e0, e1, e2)
                if sq > best:
                    best = sq
                    tied[0] = k
                    ntie = 1
                elif split_ties and sq == best and ntie > 0:
                    tied[ntie] = k
                    ntie += 1
            if ntie == 0:
                pits_row[row] += 1
                continue
            for d in range(8):
                weight[d] = 0.0
            share = 1.0 / ntie
            for t in range(ntie):
                k = tied[t]
                e1 = z[i + off[FACET_CARDINAL[k]]]
                e2 = z[i + off[FACET_DIAGONAL[k]]]
                d1 = e0 - e1
                d2 = e1 - e2
                _, case = _facet_sq(e0, e1, e2)
                if case == 0:
                    r = 0.0
                elif case == 2:
                    r = QUARTER_PI
                else:
                    r = np.arctan2(d2, d1)
                    if r > QUARTER_PI:  # guard against rounding just above pi/4
                        r = QUARTER_PI
                frac = r / QUARTER_PI
                weight[FACET_CARDINAL[k]] += share * (1.0 - frac)
                weight[FACET_DIAGONAL[k]] += share * frac
                if t == 0:
                    facet[i] = k
                    angle[i] = r
            slope[i] = np.sqrt(best) / dx
            count = 0
            for d in range(8):
                if weight[d] > 0.0:
                    if count < width:
                        receivers[i, count] = i + off[d]
                        proportions[i, count] = weight[d]
                    count += 1
            if count > need_row[row]:
                need_row[row] = count
    return pits_row.sum(), need_row.max()


@njit(cache=True)
def topological_order(receivers):
    """Order of nodes with every donor before its receivers (Kahn's algorithm, O(N)).

    Returns the order, or an array shorter than N if the receiver graph has a cycle.
    """
    n, width = receivers.shape
    indeg = np.zeros(n, dtype=np.int64)
    for i in range(n):
        for k in range(width):
            j = receivers[i, k]
            if j < 0:
                break
            indeg[j] += 1
    order = np.empty(n, dtype=np.int64)
    tail = 0
    for i in range(n):
        if indeg[i] == 0:
            order[tail] = i
            tail += 1
    head = 0
    while head < tail:
        i = order[head]
        head += 1
        for k in range(width):
            j = receivers[i, k]
            if j < 0:
                break
            indeg[j] -= 1
            if indeg[j] == 0:
                order[tail] = j
                tail += 1
    return order[:tail]


@njit(cache=True)
def accumulate_kernel(order, receivers, proportions, source):
    """``A_i = source_i + sum_j P_ji A_j`` with nodes visited in ``order``."""
    out = source.copy()
    width = receivers.shape[1]
    for i in order:
        ai = out[i]
        if ai == 0.0:
            continue
        for k in range(width):
            j = receivers[i, k]
            if j < 0:
                break
            out[j] += proportions[i, k] * ai
    return out


@njit(cache=True)
def _heap_push(hz, hs, hi, size, z, seq, i):
    # binary min-heap on (z, seq); seq breaks ties deterministically (first in, first out)
    pos = size
    while pos > 0:
        parent = (pos - 1) >> 1
        if hz[parent] < z or (hz[parent] == z and hs[parent] < seq):
            break
        hz[pos] = hz[parent]
        hs[pos] = hs[parent]
        hi[pos] = hi[parent]
        pos = parent
    hz[pos] = z
    hs[pos] = seq
    hi[pos] = i
    return size + 1


@njit(cache=True)
def _heap_pop(hz, hs, hi, size):
    top = hi[0]
    size -= 1
    lz = hz[size]
    ls = hs[size]
    li = hi[size]
    pos = 0
    while True:
        child = 2 * pos + 1
        if child >= size:
            break
        if child + 1 < size and (
            hz[child + 1] < hz[child] or (hz[child + 1] == hz[child] and hs[child + 1] < hs[child])
        ):
            child += 1
        if lz < hz[child] or (lz == hz[child] and ls < hs[child]):
            break
        hz[pos] = hz[child]
        hs[pos] = hs[child]
        hi[pos] = hi[child]
        pos = child
    hz[pos] = lz
    hs[pos] = ls
    hi[pos] = li
    return top, size


@njit(cache=True)
def priority_flood_epsilon(z, ny, nx):
    """Priority-Flood + epsilon (Barnes et al. 2014) from the edge nodes, 8-connected.

    Returns a copy of ``z`` in which every interior node has a strictly lower 8-neighbour on a
    path to an edge: depressions are raised to their spill level and given the smallest
    possible gradient (``nextafter`` steps) towards the spill point. Also returns the number of
    raised nodes.
    """
    n = ny * nx
    out = z.copy()
    done = np.zeros(n, dtype=np.bool_)
    hz = np.empty(n, dtype=np.float64)
    hs = np.empty(n, dtype=np.int64)
    hi = np.empty(n, dtype=np.int64)
    size = 0
    seq = 0
    for i in range(n):
        row = i // nx
        col = i - row * nx
        if row == 0 or row == ny - 1 or col == 0 or col == nx - 1:
            done[i] = True
            size = _heap_push(hz, hs, hi, size, out[i], seq, i)
            seq += 1
    raised = 0
    while size > 0:
        c, size = _heap_pop(hz, hs, hi, size)
        rc = c // nx
        cc = c - rc * nx
        floor = np.nextafter(out[c], np.inf)
        for d in range(8):
            r = rc + DIR_DROW[d]
            q = cc + DIR_DCOL[d]
            if r < 0 or r >= ny or q < 0 or q >= nx:
                continue
            j = r * nx + q
            if done[j]:
                continue
            done[j] = True
            if out[j] < floor:
                out[j] = floor
                raised += 1
            size = _heap_push(hz, hs, hi, size, out[j], seq, j)
            seq += 1
    return out, raised
