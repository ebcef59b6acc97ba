"""`landvar stability-lsa` writes the continuum analysis; `landvar claims --stability` reads it."""

from pathlib import Path

import numpy as np

from landvar import io
from landvar.cli import main
from landvar.stability import critical_ci, fastest_mode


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
    params, state, diag = (tmp_path / f"{k}.nc" for k in ("p", "s", "d"))
    lem = ["--nx", "9", "--ny", "9", "--dx", "1", "--m", "0.5", "--ci", "10", "--D", "0.005"]
    assert main(["lem-params", *lem, "--U", "0.01", "--out", str(params)]) == 0
    assert main(["lem", "--params", str(params), "--out", str(state)]) == 0
    assert main(["diagnose", "--lem", str(state), "--out", str(diag), "--n-dual", "20"]) == 0
    table = tmp_path / "claims.nc"
    assert main(["claims", str(diag), "--stability", str(lsa), "--out", str(table)]) == 0
    claims = io.read_dataset(table, kind="claims")
    rows = {str(i): k for k, i in enumerate(claims["id"].values)}
    m1 = rows["ci-critical-m1"]
    assert claims["measured_value"].values[m1] == crit.ci
    trend = rows["ci-critical-trend"]
    assert str(claims["verdict"].values[trend]) != "not measured"
    assert claims.attrs["param_stability"] == str(lsa)
