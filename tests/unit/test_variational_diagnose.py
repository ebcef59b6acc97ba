"""diagnose_* assemble every block; the dataset round trip is exact; claims read real output."""

import numpy as np
import pytest

from landvar import io
from landvar.fields import DIAGNOSTICS
from landvar.variational import claims, dual
from landvar.variational.dataset import dataset_to_diagnostics, diagnostics_to_dataset
from landvar.variational.diagnose import diagnose_network, diagnose_steady_state
from landvar.variational.k0 import solve_poisson


def pit_free_surface(ny, nx, seed):
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    d = np.minimum.reduce([i, j, ny - 1 - i, nx - 1 - j]).astype(float)
    return d + 0.9 * rng.random((ny, nx)) * (d > 0)


@pytest.fixture(scope="module")
def eroding():
    h = pit_free_surface(41, 41, 0)
    return h, diagnose_steady_state(h, 1.0, 0.5, 1e-3, 0.0, 0.01, n_dual=300, n_random=4)


def test_eroding_surface_blocks(eroding):
    h, d = eroding
    assert d["kind"] == "lem" and d["ci"] == np.inf and d["length"] == 40.0
    assert abs(d["residual_dinf"]) < 1e-12  # exact for any surface (notes §3)
    assert d["sv_fd_max_rel_error"] < 1e-9  # FD vs analytic second variation
    assert d["sv_along_full"].shape == (4,) and d["sv_random_full"].shape == (4,)
    assert d["sv_eigenvalues"].shape == (36,)
    assert 0.0 <= d["dual_frac_increase_nonneutral"] <= 1.0 and d["dual_n_valid"] == 300
    assert d["area_cells"].size == 39 * 39
    assert d["profile_h"].shape == (41,)
    assert set(d) - {"kind"} <= set(DIAGNOSTICS)
    # the continuum D = 0 identity differs from the grid one by the link factor and quadrature
    assert d["residual_d0"] != d["residual_d0_grid"]


def test_dual_controls_recompute(eroding):
    # the dual test's controls, each recomputed independently: the same network under
    # m' = 2 - m, and the seeded null networks of the grid under m
    from landvar.ocn.initial import pyramid_network, random_network

    h, d = eroding
    rec = dual.d8_receivers(h, 1.0)
    cross = dual.dual_test(rec, h.shape, 1.5, n_trials=300, seed=0)
    assert d["dual_cross_frac_increase_nonneutral"] == cross["frac_increase_nonneutral"]
    for name, build in (("random", random_network), ("pyramid", pyramid_network)):
        net = build(41, 41, np.random.default_rng((0, 0x6E756C6C)))
        res = dual.dual_test(net, h.shape, 0.5, n_trials=300, seed=0)
        assert d[f"dual_null_{name}_frac_increase_nonneutral"] == res["frac_increase_nonneutral"]
        assert 0.0 < res["frac_increase_nonneutral"] < 1.0


def test_dataset_round_trip_through_io(eroding, tmp_path):
    _, d = eroding
    path = tmp_path / "diag.nc"
    io.write_dataset(diagnostics_to_dataset(d), path, kind="diagnostics")
    back = dataset_to_diagnostics(io.read_dataset(path))
    assert set(back) == set(d)
    for key, value in d.items():
        if isinstance(value, str):
            assert back[key] == value
        else:
            np.testing.assert_array_equal(np.asarray(back[key]), np.asarray(value))
    with pytest.raises(ValueError, match="DIAGNOSTICS"):
        diagnostics_to_dataset({"unknown_thing": 1.0})


def test_k0_run_end_to_end_verdict():
    # A discrete Poisson steady state diagnosed as a K = 0 LEM run: the claims table must say
    # "corrected" for the K = 0 functional (paper's minimiser off, corrected one at ε = 0).
    n = 41
    h = solve_poisson((n, n), 2.5, 0.005, 0.01)
    d = diagnose_steady_state(h, 2.5, 0.5, 0.0, 0.005, 0.01)
    assert d["ci"] == 0.0 and "residual_grid" not in d
    rows = {r.claim.id: r for r in claims.evaluate([d])}
    assert rows["k0-functional"].verdict == claims.CORRECTED
    assert rows["identity-d0"].verdict == claims.NOT_MEASURED


