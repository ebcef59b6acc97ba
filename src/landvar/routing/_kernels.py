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


def _atan_coefficients(degree: int = 11) -> np.ndarray:
    """Power-series coefficients c_k of atan(t)/t ~ sum_k c_k z^k, z = t^2, |t| <= tan(pi/8).

    A least-squares fit at Chebyshev points of [0, tan(pi/8)^2] (degree 11).
    """
    zmax = np.tan(np.pi / 8) ** 2
    k = np.arange(400)
    z = 0.5 * zmax * (1 - np.cos(np.pi * (k + 0.5) / k.size))
    t = np.sqrt(z)
    f = np.where(z > 0, np.arctan(t) / np.where(t > 0, t, 1.0), 1.0)
    cheb = np.polynomial.chebyshev.Chebyshev.fit(z, f, degree, domain=[0.0, zmax])
    return np.ascontiguousarray(cheb.convert(kind=np.polynomial.Polynomial).coef)


ATAN_COEF = _atan_coefficients()
TAN_EIGHTH_PI = np.tan(np.pi / 8)


@njit(cache=True, inline="always", error_model="numpy")
def _atan_unit(x: float) -> float:
    """atan(x) for x in [0, 1], branch-free (vectorizable); relative error <= 1e-15.

    libm's atan2 costs about half of the whole facet kernel and cannot be vectorized; this is
    within 9e-16 of numpy's arctan (measured and tested), far below the 1e-12 round-off bound
    the routing tests hold the areas to.

    Range reduction atan(x) = pi/4 + atan((x - 1)/(x + 1)) above tan(pi/8), then the fitted
    odd polynomial of :func:`_atan_coefficients`.
    """
    big = x > TAN_EIGHTH_PI
    t = (x - 1.0) / (x + 1.0) if big else x
    z = t * t
    p = ATAN_COEF[ATAN_COEF.size - 1]
    for k in range(ATAN_COEF.size - 2, -1, -1):
        p = p * z + ATAN_COEF[k]
    return t * p + (QUARTER_PI if big else 0.0)


@njit(cache=True, inline="always")
def _better(q: float, k: int, best: float, kb: int) -> tuple[float, int]:
    return (q, k) if q > best else (best, kb)


@njit(cache=True, inline="always")
def _edge_sq(drop: float, weight: float) -> float:
    # squared slope (x dx^2) along one edge of the facets; weight 1/2 for diagonals (sqrt 2 dx)
    return weight * drop * drop if drop > 0.0 else -1.0


@njit(cache=True, inline="always")
def _inside_sq(e0: float, e1: float, e2: float) -> float:
    # squared slope (x dx^2) of a facet whose gradient lies strictly inside it (0 < r < pi/4)
    d1 = e0 - e1
    d2 = e1 - e2
    return d1 * d1 + d2 * d2 if (d2 > 0.0) & (d2 < d1) else -1.0


