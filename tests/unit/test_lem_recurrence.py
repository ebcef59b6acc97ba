"""landvar.lem.recurrence: the lag at which a trajectory repeats, on synthetic trajectories."""

import math

import numpy as np
import pytest

from landvar.lem import TrajectorySketch


def _fields(size=400, seed=1):
    rng = np.random.default_rng(seed)
    base = 10.0 + rng.random(size)  # the static surface: large, must cancel
    return base, rng.standard_normal(size), rng.standard_normal(size)


def test_an_exactly_periodic_trajectory_is_found_at_its_period():
    base, v1, v2 = _fields()
    sketch = TrajectorySketch(base.size, seed=4)
    period = 23
    for k in range(8 * period):
        phase = 2 * math.pi * k / period
        sketch.add(base + np.sin(phase) * v1 + 0.3 * np.cos(2 * phase) * v2)
    best = sketch.recurrence(min_lag=5)
    assert best.lag == period
    # exact repetition up to the round-off of ~1e2-sized sketches against an excursion ~20
    assert best.misfit < 1e-10
    # a lag off by one step misses by the motion of one step, ~2 pi / 23 of the amplitude
    assert sketch.misfit(period + 1).misfit > 0.1


def test_a_decaying_oscillation_does_not_repeat():
    base, v1, _ = _fields()
    sketch = TrajectorySketch(base.size, seed=4)
    tau, period = 40.0, 23
    for k in range(300):
        sketch.add(base + math.exp(-k / tau) * np.sin(2 * math.pi * k / period) * v1)
    best = sketch.recurrence(min_lag=5)
    # after one period the amplitude has fallen by 1 - exp(-23/40) = 44 %: no lag repeats the
    # trajectory to better than a share of that order of its excursion
    assert best.misfit > 0.2


def test_a_monotone_approach_does_not_repeat():
    base, v1, _ = _fields()
    sketch = TrajectorySketch(base.size)
    for k in range(300):
        sketch.add(base + math.exp(-k / 100.0) * v1)
    assert sketch.recurrence(min_lag=2).misfit > 0.2


def test_the_static_part_cancels_and_the_projection_is_seeded():
    base, v1, _ = _fields()
    runs = []
    for offset, seed in ((0.0, 7), (1e3, 7), (0.0, 7)):
        sketch = TrajectorySketch(base.size, seed=seed)
        for k in range(90):
            sketch.add(base + offset + np.sin(2 * math.pi * k / 17 + 0.1 * k / 90) * v1)
        runs.append(sketch.misfit(17))
    assert runs[0] == runs[2]  # same seed, same trajectory: the same numbers
    # adding 1e3 m everywhere changes only round-off (sketch values ~1e4 instead of ~1e2)
    assert runs[1].misfit == pytest.approx(runs[0].misfit, rel=1e-6, abs=1e-9)


def test_short_histories_and_bad_sizes():
    sketch = TrajectorySketch(10)
    assert sketch.recurrence(min_lag=3) is None
    for _ in range(5):
        sketch.add(np.zeros(10))
    assert sketch.recurrence(min_lag=3) is None  # 3 lags x 3 spans need 9 sketches
    with pytest.raises(ValueError, match="needs 9 sketches"):
        sketch.misfit(3)
    with pytest.raises(ValueError, match="expects 10"):
        sketch.add(np.zeros(11))
    with pytest.raises(ValueError, match=">= 1"):
        TrajectorySketch(0)