def test_stability_block_of_a_diffusive_steady_state(tmp_path):
    # a K, D > 0 steady state gets the lem.spectrum block (checked against the dense
    # Jacobian and finite differences in test_lem_spectrum); D = 0 and K = 0 runs do not
    from landvar.lem import LEMParams, solve_steady_state, steady_state_spectrum

    p = LEMParams.from_ci(100.0, nx=13, ny=13, dx=2.0, m=1.0, D=0.005, U=0.01, seed=2)
    h = solve_steady_state(p).elevation
    d = diagnose_steady_state(h, p.dx, p.m, p.K, p.D, p.U, n_dual=50)
    spec = steady_state_spectrum(h, p)
    assert d["sigma_max"] == spec.sigma_max < 0 and d["linearly_stable"] == 1
    assert d["sigma_max_relaxation"] == pytest.approx(spec.sigma_max * spec.relaxation_time)
    assert d["stability_mode"].shape == (13, 13) and np.abs(d["stability_mode"]).max() == 1.0
    assert d["stability_eigenvalue_real"].size == 11 * 11  # dense below 400 unknowns
    path = tmp_path / "diag.nc"
    io.write_dataset(diagnostics_to_dataset(d), path, kind="diagnostics")
    back = dataset_to_diagnostics(io.read_dataset(path))
    np.testing.assert_array_equal(back["stability_mode"], d["stability_mode"])
    assert "sigma_max" not in diagnose_steady_state(h, p.dx, p.m, p.K, 0.0, p.U, n_dual=50)
    assert "sigma_max" not in diagnose_steady_state(h, p.dx, p.m, p.K, p.D, p.U, stability=False)


def test_network_diagnostics():
    shape = (30, 30)
    rec = dual.d8_receivers(pit_free_surface(*shape, 2), 1.0)
    d = diagnose_network(rec, shape, 0.5, sense="min", n_dual=200)
    assert d["kind"] == "ocn" and d["sense"] == "min" and d["m"] == 0.5
    # γ = 1.5 (m = −0.5, Fig. 3a) is a valid OCN exponent
    assert diagnose_network(rec, shape, 1.5, n_dual=50)["m"] == -0.5
    # OCN areas count every node as 1: the outlets' areas sum to the number of nodes
    area = dual.network_areas(rec, shape, np.ones(rec.size))
    assert area[rec < 0].sum() == rec.size
    assert d["area_cells"].size == 28 * 28
    with pytest.raises(ValueError, match="sense"):
        diagnose_network(rec, shape, 0.5, sense="up")


def test_m1_has_no_second_variation_and_mean_F_identity():
    # m = 1: J2 is constant, so no second-variation block; the grid identity's residual on this
    # (non-steady) surface equals its prediction from the steady-state residual
    h = pit_free_surface(21, 21, 3)
    d = diagnose_steady_state(h, 1.0, 1.0, 1e-3, 0.0, 0.01, n_dual=100)
    assert "sv_along_full" not in d and "j2" not in d
    assert d["residual_grid"] == pytest.approx(d["residual_predicted"], abs=1e-12)
    # every reroute is neutral for m = 1 (Σ A^0 counts nodes)
    assert d["dual_frac_increase"] == 0.0 and d["dual_frac_decrease"] == 0.0
    assert np.isnan(d["dual_frac_increase_nonneutral"])
    # m' = 2 - m = 1 too: no cross score
    assert np.isnan(d["dual_cross_frac_increase_nonneutral"])


def test_validation():
    h = pit_free_surface(9, 9, 0)
    with pytest.raises(ValueError, match="K and D"):
        diagnose_steady_state(h, 1.0, 0.5, 0.0, 0.0, 0.01)
    with pytest.raises(ValueError, match="2-D"):
        diagnose_steady_state(h[0], 1.0, 0.5, 1e-3, 0.0, 0.01)
