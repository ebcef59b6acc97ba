"""``landvar ocn`` and ``landvar ocn-params`` end to end (in-process)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landvar import io
from landvar.cli import main
from landvar.ocn import OCNParams, optimise


def test_params_file_and_options_forms_agree(tmp_path: Path) -> None:
    pfile = tmp_path / "p.nc"
    opts = ["--nx", "20", "--ny", "14", "--gamma", "-0.5", "--sense", "max", "--seed", "3"]
    assert main(["ocn-params", "--out", str(pfile), *opts, "--link-length", "1"]) == 0
    stored = io.read_parameters(io.read_dataset(pfile, kind="ocn-params"))
    expected = OCNParams(nx=20, ny=14, gamma=-0.5, sense="max", seed=3, link_length=True)
    assert OCNParams.from_mapping(stored) == expected

    out_file = tmp_path / "from_file.nc"
    out_opts = tmp_path / "from_options.nc"
    assert main(["ocn", "--params", str(pfile), "--out", str(out_file)]) == 0
    assert main(["ocn", *opts, "--link-length", "1", "--out", str(out_opts)]) == 0
    a = io.read_dataset(out_file, kind="ocn")
    b = io.read_dataset(out_opts, kind="ocn")
    np.testing.assert_array_equal(a["ocn_receiver"].values, b["ocn_receiver"].values)
    # and both equal the library call with the same parameters
    direct = optimise(expected)
    np.testing.assert_array_equal(a["ocn_receiver"].values.ravel(), direct.receivers)
    assert a.attrs["param_gamma"] == -0.5 and a.attrs["param_sense"] == "max"
    assert a.attrs["stop_reason"] == "patience"


def test_options_override_the_params_file(tmp_path: Path) -> None:
    pfile = tmp_path / "p.nc"
    base = ["--nx", "12", "--ny", "12", "--gamma", "0.5", "--sense", "min"]
    assert main(["ocn-params", "--out", str(pfile), *base]) == 0
    out = tmp_path / "o.nc"
    assert main(["ocn", "--params", str(pfile), "--seed", "9", "--out", str(out)]) == 0
    assert io.read_dataset(out, kind="ocn").attrs["param_seed"] == 9


def test_bad_parameter_is_a_one_line_error_naming_it(tmp_path: Path, capsys) -> None:
    args = ["ocn", "--nx", "12", "--ny", "12", "--gamma", "0.5", "--sense", "mini"]
    assert main([*args, "--out", str(tmp_path / "x.nc")]) == 1
    err = capsys.readouterr().err
    assert "landvar ocn: error:" in err and "sense" in err and "Traceback" not in err
    assert main(["ocn", "--nx", "12", "--out", str(tmp_path / "y.nc")]) == 1
    assert "missing OCN parameter" in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()
