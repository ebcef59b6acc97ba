"""The dual (network) test: is a steady state's drainage network a local optimum of Σ a^(1−m)?

The paper's dual functional ``J[a] = ∫ a^(1−m)`` (eq. OCN_D0) has, by its second variation,
minima for m < 1 and maxima for m > 1 (§4.3, §5). On a lattice the natural perturbation of a
single-receiver network is the OCN move: reroute one node's link to another of its 8 neighbours,
rejecting moves that close a loop or cross an existing diagonal link. This module applies such
moves one at a time to the *unchanged* network (each trial is reverted), recomputes the areas
along the two affected paths, and reports the fraction of moves that increase ``Σ a^(1−m)``:
≈ 1 at a local minimum, ≈ 0 at a local maximum.

Area convention: ``source`` is each node's own contribution (default: 1 on routed nodes, 0 on
outlets, i.e. the LEM's cell areas in units of dx²; pass ones everywhere for the authors' OCN,
which also counts outlet nodes). ``include_outlets`` adds the outlets' terms to the sum (OCN);
by default only routed (interior) nodes carry area, as in ``Σ cell_area a^(1−m)``. Because the
exponent acts on a ratio, the unit of area does not change any sign.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar import graph
from landvar.grid import check_real, check_spacing
from landvar.variational.lattice import as_field


def _as_receivers(receivers: ArrayLike, shape: tuple[int, int]) -> NDArray[np.int64]:
    rec = np.asarray(receivers)
    if rec.dtype.kind not in "iu":
        raise ValueError(f"receivers must be an integer array, got dtype {rec.dtype}")
    ny, nx = shape
    rec = np.ascontiguousarray(rec, dtype=np.int64).ravel()
    if rec.size != ny * nx:
        raise ValueError(f"receivers has {rec.size} entries, shape {shape} needs {ny * nx}")
    if np.any((rec < -1) | (rec >= rec.size)):
        raise ValueError("receivers must be flat node indices or -1")
    i = np.nonzero(rec >= 0)[0]
    dr = rec[i] // nx - i // nx
    dc = rec[i] % nx - i % nx
    if np.any((np.abs(dr) > 1) | (np.abs(dc) > 1) | ((dr == 0) & (dc == 0))):
        raise ValueError("receivers must be one of the 8 neighbours of each routed node")
    order = graph.topological_order(rec)
    if order.size != rec.size:
        raise ValueError("receivers contain a cycle")
    return rec


def d8_receivers(elevation: ArrayLike, dx: float) -> NDArray[np.int64]:
    """Steepest-descent (D8) receiver of every interior node [flat index]; -1 on the edges.

    Slope to a neighbour is drop / distance (dx or √2 dx); the first of exactly tied
    directions (E, NE, N, NW, W, SW, S, SE) wins. Raises ValueError at an interior pit.
    """
    h = as_field(elevation, "elevation")
    if h.ndim != 2:
        raise ValueError("elevation must be a 2-D array")
    dx = check_spacing(dx)
    ny, nx = h.shape
    core = h[1:-1, 1:-1]
    best = np.zeros(core.shape)
    recv = np.full(core.shape, -1, dtype=np.int64)
    rows, cols = np.meshgrid(np.arange(1, ny - 1), np.arange(1, nx - 1), indexing="ij")
    for d in range(8):
        dr, dc = int(graph.DIR_DROW[d]), int(graph.DIR_DCOL[d])
        nb = h[1 + dr : ny - 1 + dr, 1 + dc : nx - 1 + dc]
        slope = (core - nb) / (dx * (np.sqrt(2.0) if dr and dc else 1.0))
        better = slope > best
        best = np.where(better, slope, best)
        recv = np.where(better, (rows + dr) * nx + cols + dc, recv)
    if np.any(recv < 0):
        raise ValueError(f"elevation has {int(np.sum(recv < 0))} interior pit(s) or flat(s)")
    out = np.full((ny, nx), -1, dtype=np.int64)
    out[1:-1, 1:-1] = recv
    return out.ravel()


def network_areas(receivers: ArrayLike, shape: tuple[int, int], source: ArrayLike | None = None):
    """Accumulated area of a single-receiver network (units of ``source``; default node counts
    with 0 on outlets)."""
    rec = _as_receivers(receivers, shape)
    src = _default_source(rec) if source is None else _as_source(source, rec)
    return graph.accumulate_single(graph.topological_order(rec), rec, src)


def _default_source(rec: NDArray[np.int64]) -> NDArray[np.float64]:
    return (rec >= 0).astype(np.float64)


def _as_source(source: ArrayLike, rec: NDArray[np.int64]) -> NDArray[np.float64]:
    src = np.ascontiguousarray(source, dtype=np.float64).ravel()
    if src.size != rec.size or not np.all(np.isfinite(src)) or np.any(src < 0):
        raise ValueError("source must be a finite non-negative array with one value per node")
    return src


def dual_test(
    receivers: ArrayLike,
    shape: tuple[int, int],
    m: float,
    n_trials: int = 2000,
    seed: int = 0,
    source: ArrayLike | None = None,
    include_outlets: bool = False,
    exhaustive: bool = False,
    link_length: bool = False,
) -> dict[str, object]:
    """Fraction of single-link reroutes that increase ``E = Σ A^(1−m)``.

    Parameters
    ----------
    receivers : array_like of int, shape (ny*nx,) or (ny, nx)
        Single-receiver network (flat indices, -1 on outlets).
    shape : (ny, nx)
        Lattice shape.
    m : float
        Erosion exponent; the exponent of the sum is γ = 1 − m (any real: OCNs with γ > 1,
        i.e. m < 0, are allowed).
    n_trials : int
        Number of *valid* reroutes to sample (loop-closing and crossing moves are rejected
        and not counted).
    seed : int
        Seed of the proposals (node uniform among routed nodes, direction uniform of 8).
    source, include_outlets : see the module docstring.
    exhaustive : bool
        Try every (node, direction) pair instead of sampling.
    link_length : bool
        Weight each term by its node's link length, ``E = Σ L A^(1−m)`` (L = 1 or √2 lattice
        units; the OCN's ``link_length`` energy).

    Returns
    -------
    dict
        ``energy`` E, ``n_valid``, ``n_loop``, ``n_cross`` (rejected moves), ``frac_increase``,
        ``frac_decrease``, ``frac_zero`` (neutral moves, e.g. between two outlets when outlets
        are not in the sum), ``frac_increase_nonneutral`` (increases among the moves that change
        E), ``median_rel_change`` (median ΔE/E), ``deltas``
        (ΔE of each valid trial, in trial order), ``trial_nodes`` and ``trial_receivers`` (the
        node and its new receiver of each valid trial), ``n_crossings_initial`` (2x2 blocks whose
        two diagonals are links in the given network).
    """
    shape = (int(shape[0]), int(shape[1]))
    rec = _as_receivers(receivers, shape)
    m = check_real(m, "m")
    if not isinstance(n_trials, int) or n_trials < 1:
        raise ValueError(f"n_trials must be a positive integer, got {n_trials!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    gamma = 1.0 - m
    src = _default_source(rec) if source is None else _as_source(source, rec)
    area = graph.accumulate_single(graph.topological_order(rec), rec, src)
    in_sum = np.ones(rec.size, dtype=bool) if include_outlets else rec >= 0
    routed = np.nonzero(rec >= 0)[0]
    if routed.size == 0:
        raise ValueError("the network has no routed nodes")
    ny, nx = shape
    if exhaustive:
        nodes = np.repeat(routed, 8)
        dirs = np.tile(np.arange(8, dtype=np.int64), routed.size)
        status, delta = graph.reroute_deltas(
            rec, area, in_sum, gamma, nodes, dirs, ny, nx, nodes.size, link_length
        )
    else:
        rng = np.random.default_rng(int(seed))
        parts = []
        valid = 0
        while valid < n_trials:
            batch = 4 * (n_trials - valid) + 64
            nb = routed[rng.integers(0, routed.size, batch)]
            db = rng.integers(0, 8, batch).astype(np.int64)
            st, de = graph.reroute_deltas(
                rec, area, in_sum, gamma, nb, db, ny, nx, n_trials - valid, link_length
            )
            reached = st >= 0
            parts.append((nb[reached], db[reached], st[reached], de[reached]))
            valid += int(np.sum(st == graph.VALID))
        nodes, dirs, status, delta = (np.concatenate(x) for x in zip(*parts, strict=True))
    ok = status == graph.VALID
    d = delta[ok]
    weight = graph.link_weights(rec, nx) if link_length else np.ones(rec.size)
    energy = float(np.sum(weight[in_sum] * _terms(area[in_sum], gamma)))
    n_valid = int(ok.sum())
    return {
        "energy": energy,
        "n_valid": n_valid,
        "n_loop": int(np.sum(status == graph.LOOP)),
        "n_cross": int(np.sum(status == graph.CROSSING)),
        "frac_increase": float(np.sum(d > 0) / n_valid) if n_valid else float("nan"),
        "frac_decrease": float(np.sum(d < 0) / n_valid) if n_valid else float("nan"),
        "frac_zero": float(np.sum(d == 0) / n_valid) if n_valid else float("nan"),
        "frac_increase_nonneutral": _fraction(int(np.sum(d > 0)), int(np.sum(d != 0))),
        "median_rel_change": float(np.median(d) / energy) if n_valid else float("nan"),
        "deltas": d,
        "trial_nodes": nodes[ok],
        "trial_receivers": _neighbour(nodes[ok], dirs[ok], nx),
        "n_crossings_initial": int(graph.count_crossings(rec, ny, nx)),
    }


def _neighbour(nodes: NDArray[np.int64], dirs: NDArray[np.int64], nx: int) -> NDArray[np.int64]:
    return nodes + graph.DIR_DROW[dirs] * nx + graph.DIR_DCOL[dirs]


def _fraction(num: int, den: int) -> float:
    return num / den if den else float("nan")


def _terms(area: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
    """``A^gamma`` with the kernel's convention at A = 0 (0, 1 or inf for γ >, =, < 0)."""
    out = np.empty_like(area)
    pos = area > 0.0
    out[pos] = area[pos] ** gamma
    out[~pos] = 1.0 if gamma == 0.0 else (0.0 if gamma > 0.0 else np.inf)
    return out


