"""figure / diagnose / claims subcommands on real (small) OCN runs; figures open as images."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg
import pytest

from landvar import io
from landvar.cli import main


@pytest.fixture(scope="module")
def ocn_files(tmp_path_factory) -> list[Path]:
    root = tmp_path_factory.mktemp("ocn")
    paths = []
    for gamma, sense in ((1.5, "min"), (0.5, "min"), (-0.5, "max")):
        out = root / f"ocn_{gamma}_{sense}.nc"
        args = ["ocn", "--nx", "12", "--ny", "12", "--gamma", str(gamma), "--sense", sense]
        assert main([*args, "--seed", "1", "--patience", "200", "--out", str(out)]) == 0
        paths.append(out)
    return paths


def test_fig3_renders_every_format(ocn_files, tmp_path: Path) -> None:
    stem = tmp_path / "fig3"
    args = ["figure", "fig3", *map(str, ocn_files), "--out", str(stem), "--dpi", "60"]
    assert main([*args, "--formats", "png", "pdf"]) == 0
    image = mpimg.imread(stem.with_suffix(".png"))
    assert image.shape[1] > 2 * image.shape[0]  # three panels side by side
    assert stem.with_suffix(".pdf").read_bytes().startswith(b"%PDF")


def test_diagnose_and_claims_on_networks(ocn_files, tmp_path: Path) -> None:
    diags = []
    for k, path in enumerate(ocn_files):
        out = tmp_path / f"d{k}.nc"
        assert main(["diagnose", "--ocn", str(path), "--out", str(out), "--n-dual", "200"]) == 0
        ds = io.read_dataset(out, kind="diagnostics")
        assert ds.attrs["diag_kind"] == "ocn" and "param_gamma" in ds.attrs
        diags.append(str(out))
    md = tmp_path / "claims.md"
    assert main(["claims", *diags, "--out", str(tmp_path / "c.nc"), "--markdown", str(md)]) == 0
    table = io.read_dataset(tmp_path / "c.nc", kind="claims")
    assert table.sizes["claim"] >= 13
    text = md.read_text()
    assert text.count("\n| **") == table.sizes["claim"]
    # the gamma = 0.5 network is there, but its 12 x 12 lattice leaves a fit range [2, 10] of
    # 0.7 decades: the exponent claim says it cannot judge it, and why
    beta = [row for row in text.splitlines() if row.startswith("| **beta-ocn")]
    assert beta and "**not measured**" in beta[0] and "1.5 decades" in beta[0]


def test_fig5_needs_pairs(tmp_path: Path, capsys) -> None:
    assert main(["figure", "fig5", "a.nc", "--out", str(tmp_path / "f")]) == 1
    assert "pairs" in capsys.readouterr().err
