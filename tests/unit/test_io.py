"""landvar.io: round trip, metadata, provenance, determinism, atomic writes, clear read errors."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from landvar import fields, io
from landvar.grid import RasterGrid


def _dataset() -> xr.Dataset:
    grid = RasterGrid(4, 5, 2.0)
    z = np.arange(20.0).reshape(4, 5)
    ds = xr.Dataset(
        {"elevation": (("y", "x"), z), "specific_catchment_area": (("y", "x"), z / 2)},
        coords={"x": grid.x, "y": grid.y},
    )
    return io.attach_parameters(ds, {"m": 0.5, "nx": 5, "flag": True, "name": "square"}, "abc123")


def test_round_trip_keeps_data_metadata_and_parameters(tmp_path: Path) -> None:
    # "field": a kind with no required content (io.LAYOUTS), so that the tiny dataset passes
    path = io.write_dataset(_dataset(), tmp_path / "sub" / "out.nc", kind="field")
    ds = io.read_dataset(path, kind="field")
    np.testing.assert_array_equal(ds["elevation"].values, np.arange(20.0).reshape(4, 5))
    assert ds["elevation"].attrs == {"units": "m", "long_name": "surface elevation h"}
    for name in ds.variables:
        assert {"units", "long_name"} <= set(ds[name].attrs), name
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds.attrs["landvar_kind"] == "field"
    assert ds.attrs["landvar_schema_version"] == io.SCHEMA_VERSION
    assert ds.attrs["landvar_version"]
    assert ds.attrs["landvar_git_commit"]
    assert ds.attrs["config_sha256"] == "abc123"
    params = io.read_parameters(ds)
    assert params == {"m": 0.5, "nx": 5, "flag": 1, "name": "square"}
    assert ds.attrs["params_sha256"] == io.params_hash(
        {"m": 0.5, "nx": 5, "flag": True, "name": "square"}
    )


def test_same_inputs_give_identical_files(tmp_path: Path) -> None:
    a = io.write_dataset(_dataset(), tmp_path / "a.nc", kind="lem")
    b = io.write_dataset(_dataset(), tmp_path / "b.nc", kind="lem")
    digest = [hashlib.sha256(p.read_bytes()).hexdigest() for p in (a, b)]
    assert digest[0] == digest[1]


def test_params_hash_is_canonical_and_sensitive() -> None:
    assert io.params_hash({"a": 1, "b": 2.0}) == io.params_hash({"b": 2.0, "a": 1})
    assert io.params_hash({"a": 1.0}) != io.params_hash({"a": 1.0000000000000002})
    with pytest.raises(ValueError, match="'a'"):
        io.params_hash({"a": float("nan")})


def test_a_variable_no_table_lists_needs_its_own_units(tmp_path: Path) -> None:
    ds = _dataset().assign(mystery=(("y", "x"), np.zeros((4, 5))))
    with pytest.raises(ValueError, match="mystery"):
        io.write_dataset(ds, tmp_path / "x.nc", kind="lem")
    assert list(tmp_path.iterdir()) == []
    ds["mystery"].attrs.update(units="1", long_name="a documented mystery")
    io.write_dataset(ds, tmp_path / "x.nc", kind="lem")


def test_dims_that_disagree_with_the_kinds_table_are_refused(tmp_path: Path) -> None:
    ds = _dataset().assign(max_residual=(("y", "x"), np.zeros((4, 5))))  # a scalar in lem files
    with pytest.raises(ValueError, match="max_residual.*dims"):
        io.write_dataset(ds, tmp_path / "x.nc", kind="lem")
    assert list(tmp_path.iterdir()) == []


def test_each_kind_is_annotated_from_its_own_table() -> None:
    # one name, two meanings: the period of the fastest stripe in a stability-discrete file,
    # the wavelength of the growing perturbation in the merged stability-critical table
    ds = xr.Dataset({"wavelength_discrete": ((), 25.0)})
    a = io.annotate(ds, "stability-discrete")["wavelength_discrete"].attrs["long_name"]
    b = io.annotate(ds.expand_dims(m=1, cells=1), "stability-critical")
    assert a == fields.STABILITY_DISCRETE["wavelength_discrete"].long_name
    assert b["wavelength_discrete"].attrs["long_name"] != a
    assert b["wavelength_discrete"].attrs["units"] == "m"


def test_every_layout_variable_is_in_its_kinds_table() -> None:
    assert set(io.LAYOUTS) == set(fields.FIELDS)
    for kind, layout in io.LAYOUTS.items():
        for name, dims in layout.variables.items():
            assert fields.FIELDS[kind][name].dims == dims, (kind, name)


def test_failed_write_leaves_no_file_and_keeps_the_old_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.nc"
    io.write_dataset(_dataset(), target, kind="lem")
    before = target.read_bytes()

    def explode(self, path, *args, **kwargs):
        Path(path).write_bytes(b"CDF half a file")  # a partial write, then the failure
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", explode)
    with pytest.raises(OSError, match="disk full"):
        io.write_dataset(_dataset(), target, kind="lem")
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.nc"]
    assert target.stat().st_mode & 0o777 == 0o666 & ~_current_umask()


def test_read_errors_are_clear(tmp_path: Path) -> None:
    with pytest.raises(io.LandvarFileError, match="no such file"):
        io.read_dataset(tmp_path / "missing.nc")

    good = io.write_dataset(_dataset(), tmp_path / "good.nc", kind="lem")
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(io.LandvarFileError, match="truncated or corrupt"):
        io.read_dataset(truncated)

    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"v": ("t", [1.0, 2.0])}).to_netcdf(foreign)
    with pytest.raises(io.LandvarFileError, match="not a landvar output"):
        io.read_dataset(foreign)

    old = tmp_path / "old.nc"
    ds = io.annotate(_dataset(), "lem")
    ds.attrs["landvar_schema_version"] = io.SCHEMA_VERSION + 1
    ds.to_netcdf(old)
    with pytest.raises(io.LandvarFileError, match="schema version"):
        io.read_dataset(old)

    with pytest.raises(io.LandvarFileError, match="expected 'ocn'"):
        io.read_dataset(good, kind="ocn")
    assert isinstance(io.LandvarFileError("x"), ValueError)


def test_write_needs_a_kind(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="kind"):
        io.write_dataset(_dataset(), tmp_path / "x.nc")


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
