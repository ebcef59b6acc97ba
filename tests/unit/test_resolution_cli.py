"""``landvar resolution``: one case at three dx in, statistics and their analysis out."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from landvar import io
from landvar.cli import main
from landvar.fields import RESOLUTION_STATISTICS
from landvar.resolution import STATISTICS, StatisticsSettings, steady_state_statistics

PHYSICS = ["--m", "0.5", "--ci", "10", "--D", "0.005", "--U", "0.01"]
GRIDS = {"2": "9", "1": "17", "0.5": "33"}  # a 16 m square
OPTIONS = ["--case", "square_m0.5_ci1e1", "--channel-threshold", "16", "--beta-range", "1", "8"]


def lem(path: Path, dx: str, n: str, *extra: str) -> Path:
    assert (
        main(["lem", "--nx", n, "--ny", n, "--dx", dx, *PHYSICS, *extra, "--out", str(path)]) == 0
    )
    return path


@pytest.fixture(scope="module")
def grids(tmp_path_factory) -> list[Path]:
    root = tmp_path_factory.mktemp("grids")
    return [lem(root / f"dx{dx}.nc", dx, n) for dx, n in GRIDS.items()]


def test_fields_table_lists_every_statistic():
    assert tuple(RESOLUTION_STATISTICS) == STATISTICS


def test_writes_statistics_and_analysis(grids, tmp_path):
    out = tmp_path / "res.nc"
    # given finest first: the file lists the grids coarsest first
    assert main(["resolution", "--lem", *map(str, grids[::-1]), *OPTIONS, "--out", str(out)]) == 0
    ds = io.read_dataset(out, kind="resolution")
    np.testing.assert_array_equal(ds["dx"].values, [2.0, 1.0, 0.5])
    for name, var in ds.variables.items():
        assert var.attrs.get("units") and var.attrs.get("long_name"), name
    assert ds.attrs["case"] == "square_m0.5_ci1e1"
    assert int(ds["all_converged"]) == 1 and ds["converged"].values.tolist() == [1, 1, 1]
    assert ds.attrs["analysis_note"] == "every grid's steady state converged"
    # the spectrum of each grid's state, as landvar.lem computes it (CI = 10: unchannelled,
    # stable); the default node limit covers these grids
    from landvar.lem import params_from_dataset, steady_state_spectrum

    source = xr.open_dataset(grids[2])
    expected = steady_state_spectrum(source["elevation"].values, params_from_dataset(source))
    assert float(ds["sigma_max"].values[2]) == pytest.approx(expected.sigma_max, rel=1e-9)
    assert np.all(ds["sigma_max"].values < 0)
    assert float(ds["relaxation_time"]) == pytest.approx(
        params_from_dataset(source).relaxation_time(), rel=1e-12
    )
    settings = StatisticsSettings(length=16.0, channel_threshold=16.0, beta_range=(1.0, 8.0))
    source = xr.open_dataset(grids[1])
    direct = steady_state_statistics(source["elevation"].values, 1.0, settings)
    for name in STATISTICS:
        assert ds[name].values[1] == pytest.approx(direct[name], rel=1e-12, nan_ok=True)
        assert f"{name}_reason" in ds.attrs
        if int(ds[f"{name}_asymptotic"]):
            assert np.isfinite(float(ds[f"{name}_reference_error"]))
        else:
            assert np.isnan(float(ds[f"{name}_limit"]))
    assert ds.attrs["param_ci"] == pytest.approx(10.0)
    # each grid's channel network as the diagnostics compute it, angles over the reference
    # grid's five links (here 5 m: 10 links at dx = 0.5)
    from landvar.variational.channels import channel_statistics, valley_width
    from landvar.variational.dual import d8_receivers

    source = xr.open_dataset(grids[2])
    h = source["elevation"].values
    rec = d8_receivers(h, 0.5)
    expected = channel_statistics(rec, h.shape, 0.5, 8.0, reach=10) | valley_width(h, rec, 0.5, 8.0)
    for name in ("channel_heads", "strahler_max", "valley_width", "channel_length"):
        assert ds[f"network_{name}"].values[2] == pytest.approx(expected[name], nan_ok=True)
    angle = ds["network_bifurcation_angle_mean"].values[2]
    assert angle == pytest.approx(expected["bifurcation_angle_mean"], nan_ok=True)


def test_unconverged_grid_is_recorded(grids, tmp_path):
    stopped = lem(tmp_path / "stopped.nc", "0.5", "33", "--max-steps", "1")
    out = tmp_path / "res.nc"
    assert (
        main(
            ["resolution", "--lem", *map(str, grids[:2]), str(stopped), *OPTIONS, "--out", str(out)]
        )
        == 0
    )
    ds = io.read_dataset(out, kind="resolution")
    assert ds["converged"].values.tolist() == [1, 1, 0]
    assert int(ds["all_converged"]) == 0
    assert (
        ds.attrs["analysis_note"] == "not trusted: the steady state at dx = 0.5 m did not converge"
    )


def test_bad_inputs(grids, tmp_path, capsys):
    other = lem(tmp_path / "m1.nc", "0.5", "33", "--m", "1")
    wide = tmp_path / "wide.nc"
    assert (
        main(["lem", "--nx", "41", "--ny", "33", "--dx", "0.5", *PHYSICS, "--out", str(wide)]) == 0
    )
    out = str(tmp_path / "res.nc")
    cases = [
        ([*map(str, grids[:2])], OPTIONS, "at least 3 grids"),
        ([*map(str, grids[:2]), str(other)], OPTIONS, "m = 1"),
        ([*map(str, grids[:2]), str(wide)], OPTIONS, "one domain per case"),
        ([*map(str, grids[:2]), str(grids[1])], OPTIONS, "dx 1 m again"),
        ([*map(str, grids)], [*OPTIONS, "--reference-dx", "0.25"], "no input has this dx"),
        ([*map(str, grids)], [*OPTIONS[:-2], "8", "1"], "--beta-range 8 1"),
        ([*map(str, grids)], [*OPTIONS, "--ring-fraction", "0.01"], "hold no ring"),
    ]
    for files, options, message in cases:
        assert main(["resolution", "--lem", *files, *options, "--out", out]) == 1
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
        assert not Path(out).exists()


def test_figure_s5(grids, tmp_path, capsys):
    res = tmp_path / "res.nc"
    assert main(["resolution", "--lem", *map(str, grids), *OPTIONS, "--out", str(res)]) == 0
    out = tmp_path / "figS5"
    argv = ["figure", "figS5", *map(str, grids), str(res), "--out", str(out)]
    assert main([*argv, "--formats", "png", "--dpi", "50"]) == 0
    assert (tmp_path / "figS5.png").stat().st_size > 0
    # a resolution file whose grids are not all given is refused, naming the missing one
    missing = ["figure", "figS5", *map(str, grids[:2]), str(res), "--out", str(tmp_path / "x")]
    assert main([*missing, "--formats", "png"]) == 1
    assert f"its grid {grids[2]} is not among the inputs" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("dx", "reference", "reach"), [(1.0, 1.0, 5), (0.25, 1.0, 20), (2.0, 1.0, 2)]
)
def test_network_angles_span_the_reference_grids_five_links(monkeypatch, dx, reference, reach):
    # the bifurcation angle is taken over the same length on every grid: ANGLE_REACH links of
    # the reference grid (at least one link)
    from landvar.commands import resolution
    from landvar.variational import channels

    seen, original = [], channels.channel_statistics

    def spy(receivers, shape, dx_, threshold, reach=channels.ANGLE_REACH):
        seen.append((threshold, reach))
        return original(receivers, shape, dx_, threshold, reach=reach)

    monkeypatch.setattr(channels, "channel_statistics", spy)
    h = np.zeros((5, 5))
    h[1:-1, 1:-1] = 1.0 + np.arange(9).reshape(3, 3) * 0.1  # no pits: every node drains out
    out = resolution._network_statistics(h, dx, 16.0, reference)
    assert seen == [(8.0, reach)] and set(out) == set(resolution.NETWORK)
