"""A sweep with ``initial: {from: <sweep>}`` starts each run from the other sweep's steady state.

The tiny config gains domain ``fine`` (the square's 96 m at dx = 2 m) and sweep ``seq`` on it,
sequenced from ``fig2``; only the fine m = 0.5, CI = 1e3 case and what it needs are built.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from landvar import io
from tests.workflow.helpers import make_workdir, snakemake, tiny_config

pytestmark = pytest.mark.workflow

FINE = "results/lem/fine_m0.5_ci1e3.nc"
COARSE = "results/lem/square_m0.5_ci1e3.nc"


def _config() -> dict:
    cfg = tiny_config()
    cfg["domains"]["fine"] = dict(cfg["domains"]["square"], nx=49, ny=49, dx=2.0)
    cfg["lem"]["sweeps"]["seq"] = {
        "domain": "fine", "m": [0.5], "ci": [1000], "initial": {"from": "fig2"},
    }  # fmt: skip
    return cfg


def test_sequenced_case_runs_from_the_coarse_steady_state(tmp_path: Path) -> None:
    work = make_workdir(tmp_path, _config())
    plan = snakemake(work, "-n", "-p", "--cores", "1", FINE).stdout
    assert f"--initial {COARSE}" in plan, plan
    # only the sequenced case names a start; the random-start coarse run does not
    assert plan.count("--initial") == 1, plan

    snakemake(work, "--cores", "2", FINE)
    fine = io.read_dataset(work / FINE, kind="lem")
    coarse = io.read_dataset(work / COARSE, kind="lem")
    assert int(fine["converged"]) == 1
    assert fine.attrs["initial_surface"] == COARSE
    assert fine.attrs["initial_grid"] == "25 x 25 nodes, dx 4 m"
    assert fine.attrs["initial_interpolation"] == "bilinear"
    assert fine.attrs["initial_config_sha256"] == coarse.attrs["config_sha256"]
    # the start is part of the case's config: the same case from a random start hashes otherwise
    cfg = _config()
    del cfg["lem"]["sweeps"]["seq"]["initial"]
    other = make_workdir(tmp_path / "random-start", cfg)
    params = "results/params/lem/fine_m0.5_ci1e3.nc"
    snakemake(other, "--cores", "1", params)
    random_start = io.read_dataset(other / params, kind="lem-params")
    assert fine.attrs["config_sha256"] != random_start.attrs["config_sha256"]

    # a change of the coarse case's solver output reruns the fine one (it is an input)
    plan = snakemake(work, "-n", "--cores", "1", "--forcerun", COARSE, FINE).stdout
    assert "fine_m0.5_ci1e3" in plan, plan