def network_energy(
    receivers: ArrayLike,
    shape: tuple[int, int],
    m: float,
    source: ArrayLike | None = None,
    include_outlets: bool = False,
) -> float:
    """``E = Σ A^(1−m)`` of a network (the quantity :func:`dual_test` perturbs)."""
    shape = (int(shape[0]), int(shape[1]))
    rec = _as_receivers(receivers, shape)
    m = check_real(m, "m")
    area = network_areas(rec, shape, source)
    in_sum = np.ones(rec.size, dtype=bool) if include_outlets else rec >= 0
    return float(np.sum(_terms(area[in_sum], 1.0 - m)))


def greedy_distance(
    receivers: ArrayLike, shape: tuple[int, int], m: float, seed: int = 0, sweeps: int = 40
) -> dict[str, object]:
    """How far a network is from the nearest local optimum reached by greedy single-link moves.

    The OCN optimiser (:class:`landvar.ocn.optimise.Engine`, greedy, the paper's moves) starts
    from ``receivers`` and accepts every strictly improving reroute of ``J = Σ A^(1−m)``
    (minimised for m < 1, maximised for m > 1; the OCN's convention: every node counts one unit
    of area, outlets included) until ``sweeps × N_interior`` consecutive proposals fail. An
    exhaustive scan of the result then counts the improving moves that are left (0 at a strict
    local optimum).

    Returns
    -------
    dict
        ``moves`` (strict improvements accepted), ``changed_fraction`` (interior nodes whose
        receiver differs at the end), ``rel_energy_change`` ((J_end − J_start)/|J_start|) and
        ``remaining`` (improving single-link moves of the end network); ``end`` the end
        network (receivers, int64).
    """
    from landvar.ocn._kernels import RUNNING
    from landvar.ocn.optimise import Engine
    from landvar.ocn.params import OCNParams

    shape = (int(shape[0]), int(shape[1]))
    rec = _as_receivers(receivers, shape)
    m = check_real(m, "m")
    if m == 1.0:
        raise ValueError("m = 1: every reroute is neutral, there is no optimum to walk to")
    if not isinstance(sweeps, int) or sweeps < 1:
        raise ValueError(f"sweeps must be a positive integer, got {sweeps!r}")
    ny, nx = shape
    sense = "min" if m < 1.0 else "max"
    params = OCNParams(
        nx=nx,
        ny=ny,
        gamma=1.0 - m,
        sense=sense,
        seed=int(seed),
        patience=sweeps * max((nx - 2) * (ny - 2), 1),
    )
    engine = Engine(params, receivers=rec)
    while engine.run(1 << 20) == RUNNING:
        pass
    result = engine.result()
    inner = rec >= 0
    scan = dual_test(
        result.receivers, shape, m, exhaustive=True, source=np.ones(rec.size), include_outlets=True
    )
    # improvements above the rounding of a sum of ~N terms (the OCN's own acceptance bound is
    # of this order), so that exactly neutral moves that round to ±1 ulp are not counted
    gain = -scan["deltas"] if sense == "min" else scan["deltas"]
    remaining = int(np.sum(gain > 1e-12 * abs(scan["energy"])))
    return {
        "moves": float(result.improved),
        "changed_fraction": float(np.mean(result.receivers[inner] != rec[inner])),
        "rel_energy_change": (result.energy - result.initial_energy) / abs(result.initial_energy),
        "remaining": float(remaining),
        "end": result.receivers,
    }
