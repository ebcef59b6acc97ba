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


SQRT_HALF = np.sqrt(0.5)


@njit(cache=True, inline="always")
def _facet_sq(e0: float, e1: float, e2: float) -> float:
    """Squared facet slope times dx^2 of the facet (e0, e1, e2); -1 if it does not descend.

    With drops d1 = e0 - e1 and d2 = e1 - e2 the facet angle r = atan2(d2, d1) lies in
    [0, pi/4] iff 0 <= d2 <= d1, and then the slope is hypot(d1, d2). Otherwise r is clipped
    and the slope is that of the facet edge nearest to the gradient: d1 (r < 0) or
    (e0 - e2)/sqrt(2) (r > pi/4); the larger of the two is always the right one where it is
    positive, which lets the selection compile to conditional moves instead of branches.
    The diagonal drop is computed as e0 - e2, not d1 + d2, whose rounding can hide a one-ulp
    drop (e.g. on pit-filled flats).
    """
    d1 = e0 - e1
    d2 = e1 - e2
    t = (e0 - e2) * SQRT_HALF
    m = d1 if d1 > t else t
    q_edge = m * m if m > 0.0 else -1.0
    inside = d2 >= 0.0 and d2 <= d1 and d1 > 0.0
    return d1 * d1 + d2 * d2 if inside else q_edge


@njit(cache=True, inline="always")
def _facet_angle(e0: float, e1: float, e2: float) -> float:
    """Facet angle r in [0, pi/4] of a descending facet (clipped as in _facet_sq)."""
    d1 = e0 - e1
    d2 = e1 - e2
    if d2 < 0.0:
        return 0.0
    if d2 > d1:
        return QUARTER_PI
    return min(np.arctan2(d2, d1), QUARTER_PI)  # min: guard against rounding above pi/4


@njit(cache=True, parallel=True)
def dinf_facets(z, ny, nx, dx, split_ties, width, receivers, proportions, slope, angle, facet):
    """Steepest D-infinity facet of every node, written into the output arrays.

    With ``split_ties``, exact ties between facets (symmetric surfaces) split the flow equally
    between the tied facets, so the result commutes with the symmetries of the square; without,
    the first steepest facet wins (at most two receivers). Edge nodes and nodes without a
    descending facet get no receivers, slope 0, angle 0 and facet -1.

    Parameters
    ----------
    z : float64[ny*nx]
        Elevation [m] (flat).
    width : int
        Number of receiver columns in ``receivers``/``proportions``.
    receivers, proportions : int64[N, width], float64[N, width]
        Receiver indices (-1 padding) and flow fractions (outputs).
    slope, angle : float64[N]
        Steepest facet slope [1] and its facet angle r [rad] (outputs).
    facet : int8[N]
        Index of the steepest facet (first of tied ones) (output).

    Returns
    -------
    (int, int)
        Number of interior nodes without any descending facet (pits and flats), and the largest
        number of receivers any node needs (if larger than ``width`` the call must be repeated
        with a wider output).
    """
    off = np.empty(8, dtype=np.int64)
    for d in range(8):
        off[d] = DIR_DROW[d] * nx + DIR_DCOL[d]
    pits_row = np.zeros(ny, dtype=np.int64)
    need_row = np.zeros(ny, dtype=np.int64)
    for row in prange(ny):
        nb = np.empty(8, dtype=np.float64)
        q = np.empty(8, dtype=np.float64)
        weight = np.empty(8, dtype=np.float64)
        for col in range(nx):
            i = row * nx + col
            for w in range(width):
                receivers[i, w] = -1
                proportions[i, w] = 0.0
            slope[i] = 0.0
            angle[i] = 0.0
            facet[i] = -1
            if row == 0 or row == ny - 1 or col == 0 or col == nx - 1:
                continue
            e0 = z[i]
            for d in range(8):
                nb[d] = z[i + off[d]]
            # facet k: cardinal (k + 1) & 6 -> 0 2 2 4 4 6 6 0, diagonal k | 1 -> 1 1 3 3 5 5 7 7
            for k in range(8):
                q[k] = _facet_sq(e0, nb[(k + 1) & 6], nb[k | 1])
            best = q[0]
            kb = 0
            for k in range(1, 8):
                v = q[k]
                kb = k if v > best else kb
                best = v if v > best else best
            if best <= 0.0:
                pits_row[row] += 1
                continue
            ntie = 0
            if split_ties:
                for k in range(8):
                    if q[k] == best:
                        ntie += 1
            slope[i] = np.sqrt(best) / dx
            facet[i] = kb
            c = (kb + 1) & 6
            g = kb | 1
            r = _facet_angle(e0, nb[c], nb[g])
            angle[i] = r
            if ntie <= 1:
                # Common case: one facet, at most two receivers, written in increasing direction.
                frac = r / QUARTER_PI
                if frac == 0.0:
                    receivers[i, 0] = i + off[c]
                    proportions[i, 0] = 1.0
                    count = 1
                elif frac == 1.0:
                    receivers[i, 0] = i + off[g]
                    proportions[i, 0] = 1.0
                    count = 1
                else:
                    lo, plo, hi, phi = c, 1.0 - frac, g, frac
                    if g < c:
                        lo, plo, hi, phi = g, frac, c, 1.0 - frac
                    count = 2
                    if width >= 2:
                        receivers[i, 0] = i + off[lo]
                        proportions[i, 0] = plo
                        receivers[i, 1] = i + off[hi]
                        proportions[i, 1] = phi
            else:
                for d in range(8):
                    weight[d] = 0.0
                share = 1.0 / ntie
                for k in range(8):
                    if q[k] == best:
                        c = (k + 1) & 6
                        g = k | 1
                        frac = _facet_angle(e0, nb[c], nb[g]) / QUARTER_PI
                        weight[c] += share * (1.0 - frac)
                        weight[g] += share * frac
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
    possible gradient (``nextafter`` steps, at least 1e-150) towards the spill point. Also
    returns the number of raised nodes.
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
        # One ulp up, but never less than 1e-150 so that squared facet drops (~1e-300) stay
        # normal numbers even where the fill runs at elevations ~0 (h = 0 edges).
        floor = max(np.nextafter(out[c], np.inf), out[c] + 1e-150)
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


@njit(cache=True)
def upstream_fraction_kernel(order, receivers, proportions, target):
    """Fraction of each node's flow that passes through a node of ``target`` (1 on target).

    Visits receivers before donors (reverse topological order): f_i = sum_k P_ik f_k.
    """
    n = order.size
    width = receivers.shape[1]
    out = np.zeros(target.size, dtype=np.float64)
    for idx in range(n - 1, -1, -1):
        i = order[idx]
        if target[i]:
            out[i] = 1.0
            continue
        s = 0.0
        for k in range(width):
            j = receivers[i, k]
            if j < 0:
                break
            s += proportions[i, k] * out[j]
        out[i] = s
    return out
