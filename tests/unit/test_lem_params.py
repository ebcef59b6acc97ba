"""LEMParams: validation (errors name the parameter), CI conversion, dict round trip."""

import math

import pytest

from landvar.lem import LEMParams

BASE = dict(nx=11, ny=9, dx=2.0, m=0.5, K=1e-3, D=0.005, U=0.01)


def test_from_ci_sets_k_from_the_channelization_index():
    # K = CI D / l^(m+1) with l the distance between the closer pair of h = 0 edges
    p = LEMParams.from_ci(1e3, nx=101, ny=101, dx=1.0, m=0.5, D=0.005, U=0.01)
    assert p.K == pytest.approx(1e3 * 0.005 / 100.0**1.5, rel=1e-15)
    assert p.ci() == pytest.approx(1e3, rel=1e-14)
    # the 701 x 101 stripe: l = 100 m, the distance between the long edges
    q = LEMParams.from_ci(10.0, nx=701, ny=101, dx=1.0, m=0.5, D=0.005, U=0.01)
    assert q.length == 100.0
    assert q.K == pytest.approx(10.0 * 0.005 / 100.0**1.5, rel=1e-15)
    r = LEMParams.from_ci(10.0, length=700.0, nx=701, ny=101, dx=1.0, m=1.0, D=0.005, U=0.01)
    assert r.K == pytest.approx(10.0 * 0.005 / 700.0**2, rel=1e-15)


def test_both_limits_are_valid():
    assert LEMParams(**{**BASE, "D": 0.0}).ci() == math.inf
    assert LEMParams(**{**BASE, "K": 0.0}).ci() == 0.0
    with pytest.raises(ValueError, match="K and D are both 0"):
        LEMParams(**{**BASE, "K": 0.0, "D": 0.0})


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("m", 0.0),
        ("m", -0.5),
        ("D", -1e-3),
        ("K", -1e-3),
        ("U", 0.0),
        ("U", -0.01),
        ("nx", 2),
        ("ny", 2),
        ("dx", 0.0),
        ("tol", 0.0),
        ("seed", -1),
        ("perturbation", -1.0),
        ("max_steps", 0),
        ("dt_growth", 1.0),
        ("nx", 10.5),
        ("U", "0.01"),
    ],
)
def test_bad_values_raise_naming_the_parameter(name, value):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        LEMParams(**{**BASE, name: value})


@pytest.mark.parametrize("name", ["dx", "m", "K", "D", "U", "perturbation", "tol"])
def test_nan_raises_naming_the_parameter(name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        LEMParams(**{**BASE, name: math.nan})


def test_from_ci_rejects_bad_input():
    with pytest.raises(ValueError, match="ci"):
        LEMParams.from_ci(-1.0, nx=11, ny=11, dx=1.0, m=0.5, D=0.005, U=0.01)
    with pytest.raises(ValueError, match="ci"):
        LEMParams.from_ci(math.nan, nx=11, ny=11, dx=1.0, m=0.5, D=0.005, U=0.01)
    with pytest.raises(ValueError, match=r"\bD\b"):
        LEMParams.from_ci(10.0, nx=11, ny=11, dx=1.0, m=0.5, D=0.0, U=0.01)
    with pytest.raises(ValueError, match=r"\bm\b"):
        LEMParams.from_ci(10.0, nx=11, ny=11, dx=1.0, m=0.0, D=0.005, U=0.01)
    with pytest.raises(ValueError, match="length"):
        LEMParams.from_ci(10.0, length=-1.0, nx=11, ny=11, dx=1.0, m=0.5, D=0.005, U=0.01)
    with pytest.raises(ValueError, match="K is set by ci"):
        LEMParams.from_ci(10.0, nx=11, ny=11, dx=1.0, m=0.5, D=0.005, U=0.01, K=1.0)


def test_dict_round_trip_and_unknown_keys():
    p = LEMParams(**BASE, seed=7, tol=1e-8)
    assert LEMParams.from_dict(p.to_dict()) == p
    # netCDF attributes come back as numpy scalars / integral floats
    values = {k: (float(v) if k in ("nx", "seed") else v) for k, v in p.to_dict().items()}
    assert LEMParams.from_dict(values) == p
    with pytest.raises(ValueError, match="unknown LEM parameter.*bogus"):
        LEMParams.from_dict({**p.to_dict(), "bogus": 1})
    with pytest.raises(ValueError, match="missing LEM parameter.*U"):
        LEMParams.from_dict({k: v for k, v in p.to_dict().items() if k != "U"})
    assert p.replace(seed=8).seed == 8
    with pytest.raises(ValueError, match="U"):
        p.replace(U=-1.0)
