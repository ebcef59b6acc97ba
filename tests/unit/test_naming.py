"""landvar.naming: one canonical spelling per number, round trips, clear errors."""

import pytest

from landvar.naming import (
    format_ci,
    format_real,
    lem_case,
    lem_d0_case,
    lem_k0_case,
    ocn_case,
    parse_lem_case,
    parse_number,
    stripe_case,
)


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (10, "1e1"),
        (100.0, "1e2"),
        (1000, "1e3"),
        (1e3, "1e3"),
        (1e5, "1e5"),
        (37, "3.7e1"),
        (25000, "2.5e4"),
        (0.5, "5e-1"),
        (1, "1e0"),
    ],
)
def test_ci_format(value, text) -> None:
    assert format_ci(value) == text
    assert parse_number(text) == float(value)


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (0.5, "0.5"),
        (1, "1"),
        (1.0, "1"),
        (1.5, "1.5"),
        (-0.5, "-0.5"),
        (0.0, "0"),
        (-0.0, "0"),
        (1e-5, "1e-5"),
        (0.1, "0.1"),
    ],
)
def test_real_format(value, text) -> None:
    assert format_real(value) == text
    assert parse_number(text) == float(value)


def test_case_names() -> None:
    assert lem_case("square", 0.5, 1000) == lem_case("square", 0.5, 1e3) == "square_m0.5_ci1e3"
    assert lem_case("long", 0.5, 1e3, seed=2) == "long_m0.5_ci1e3_seed2"
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="positive integer"):
            lem_case("long", 0.5, 1e3, seed=bad)
    assert ocn_case("lattice30", -0.5, "max", 1) == "lattice30_gamma-0.5_max_seed1"
    assert lem_d0_case("square", 1.0, 2) == "square_m1_d0_seed2"
    assert lem_k0_case("square") == "square_k0"


@pytest.mark.parametrize(
    "call",
    [
        lambda: format_ci(0),
        lambda: format_ci(float("nan")),
        lambda: format_ci(1.2345678901234567e3),
        lambda: format_real(float("inf")),
        lambda: lem_case("my_square", 0.5, 10),
        lambda: ocn_case("lat", 0.5, "minimise", 1),
        lambda: parse_number("abc"),
    ],
)
def test_bad_values(call) -> None:
    with pytest.raises(ValueError):
        call()


def test_stripe_case_names_m_and_cells():
    assert stripe_case(1.0, 99) == "stripe_m1_n99"
    assert stripe_case(0.5, 199) == "stripe_m0.5_n199"
    with pytest.raises(ValueError, match="cells"):
        stripe_case(1.0, 0)


@pytest.mark.parametrize("dx", [2, 1.0, 0.5, 0.25, 0.125, 0.1, 1e-5, 3.7])
@pytest.mark.parametrize("seed", [None, 2])
def test_lem_case_round_trips_dx(dx, seed) -> None:
    name = lem_case("square", 0.5, 1e3, seed=seed, dx=dx)
    fields = parse_lem_case(name)
    assert fields == {"domain": "square", "m": 0.5, "ci": 1e3, "seed": seed, "dx": float(dx)}
    assert lem_case(**fields) == name


def test_lem_case_dx_names() -> None:
    assert lem_case("square", 0.5, 1e3, dx=0.25) == "square_m0.5_ci1e3_dx0.25"
    assert lem_case("square", 1.5, 1e4, dx=1) == lem_case("square", 1.5, 1e4, dx=1.0)
    assert lem_case("square", 1.5, 1e4, dx=1) == "square_m1.5_ci1e4_dx1"
    # names without dx are unchanged, and read back with dx None
    assert lem_case("square", 0.5, 1e3) == "square_m0.5_ci1e3"
    assert parse_lem_case("long_m0.5_ci1e3_seed2")["dx"] is None
    for bad in (0, -0.5, float("nan"), True):
        with pytest.raises(ValueError, match="dx"):
            lem_case("square", 0.5, 1e3, dx=bad)
    for bad in ("square_m0.5_ci1000_dx1", "square_m0.5_ci1e3_dx1.0", "square_k0", "x_m0.5"):
        with pytest.raises(ValueError, match="LEM case name"):
            parse_lem_case(bad)
