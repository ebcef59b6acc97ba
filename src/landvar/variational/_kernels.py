"""numba kernels of the dual (network) test. Plain arrays in, plain arrays out.

A network is a single-receiver array ``receivers[i]`` (flat index ``row * nx + col``, -1 for
nodes that do not route, i.e. outlets).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# direction d -> (drow, dcol), d = 0 E, 1 NE, 2 N, 3 NW, 4 W, 5 SW, 6 S, 7 SE
DROW = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
DCOL = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)

VALID = 0
SAME = 1
LOOP = 2
CROSS = 3
OFF_GRID = 4


@njit(cache=True)
def topological_order(receivers):
    """Donors before receivers (Kahn); a result shorter than N means the network has a cycle."""
    n = receivers.size
    indeg = np.zeros(n, dtype=np.int64)
    for i in range(n):
        r = receivers[i]
        if r >= 0:
            indeg[r] += 1
    stack = np.empty(n, dtype=np.int64)
    top = 0
    for i in range(n):
        if indeg[i] == 0:
            stack[top] = i
            top += 1
    order = np.empty(n, dtype=np.int64)
    k = 0
    while top > 0:
        top -= 1
        i = stack[top]
        order[k] = i
        k += 1
        r = receivers[i]
        if r >= 0:
            indeg[r] -= 1
            if indeg[r] == 0:
                stack[top] = r
                top += 1
    return order[:k]


@njit(cache=True)
def accumulate_single(order, receivers, source):
    """``A_i = source_i + Σ_{donors j} A_j`` on a single-receiver network."""
    area = source.copy()
    for i in order:
        r = receivers[i]
        if r >= 0:
            area[r] += area[i]
    return area


@njit(cache=True, inline="always")
def _term(a, gamma):
    if a > 0.0:
        return a**gamma
    if gamma == 0.0:
        return 1.0
    if gamma > 0.0:
        return 0.0
    return np.inf


@njit(cache=True)
def count_crossings(receivers, ny, nx):
    """Number of 2x2 blocks whose two diagonals are both links."""
    count = 0
    for r in range(ny - 1):
        for c in range(nx - 1):
            a = r * nx + c
            b = a + 1
            d = a + nx
            e = d + 1
            diag1 = receivers[a] == e or receivers[e] == a
            diag2 = receivers[b] == d or receivers[d] == b
            if diag1 and diag2:
                count += 1
    return count


@njit(cache=True)
def reroute_deltas(receivers, area, in_sum, gamma, nodes, dirs, ny, nx, max_valid):
    """Energy change of single-link reroutes, each applied alone to the unchanged network.

    Trial t moves ``nodes[t]``'s link to its neighbour in direction ``dirs[t]``. The change of
    ``E = Σ_{in_sum} A^gamma`` is computed along the two affected downstream paths: the old
    path loses ``A_i`` and the new one gains it, up to the node where they merge (beyond it
    nothing changes). Stops after ``max_valid`` valid trials.

    Returns
    -------
    status : int8[T]  (VALID, SAME, LOOP, CROSS, OFF_GRID; -1 = not reached)
    delta : float64[T]  (NaN unless VALID)
    """
    n_trials = nodes.size
    status = np.full(n_trials, -1, dtype=np.int8)
    delta = np.full(n_trials, np.nan)
    n = receivers.size
    stamp = np.full(n, -1, dtype=np.int64)
    pos = np.zeros(n, dtype=np.int64)
    path = np.empty(n, dtype=np.int64)
    valid = 0
    for t in range(n_trials):
        if valid >= max_valid:
            break
        i = nodes[t]
        ri = i // nx
        ci = i % nx
        rj = ri + DROW[dirs[t]]
        cj = ci + DCOL[dirs[t]]
        if rj < 0 or rj >= ny or cj < 0 or cj >= nx:
            status[t] = OFF_GRID
            continue
        j = rj * nx + cj
        if j == receivers[i]:
            status[t] = SAME
            continue
        if rj != ri and cj != ci:
            p = ri * nx + cj
            q = rj * nx + ci
            if receivers[p] == q or receivers[q] == p:
                status[t] = CROSS
                continue
        # old path, marked with this trial's stamp
        k = 0
        node = receivers[i]
        while node >= 0:
            stamp[node] = t
            pos[node] = k
            path[k] = node
            k += 1
            node = receivers[node]
        n_old = k
        ai = area[i]
        d = 0.0
        node = j
        loop = False
        merge_pos = n_old
        while node >= 0:
            if node == i:
                loop = True
                break
            if stamp[node] == t:
                merge_pos = pos[node]
                break
            if in_sum[node]:
                d += _term(area[node] + ai, gamma) - _term(area[node], gamma)
            node = receivers[node]
        if loop:
            status[t] = LOOP
            continue
        for kk in range(merge_pos):
            node = path[kk]
            if in_sum[node]:
                d += _term(area[node] - ai, gamma) - _term(area[node], gamma)
        status[t] = VALID
        delta[t] = d
        valid += 1
    return status, delta
