"""The Snakemake pipeline end to end on the tiny config (tests/workflow/config/config.yaml).

Each test runs snakemake as a subprocess in a temporary working directory holding only a
config/config.yaml, with the repository's Snakefile (-s), so results/, logs/ and figures/ land
in the temporary directory (helpers in tests/workflow/helpers.py).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import xarray as xr
import yaml

from landvar import io
from landvar.naming import FIGURES
from tests.workflow.helpers import (
    SNAKEMAKE,
    dry_run_jobs,
    make_workdir,
    planned_jobs,
    snakemake,
    tiny_config,
)

pytestmark = pytest.mark.workflow


#: every figure rule, named as its output stem; the supplementary ones are not listed in the
#: tiny config, so its default (all of them) applies
FIGURE_RULES = tuple(FIGURES.values())


# --------------------------------------------------------------------------- static checks


# landvar runs every rule in the one virtualenv its package is installed in (the CLI of an
# installed package, see README); machines it targets have no conda, so per-rule conda
# environments would be untested guesses. That is the one lint accepted.
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."}


def test_lint_is_clean(tmp_path: Path) -> None:
    work = make_workdir(tmp_path)
    out = snakemake(work, "--lint", check=False)
    text = out.stdout + out.stderr
    lints = {line.strip()[2:-1] for line in text.splitlines() if line.strip().startswith("* ")}
    assert lints <= ACCEPTED_LINTS, text


def test_dry_run_lists_the_expected_jobs(tmp_path: Path) -> None:
    cfg = tiny_config()
    work = make_workdir(tmp_path)
    counts = planned_jobs(work)
    sweeps = cfg["lem"]["sweeps"]
    n_sweep = len({(s["domain"], m, c) for s in sweeps.values() for m in s["m"] for c in s["ci"]})
    n_d0 = len(cfg["lem"]["d0"]["m"]) * len(cfg["lem"]["d0"]["seeds"])
    n_lem = n_sweep + n_d0 + 1  # + the K = 0 run
    n_ocn = len(cfg["ocn"]["runs"])
    # the resolution study: each case at every dx, run but not diagnosed, one analysis per case
    n_cases = len(cfg["resolution"]["cases"])
    n_res = n_cases * len(cfg["resolution"]["dx"])
    assert counts["lem_params"] == counts["lem_steady_state"] == n_lem + n_res
    assert counts["diagnose_lem"] == n_lem
    assert counts["resolution_analysis"] == n_cases
    assert counts["ocn_params"] == counts["ocn_optimise"] == counts["diagnose_ocn"] == n_ocn
    n_stripe = sum(len(r["m"]) for r in cfg["stability"]["discrete"]["runs"])
    assert counts["stability_discrete"] == n_stripe
    singles = ("claims_table", "stability_lsa", "stability_critical", *FIGURE_RULES, "all")
    for rule in singles:
        assert counts[rule] == 1, rule
    assert sum(counts.values()) == (
        3 * n_lem + 2 * n_res + n_cases + 3 * n_ocn + n_stripe + len(singles)
    )


def test_resolution_runs_are_sequenced_coarse_to_fine(tmp_path: Path) -> None:
    """Each finer run of a resolution case starts from the next coarser steady state (lem
    --initial, the sweeps' grid sequencing); the coarsest from the seeded random surface."""
    cfg = tiny_config()
    work = make_workdir(tmp_path, cfg)
    domain, (case,) = cfg["resolution"]["domain"], cfg["resolution"]["cases"]
    target = f"results/resolution/{domain}_m{case['m']:g}_ci1e3.nc"
    text = snakemake(work, "-n", "--cores", "1", "-p", target).stdout
    names = [f"{domain}_m{case['m']:g}_ci1e3_dx{dx:g}" for dx in cfg["resolution"]["dx"]]
    lem_lines = {
        name: next(ln for ln in text.splitlines() if f"--out results/lem/{name}.nc" in ln)
        for name in names
    }
    assert "--initial" not in lem_lines[names[0]]
    for coarse, fine in zip(names[:-1], names[1:], strict=True):
        assert f"--initial results/lem/{coarse}.nc" in lem_lines[fine]
    analysis = next(ln for ln in text.splitlines() if "landvar resolution" in ln)
    assert all(f"results/lem/{n}.nc" in analysis for n in names)


def test_extra_seeds_add_replicates_the_claims_read_and_the_figures_do_not(tmp_path: Path) -> None:
    cfg = tiny_config()
    cfg["lem"]["sweeps"]["fig6"]["extra_seeds"] = [1, 2]
    work = make_workdir(tmp_path, cfg)
    jobs = dry_run_jobs(work, "--cores", "1", "--forceall")
    runs = {j.wildcards["case"] for j in jobs if j.rule == "lem_steady_state"}
    fig6 = [f"long_m0.5_ci{ci}" for ci in ("1e1", "1e2")]
    replicates = {f"{c}_seed{s}" for c in fig6 for s in (1, 2)}
    assert replicates <= runs and set(fig6) <= runs
    diagnosed = {j.wildcards["case"] for j in jobs if j.rule == "diagnose_lem"}
    assert replicates <= diagnosed  # the claims table reads every diagnostics file
    # the replicate's parameters carry the seed offset; Fig. 6 reads the base runs only
    out = snakemake(work, "--cores", "1", "results/params/lem/long_m0.5_ci1e1_seed2.nc")
    assert out.returncode == 0
    with xr.open_dataset(work / "results/params/lem/long_m0.5_ci1e1_seed2.nc") as ds:
        assert int(ds.attrs["param_seed"]) == cfg["seed"] + 2
    text = snakemake(work, "-n", "--cores", "1", "--forceall", "-p", "fig6_long_profiles").stdout
    fig6_line = next(line for line in text.splitlines() if "figure fig6" in line)
    assert "long_m0.5_ci1e1.nc" in fig6_line and "_seed1" not in fig6_line


def _resources_at(tmp_path: Path, n: int) -> dict[str, dict[str, int | str]]:
    """Resources of one job per heavy rule when the square domain and the OCN lattice are n²."""
    cfg = tiny_config()
    cfg["domains"]["square"].update(nx=n, ny=n)
    cfg["ocn"]["lattices"]["small"].update(nx=n, ny=n)
    jobs = dry_run_jobs(make_workdir(tmp_path / f"n{n}", cfg), "--cores", "1")
    case = {"case": "square_m0.5_ci1e3"}
    net = {"net": "small_gamma0.5_min_seed1"}
    wanted = {
        "lem_steady_state": case,
        "diagnose_lem": case,
        "ocn_optimise": net,
        "diagnose_ocn": net,
    }
    found = {j.rule: j.resources for j in jobs if wanted.get(j.rule) == j.wildcards}
    assert set(found) == set(wanted), found
    return found


def test_resources_scale_with_the_grid(tmp_path: Path) -> None:
    """A 1024² run asks SLURM for more memory, and its solvers for more time, than a 100² one.

    These are the resources snakemake resolves from the rules (common.smk) and passes to the
    SLURM executor as --mem and -t (the cluster test checks them against sacct).
    """
    small = _resources_at(tmp_path, 100)
    large = _resources_at(tmp_path, 1024)
    for rule in small:
        assert large[rule]["mem_mb"] > small[rule]["mem_mb"], rule
    # the solvers' time limits grow with the grid; the diagnostics' is a fixed 30 min (the
    # diagnostics of a 1024² LEM file took 70 s on a busy core)
    for rule in ("lem_steady_state", "ocn_optimise"):
        assert large[rule]["runtime"] > small[rule]["runtime"], rule


# Malformed configs: tests/workflow/test_config_validation.py (a table of 80).


# --------------------------------------------------------------------------- full run


def _nc_files(root: Path) -> list[Path]:
    return sorted((root / "results").rglob("*.nc"))


def test_full_run_outputs(finished_run: Path) -> None:
    cfg = tiny_config()
    files = _nc_files(finished_run)
    assert files
    for path in files:
        ds = io.read_dataset(path)
        for key in ("landvar_version", "landvar_git_commit", "params_sha256"):
            assert key in ds.attrs, (path, key)
        for name in ds.variables:
            assert {"units", "long_name"} <= set(ds[name].attrs), (path, name)
    for path in (finished_run / "results" / "lem").glob("*.nc"):
        ds = io.read_dataset(path, kind="lem")
        assert "config_sha256" in ds.attrs
    for stem in FIGURE_RULES:
        for fmt in cfg["figures"]["formats"]:
            figure = finished_run / "figures" / f"{stem}.{fmt}"
            assert figure.stat().st_size > 1000, figure
    claims = (finished_run / "figures" / "claims.md").read_text()
    assert "| Claim | Paper | Measured | Tolerance | Verdict |" in claims
    # one grid-resolution row per case of the resolution block, measured from its file
    (case,) = cfg["resolution"]["cases"]
    study = f"{cfg['resolution']['domain']}_m{case['m']:g}_ci1e3"
    row = next(line for line in claims.splitlines() if f"**grid-resolution-{study}**" in line)
    assert "not measured" not in row, row
    ds = io.read_dataset(finished_run / "results" / "resolution" / f"{study}.nc", kind="resolution")
    assert ds["dx"].values.tolist() == sorted(cfg["resolution"]["dx"], reverse=True)
    # the stability rows are measured from the continuum analysis and the steady states' spectra
    for claim in ("steady-states-stable", "ci-critical-trend"):
        row = next(line for line in claims.splitlines() if f"**{claim}**" in line)
        assert "not measured" not in row, row
    for log in (finished_run / "logs").rglob("*.log"):
        assert "Traceback" not in log.read_text(), log


def test_deleting_one_steady_state_reruns_it_and_its_dependents(
    finished_run: Path, tmp_path: Path
) -> None:
    work = tmp_path / "copy"
    shutil.copytree(finished_run, work, symlinks=True)
    rel = "results/lem/square_m0.5_ci1e3.nc"
    (work / rel).unlink()
    # every intermediate is part of the default target, so a missing one is rebuilt ...
    assert planned_jobs(work).get("lem_steady_state") == 1
    # ... and asked for alone, exactly that job runs
    assert planned_jobs(work, rel) == {"lem_steady_state": 1}
    snakemake(work, "--cores", "1", rel)
    # ... whose file is bit-identical to the first run's (same config, same data), so
    # Snakemake (which records input checksums) finds its dependents up to date.
    assert (work / rel).read_bytes() == (finished_run / rel).read_bytes()
    assert planned_jobs(work) == {}
    # A change that does alter one stage's inputs reruns exactly the affected runs and what
    # depends on them: here the long domain's CI length changes its two runs' K. The
    # supplementary figures S1-S3 read the diagnostics of every eroding run (S2/S3 select the
    # ones they show with the claims' own predicates), so they rerun too; S4 (K = 0) does not.
    # The stripe analyses take their width l from the long domain, so they, their merge and S6
    # rerun as well.
    cfg = yaml.safe_load((work / "config" / "config.yaml").read_text())
    cfg["domains"]["long"]["length"] = 90.0
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    assert planned_jobs(work) == {
        "lem_params": 2,
        "lem_steady_state": 2,
        "diagnose_lem": 2,
        "claims_table": 1,
        "fig6_long_profiles": 1,
        "figS1_identity_residuals": 1,
        "figS2_second_variation": 1,
        "figS3_dual_perturbations": 1,
        "stability_lsa": 1,
        "stability_discrete": 1,
        "stability_critical": 1,
        "figS6_channelization_threshold": 1,
        "all": 1,
    }


def test_rerun_of_an_ocn_gives_identical_data(finished_run: Path, tmp_path: Path) -> None:
    work = tmp_path / "copy"
    shutil.copytree(finished_run, work, symlinks=True)
    rel = "results/ocn/small_gamma0.5_min_seed1.nc"
    (work / rel).unlink()
    snakemake(work, "--cores", "2", rel)
    assert (work / rel).read_bytes() == (finished_run / rel).read_bytes()


def test_interrupted_run_leaves_nothing_a_rerun_trusts(tmp_path: Path) -> None:
    work = make_workdir(tmp_path)
    target = "results/lem/square_m0.5_ci1e3.nc"
    snakemake(work, "--cores", "1", "results/params/lem/square_m0.5_ci1e3.nc")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    proc = subprocess.Popen(
        [*SNAKEMAKE, "-d", str(work), "--cores", "1", target],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        start_new_session=True,
    )
    log = work / "logs" / "lem" / "square_m0.5_ci1e3.log"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not log.exists():
        time.sleep(0.1)
    time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGKILL)  # no chance to clean up: like a node dying
    proc.wait()
    assert not (work / target).exists()  # the job had not finished: nothing to trust
    # a killed Snakemake leaves its lock (it cannot know it died); --unlock, then rerun
    snakemake(work, "--unlock")
    snakemake(work, "--cores", "1", target)
    ds = io.read_dataset(work / target, kind="lem")
    assert int(ds["converged"].values) == 1