# error_model="numpy": float division without Python's zero check, so the passes stay
# branch-free (every division here is guarded or harmless)
@njit(cache=True, parallel=True, error_model="numpy")
def dinf_facets(z, ny, nx, dx, split_ties, width, receivers, proportions, slope, angle, facet):
    """Steepest D-infinity facet of every node, written into the output arrays.

    A facet's (clipped) slope is either the slope of its interior gradient, when
    ``0 < r < pi/4``, or the slope along one of its two edges (``r`` clipped to 0 or pi/4, or
    on the boundary). So the steepest facet slope is the largest of 16 candidates: the 8 edges
    (each shared by two facets, counted once) and the 8 strict facet interiors. Counting each
    edge once means that two facets clipped onto the same edge are not a tie; real ties
    (symmetric surfaces) split the flow equally between the tied candidates when
    ``split_ties``, so the result commutes with the symmetries of the square; without, the
    first candidate wins (at most two receivers). Edge nodes and nodes without a descending
    facet get no receivers, slope 0, angle 0 and facet -1.

    Each row is done in two branch-free passes that the compiler can vectorize, then a scalar
    pass over its (rare) tied nodes.

    Parameters
    ----------
    z : float64[ny*nx]
        Elevation [m] (flat).
    width : int
        Number of receiver columns in ``receivers``/``proportions`` (>= 2).
    receivers, proportions : int64[N, width], float64[N, width]
        Receiver indices (-1 padding) and flow fractions (outputs).
    slope, angle : float64[N]
        Steepest facet slope [1] and its facet angle r [rad] (outputs).
    facet : int8[N]
        Index of a steepest facet (outputs; for an edge, the lower-numbered facet holding it).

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
    off_c = np.empty(8, dtype=np.int64)  # facet k -> offset of its cardinal neighbour
    off_g = np.empty(8, dtype=np.int64)  # facet k -> offset of its diagonal neighbour
    for k in range(8):
        off_c[k] = off[(k + 1) & 6]
        off_g[k] = off[k | 1]
    pits_row = np.zeros(ny, dtype=np.int64)
    need_row = np.zeros(ny, dtype=np.int64)
    for row in prange(ny):
        base = row * nx
        edge_row = row == 0 or row == ny - 1
        for col in range(nx):
            i = base + col
            # columns beyond the first two, and every output of edge nodes; pass 2 writes
            # the rest exactly once
            for w in range(2, width):
                receivers[i, w] = -1
                proportions[i, w] = 0.0
            if edge_row or col == 0 or col == nx - 1:
                receivers[i, 0] = -1
                receivers[i, 1] = -1
                proportions[i, 0] = 0.0
                proportions[i, 1] = 0.0
                slope[i] = 0.0
                angle[i] = 0.0
                facet[i] = -1
        if edge_row:
            continue
        bq = np.empty(nx, dtype=np.float64)
        bk = np.empty(nx, dtype=np.int64)
        bt = np.empty(nx, dtype=np.int64)
        # pass 1: the 16 candidate slopes and the steepest one (straight-line code)
        for col in range(1, nx - 1):
            i = base + col
            e0 = z[i]
            ze = z[i + 1]
            zne = z[i + nx + 1]
            zn = z[i + nx]
            znw = z[i + nx - 1]
            zw = z[i - 1]
            zsw = z[i - nx - 1]
            zs = z[i - nx]
            zse = z[i - nx + 1]
            # candidates 0..7: edges in direction d (E NE N NW W SW S SE)
            c0 = _edge_sq(e0 - ze, 1.0)
            c1 = _edge_sq(e0 - zne, 0.5)
            c2 = _edge_sq(e0 - zn, 1.0)
            c3 = _edge_sq(e0 - znw, 0.5)
            c4 = _edge_sq(e0 - zw, 1.0)
            c5 = _edge_sq(e0 - zsw, 0.5)
            c6 = _edge_sq(e0 - zs, 1.0)
            c7 = _edge_sq(e0 - zse, 0.5)
            # candidates 8..15: interiors of facets k = 0..7
            f0 = _inside_sq(e0, ze, zne)
            f1 = _inside_sq(e0, zn, zne)
            f2 = _inside_sq(e0, zn, znw)
            f3 = _inside_sq(e0, zw, znw)
            f4 = _inside_sq(e0, zw, zsw)
            f5 = _inside_sq(e0, zs, zsw)
            f6 = _inside_sq(e0, zs, zse)
            f7 = _inside_sq(e0, ze, zse)
            best, kb = c0, 0
            best, kb = _better(c1, 1, best, kb)
            best, kb = _better(c2, 2, best, kb)
            best, kb = _better(c3, 3, best, kb)
            best, kb = _better(c4, 4, best, kb)
            best, kb = _better(c5, 5, best, kb)
            best, kb = _better(c6, 6, best, kb)
            best, kb = _better(c7, 7, best, kb)
            best, kb = _better(f0, 8, best, kb)
            best, kb = _better(f1, 9, best, kb)
            best, kb = _better(f2, 10, best, kb)
            best, kb = _better(f3, 11, best, kb)
            best, kb = _better(f4, 12, best, kb)
            best, kb = _better(f5, 13, best, kb)
            best, kb = _better(f6, 14, best, kb)
            best, kb = _better(f7, 15, best, kb)
            bq[col] = best
            bk[col] = kb
            bt[col] = (
                (c0 == best) + (c1 == best) + (c2 == best) + (c3 == best)
                + (c4 == best) + (c5 == best) + (c6 == best) + (c7 == best)
                + (f0 == best) + (f1 == best) + (f2 == best) + (f3 == best)
                + (f4 == best) + (f5 == best) + (f6 == best) + (f7 == best)
            )  # fmt: skip
        # pass 2: receivers, proportions, slope and angle of the steepest candidate
        pits = 0
        ties = 0
        need = 0
        for col in range(1, nx - 1):
            i = base + col
            best = bq[col]
            kb = bk[col]
            routed = best > 0.0
            is_edge = kb < 8
            k = kb - 8 if not is_edge else max(kb - 1, 0)  # facet; an edge's lower facet
            d2 = z[i + off_c[k]] - z[i + off_g[k]]
            d1 = z[i] - z[i + off_c[k]]
            r_in = _atan_unit(min(max(d2 / d1 if d1 > 0.0 else 0.0, 0.0), 1.0))
            r = (QUARTER_PI if (kb & 1) == 1 else 0.0) if is_edge else r_in
            frac = r / QUARTER_PI
            odd = (k & 1) == 1  # odd facets list the diagonal (lower direction) first
            first = off[kb] if is_edge else (off_g[k] if odd else off_c[k])
            second = off_c[k] if odd else off_g[k]
            p_first = 1.0 if is_edge else (frac if odd else 1.0 - frac)
            two = routed and not is_edge
            receivers[i, 0] = i + first if routed else -1
            proportions[i, 0] = p_first if routed else 0.0
            receivers[i, 1] = i + second if two else -1
            proportions[i, 1] = 1.0 - p_first if two else 0.0
            slope[i] = np.sqrt(best) / dx if routed else 0.0
            angle[i] = r if routed else 0.0
            facet[i] = k if routed else -1
            pits += 0 if routed else 1
            need = max(need, 0 if not routed else (1 if is_edge else 2))
            ties += 1 if (routed and split_ties and bt[col] > 1) else 0
        # pass 3: tied nodes share their flow equally between the tied candidates
        if ties:
            weight = np.empty(8, dtype=np.float64)
            for col in range(1, nx - 1):
                if bq[col] <= 0.0 or bt[col] <= 1:
                    continue
                i = base + col
                e0 = z[i]
                for d in range(8):
                    weight[d] = 0.0
                share = 1.0 / bt[col]
                for d in range(8):
                    if _edge_sq(e0 - z[i + off[d]], 1.0 if (d & 1) == 0 else 0.5) == bq[col]:
                        weight[d] += share
                for k in range(8):
                    e1 = z[i + off_c[k]]
                    e2 = z[i + off_g[k]]
                    if _inside_sq(e0, e1, e2) == bq[col]:
                        frac = _atan_unit((e1 - e2) / (e0 - e1)) / QUARTER_PI
                        weight[(k + 1) & 6] += share * (1.0 - frac)
                        weight[k | 1] += share * frac
                count = 0
                for d in range(8):
                    if weight[d] > 0.0:
                        if count < width:
                            receivers[i, count] = i + off[d]
                            proportions[i, count] = weight[d]
                        count += 1
                for w in range(count, width):
                    receivers[i, w] = -1
                    proportions[i, w] = 0.0
                need = max(need, count)
        pits_row[row] = pits
        need_row[row] = need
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
