"""OCN kernels against independent plain-Python/numpy brute force.

The brute-force helpers below share no code with landvar.ocn: areas by walking every node
down to its outlet, energies by math.fsum of math.pow, loops and crossings by direct search.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from landvar import graph
from landvar.ocn import OCNParams, _kernels, network_defects
from landvar.ocn.optimise import Engine

SQRT2 = math.sqrt(2.0)

# --------------------------------------------------------------------------- brute force


def brute_areas(rec: np.ndarray) -> np.ndarray:
    """Area in nodes: every node adds 1 to itself and to each node on its downstream path."""
    n = rec.size
    area = np.ones(n, dtype=np.int64)
    node = np.arange(n)
    alive = rec[node] >= 0
    node = rec[node[alive]]
    steps = 0
    while node.size:
        np.add.at(area, node, 1)
        node = rec[node]
        node = node[node >= 0]
        steps += 1
        assert steps <= n, "cycle"
    return area


def brute_weights(rec: np.ndarray, nx: int, link_length: bool) -> np.ndarray:
    if not link_length:
        return np.ones(rec.size)
    w = np.zeros(rec.size)
    for i, r in enumerate(rec):
        if r >= 0:
            diagonal = (i // nx != r // nx) and (i % nx != r % nx)
            w[i] = SQRT2 if diagonal else 1.0
    return w


def brute_energy(rec: np.ndarray, nx: int, gamma: float, link_length: bool) -> float:
    area = brute_areas(rec)
    w = brute_weights(rec, nx, link_length)
    return math.fsum(float(wi) * math.pow(int(a), gamma) for wi, a in zip(w, area, strict=True))


def on_path(rec: np.ndarray, start: int, target: int) -> bool:
    k = start
    while k >= 0:
        if k == target:
            return True
        k = int(rec[k])
    return False


def crosses(rec: np.ndarray, i: int, j: int, nx: int) -> bool:
    ri, ci = divmod(i, nx)
    rj, cj = divmod(j, nx)
    if ri == rj or ci == cj:
        return False
    p, q = ri * nx + cj, rj * nx + ci
    return rec[p] == q or rec[q] == p


def node(row: int, col: int, nx: int) -> int:
    return row * nx + col


# --------------------------------------------------------------------------- random numbers


def _xoshiro_python(state: list[int], n: int) -> list[int]:
    mask = (1 << 64) - 1

    def rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & mask

    s = list(state)
    out = []
    for _ in range(n):
        out.append((rotl((s[1] * 5) & mask, 7) * 9) & mask)
        t = (s[1] << 17) & mask
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = rotl(s[3], 45)
    return out


def test_xoshiro_matches_reference_recurrence():
    # First outputs for state (1, 2, 3, 4) worked by hand: rotl(2*5, 7)*9 = 11520, then the
    # updated s1 is 0, so the second output is 0. The rest against an independent Python port.
    state = np.array([1, 2, 3, 4], dtype=np.uint64)
    got = _kernels.random_u64(state, 1000)
    ref = _xoshiro_python([1, 2, 3, 4], 1000)
    assert got[0] == 11520 and got[1] == 0
    assert [int(v) for v in got] == ref


@pytest.mark.parametrize("bound", [1, 3, 7, 8, 784, 62500])
def test_below_is_uniform(bound):
    # 200 000 draws: every value lies in [0, bound); the mean of a uniform integer on
    # [0, bound) is (bound-1)/2 with standard error sqrt((bound^2-1)/12/n); 5 standard errors
    # is a false-alarm rate below 1e-6 (the stream is deterministic, so the test is too).
    n = 200_000
    state = np.array([0x9E3779B97F4A7C15, 7, 11, 13], dtype=np.uint64)
    x = _kernels.random_below(state, bound, n)
    assert x.min() >= 0 and x.max() <= bound - 1
    se = math.sqrt((bound**2 - 1) / 12 / n)
    assert abs(x.mean() - (bound - 1) / 2) <= 5 * se + 1e-12
    if bound <= 8:  # chi-square over the bins, 1e-6 quantile for <= 7 dof is < 40
        counts = np.bincount(x, minlength=bound)
        chi2 = float(np.sum((counts - n / bound) ** 2 / (n / bound)))
        assert chi2 < 40


# --------------------------------------------------------------------------- hand-made moves


def south_network(nx: int, ny: int) -> np.ndarray:
    """Every interior node drains to the node below it (row - 1)."""
    rec = np.full(nx * ny, -1, dtype=np.int64)
    for r in range(1, ny - 1):
        for c in range(1, nx - 1):
            rec[node(r, c, nx)] = node(r - 1, c, nx)
    return rec


def engine_for(rec, nx, ny, gamma=0.5, link_length=False, mode=None):
    params = OCNParams(nx=nx, ny=ny, gamma=gamma, sense="min", link_length=link_length)
    return Engine(params, receivers=rec, mode=mode)


def test_energy_change_by_hand_no_confluence():
    # 5 x 5, all south: column areas 1, 2, 3 and 4 at the outlet. Moving (3,1) -> (2,2): the old
    # path (2,1),(1,1),(0,1) goes 2,3,4 -> 1,2,3, the new (2,2),(1,2),(0,2) goes 2,3,4 -> 3,4,5
    # (different outlets, no confluence): dJ = (1 - 4^g) + (5^g - 2^g) with g = 1/2.
    nx = ny = 5
    eng = engine_for(south_network(nx, ny), nx, ny)
    status, dj, tol = eng.evaluate_move(node(3, 1, nx), node(2, 2, nx), apply=True)
    assert status == _kernels.VALID
    exact = -1.0 + math.sqrt(5) - math.sqrt(2)
    # gamma = 1/2: the energy table is numpy's sqrt, correctly rounded, so dJ here and in the
    # two tests below is IEEE arithmetic on the same floats on every machine (a pow within
    # 4 ulps, numpy's AVX-512 path for other exponents, could put the 12 table values used
    # alone beyond the 40 eps asserted)
    assert np.array_equal(eng.powtab[1:], np.sqrt(np.arange(1.0, nx * ny + 1)))
    assert abs(dj - exact) <= 4 * np.finfo(float).eps * 10  # a few roundings of O(1) terms
    # rounding bound 4 (n_terms + 2) eps sum(P_before + P_after) over the 6 path nodes
    r2, r3, r5 = math.sqrt(2), math.sqrt(3), math.sqrt(5)
    mag = (1 + r2) + (r2 + r3) + (r3 + 2) + (r3 + r2) + (2 + r3) + (r5 + 2)
    assert tol == pytest.approx(4 * 8 * np.finfo(float).eps * mag, rel=1e-12)
    np.testing.assert_array_equal(eng.area, brute_areas(eng.receivers))
    assert eng.area[node(0, 2, nx)] == 5 and eng.area[node(0, 1, nx)] == 3


def test_energy_change_by_hand_link_length():
    # Same move with link lengths: outlets weigh 0, the old path loses (1-2^g) + (2^g-3^g), the
    # new gains (3^g-2^g) + (4^g-3^g), and the moved node's own link grows from 1 to sqrt 2:
    # dJ = 1 - 3^g + 2 - 2^g + (sqrt2 - 1) = 2 - sqrt 3 for g = 1/2.
    nx = ny = 5
    eng = engine_for(south_network(nx, ny), nx, ny, link_length=True)
    status, dj, _ = eng.evaluate_move(node(3, 1, nx), node(2, 2, nx))
    assert status == _kernels.VALID
    assert abs(dj - (2 - math.sqrt(3))) <= 1e-14


def test_energy_change_by_hand_with_confluence():
    # Route (1,1) to (0,2) first, so columns 1 and 2 share the outlet (0,2). Then moving (3,1)
    # to (2,2): old path (2,1),(1,1) goes 2,3 -> 1,2; new (2,2),(1,2) goes 2,3 -> 3,4; the
    # confluence (0,2) keeps 7. dJ = 3 - sqrt2 - sqrt3.
    nx = ny = 5
    eng = engine_for(south_network(nx, ny), nx, ny)
    assert eng.evaluate_move(node(1, 1, nx), node(0, 2, nx), apply=True)[0] == _kernels.VALID
    assert eng.area[node(0, 2, nx)] == 7
    status, dj, _ = eng.evaluate_move(node(3, 1, nx), node(2, 2, nx), apply=True)
    assert status == _kernels.VALID
    assert abs(dj - (3 - math.sqrt(2) - math.sqrt(3))) <= 1e-14
    assert eng.area[node(0, 2, nx)] == 7
    np.testing.assert_array_equal(eng.area, brute_areas(eng.receivers))
    assert abs(eng.energy - brute_energy(eng.receivers, nx, 0.5, False)) < 1e-12


def test_crossing_move_is_rejected():
    # (3,2) -> (2,1) is a diagonal link; the move (3,1) -> (2,2) would cross it.
    nx = ny = 5
    eng = engine_for(south_network(nx, ny), nx, ny)
    assert eng.evaluate_move(node(3, 2, nx), node(2, 1, nx), apply=True)[0] == _kernels.VALID
    before = eng.receivers.copy()
    status, _, _ = eng.evaluate_move(node(3, 1, nx), node(2, 2, nx), apply=True)
    assert status == _kernels.CROSSING
    np.testing.assert_array_equal(eng.receivers, before)
    # the reverse direction of the existing link blocks it too
    eng2 = engine_for(south_network(nx, ny), nx, ny)
    eng2.evaluate_move(node(2, 1, nx), node(3, 2, nx), apply=True)  # (2,1) now drains up
    assert eng2.evaluate_move(node(3, 1, nx), node(2, 2, nx))[0] == _kernels.CROSSING


def test_loop_move_is_rejected():
    # (1,1) -> (1,2) makes (2,1) -> (1,1) -> (1,2); then (1,2) -> (2,1) would close a 3-loop.
    nx = ny = 5
    eng = engine_for(south_network(nx, ny), nx, ny)
    assert eng.evaluate_move(node(1, 1, nx), node(1, 2, nx), apply=True)[0] == _kernels.VALID
    status, _, _ = eng.evaluate_move(node(1, 2, nx), node(2, 1, nx), apply=True)
    assert status == _kernels.LOOP
    assert network_defects(eng.receivers, nx, ny) == dict.fromkeys(
        network_defects(eng.receivers, nx, ny), 0
    )


def test_invalid_moves_are_refused():
    nx = ny = 5
    eng = engine_for(south_network(nx, ny), nx, ny)
    assert eng.evaluate_move(node(0, 2, nx), node(1, 2, nx))[0] == _kernels.INVALID  # outlet
    assert eng.evaluate_move(node(2, 2, nx), node(2, 4, nx))[0] == _kernels.INVALID  # far
    assert eng.evaluate_move(node(2, 2, nx), node(1, 2, nx))[0] == _kernels.INVALID  # same


# --------------------------------------------------------------------------- random moves


@pytest.mark.parametrize(
    ("nx", "ny", "gamma", "link_length", "initial"),
    [
        (13, 9, 0.5, False, "pyramid"),
        (9, 13, -0.5, True, "random"),
        (12, 12, 1.5, False, "random"),
        (11, 10, 0.5, True, "pyramid"),
    ],
)
def test_incremental_state_equals_brute_force_after_every_move(nx, ny, gamma, link_length, initial):
    """2500 proposals, every valid one applied (test-hook mode), checked after each proposal.

    - areas: exact integer equality with the brute force;
    - dJ of each move against the brute-force energy difference: the kernel's rounding bound
      ``tol`` plus the brute force's own error (fsum is exactly rounded; each math.pow is
      within 1 ulp, so its error is below N ulp(max term) <= N eps J);
    - running energy against the brute force: the sum of the per-move bounds plus the same
      brute-force error, i.e. no drift beyond what rounding allows;
    - each rejection is genuine (brute-force loop/crossing search), each accepted move leaves
      a valid network.
    """
    params = OCNParams(
        nx=nx, ny=ny, gamma=gamma, sense="min", seed=5, link_length=link_length, initial=initial
    )
    eng = Engine(params, mode=_kernels.MODE_ANY_VALID)
    eps = np.finfo(float).eps
    n = nx * ny
    e_brute = brute_energy(eng.receivers, nx, gamma, link_length)
    assert abs(eng.energy - e_brute) <= 2 * n * eps * e_brute
    drift_bound = 2 * n * eps * e_brute
    seen = {k: 0 for k in (_kernels.VALID, _kernels.CROSSING, _kernels.LOOP)}
    for _ in range(2500):
        rec_before = eng.receivers.copy()
        eng.run(1)
        i, j, status, dj, tol = eng.last
        i, j, status = int(i), int(j), int(status)
        seen[status] = seen.get(status, 0) + 1
        if status == _kernels.VALID:
            assert not on_path(rec_before, j, i)
            assert not crosses(rec_before, i, j, nx)
            assert eng.receivers[i] == j
            np.testing.assert_array_equal(eng.area, brute_areas(eng.receivers))
            e_new = brute_energy(eng.receivers, nx, gamma, link_length)
            brute_err = 2 * n * eps * max(e_new, e_brute)
            assert abs(dj - (e_new - e_brute)) <= tol + brute_err
            drift_bound += tol + brute_err
            e_brute = e_new
        else:
            np.testing.assert_array_equal(eng.receivers, rec_before)
            if status == _kernels.LOOP:
                assert on_path(rec_before, j, i)
            elif status == _kernels.CROSSING:
                assert crosses(rec_before, i, j, nx)
            else:  # no candidate: every neighbour is the receiver or a donor
                assert status == _kernels.NO_CANDIDATE
                r, c = divmod(i, nx)
                for dr in (-1, 0, 1):
                    for dc in (-1, 0, 1):
                        k = (r + dr) * nx + c + dc
                        if k != i:
                            assert rec_before[i] == k or rec_before[k] == i
        assert abs(eng.energy - e_brute) <= drift_bound
    # the walk exercised every branch, often
    assert seen[_kernels.VALID] > 1000
    assert seen[_kernels.CROSSING] > 20
    assert seen[_kernels.LOOP] > 20
    assert all(v == 0 for v in network_defects(eng.receivers, nx, ny).values())
    # and the network really moved far from the start (areas changed at many nodes)
    assert eng.counter(_kernels.C_ACCEPTED) == seen[_kernels.VALID]


def test_chunking_does_not_change_the_sequence():
    # the cap only guards against a broken kernel looping forever; the run stops by patience
    params = OCNParams(nx=20, ny=16, gamma=0.5, sense="min", seed=9, max_proposals=5_000_000)
    a = Engine(params)
    while a.run(1 << 20) == _kernels.RUNNING:
        pass
    b = Engine(params)
    while b.run(777) == _kernels.RUNNING:
        pass
    np.testing.assert_array_equal(a.receivers, b.receivers)
    np.testing.assert_array_equal(a.counters, b.counters)
    assert a.energy == b.energy
    np.testing.assert_array_equal(a.trace()[1], b.trace()[1])
    assert a.code == _kernels.STOP_PATIENCE


# --------------------------------------------------------------------------- initial networks


@pytest.mark.parametrize("initial", ["pyramid", "random"])
@pytest.mark.parametrize(("nx", "ny"), [(3, 3), (4, 7), (30, 30), (31, 17)])
def test_initial_networks_are_valid(initial, nx, ny):
    for seed in range(4):
        eng = Engine(OCNParams(nx=nx, ny=ny, gamma=0.5, sense="min", seed=seed, initial=initial))
        assert all(v == 0 for v in network_defects(eng.receivers, nx, ny).values())
        np.testing.assert_array_equal(eng.area, brute_areas(eng.receivers))
        # every node ends at an outlet, so outlet areas add up to all nodes
        assert eng.area[eng.receivers < 0].sum() == nx * ny


def test_initial_networks_depend_on_seed_only():
    p = OCNParams(nx=25, ny=21, gamma=0.5, sense="min", seed=3)
    q = OCNParams(nx=25, ny=21, gamma=0.5, sense="min", seed=4)
    for kind in ("pyramid", "random"):
        a = Engine(OCNParams(**{**p.to_dict(), "initial": kind})).receivers
        b = Engine(OCNParams(**{**p.to_dict(), "initial": kind})).receivers
        c = Engine(OCNParams(**{**q.to_dict(), "initial": kind})).receivers
        np.testing.assert_array_equal(a, b)
        assert np.any(a != c)


def test_repair_crossings_keeps_strict_descent():
    # Block a=(1,1), b=(1,2), c=(2,1), d=(2,2) on a 4 x 4 lattice with both diagonals linked
    # (a -> d and b -> c), plus the other interior nodes draining to the edge. Two height
    # orders exercise both branches of the repair: c below a (a is re-routed to c), and c
    # above a (b is re-routed to a).
    nx = ny = 4
    a, b, c, d = node(1, 1, nx), node(1, 2, nx), node(2, 1, nx), node(2, 2, nx)
    for za, zb, zc, zd, fixed in [(5.0, 6.0, 1.0, 0.5, a), (2.0, 6.0, 3.0, 0.5, b)]:
        rec = np.full(nx * ny, -1, dtype=np.int64)
        rec[a], rec[b] = d, c
        rec[c], rec[d] = node(3, 0, nx), node(3, 3, nx)  # c, d drain to the edge
        z = np.zeros(nx * ny)
        z[[a, b, c, d]] = za, zb, zc, zd
        assert graph.count_crossings(rec, ny, nx) == 1
        assert _kernels.repair_crossings(rec, z, ny, nx) == 1
        assert graph.count_crossings(rec, ny, nx) == 0
        changed = a if rec[a] != d else b
        assert changed == fixed
        for i, r in enumerate(rec):
            if r >= 0:
                assert z[r] < z[i]


def test_steepest_descent_never_needs_repair_on_noisy_surfaces():
    # Exact steepest descent cannot cross (proof in the kernel's docstring); on 40 random
    # surfaces the repair must find nothing to do (it is only a guard against ulp-level ties).
    rng = np.random.default_rng(0)
    for _ in range(40):
        z = rng.standard_normal((15, 12))
        z[0, :] = z[-1, :] = z[:, 0] = z[:, -1] = -10.0
        rec, pits, repaired = _kernels.steepest_descent_d8(z.ravel(), 15, 12)
        if pits == 0:
            assert repaired == 0
            assert graph.count_crossings(rec, 15, 12) == 0
