"""io.LAYOUTS: every kind's real writer passes its own requirements; each requirement is checked.

One tiny file of every kind landvar writes is made with the real command (in-process), then
read as its kind; then every required variable and attribute is dropped in turn and the read
must fail in one line naming it (a half-written or foreign file is never taken for a result).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from landvar import io
from landvar.cli import main

LEM = ["--nx", "9", "--ny", "9", "--dx", "1", "--m", "0.5", "--ci", "10", "--D", "0.005"]
LEM += ["--U", "0.01"]
#: one case on a 16 m square at three dx, for `landvar resolution`
SQUARE = ["--m", "0.5", "--ci", "10", "--D", "0.005", "--U", "0.01"]
GRIDS = {"2": "9", "1": "17", "0.5": "33"}
OCN = ["--nx", "9", "--ny", "9", "--gamma", "0.5", "--sense", "min", "--patience", "100"]


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """One file of every kind, written by the real command."""
    root = tmp_path_factory.mktemp("kinds")
    f = {kind: root / f"{kind}.nc" for kind in io.LAYOUTS}
    diag_ocn = root / "diagnostics-ocn.nc"
    steps = [
        ["lem-params", *LEM, "--out", f["lem-params"]],
        ["lem", "--params", f["lem-params"], "--out", f["lem"]],
        ["ocn-params", *OCN, "--out", f["ocn-params"]],
        ["ocn", "--params", f["ocn-params"], "--out", f["ocn"]],
        ["diagnose", "--lem", f["lem"], "--out", f["diagnostics"], "--n-dual", "50"],
        ["diagnose", "--ocn", f["ocn"], "--out", diag_ocn, "--n-dual", "50"],
        ["claims", f["diagnostics"], diag_ocn, "--out", f["claims"]],
        ["route", "--elevation", f["lem"], "--out", f["routing"]],
        ["stability-lsa", "--m", "1", "--ci-curve", "40", "--points", "16"]
        + ["--out", f["stability-lsa"]],
        # a coarse stripe (19 cells): the layout, not the number, is what is tested here
        ["stability-discrete", "--m", "1", "--cells", "19", "--bracket", "15", "45"]
        + ["--dt", "2e-2", "--t-end", "0.4", "--scan", "0.2", "0.6", "0.02"]
        + ["--ci-curve", "20", "--dt-curve", "1e-2", "--t-end-curve", "0.2"]
        + ["--out", f["stability-discrete"]],
        ["stability-critical", "--lsa", f["stability-lsa"]]
        + ["--discrete", f["stability-discrete"], "--out", f["stability-critical"]],
    ]
    grids = [root / f"square_dx{dx}.nc" for dx in GRIDS]
    steps += [
        ["lem", "--nx", n, "--ny", n, "--dx", dx, *SQUARE, "--out", path]
        for (dx, n), path in zip(GRIDS.items(), grids, strict=True)
    ]
    steps.append(
        ["resolution", "--lem", *grids, "--case", "square_m0.5_ci1e1"]
        + ["--channel-threshold", "16", "--beta-range", "1", "8", "--out", f["resolution"]]
    )
    for argv in steps:
        assert main([str(a) for a in argv]) == 0, argv
    f["diagnostics-ocn"] = diag_ocn
    return f


def _kind_of(name: str) -> str:
    return "diagnostics" if name == "diagnostics-ocn" else name


def test_every_kind_has_a_writer_and_a_layout(files) -> None:
    assert set(io.LAYOUTS) == {"lem-params", "lem", "ocn-params", "ocn", "diagnostics"} | {
        "claims",
        "routing",
        "stability-lsa",
        "stability-discrete",
        "stability-critical",
        "resolution",
    }
    for name, path in files.items():
        ds = io.read_dataset(path, kind=_kind_of(name))  # the writer meets its own layout
        assert ds.attrs["landvar_kind"] == _kind_of(name)


@pytest.mark.parametrize("name", list(io.LAYOUTS))
def test_layout_is_what_the_writer_writes(files, name) -> None:
    """Every requirement is met by the writer, with the declared dims (not merely present)."""
    ds = io.read_dataset(files[name])
    layout = io.LAYOUTS[name]
    for var, dims in layout.variables.items():
        assert ds[var].dims == dims, var
    assert set(layout.attributes) <= set(ds.attrs)


def _cases():
    for kind, layout in io.LAYOUTS.items():
        for var in layout.variables:
            yield pytest.param(kind, "variable", var, id=f"{kind}-var-{var}")
        for attr in layout.attributes:
            yield pytest.param(kind, "attribute", attr, id=f"{kind}-attr-{attr}")


@pytest.fixture(scope="module")
def loaded(files) -> dict[str, xr.Dataset]:
    return {kind: io.read_dataset(files[kind]) for kind in io.LAYOUTS}


@pytest.mark.parametrize(("kind", "what", "name"), list(_cases()))
def test_dropping_a_requirement_fails_naming_it(loaded, tmp_path, kind, what, name) -> None:
    ds = loaded[kind]
    if what == "variable":
        broken = ds.drop_vars(name)
    else:
        broken = ds.copy()
        broken.attrs = {k: v for k, v in ds.attrs.items() if k != name}
    path = tmp_path / "broken.nc"
    broken.to_netcdf(path, engine="netcdf4")
    with pytest.raises(io.LandvarFileError) as info:
        io.read_dataset(path, kind=kind)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {kind} file lacks {what}")
    assert repr(name) in message
    assert "incomplete or written by another version" in message
    assert f"rerun the step that wrote it (`{io.LAYOUTS[kind].writer}`)" in message
    # without a kind nothing is promised, so nothing is checked
    io.read_dataset(path)


def test_half_written_lem_file_is_refused_and_names_converged(loaded, tmp_path) -> None:
    # the case: 2 of the 16 data variables, `converged` among the missing ones
    ds = loaded["lem"][["elevation", "max_residual"]]
    ds.attrs = dict(loaded["lem"].attrs)
    path = tmp_path / ".s.abcdefgh.tmp.nc"
    ds.to_netcdf(path, engine="netcdf4")
    with pytest.raises(io.LandvarFileError, match="lacks variables .*'converged'"):
        io.read_dataset(path, kind="lem")


def test_wrong_dims_are_refused(loaded, tmp_path) -> None:
    ds = loaded["lem"].copy()
    ds["elevation"] = ds["elevation"].transpose("x", "y")
    path = tmp_path / "transposed.nc"
    ds.to_netcdf(path, engine="netcdf4")
    with pytest.raises(io.LandvarFileError, match=r"'elevation' with dims \('x', 'y'\)"):
        io.read_dataset(path, kind="lem")


def test_a_reader_may_accept_several_kinds(files) -> None:
    for name in ("lem-params", "lem"):
        io.read_dataset(files[name], kind=("lem-params", "lem"))
    with pytest.raises(io.LandvarFileError, match="holds 'ocn' data, expected 'lem-params' or"):
        io.read_dataset(files["ocn"], kind=("lem-params", "lem"))
    with pytest.raises(ValueError, match="kind"):
        io.read_dataset(files["lem"], kind=())


def test_unreadable_files_are_one_line_with_advice(files, tmp_path) -> None:
    good = files["lem"].read_bytes()
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(good[: len(good) // 3])
    with pytest.raises(io.LandvarFileError) as info:
        io.read_dataset(truncated, kind="lem")
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{truncated}: ")
    assert "truncated or corrupt" in message
    assert "delete it and rerun the step that wrote it (`landvar lem`)" in message

    empty = tmp_path / "empty.nc"
    empty.write_bytes(b"")
    with pytest.raises(io.LandvarFileError, match="is empty .*delete it"):
        io.read_dataset(empty)

    text = tmp_path / "notes.txt"
    text.write_text("h = 1 m\nnot netCDF\n")
    with pytest.raises(io.LandvarFileError, match=r"notes.txt: not a netCDF file") as info:
        io.open_netcdf(text)
    assert "\n" not in str(info.value) and "delete" not in str(info.value)

    with pytest.raises(io.LandvarFileError, match="is a directory"):
        io.read_dataset(tmp_path)


def test_open_netcdf_reads_foreign_files(tmp_path) -> None:
    path = tmp_path / "foreign.nc"
    xr.Dataset({"z": (("y", "x"), np.ones((3, 4)))}).to_netcdf(path)
    assert io.open_netcdf(path)["z"].shape == (3, 4)
