"""``landvar lem`` and ``landvar lem-params`` end to end on tiny grids."""

import numpy as np
import pytest

from landvar import io
from landvar.cli import main
from landvar.lem import LEMParams, params_from_dataset

OPTIONS = ["--nx", "21", "--ny", "17", "--dx", "5", "--m", "0.5", "--D", "0.005", "--U", "0.01"]


def test_params_file_then_run(tmp_path):
    pfile = tmp_path / "p.nc"
    assert main(["lem-params", *OPTIONS, "--ci", "100", "--seed", "3", "--out", str(pfile)]) == 0
    ds = io.read_dataset(pfile, kind="lem_params")
    expect = LEMParams.from_ci(100.0, nx=21, ny=17, dx=5.0, m=0.5, D=0.005, U=0.01, seed=3)
    assert params_from_dataset(ds) == expect
    out = tmp_path / "o.nc"
    assert main(["lem", "--params", str(pfile), "--out", str(out)]) == 0
    res = io.read_dataset(out, kind="lem")
    assert int(res["converged"]) == 1 and float(res["max_residual"]) <= 1e-6
    assert params_from_dataset(res) == expect
    # the options form gives the same run, bit for bit
    out2 = tmp_path / "o2.nc"
    assert main(["lem", *OPTIONS, "--ci", "100", "--seed", "3", "--out", str(out2)]) == 0
    np.testing.assert_array_equal(
        io.read_dataset(out2)["elevation"].values, res["elevation"].values
    )


def test_continuation_and_overrides(tmp_path):
    first = tmp_path / "a.nc"
    assert main(["lem", *OPTIONS, "--ci", "100", "--out", str(first)]) == 0
    second = tmp_path / "b.nc"
    # an output is also a parameter file; options override its values
    args = ["lem", "--params", str(first), "--ci", "120", "--initial", str(first)]
    assert main([*args, "--out", str(second)]) == 0
    res = io.read_dataset(second, kind="lem")
    assert params_from_dataset(res).ci() == pytest.approx(120.0, rel=1e-12)
    assert res.attrs["initial_file"] == str(first)


def test_unconverged_run_exits_3_but_writes(tmp_path, capsys):
    out = tmp_path / "u.nc"
    assert main(["lem", *OPTIONS, "--ci", "1e3", "--max-steps", "2", "--out", str(out)]) == 3
    assert "did not converge" in capsys.readouterr().out
    res = io.read_dataset(out, kind="lem")
    assert int(res["converged"]) == 0 and "max_steps=2" in res.attrs["stop_reason"]
    args = ["lem", *OPTIONS, "--ci", "1e3", "--max-steps", "2", "--allow-unconverged"]
    assert main([*args, "--out", str(out)]) == 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--nx", "21", "--ny", "21", "--m", "0.5", "--D", "0.005", "--U", "0.01"], "--K or --ci"),
        ([*OPTIONS, "--ci", "10", "--K", "1"], "either --K or --ci"),
        ([*OPTIONS, "--K", "1", "--length", "3"], "--length only applies"),
        ([*OPTIONS, "--ci", "10", "--U", "-1"], "U must be"),
        ([*OPTIONS, "--ci", "10", "--initial", "/nonexistent.nc"], "no such file"),
    ],
)
def test_bad_input_is_a_one_line_error(tmp_path, capsys, argv, message):
    assert main(["lem", *argv, "--out", str(tmp_path / "x.nc")]) == 1
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_initial_of_another_shape_is_refused(tmp_path, capsys):
    small = tmp_path / "s.nc"
    assert main(["lem", *OPTIONS, "--ci", "10", "--out", str(small)]) == 0
    args = ["lem", "--nx", "21", "--ny", "25", *OPTIONS[4:], "--ci", "10", "--initial", str(small)]
    assert main([*args, "--out", str(tmp_path / "t.nc")]) == 1
    assert "elevation has shape (17, 21)" in capsys.readouterr().err
