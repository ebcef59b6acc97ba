"""Richardson analysis (landvar.resolution.richardson) on sequences whose answer is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landvar.resolution.richardson import (
    ORDER_RANGE,
    Convergence,
    reference_error,
    richardson,
)

# A sequence f0 + C dx^p is recovered exactly up to rounding: the only error is the root find
# of p (Brent, xtol 1e-14) and the cancellation in f1 - f2, f2 - f3 (~1e-16 of f over the
# differences, ~1e-3 of f here). 1e-9 leaves five orders of magnitude for that.
EXACT = 1e-9


def power_law(dx, f0, c, p):
    return [f0 + c * h**p for h in dx]


@pytest.mark.parametrize(
    "dx",
    [
        [2.0, 1.0, 0.5],  # constant ratio 2
        [1.0, 0.5, 0.25, 0.125],  # four grids: only the three finest count
        [3.0, 1.0, 0.8],  # ratios 3 and 1.25
        [0.1, 0.9, 0.35, 0.2],  # unsorted, ratios 2.57, 1.75, 2
    ],
)
@pytest.mark.parametrize("p", [0.75, 1.0, 2.0, 2.9])
@pytest.mark.parametrize("c", [3.0, -0.4])
def test_recovers_order_and_limit(dx, p, c):
    f0 = 7.25
    result = richardson(dx, power_law(dx, f0, c, p))
    assert result.asymptotic and result.reason == ""
    assert result.order == pytest.approx(p, rel=EXACT)
    assert result.limit == pytest.approx(f0, rel=EXACT)


def test_coarse_grids_do_not_enter():
    # the coarsest value is off the power law; the three finest alone fix p and the limit
    dx = [4.0, 1.0, 0.5, 0.25]
    values = power_law(dx, 2.0, 1.0, 2.0)
    values[0] = -100.0
    result = richardson(dx, values)
    assert result.order == pytest.approx(2.0, rel=EXACT)
    assert result.limit == pytest.approx(2.0, rel=EXACT)


def test_oscillating_sequence_is_not_asymptotic():
    dx = [2.0, 1.0, 0.5, 0.25]
    values = [1.0 + 0.3 * (-1) ** k * h for k, h in enumerate(dx)]
    result = richardson(dx, values)
    assert not result.asymptotic
    assert "sign" in result.reason
    assert math.isnan(result.limit)
    assert math.isnan(reference_error(dx, values, 1.0, result))


@pytest.mark.parametrize("p", [0.2, 4.0, -1.0])
def test_implausible_order_is_not_asymptotic(p):
    # a power law nonetheless, so its p is reported, but it is outside ORDER_RANGE
    dx = [2.0, 1.0, 0.5]
    result = richardson(dx, power_law(dx, 1.0, 0.5, p))
    assert not result.asymptotic
    assert result.order == pytest.approx(p, rel=1e-9)
    assert not ORDER_RANGE[0] <= result.order <= ORDER_RANGE[1]
    assert "outside" in result.reason


def test_unchanged_values_are_converged():
    result = richardson([2.0, 1.0, 0.5], [12.0, 12.0, 12.0])
    assert result.asymptotic and result.reason == "unchanged"
    assert result.limit == 12.0 and math.isnan(result.order)


def test_one_vanishing_difference_is_not_asymptotic():
    result = richardson([2.0, 1.0, 0.5], [10.0, 12.0, 12.0])
    assert not result.asymptotic
    assert "vanishes" in result.reason


def test_nan_value_is_not_asymptotic():
    result = richardson([2.0, 1.0, 0.5], [1.0, math.nan, 1.2])
    assert not result.asymptotic and math.isnan(result.limit)


def test_reference_error():
    dx = [2.0, 1.0, 0.5]
    values = power_law(dx, 10.0, 0.5, 1.0)  # f(1) = 10.5: 5 % above the limit
    result = richardson(dx, values)
    assert reference_error(dx, values, 1.0, result) == pytest.approx(0.05, rel=EXACT)
    with pytest.raises(ValueError, match="not one of the grids"):
        reference_error(dx, values, 0.25, result)
    zero = Convergence(1.0, 0.0, True, "")
    assert reference_error(dx, [1.0, 0.0, 0.0], 1.0, zero) == 0.0
    assert reference_error(dx, [1.0, 0.5, 0.0], 1.0, zero) == math.inf


@pytest.mark.parametrize(
    ("dx", "values", "match"),
    [
        ([1.0, 0.5], [1.0, 2.0], "at least 3"),
        ([1.0, 0.5, 0.5], [1.0, 2.0, 3.0], "distinct"),
        ([1.0, 0.0, 0.5], [1.0, 2.0, 3.0], "> 0"),
        ([1.0, 0.5, 0.25], [1.0, 2.0], "values"),
    ],
)
def test_bad_sequences(dx, values, match):
    with pytest.raises(ValueError, match=match):
        richardson(dx, values)


def test_order_is_monotone_root():
    # g(p) = (h1^p - h2^p)/(h2^p - h3^p) increases in p, so its root is unique: the order found
    # for a ratio between two sequences' lies between their orders
    dx = [1.0, 0.6, 0.25]
    lo = richardson(dx, power_law(dx, 0.0, 1.0, 1.0)).order
    hi = richardson(dx, power_law(dx, 0.0, 1.0, 2.0)).order
    mixed = np.add(power_law(dx, 0.0, 1.0, 1.0), power_law(dx, 0.0, 1.0, 2.0))
    mid = richardson(dx, mixed).order
    assert lo < mid < hi
