"""Supplementary figures S1–S4 render from diagnostics netCDF files (``landvar figure figS*``).

The diagnostics come from small synthetic surfaces (pit-free random hills, a discrete Poisson
solution, D8 networks) run through the real diagnose functions and written by landvar.io, so
the files have exactly the variables ``landvar diagnose`` writes.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from landvar import io
from landvar.cli import main
from landvar.commands.figure import diagnostics_records
from landvar.plotting import variational as pv
from landvar.variational import dual
from landvar.variational.dataset import diagnostics_to_dataset
from landvar.variational.diagnose import diagnose_network, diagnose_steady_state
from landvar.variational.k0 import solve_poisson

U = 0.01


def hills(n, seed):
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    d = np.minimum.reduce([i, j, n - 1 - i, n - 1 - j]).astype(float)
    return d + 0.9 * rng.random((n, n)) * (d > 0)


def write(diag, path: Path, converged: bool = True) -> Path:
    ds = diagnostics_to_dataset(diag)
    ds.attrs["source_converged"] = int(converged)
    ds.attrs["source_max_residual"] = 1e-7 if converged else 1e-2
    io.write_dataset(ds, path, kind="diagnostics")
    return path


@pytest.fixture(scope="module")
def diag_files(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("diag")
    kw = dict(n_dual=200, n_random=3, n_cross=2, n_modes=4)
    files = {}
    # D = 0 runs for m = 0.5 and 1.5, one of them unconverged
    files["d0_m0.5"] = write(
        diagnose_steady_state(hills(21, 1), 1.0, 0.5, 1e-3, 0.0, U, **kw), root / "d0_m0.5.nc"
    )
    files["d0_m1.5"] = write(
        diagnose_steady_state(hills(21, 2), 1.0, 1.5, 1e-3, 0.0, U, **kw), root / "d0_m1.5.nc"
    )
    files["d0_bad"] = write(
        diagnose_steady_state(hills(21, 3), 1.0, 0.5, 1e-3, 0.0, U, **kw),
        root / "d0_bad.nc",
        converged=False,
    )
    # D > 0: CI = K l^1.5 / D with l = 20 m: 8.9e5 (negligible diffusion) and 0.018
    for name, D in (("ci_high", 1e-7), ("ci_low", 5e-3)):
        files[name] = write(
            diagnose_steady_state(hills(21, 4), 1.0, 0.5, 1e-3, D, U, **kw), root / f"{name}.nc"
        )
    files["k0"] = write(
        diagnose_steady_state(solve_poisson((21, 21), 1.0, 0.005, U), 1.0, 1.0, 0.0, 0.005, U),
        root / "k0.nc",
    )
    rec = dual.d8_receivers(hills(16, 5), 1.0)
    for gamma, sense in ((0.5, "min"), (-0.5, "max")):
        files[f"ocn_{gamma}"] = write(
            diagnose_network(rec, (16, 16), gamma, sense=sense, n_dual=200),
            root / f"ocn_{gamma}.nc",
        )
    return files


@pytest.mark.parametrize(
    ("figure", "keys", "wide"),
    [
        ("figS1", ["d0_m0.5", "d0_m1.5", "d0_bad", "ci_high", "ci_low", "k0"], True),
        ("figS2", ["d0_m0.5", "d0_m1.5", "d0_bad", "ci_high", "ci_low"], False),
        ("figS3", ["d0_m0.5", "d0_m1.5", "ci_high", "ocn_0.5", "ocn_-0.5"], True),
        ("figS4", ["k0"], True),
    ],
)
def test_supplementary_figure_renders(diag_files, tmp_path: Path, figure, keys, wide) -> None:
    stem = tmp_path / figure
    args = ["figure", figure, *(str(diag_files[k]) for k in keys), "--out", str(stem)]
    assert main([*args, "--dpi", "60", "--formats", "png", "pdf"]) == 0
    image = mpimg.imread(stem.with_suffix(".png"))
    # S1, S3, S4: one row of panels; S2: two rows (one column per m)
    assert (image.shape[1] > 1.5 * image.shape[0]) == wide
    assert stem.with_suffix(".pdf").read_bytes().startswith(b"%PDF")


def test_records_carry_convergence_and_names(diag_files) -> None:
    recs = diagnostics_records([diag_files["d0_bad"], diag_files["k0"]])
    assert [r["converged"] for r in recs] == [False, True]
    assert [r["name"] for r in recs] == ["d0_bad", "k0"]


def test_s2_and_s3_leave_out_unconverged_and_diffusive_runs(diag_files) -> None:
    # the unconverged D = 0 run and the CI = 0.018 run are not steady states the D = 0 theory
    # applies to (claims' selection): alone they give no figure
    recs = diagnostics_records([diag_files["d0_bad"], diag_files["ci_low"]])
    with pytest.raises(ValueError, match="second-variation"):
        pv.figure_second_variation(recs)
    with pytest.raises(ValueError, match="dual"):
        pv.figure_dual_perturbations(recs)


def test_s3_legend_states_the_diagnostics_fraction(diag_files) -> None:
    # the fraction in each legend is the diagnostics' own frac_increase_nonneutral
    recs = diagnostics_records([diag_files["d0_m0.5"], diag_files["ocn_0.5"]])
    fig = pv.figure_dual_perturbations(recs)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    for rec, label in ((recs[0], "LEM"), (recs[1], "OCN")):
        frac = f"{rec['dual_frac_increase_nonneutral']:.0%}"
        assert any(t.startswith(label) and frac in t for t in texts), (frac, texts)


def test_s4_needs_a_k0_run(diag_files, tmp_path: Path, capsys) -> None:
    args = ["figure", "figS4", str(diag_files["d0_m0.5"]), "--out", str(tmp_path / "f")]
    assert main(args) == 1
    assert "K = 0" in capsys.readouterr().err
