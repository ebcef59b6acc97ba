"""OCN optimiser: invariants, the four gamma/sense regimes, determinism, validation, files.

Regime statistics (all on interior nodes, see landvar.ocn.stats):

- R = mean D8 path length / mean D8 distance to the perimeter. R = 1 exactly for shortest
  paths; trees wander a little (R ~ 1.1); winding spiral-like paths have R >> 1.
- beta, r^2: exceedance exponent P(A >= x) ~ x^-beta by the fixed procedure of
  landvar.ocn.stats (range 2 .. side - 2 nodes) and the r^2 of that log-log fit. Branching
  trees aggregate area hierarchically: a clean power law (r^2 >= 0.95) with beta ~ 0.4-0.7.
  Parallel shortest paths have no aggregation (beta > 1, r^2 < 0.7); winding paths hold
  long chains of all sizes (beta < 0.3).

Measured while writing these tests (``python benchmarks/bench_ocn.py --regimes``: seeds 0-4,
both initial networks, 30/50/100 nodes): tree-like cases (0.5 min, -0.5 max) R 1.077-1.314,
beta 0.42-0.67, r^2 >= 0.966; gamma = 1.5 min R 1.000-1.003, r^2 <= 0.67; gamma = -0.5 min
R 4.4-46 (4.4 on 100^2 from the pyramid, where the greedy stops early; 11-46 on 30^2); the
wrong sense for gamma > 0 (maximising) gives R 56-150. Each threshold below sits between the
regimes with a wide margin, and each test checks that a contrasting regime falls on the other
side, so the statistic can fail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from landvar import io
from landvar.ocn import (
    OCNParams,
    OCNResult,
    network_defects,
    optimise,
    path_length_ratio,
)
from landvar.ocn.optimise import Engine
from landvar.ocn.stats import areas

CAP = 20_000_000  # guard against a broken kernel looping forever; runs stop by patience


def run(nx, ny, gamma, sense, seed=0, **kw) -> OCNResult:
    return optimise(
        OCNParams(nx=nx, ny=ny, gamma=gamma, sense=sense, seed=seed, max_proposals=CAP, **kw)
    )


def valid(result: OCNResult) -> bool:
    return all(
        v == 0
        for v in network_defects(result.receivers, result.params.nx, result.params.ny).values()
    )


def tree_like(result: OCNResult) -> bool:
    fit = result.exceedance_fit()
    return (
        1.03 < result.path_length_ratio() < 1.5
        and 0.35 <= fit.beta <= 0.75
        and fit.r_squared >= 0.95
    )


# --------------------------------------------------------------------------- invariants


@pytest.mark.parametrize(
    "kw",
    [
        dict(nx=30, ny=30, gamma=0.5, sense="min"),
        dict(nx=23, ny=37, gamma=-0.5, sense="max", initial="random"),
        dict(nx=30, ny=20, gamma=-0.5, sense="min", link_length=True),
        dict(nx=25, ny=25, gamma=1.5, sense="min", initial="random"),
        dict(nx=20, ny=20, gamma=0.5, sense="min", schedule="geometric", t0=2.0, cooling=0.7),
        dict(nx=3, ny=3, gamma=0.5, sense="min"),
    ],
)
def test_invariants_after_optimisation(kw):
    r = run(**kw)
    nx, ny = r.params.nx, r.params.ny
    # every node drains to an outlet, no cycles, D8 neighbours only, no crossing diagonals
    assert valid(r)
    assert r.stop_reason == "patience"
    # areas are the node counts of the final network; outlets collect every node
    np.testing.assert_array_equal(r.area, areas(r.receivers))
    assert r.area[r.receivers < 0].sum() == nx * ny
    # reported energy is a full recomputation: compare with fsum over the geometry's weights
    # (1 or sqrt 2 per link, 0 at outlets, or all 1); a plain sum of N <= 851 terms is within
    # N eps ~ 2e-13 relative of the exact one, so rel 1e-12 is a safe bound
    idx = np.arange(nx * ny)
    rec = r.receivers
    diagonal = (rec >= 0) & (idx // nx != rec // nx) & (idx % nx != rec % nx)
    w = np.where(rec < 0, 0.0, np.where(diagonal, math.sqrt(2), 1.0))
    if not r.params.link_length:
        w = np.ones(nx * ny)
    exact = math.fsum(
        float(wi) * math.pow(int(a), r.params.gamma) for wi, a in zip(w, r.area, strict=True)
    )
    assert r.energy == pytest.approx(exact, rel=1e-12)
    # the running energy accumulates one rounding bound 4 (n + 2) eps mag per accepted move
    # (n <= path lengths ~ 100, mag ~ a few J): over <= 1e4 moves that is <= ~1e-9 J
    assert r.trace_energy[-1] == pytest.approx(r.energy, rel=1e-9)
    assert r.trace_proposals[0] == 0 and r.trace_proposals[-1] == r.proposals
    assert r.accepted <= r.evaluated <= r.proposals
    assert r.evaluated + r.rejected_crossing + r.rejected_loop <= r.proposals


def test_greedy_trace_is_monotone_and_accepts_only_improvements():
    for sense, direction in (("min", -1), ("max", 1)):
        r = run(40, 40, 0.5 if sense == "min" else -0.5, sense, seed=2)
        steps = np.diff(r.trace_energy) * direction
        assert np.all(steps >= 0)  # each sample is after some strict improvements or none
        assert (r.energy - r.initial_energy) * direction > 0
        assert r.improved == r.accepted
        assert r.trace_accepted[-1] == r.accepted and r.trace_accepted[0] == 0


def test_annealing_accepts_worse_moves_then_freezes():
    # Hot start: T0 = 5 is of the order of a single move's |dJ| at gamma = 0.5, so Metropolis
    # accepts worsening moves (accepted > improved); cooling 0.8 per sweep freezes it, and the
    # patience rule stops it like a greedy run.
    r = run(30, 30, 0.5, "min", seed=1, schedule="geometric", t0=5.0, cooling=0.8)
    assert valid(r)
    assert r.accepted > r.improved > 0
    assert r.stop_reason == "patience"
    assert np.any(np.diff(r.trace_energy) > 0)  # energy went up at times
    assert r.energy < r.initial_energy


# --------------------------------------------------------------------------- regimes


@pytest.fixture(scope="module")
def minimised_spiral():
    # Fig. 3c set-up: 30 x 30 from a random loop-less network, gamma < 0 *minimised*
    return run(30, 30, -0.5, "min", seed=0, initial="random")


def test_gamma_half_minimised_is_tree_like_on_100x100():
    r = run(100, 100, 0.5, "min", seed=0)
    fit = r.exceedance_fit()
    ratio = r.path_length_ratio()
    # tree: paths a little longer than the shortest (1.03 < R < 1.5; measured 1.08), and a
    # clean power-law exceedance with a tree exponent (measured beta 0.49, r^2 0.997)
    assert 1.03 < ratio < 1.5, ratio
    assert 0.35 <= fit.beta <= 0.75, fit
    assert fit.r_squared >= 0.95, fit
    assert fit.x_min == 2 and fit.x_max == 98
    assert valid(r)
    # the statistic discriminates: maximising gamma = 0.5 instead gives winding paths
    wrong = run(30, 30, 0.5, "max", seed=0)
    assert not tree_like(wrong) and wrong.path_length_ratio() > 5


def test_gamma_one_and_a_half_minimised_follows_shortest_paths():
    # From a random forest (R ~ 1.3) the greedy must straighten every path: R <= 1.01
    # (measured 1.001-1.002), whereas trees have R >= 1.07.
    eng = Engine(OCNParams(nx=50, ny=50, gamma=1.5, sense="min", seed=0, initial="random"))
    r0 = eng.result()
    assert r0.path_length_ratio() > 1.2
    r = run(50, 50, 1.5, "min", seed=0, initial="random")
    assert r.path_length_ratio() <= 1.01
    # and the area distribution is that of parallel paths, not a tree
    assert not tree_like(r)
    tree = run(50, 50, 0.5, "min", seed=0, initial="random")
    assert tree.path_length_ratio() > 1.03


def test_gamma_minus_half_minimised_winds_into_spirals(minimised_spiral):
    r = minimised_spiral
    # long winding paths: R >= 5 (measured 22-46 on 30^2 from random forests), while every
    # tree-like case has R <= 1.31
    assert r.path_length_ratio() >= 5
    assert valid(r)
    # one path snakes through a large part of the lattice: the longest path is many times the
    # largest distance to the boundary (14 on 30 x 30)
    assert r.path_lengths.max() >= 10 * 14
    assert r.energy < r.initial_energy


def test_gamma_minus_half_maximised_is_tree_like(minimised_spiral):
    r = run(50, 50, -0.5, "max", seed=0)
    fit = r.exceedance_fit()
    # measured R 1.12-1.16, beta 0.47-0.51, r^2 >= 0.970 on 50^2 from the pyramid
    assert tree_like(r), (r.path_length_ratio(), fit)
    assert r.energy > r.initial_energy
    # the same exponent minimised (the paper's Fig. 3c) is not tree-like
    assert not tree_like(minimised_spiral)
    assert minimised_spiral.path_length_ratio() > 3 * r.path_length_ratio()


# --------------------------------------------------------------------------- determinism


def test_same_seed_same_network_other_seed_other_network():
    kw = dict(nx=40, ny=33, gamma=0.5, sense="min", initial="random")
    a, b, c = run(seed=7, **kw), run(seed=7, **kw), run(seed=8, **kw)
    np.testing.assert_array_equal(a.receivers, b.receivers)
    np.testing.assert_array_equal(a.area, b.area)
    np.testing.assert_array_equal(a.trace_energy, b.trace_energy)
    assert a.energy == b.energy and a.proposals == b.proposals
    assert np.any(a.receivers != c.receivers)


def test_chunk_size_does_not_change_the_result():
    p = OCNParams(nx=30, ny=30, gamma=-0.5, sense="max", seed=4, max_proposals=CAP)
    a = optimise(p)
    b = optimise(p, chunk=1000)
    np.testing.assert_array_equal(a.receivers, b.receivers)
    assert a.energy == b.energy and a.proposals == b.proposals


def test_proposal_cap_stops_the_run():
    r = optimise(OCNParams(nx=30, ny=30, gamma=0.5, sense="min", max_proposals=500))
    assert r.stop_reason == "max_proposals" and r.proposals == 500
    assert valid(r)


def test_patience_is_consecutive_failures():
    r = optimise(OCNParams(nx=30, ny=30, gamma=0.5, sense="min", patience=1))
    # with patience 1 the run stops at the first non-improving proposal
    assert r.stop_reason == "patience"
    assert r.proposals == r.accepted + 1


def test_progress_callback_gets_counts_and_a_final_call():
    calls = []
    optimise(
        OCNParams(nx=30, ny=30, gamma=0.5, sense="min"),
        progress=lambda **kw: calls.append(kw),
        chunk=5000,
    )
    assert len(calls) >= 2
    assert calls[-1]["final"] is True and all(c["final"] is False for c in calls[:-1])
    props = [c["proposals"] for c in calls]
    assert props == sorted(props) and set(calls[0]) >= {"proposals", "accepted", "energy"}


def test_link_length_changes_the_optimum():
    plain = run(30, 30, 0.5, "min", seed=3)
    linked = run(30, 30, 0.5, "min", seed=3, link_length=True)
    assert np.any(plain.receivers != linked.receivers)

    # link weights penalise diagonals: fewer diagonal links than without them
    def diagonals(r):
        i = np.flatnonzero(r.receivers >= 0)
        j = r.receivers[i]
        return int(np.sum((i // 30 != j // 30) & (i % 30 != j % 30)))

    assert diagonals(linked) < diagonals(plain)


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("nx", 2),
        ("nx", 10.0),
        ("ny", True),
        ("gamma", float("nan")),
        ("gamma", "0.5"),
        ("sense", "minimum"),
        ("seed", -1),
        ("patience", 0),
        ("initial", "spiral"),
        ("link_length", "yes"),
        ("schedule", "linear"),
        ("t0", -1.0),
        ("max_proposals", 0),
    ],
)
def test_bad_parameter_raises_value_error_naming_it(field, value):
    kw = dict(nx=10, ny=10, gamma=0.5, sense="min")
    kw[field] = value
    with pytest.raises(ValueError, match=field):
        OCNParams(**kw)


def test_annealing_parameters_are_checked():
    with pytest.raises(ValueError, match="t0"):
        OCNParams(nx=10, ny=10, gamma=0.5, sense="min", schedule="geometric", cooling=0.9)
    with pytest.raises(ValueError, match="cooling"):
        OCNParams(nx=10, ny=10, gamma=0.5, sense="min", schedule="geometric", t0=1.0)
    with pytest.raises(ValueError, match="params"):
        optimise({"nx": 10})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown OCN parameter"):
        OCNParams.from_mapping({"nx": 10, "ny": 10, "gamma": 0.5, "sense": "min", "nxx": 3})


# --------------------------------------------------------------------------- files


def test_dataset_round_trip(tmp_path):
    r = run(24, 17, -0.5, "max", seed=5, link_length=True)
    ds = r.to_dataset()
    assert ds["ocn_area"].dims == ("y", "x") and ds["ocn_area"].shape == (17, 24)
    np.testing.assert_array_equal(ds["x"].values, np.arange(24.0))
    path = io.write_dataset(ds, tmp_path / "ocn.nc")
    back = io.read_dataset(path, kind="ocn")
    for name in back.variables:
        assert back[name].attrs.get("units") and back[name].attrs.get("long_name"), name
    r2 = OCNResult.from_dataset(back)
    assert r2.params == r.params
    np.testing.assert_array_equal(r2.receivers, r.receivers)
    np.testing.assert_array_equal(r2.area, r.area)
    np.testing.assert_array_equal(r2.trace_energy, r.trace_energy)
    assert r2.energy == r.energy and r2.proposals == r.proposals
    assert r2.stop_reason == r.stop_reason and r2.improved == r.improved
    np.testing.assert_array_equal(
        back["ocn_specific_catchment_area"].values, r.area.reshape(17, 24) * 1.0
    )
    assert back["ocn_specific_catchment_area"].attrs["units"] == "m"
    assert path_length_ratio(r2.receivers, 24, 17) == r.path_length_ratio()
