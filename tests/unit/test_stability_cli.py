"""`landvar stability-lsa` writes the continuum analysis; `landvar claims --stability` reads it."""

from pathlib import Path

import numpy as np

from landvar import io
from landvar.cli import main
from landvar.stability import critical_ci, fastest_mode


def _claims_with(tmp_path: Path, stability: Path):
    """The claims table of one small steady state with ``--stability`` (rows by id)."""
    params, state, diag = (tmp_path / f"{k}.nc" for k in ("p", "s", "d"))
    lem = ["--nx", "9", "--ny", "9", "--dx", "1", "--m", "0.5", "--ci", "10", "--D", "0.005"]
    assert main(["lem-params", *lem, "--U", "0.01", "--out", str(params)]) == 0
    assert main(["lem", "--params", str(params), "--out", str(state)]) == 0
    assert main(["diagnose", "--lem", str(state), "--out", str(diag), "--n-dual", "20"]) == 0
    table = tmp_path / "claims.nc"
    assert main(["claims", str(diag), "--stability", str(stability), "--out", str(table)]) == 0
    claims = io.read_dataset(table, kind="claims")
    return claims, {str(i): k for k, i in enumerate(claims["id"].values)}


def test_stability_lsa_file_and_its_claims_rows(tmp_path: Path) -> None:
    lsa = tmp_path / "lsa.nc"
    argv = ["stability-lsa", "--m", "1.5", "1", "--ci-curve", "40", "20", "--points", "24"]
    assert main([*argv, "--length", "50", "--out", str(lsa)]) == 0
    ds = io.read_dataset(lsa, kind="stability-lsa")
    assert list(ds["m"].values) == [1.5, 1.0] and list(ds["ci"].values) == [20.0, 40.0]
    crit = critical_ci(1.0, 24)
    assert ds["ci_critical_lsa"].sel(m=1.0).item() == crit.ci
    assert ds["ci_critical_lsa_coarse"].sel(m=1.0).item() == critical_ci(1.0, 12).ci
    assert ds["wavelength_lsa"].sel(m=1.0).item() == crit.wavelength * 50.0
    assert str(ds["parity_lsa"].sel(m=1.0).item()) == crit.parity
    odd = fastest_mode(40.0, 1.5, 24, ("odd",))
    assert ds["sigma_max_odd_lsa"].sel(m=1.5, ci=40.0).item() == odd.sigma
    np.testing.assert_array_equal(
        ds["sigma_max_lsa"], np.maximum(ds["sigma_max_even_lsa"], ds["sigma_max_odd_lsa"])
    )
    for name in ds.variables:
        assert {"units", "long_name"} <= set(ds[name].attrs), name

    # the claims table measures the two CI_cr rows from it
    claims, rows = _claims_with(tmp_path, lsa)
    m1 = rows["ci-critical-m1"]
    assert claims["measured_value"].values[m1] == crit.ci
    trend = rows["ci-critical-trend"]
    assert str(claims["verdict"].values[trend]) != "not measured"
    assert claims.attrs["param_stability"] == str(lsa)


def test_stability_discrete_and_critical_files_and_the_claims(tmp_path: Path) -> None:
    # a coarse stripe (19 cells, dx = 5.3 m) keeps this quick; the numbers are checked against
    # the library call with the same arguments (the CLI adds nothing numerical)
    from landvar.stability.discrete import PeriodicStripe, TransientSearch, stripe_threshold

    lsa = tmp_path / "lsa.nc"
    base = ["stability-lsa", "--m", "1", "1.5", "--ci-curve", "20", "--points", "16"]
    assert main([*base, "--out", str(lsa)]) == 0
    stripe = tmp_path / "stripe.nc"
    argv = ["stability-discrete", "--m", "1", "--cells", "19", "--bracket", "15", "45"]
    opts = ["--dt", "1e-2", "--t-end", "0.4", "--ci-curve", "20", "--t-end-curve", "0.2"]
    opts += ["--scan", "0.2", "0.6", "0.01"]  # on this coarse lattice the fastest is 0.32 l
    assert main([*argv, *opts, "--dt-curve", "5e-3", "--out", str(stripe)]) == 0
    ds = io.read_dataset(stripe, kind="stability-discrete")
    found = stripe_threshold(
        lambda ci, nx: PeriodicStripe(20, nx, 100.0, 1.0, ci),
        columns=38,
        scan=range(4, 12),
        bracket=(15.0, 45.0),
        search=TransientSearch(dt=1e-2, t_end=0.4),
    )
    assert ds["ci_critical_discrete"].item() == found.ci
    assert ds["wavelength_discrete"].item() == found.wavelength
    assert ds["sigma_below"].item() < 0 < ds["sigma_above"].item()
    assert ds.attrs["param_cells"] == 19 and ds.attrs["dx"] == 100.0 / 19
    for name in ds.variables:
        assert {"units", "long_name"} <= set(ds[name].attrs), name

    merged = tmp_path / "ci_critical.nc"
    assert main(["stability-critical", "--lsa", str(lsa), "--discrete", str(stripe),
                 "--out", str(merged)]) == 0  # fmt: skip
    crit = io.read_dataset(merged, kind="stability-critical")
    assert crit["ci_critical_discrete"].sel(m=1.0, cells=19).item() == found.ci
    assert np.isnan(crit["ci_critical_discrete"].sel(m=1.5, cells=19).item())  # not run
    assert crit["ci_critical_lsa"].sel(m=1.0).item() == critical_ci(1.0, 16).ci
    for name in crit.variables:
        assert {"units", "long_name"} <= set(crit[name].attrs), name

    # the claims read the merged file: the discrete threshold is in the m = 1 row's note
    claims, rows = _claims_with(tmp_path, merged)
    note = str(claims["note"].values[rows["ci-critical-m1"]])
    assert f"{found.ci:.4g}" in note and "D∞" in note
