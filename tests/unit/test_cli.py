"""The landvar CLI: help without numerics, one-line errors, the route subcommand end to end."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from landvar import io
from landvar.cli import main
from landvar.grid import RasterGrid
from landvar.routing import specific_catchment_area


def test_help_lists_commands_and_compiles_nothing() -> None:
    code = (
        "import sys; from landvar.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "assert 'numba' not in sys.modules, 'landvar --help imported numba'\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "route" in out.stdout


def test_parameter_files_are_written_without_numerics(tmp_path: Path) -> None:
    # `landvar lem-params` runs once per case of the pipeline: it must not load the solver
    # (numba, scipy), which the lazy landvar.lem face defers to the first use of a solver name
    out = tmp_path / "p.nc"
    code = (
        "import sys; from landvar.cli import main\n"
        f"main(['lem-params', '--nx', '11', '--ny', '11', '--dx', '1', '--m', '0.5',"
        f" '--ci', '100', '--D', '0.005', '--U', '0.01', '--out', {str(out)!r}])\n"
        "assert 'numba' not in sys.modules and 'scipy' not in sys.modules, 'solver imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.exists()


def test_route_command(tmp_path: Path) -> None:
    grid = RasterGrid(7, 9, 2.0)
    z = np.random.default_rng(3).random(grid.shape)
    src = tmp_path / "z.nc"
    io.write_dataset(
        xr.Dataset({"elevation": (("y", "x"), z)}, coords={"x": grid.x, "y": grid.y}),
        src,
        kind="field",
    )
    out = tmp_path / "a.nc"
    assert main(["route", "--elevation", str(src), "--out", str(out)]) == 0
    ds = io.read_dataset(out, kind="routing")
    np.testing.assert_array_equal(
        ds["specific_catchment_area"].values, specific_catchment_area(z, 2.0)
    )
    assert ds.attrs["param_dx"] == 2.0


def test_bad_input_is_one_line_error(tmp_path: Path, capsys) -> None:
    assert main(["route", "--elevation", str(tmp_path / "nope.nc"), "--out", "x.nc"]) == 1
    err = capsys.readouterr().err
    assert "landvar route: error:" in err and "Traceback" not in err
