"""numba kernels for optimal channel networks (OCN). Plain arrays in, plain arrays out.

Lattice conventions, direction numbering, move status codes and the network helpers (order,
accumulation, crossings, path lengths) are those of :mod:`landvar.graph`. Every perimeter node
is an outlet (``receivers[i] == -1``) and is never moved; every interior node has exactly one
receiver among its eight neighbours.

The network state is ``receivers`` (int64[N]), ``area`` (int64[N], nodes counted, own node
included) and ``weight`` (float64[N]): the energy is ``J = sum_i weight_i * area_i**gamma``,
evaluated through the table ``powtab[a] = a**gamma`` (a = 1..N), so every evaluation of the
same area gives the bit-identical value.

One *proposal* draws an interior node ``i`` uniformly and a new receiver ``j`` uniformly among
its neighbours that are neither its current receiver nor one of its donors (as the authors'
code does: a donor would close a two-node loop at once). The proposal is *valid* unless

- ``i -> j`` is diagonal and the other diagonal of the 2 x 2 block is a link (flows may not
  cross), or
- ``i`` lies on the downstream path of ``j`` (the move would close a loop).

For a valid move, only two paths change area: the old downstream path of ``i`` (from its old
receiver) loses ``A_i`` and the new one (from ``j``) gains ``A_i``. Once the two paths meet
(the *confluence*) they coincide down to the outlet, where the loss and gain cancel exactly,
so both sums stop at the confluence:

    dJ = sum_{old, above confluence} w_k [(A_k - A_i)^g - A_k^g]
       + sum_{new, above confluence} w_k [(A_k + A_i)^g - A_k^g]
       + A_i^g (w_i,new - w_i,old)            (only with link-length weights)

Both paths are walked in lockstep, each node stamped with its path and position; the walks
stop at the confluence (one walk meets the other's stamp), when the walk from ``j`` reaches
``i`` (a loop), or at the outlets (disjoint paths). Cost: O(path lengths above the confluence)
-- about twice the longer of the two when they merge -- never O(N). No work array is ever
cleared: stamps only grow.

Rounding: the computed ``dJ`` differs from the exact one by at most about
``(n_terms + 2) * eps * mag`` with ``mag = sum w_k (P_before + P_after)`` (one rounding per
table entry, subtraction and addition). A move counts as an improvement only if it beats that
bound by a factor 4 (``tol``); moves within ``tol`` are ties. This makes "strict improvement"
independent of summation order, so exact ties (e.g. mirror-image moves) never reset patience.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from landvar.graph import (  # noqa: F401  (status codes re-exported for the optimiser's callers)
    CROSSING,
    DIR_DCOL,
    DIR_DROW,
    INVALID,
    LOOP,
    NO_CANDIDATE,
    SQRT2,
    VALID,
    crosses,
)

EPS = np.finfo(np.float64).eps

# acceptance modes of run_chunk
MODE_GREEDY = 0
MODE_METROPOLIS = 1
MODE_ANY_VALID = 2  # test hook: accept every valid move, whatever its energy change

# stop codes of run_chunk
RUNNING = 0
STOP_PATIENCE = 1
STOP_CAP = 2

# counters[] layout
C_PROPOSALS = 0
C_ACCEPTED = 1
C_STALL = 2  # consecutive proposals without a strict improvement
C_EVALUATED = 3  # valid proposals whose energy change was computed
C_CROSSING = 4
C_LOOP = 5
C_NO_CANDIDATE = 6
C_STAMP = 7
C_IMPROVED = 8
N_COUNTERS = 9


# --------------------------------------------------------------------------- random numbers
# xoshiro256** (Blackman & Vigna 2018), seeded from a numpy Generator by the driver. Its state
# is four uint64 words carried in an array between calls, so results do not depend on how a run
# is cut into chunks. Every literal is a np.uint64: mixing int64 and uint64 in numba promotes
# to float64.


@njit(cache=True, inline="always")
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(cache=True, inline="always")
def _next(s):
    s0 = s[0]
    s1 = s[1]
    s2 = s[2]
    s3 = s[3]
    result = _rotl(s1 * np.uint64(5), 7) * np.uint64(9)
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    s[0] = s0
    s[1] = s1
    s[2] = s2
    s[3] = s3
    return result


@njit(cache=True, inline="always")
def _below(s, n):
    """Uniform integer in [0, n) for 1 <= n < 2**32, exactly unbiased (Lemire 2019)."""
    un = np.uint64(n)
    mask = np.uint64(0xFFFFFFFF)
    m = (_next(s) >> np.uint64(32)) * un
    low = m & mask
    if low < un:
        threshold = (np.uint64(0x100000000) - un) % un
        while low < threshold:
            m = (_next(s) >> np.uint64(32)) * un
            low = m & mask
    return np.int64(m >> np.uint64(32))


@njit(cache=True, inline="always")
def _uniform(s):
    """Uniform double in [0, 1) with 53 random bits."""
    return np.float64(_next(s) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def random_u64(s, n):
    """``n`` raw outputs of the xoshiro256** stream ``s`` (for tests of the generator)."""
    out = np.empty(n, dtype=np.uint64)
    for k in range(n):
        out[k] = _next(s)
    return out


@njit(cache=True)
def random_doubles(s, n):
    """``n`` uniform doubles from the xoshiro stream ``s`` (for tests of the generator)."""
    out = np.empty(n)
    for k in range(n):
        out[k] = _uniform(s)
    return out


@njit(cache=True)
def random_below(s, bound, n):
    """``n`` uniform integers in ``[0, bound)`` from the stream ``s`` (for tests)."""
    out = np.empty(n, dtype=np.int64)
    for k in range(n):
        out[k] = _below(s, bound)
    return out


# --------------------------------------------------------------------------- energy


@njit(cache=True)
def total_energy(area, weight, powtab):
    """``sum_i weight_i * powtab[area_i]`` (plain left-to-right sum)."""
    e = 0.0
    for i in range(area.size):
        e += weight[i] * powtab[area[i]]
    return e


# --------------------------------------------------------------------------- one move


@njit(cache=True, inline="always")
def _evaluate(i, j, drow, dcol, receivers, area, weight, powtab, nx, weighted, stamp, paths):
    """Validity and energy change of re-routing ``i`` to its neighbour ``j``.

    ``paths`` is int64[3, N]: row 0 the old path, row 1 the new path, row 2 the marks.
    Returns ``(status, dJ, tol, n_old, n_new, n_marked)`` where the first ``n_old`` entries of
    the old path and the first ``n_new`` of the new path lie above the confluence, and
    every mark written is below ``stamp + n_marked``. ``stamp`` must be >= 1 and above every
    earlier mark: callers pass ``counter + 1`` and then advance ``counter`` by
    ``n_marked + 1``.

    A second, independent implementation of :func:`landvar.graph.reroute_deltas` (which marks
    the old path and walks the new one, on real areas): this one walks both in lockstep on
    integer areas and the power table, the optimiser's hot loop. Kept on purpose; the unit
    tests check the two against each other.
    """
    if crosses(receivers, i, drow, dcol, nx):
        return CROSSING, 0.0, 0.0, 0, 0, 0
    oldpath = paths[0]
    newpath = paths[1]
    mark = paths[2]
    # Walk the old path (from i's receiver) and the new one (from j) in lockstep, marking each
    # node with mark = stamp + 2 * position + side (side 0 old, 1 new). Marks of earlier calls
    # are below stamp (the caller advances it past every mark used here). The walks stop when
    # one meets the other's mark (the confluence: both are single-receiver paths, so below it
    # they coincide and cannot pass through i), when the new walk reaches i (a loop), or when
    # both reach outlets (disjoint paths).
    a = receivers[i]
    b = j
    n_old = 0
    n_new = 0
    while True:
        if b >= 0:
            if b == i:
                return LOOP, 0.0, 0.0, 0, 0, 2 * (n_old + n_new)
            m = mark[b] - stamp
            if m >= 0 and (m & 1) == 0:  # b is on the old path: confluence
                n_old = m >> 1
                break
            mark[b] = stamp + 2 * n_new + 1
            newpath[n_new] = b
            n_new += 1
            b = receivers[b]
        if a >= 0:
            m = mark[a] - stamp
            if m >= 0 and (m & 1) == 1:  # a is on the new path: confluence
                n_new = m >> 1
                break
            mark[a] = stamp + 2 * n_old
            oldpath[n_old] = a
            n_old += 1
            a = receivers[a]
        elif b < 0:
            break
    used = 2 * (n_old + n_new) + 2
    ai = area[i]
    s_old = 0.0
    s_new = 0.0
    mag = 0.0
    own = 0.0
    if weighted:
        for t in range(n_old):
            kk = oldpath[t]
            a = area[kk]
            x = powtab[a - ai]
            y = powtab[a]
            w = weight[kk]
            s_old += w * (x - y)
            mag += w * (x + y)
        for t in range(n_new):
            kk = newpath[t]
            a = area[kk]
            x = powtab[a + ai]
            y = powtab[a]
            w = weight[kk]
            s_new += w * (x - y)
            mag += w * (x + y)
        f_new = SQRT2 if (drow != 0 and dcol != 0) else 1.0
        pa = powtab[ai]
        own = pa * (f_new - weight[i])
        mag += pa * (f_new + weight[i])
    else:
        for t in range(n_old):
            a = area[oldpath[t]]
            x = powtab[a - ai]
            y = powtab[a]
            s_old += x - y
            mag += x + y
        for t in range(n_new):
            a = area[newpath[t]]
            x = powtab[a + ai]
            y = powtab[a]
            s_new += x - y
            mag += x + y
    dj = (s_old + s_new) + own
    tol = 4.0 * (n_old + n_new + 2) * EPS * mag
    return VALID, dj, tol, n_old, n_new, used


@njit(cache=True, inline="always")
def _apply(i, j, diagonal, receivers, area, weight, weighted, n_old, n_new, paths):
    ai = area[i]
    oldpath = paths[0]
    newpath = paths[1]
    for t in range(n_old):
        area[oldpath[t]] -= ai
    for t in range(n_new):
        area[newpath[t]] += ai
    receivers[i] = j
    if weighted:
        weight[i] = SQRT2 if diagonal else 1.0


@njit(cache=True)
def evaluate_move(i, j, apply, receivers, area, weight, powtab, nx, ny, weighted, counters, paths):
    """Test hook: evaluate (and with ``apply``, perform) the move ``i -> j`` regardless of dJ.

    Returns ``(status, dJ, tol)``; ``status`` is INVALID if ``i`` is an outlet, ``j`` is not an
    8-neighbour of ``i`` or is already its receiver.
    """
    row = i // nx
    col = i - row * nx
    if row <= 0 or row >= ny - 1 or col <= 0 or col >= nx - 1:
        return INVALID, 0.0, 0.0
    jr = j // nx
    jc = j - jr * nx
    drow = jr - row
    dcol = jc - col
    if j < 0 or j >= nx * ny or abs(drow) > 1 or abs(dcol) > 1 or j == i:
        return INVALID, 0.0, 0.0
    if receivers[i] == j:
        return INVALID, 0.0, 0.0
    # marks start at 0 and stamps at 1 or more, so a fresh mark array holds no valid mark
    status, dj, tol, n_old, n_new, used = _evaluate(
        i,
        j,
        drow,
        dcol,
        receivers,
        area,
        weight,
        powtab,
        nx,
        weighted,
        counters[C_STAMP] + 1,
        paths,
    )
    counters[C_STAMP] += used + 1
    if status == VALID and apply:
        _apply(
            i, j, drow != 0 and dcol != 0, receivers, area, weight, weighted, n_old, n_new, paths
        )
    return status, dj, tol


# --------------------------------------------------------------------------- the optimiser


@njit(cache=True)
def run_chunk(
    receivers,
    area,
    weight,
    powtab,
    interior,
    nx,
    sign,
    weighted,
    mode,
    t0,
    cooling,
    sweep,
    rng,
    counters,
    energy,
    patience,
    max_proposals,
    chunk,
    paths,
    trace_p,
    trace_e,
    trace_a,
    trace_state,
    last,
):
    """Run up to ``chunk`` proposals, or until a stopping rule holds; returns a stop code.

    Parameters
    ----------
    receivers, area, weight : network state, updated in place (see module docstring).
    powtab : float64[N+1]
        ``powtab[a] = a**gamma``.
    interior : int64[M]
        Flat indices of the movable (interior) nodes.
    sign : float
        +1 to minimise J, -1 to maximise it.
    mode : int
        MODE_GREEDY (accept strict improvements only), MODE_METROPOLIS (also accept a worsening
        ``c`` with probability ``exp(-c/T)``, ties always) or MODE_ANY_VALID (test hook).
    t0, cooling, sweep : float, float, int
        Metropolis temperature ``T = t0 * cooling**k`` during the k-th block of ``sweep``
        proposals (k = 0, 1, ...), in units of J.
    rng : uint64[4]
        xoshiro256** state.
    counters : int64[N_COUNTERS]
        Proposal counters (layout C_*), updated in place.
    energy : float64[1]
        Running energy, updated incrementally.
    patience, max_proposals : int
        Stop once ``patience`` consecutive proposals brought no strict improvement, or after
        ``max_proposals`` proposals in total.
    chunk : int
        Maximum number of proposals in this call.
    paths : int64[3, N]
        Work arrays (old path, new path, marks).
    trace_p, trace_e, trace_a, trace_state : energy trace buffers
        Entry k holds (proposals, energy, accepted) after proposal ``k * stride``;
        ``trace_state = [count, stride]``. When the buffer is full every other entry is dropped
        and the stride doubles, so the trace always spans the whole run evenly.
    last : float64[5]
        Last proposal: i, j, status (VALID/CROSSING/LOOP/NO_CANDIDATE), dJ, tol (test hook).
    """
    cand = np.empty(8, dtype=np.int64)
    offs = np.empty(8, dtype=np.int64)
    for d in range(8):
        offs[d] = DIR_DROW[d] * nx + DIR_DCOL[d]
    n_int = interior.size
    cap = trace_p.size
    tcount = trace_state[0]
    stride = trace_state[1]
    next_trace = tcount * stride

    proposals = counters[C_PROPOSALS]
    accepted = counters[C_ACCEPTED]
    stall = counters[C_STALL]
    evaluated = counters[C_EVALUATED]
    n_cross = counters[C_CROSSING]
    n_loop = counters[C_LOOP]
    n_nocand = counters[C_NO_CANDIDATE]
    stamp = counters[C_STAMP]
    improved = counters[C_IMPROVED]
    e = energy[0]

    temperature = 0.0
    next_cool = 0
    if mode == MODE_METROPOLIS:
        k_sweep = proposals // sweep
        temperature = t0 * cooling**k_sweep
        next_cool = (k_sweep + 1) * sweep

    done = 0
    code = RUNNING
    while True:
        if stall >= patience:
            code = STOP_PATIENCE
            break
        if proposals >= max_proposals:
            code = STOP_CAP
            break
        if done >= chunk:
            break
        done += 1
        if mode == MODE_METROPOLIS and proposals == next_cool:
            k_sweep = proposals // sweep
            temperature = t0 * cooling**k_sweep
            next_cool = (k_sweep + 1) * sweep
        proposals += 1

        i = interior[_below(rng, n_int)]
        ri = receivers[i]
        count = 0
        for d in range(8):
            jj = i + offs[d]
            if jj != ri and receivers[jj] != i:
                cand[count] = d
                count += 1
        status = NO_CANDIDATE
        dj = 0.0
        tol = 0.0
        j = -1
        if count > 0:
            d = cand[_below(rng, count)]
            j = i + offs[d]
            drow = DIR_DROW[d]
            dcol = DIR_DCOL[d]
            status, dj, tol, n_old, n_new, used = _evaluate(
                i, j, drow, dcol, receivers, area, weight, powtab, nx, weighted, stamp + 1, paths
            )
            stamp += used + 1
            if status == VALID:
                evaluated += 1
                c = sign * dj
                better = c < -tol
                if mode == MODE_GREEDY:
                    take = better
                elif mode == MODE_METROPOLIS:
                    if better or c <= tol:
                        take = True
                    elif temperature > 0.0:
                        take = _uniform(rng) < np.exp(-c / temperature)
                    else:
                        take = False
                else:
                    take = True
                if take:
                    _apply(i, j, d % 2 == 1, receivers, area, weight, weighted, n_old, n_new, paths)
                    e += dj
                    accepted += 1
                if better and take:
                    improved += 1
                    stall = 0
                else:
                    stall += 1
            elif status == CROSSING:
                n_cross += 1
                stall += 1
            else:
                n_loop += 1
                stall += 1
        else:
            n_nocand += 1
            stall += 1
        last[0] = i
        last[1] = j
        last[2] = status
        last[3] = dj
        last[4] = tol

        if proposals == next_trace:
            trace_p[tcount] = proposals
            trace_e[tcount] = e
            trace_a[tcount] = accepted
            tcount += 1
            if tcount == cap:
                half = cap // 2
                for t in range(half):
                    trace_p[t] = trace_p[2 * t]
                    trace_e[t] = trace_e[2 * t]
                    trace_a[t] = trace_a[2 * t]
                tcount = half
                stride *= 2
            next_trace = tcount * stride

    counters[C_PROPOSALS] = proposals
    counters[C_ACCEPTED] = accepted
    counters[C_STALL] = stall
    counters[C_EVALUATED] = evaluated
    counters[C_CROSSING] = n_cross
    counters[C_LOOP] = n_loop
    counters[C_NO_CANDIDATE] = n_nocand
    counters[C_STAMP] = stamp
    counters[C_IMPROVED] = improved
    energy[0] = e
    trace_state[0] = tcount
    trace_state[1] = stride
    return code


# --------------------------------------------------------------------------- initial networks


@njit(cache=True)
def steepest_descent_d8(z, ny, nx):
    """D8 receivers by steepest descent (drop / link length) on ``z``; perimeter nodes -> -1.

    Every interior node must have a strictly lower neighbour (the caller fills pits first);
    ties go to the lowest direction index. Exact steepest descent cannot cross diagonals (if
    a->d and b->c cross in block a b / c d, the four steepness inequalities give
    za + zb <= zc + zd while za > zd and zb > zc), but on filled flats with one-ulp gradients
    rounding could break that argument, so :func:`repair_crossings` runs afterwards.

    Returns ``(receivers, n_pits, n_repaired)``.
    """
    n = ny * nx
    rec = np.full(n, -1, dtype=np.int64)
    pits = 0
    for row in range(1, ny - 1):
        for col in range(1, nx - 1):
            i = row * nx + col
            best = 0.0
            arg = -1
            for d in range(8):
                j = i + DIR_DROW[d] * nx + DIR_DCOL[d]
                drop = z[i] - z[j]
                if d % 2 == 1:
                    drop /= SQRT2
                if drop > best:
                    best = drop
                    arg = j
            if arg < 0:
                pits += 1
            rec[i] = arg
    repaired = repair_crossings(rec, z, ny, nx)
    return rec, pits, repaired


@njit(cache=True)
def repair_crossings(rec, z, ny, nx):
    """Remove crossing diagonals from a strict-descent D8 network ``rec`` on ``z``, in place.

    For each 2 x 2 block whose two diagonals are links, with upper ends t1 (of the first) and
    t2 (of the second): b and c are the cardinal neighbours of a and d and vice versa, so if the
    lower end of the second link is below t1, t1 is re-routed there; otherwise t2 lies above
    that lower end, hence above t1, and t2 is re-routed to t1. Either way the new link is
    cardinal (it crosses nothing) and strictly descending (no loop). Returns the repair count.
    """
    repaired = 0
    for row in range(ny - 1):
        for col in range(nx - 1):
            a = row * nx + col
            b = a + 1
            c = a + nx
            d = c + 1
            if (rec[a] == d or rec[d] == a) and (rec[b] == c or rec[c] == b):
                t1 = a if rec[a] == d else d
                t2 = b if rec[b] == c else c
                l2 = c if t2 == b else b
                if z[l2] < z[t1]:
                    rec[t1] = l2
                else:
                    rec[t2] = t1
                repaired += 1
    return repaired


@njit(cache=True)
def random_forest(ny, nx, rng):
    """A random spanning forest rooted at the perimeter, grown by random frontier attachment.

    Starting with the perimeter nodes as the forest, repeatedly pick a uniformly random interior
    node adjacent to the forest and link it to a uniformly random forest neighbour, excluding
    diagonal links that would cross an existing link. One cardinal forest neighbour always
    exists when a diagonal one is blocked (the blocking link joins two cardinal neighbours of
    the node, both already in the forest), so every node is attached. Links always point into
    the existing forest, so there are no loops. (Not a uniform spanning forest; seeded.)
    """
    n = ny * nx
    rec = np.full(n, -1, dtype=np.int64)
    state = np.zeros(n, dtype=np.int8)  # 0 free, 1 frontier, 2 in forest
    frontier = np.empty(n, dtype=np.int64)
    size = 0
    for row in range(ny):
        for col in range(nx):
            if row == 0 or row == ny - 1 or col == 0 or col == nx - 1:
                state[row * nx + col] = 2
    for row in range(1, ny - 1):
        for col in range(1, nx - 1):
            if row == 1 or row == ny - 2 or col == 1 or col == nx - 2:
                i = row * nx + col
                state[i] = 1
                frontier[size] = i
                size += 1
    cand = np.empty(8, dtype=np.int64)
    while size > 0:
        t = _below(rng, size)
        i = frontier[t]
        size -= 1
        frontier[t] = frontier[size]
        count = 0
        for d in range(8):
            drow = DIR_DROW[d]
            dcol = DIR_DCOL[d]
            j = i + drow * nx + dcol
            if state[j] != 2:
                continue
            if crosses(rec, i, drow, dcol, nx):
                continue
            cand[count] = j
            count += 1
        rec[i] = cand[_below(rng, count)]
        state[i] = 2
        row = i // nx
        col = i - row * nx
        for d in range(8):
            r2 = row + DIR_DROW[d]
            c2 = col + DIR_DCOL[d]
            if r2 <= 0 or r2 >= ny - 1 or c2 <= 0 or c2 >= nx - 1:
                continue
            j = r2 * nx + c2
            if state[j] == 0:
                state[j] = 1
                frontier[size] = j
                size += 1
    return rec
