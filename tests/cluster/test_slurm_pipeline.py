"""The landvar pipeline itself on a real one-node SLURM cluster, with ``--profile profiles/slurm``.

A cut of the workflow tests' tiny config (one run of each kind: ``cluster_config``) runs twice:
once with the repository's SLURM profile, in which only the two placeholders the README tells
users to fill in (account, partition) are set, and once locally. Every non-local job must have
run as one SLURM job that COMPLETED (from sacct), with the resources its rule computed and the
environment the README advises, and both runs must have written the same data. A LEM job that
fails inside SLURM must fail the run with SLURM's verdict in Snakemake's log.

Opt-in like every cluster test (``LANDVAR_CLUSTER_TESTS=1``, root); the cluster is the session's
``slurm_cluster`` fixture (conftest.py), stopped at the end whatever happened.
"""

from __future__ import annotations

import os
import re
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from landvar import io
from landvar.naming import FIGURES
from tests.cluster.slurm import (
    FAST_POLLING,
    MARKS,
    profile_with_placeholders_set,
    require_plugin,
    run_uuid,
    sacct_batch_scripts,
    sacct_environments,
    sacct_jobs,
    submitted_ids,
    wait_for_sacct,
)
from tests.workflow.helpers import (
    REPO,
    PlannedJob,
    dry_run_jobs,
    make_workdir,
    snakemake,
    tiny_config,
)

pytestmark = MARKS

# Both runs stop at the claims table, which needs every result of the config: the figures are
# local rules (snakemake's own process, also with the SLURM profile) and are tested by the
# workflow tests; leaving them out saves half a minute of CPU.
TARGETS = ["results/claims.nc"]
# A generous bound: the run through SLURM takes 1-3 min on 2 cores, depending on their load.
RUN_TIMEOUT = 1200


def cluster_config() -> dict:
    """The tiny config of the workflow tests with one run of each kind: 6 runs, the stripe's
    two stability analyses and the resolution case (three grids and its analysis), 18 SLURM
    jobs.

    A LEM run with K from CI on each domain (square, long), a D = 0 run, the K = 0 run, an OCN
    minimisation and maximisation, the continuum stability analysis and one discrete stripe
    threshold, the tiny resolution block's one case at its three dx (each finer run started
    from the coarser one) and its analysis, i.e. every non-local rule on every kind of input. All 17
    runs of the tiny config would make 34 SLURM jobs: each pays two snakemake start-ups besides
    landvar's own (~7 s of CPU per job in sacct's TotalCPU), and that run took 7 min on this
    project's 2 (busy) cores.
    The workflow tests run all of them locally.
    """
    cfg = tiny_config()
    sweeps = cfg["lem"]["sweeps"]
    sweeps["fig2"].update(m=[0.5], ci=[1000])
    sweeps["fig6"].update(m=[0.5], ci=[100])
    cfg["lem"]["d0"].update(m=[0.5], seeds=[1])
    kept = {(0.5, "min"), (-0.5, "max")}
    cfg["ocn"]["runs"] = [r for r in cfg["ocn"]["runs"] if (r["gamma"], r["sense"]) in kept]
    assert len(cfg["ocn"]["runs"]) == 2
    # the figures may only ask for runs the config makes (checked before any job)
    cfg["figures"]["fig5"]["m"] = [0.5]
    cfg["figures"]["fig6"]["fields_ci"] = [100]
    return cfg


def snakefile_localrules() -> set[str]:
    """The rules run by snakemake itself, not SLURM: the Snakefile's ``localrules`` and the
    figure rules (one per ``landvar.naming.FIGURES`` entry, local by their own directive)."""
    text = (REPO / "Snakefile").read_text()
    block = re.search(r"(?m)^localrules:\n((?:[ \t]+\w+,?[ \t]*\n)+)", text)
    assert block, "the Snakefile has no multi-line 'localrules:' block"
    return set(re.findall(r"\w+", block.group(1))) | set(FIGURES.values())


def slurm_comment(job: PlannedJob) -> str:
    """The ``--comment`` snakemake-executor-plugin-slurm (2.8) gives a job of this rule."""
    if not job.wildcards:
        return f"rule_{job.rule}"
    return f"rule_{job.rule}_wildcards_{'_'.join(job.wildcards.values())}"


def slurm_minutes(minutes: int) -> str:
    """sacct's Timelimit of ``sbatch -t minutes``: [D-]HH:MM:SS."""
    days, rest = divmod(minutes, 24 * 60)
    text = f"{rest // 60:02d}:{rest % 60:02d}:00"
    return f"{days}-{text}" if days else text


@dataclass
class PipelineRuns:
    slurm: Path  # working directory of the run through SLURM
    local: Path  # working directory of the local run of the same config
    output: str  # snakemake's output of the SLURM run
    planned: list[PlannedJob]  # its dry run
    job_env: dict[str, str]  # what the README says to export before a cluster run
    jobs: dict[str, dict[str, str]]  # sacct's record of the run's SLURM jobs


@pytest.fixture(scope="module")
def slurm_profile(slurm_cluster: dict[str, str], tmp_path_factory) -> Path:
    require_plugin()
    return profile_with_placeholders_set(
        tmp_path_factory.mktemp("profile") / "slurm",
        slurm_cluster["account"],
        slurm_cluster["partition"],
    )


@pytest.fixture(scope="module")
def job_env(tmp_path_factory) -> dict[str, str]:
    # the caller's cache if it set one (.ci/run shares one with make test), else a new one
    cache = os.environ.get("NUMBA_CACHE_DIR") or str(tmp_path_factory.mktemp("numba-cache"))
    return {"NUMBA_CACHE_DIR": cache, "HDF5_USE_FILE_LOCKING": "FALSE"}


@pytest.fixture(scope="module")
def runs(slurm_profile: Path, job_env: dict[str, str], tmp_path_factory) -> PipelineRuns:
    root = tmp_path_factory.mktemp("pipeline")
    # The local run first: it also fills the numba cache that the SLURM jobs then load from.
    # (Compiling takes 10-40 s of CPU per kernel set; through SLURM, a job that long also
    # stretches the plugin's status-poll interval, by 10 s per poll that finds no job done.)
    local = make_workdir(root / "local", cluster_config())
    t0 = time.monotonic()
    snakemake(local, "--cores", "2", *TARGETS, timeout=RUN_TIMEOUT, env=job_env)
    t_local = time.monotonic() - t0

    slurm = make_workdir(root / "slurm", cluster_config())
    profile = ["--profile", str(slurm_profile)]
    planned = dry_run_jobs(slurm, *profile, *TARGETS)
    t0 = time.monotonic()
    out = snakemake(
        slurm, *profile, *FAST_POLLING, *TARGETS, check=False, timeout=RUN_TIMEOUT, env=job_env
    )
    t_slurm = time.monotonic() - t0
    output = out.stdout + out.stderr
    (root / "snakemake-slurm.out").write_text(output)
    assert out.returncode == 0, f"the SLURM run failed:\n{output[-6000:]}"

    jobs = sacct_jobs(
        ["Comment", "State", "ExitCode", "ReqMem", "Timelimit", "ReqCPUS"], name=run_uuid(output)
    )
    print(
        f"\nlandvar pipeline ({' '.join(TARGETS)}): locally (--cores 2) {t_local:.0f} s; "
        f"through SLURM {t_slurm:.0f} s, {len(jobs)} SLURM jobs, "
        f"ids {', '.join(sorted(jobs, key=int))}"
    )
    return PipelineRuns(slurm, local, output, planned, job_env, jobs)


def test_every_nonlocal_job_ran_as_one_completed_slurm_job(runs: PipelineRuns) -> None:
    local_rules = snakefile_localrules()
    remote = [j for j in runs.planned if j.rule not in local_rules]
    # the pipeline's heavy stages are the non-local ones
    assert {j.rule for j in remote} == {
        "lem_steady_state",
        "ocn_optimise",
        "diagnose_lem",
        "diagnose_ocn",
        "stability_lsa",
        "stability_discrete",
        "resolution_analysis",
    }

    # sacct knows exactly the jobs snakemake submitted (all named after the run's id) ...
    assert sorted(runs.jobs) == sorted(submitted_ids(runs.output))
    # ... one per non-local job of the plan, and each COMPLETED
    assert len(runs.jobs) == len(remote)
    states = {j: (v["State"], v["ExitCode"]) for j, v in runs.jobs.items()}
    assert states == {j: ("COMPLETED", "0:0") for j in runs.jobs}, states

    # each job's comment names its rule and wildcards, i.e. the planned jobs map one to one
    # onto the SLURM jobs ...
    by_comment = {v["Comment"]: job_id for job_id, v in runs.jobs.items()}
    planned_by_comment = {slurm_comment(j): j for j in remote}
    assert len(by_comment) == len(runs.jobs)
    assert set(by_comment) == set(planned_by_comment)
    print(
        "SLURM jobs by rule:",
        dict(Counter(planned_by_comment[c].rule for c in by_comment)),
    )
    # ... and got what their rule asked for (common.smk's grid-scaled mem_mb and runtime)
    for comment, job in planned_by_comment.items():
        record = runs.jobs[by_comment[comment]]
        asked = (f"{job.resources['mem_mb']}M", slurm_minutes(job.resources["runtime"]), "1")
        assert (record["ReqMem"], record["Timelimit"], record["ReqCPUS"]) == asked, comment

    # and the local rules ran in snakemake's own process, each job once
    ran_locally = Counter(re.findall(r"(?m)^localrule (\w+):$", runs.output))
    assert ran_locally == Counter(j.rule for j in runs.planned if j.rule in local_rules)


def test_slurm_jobs_ran_the_venvs_landvar_in_the_advised_environment(runs: PipelineRuns) -> None:
    ids = sorted(runs.jobs, key=int)
    # --export=ALL: each job was submitted with the environment of the shell that started
    # snakemake, here what the README tells users to export
    envs = sacct_environments(ids)
    assert set(envs) == set(ids)
    for job_id, env in envs.items():
        for key, value in runs.job_env.items():
            assert env.get(key) == value, (job_id, key)
    # each job runs snakemake with the interpreter of the submitting snakemake (the venv's) ...
    scripts = sacct_batch_scripts(ids)
    assert set(scripts) == set(ids)
    for job_id, script in scripts.items():
        assert f"{sys.executable} -m snakemake" in script, (job_id, script)
    # ... whose rules call that interpreter's landvar (common.smk: LANDVAR); the shell command
    # is in each job's SLURM log (printshellcmds)
    logs = submitted_ids(runs.output)
    command = {
        "lem_steady_state": "lem",
        "ocn_optimise": "ocn",
        "diagnose_lem": "diagnose",
        "diagnose_ocn": "diagnose",
        "stability_lsa": "stability-lsa",
        "stability_discrete": "stability-discrete",
        "resolution_analysis": "resolution",
    }
    for job_id, record in runs.jobs.items():
        # slurm_comment: rule_<rule>, then _wildcards_<values> for a rule with wildcards
        rule = re.fullmatch(r"rule_(\w+?)(?:_wildcards_.*)?", record["Comment"]).group(1)
        text = Path(runs.slurm, logs[job_id]).read_text()
        assert f"{sys.executable} -m landvar {command[rule]} " in text, (job_id, rule)


def _same_value(a: object, b: object) -> bool:
    """Bit-identical attribute values (numpy scalars and arrays by their bytes: NaN == NaN)."""
    if isinstance(a, np.ndarray | np.generic) or isinstance(b, np.ndarray | np.generic):
        a, b = np.asarray(a), np.asarray(b)
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    return type(a) is type(b) and a == b


def _assert_same_dataset(path_a: Path, path_b: Path) -> None:
    a, b = io.read_dataset(path_a), io.read_dataset(path_b)
    assert list(a.variables) == list(b.variables), path_a
    for name in a.variables:
        va, vb = a[name].variable, b[name].variable
        assert va.dims == vb.dims and va.dtype == vb.dtype and va.shape == vb.shape, (path_a, name)
        if va.dtype.kind == "O":  # strings
            assert va.values.tolist() == vb.values.tolist(), (path_a, name)
        else:  # bit for bit (NaNs and signed zeros included)
            assert va.values.tobytes() == vb.values.tobytes(), (path_a, name)
        assert va.attrs.keys() == vb.attrs.keys(), (path_a, name)
        for key in va.attrs:
            assert _same_value(va.attrs[key], vb.attrs[key]), (path_a, name, key)
    # Global attributes too, all of them: landvar records no time or host, only what the config
    # and the code determine (params_sha256, config_sha256, version, git commit, input paths
    # relative to the working directory), so a job's node must not show in its file.
    assert a.attrs.keys() == b.attrs.keys(), path_a
    for key in a.attrs:
        assert _same_value(a.attrs[key], b.attrs[key]), (path_a, key)


def test_slurm_outputs_equal_a_local_run(runs: PipelineRuns) -> None:
    def nc_files(root: Path) -> list[Path]:
        return sorted(p.relative_to(root) for p in (root / "results").rglob("*.nc"))

    files = nc_files(runs.slurm)
    assert files == nc_files(runs.local)
    n_lem = sum(1 for j in runs.planned if j.rule == "lem_steady_state")
    n_ocn = sum(1 for j in runs.planned if j.rule == "ocn_optimise")
    n_lsa = sum(1 for j in runs.planned if j.rule == "stability_lsa")
    n_stripe = sum(1 for j in runs.planned if j.rule == "stability_discrete")
    n_diag = sum(1 for j in runs.planned if j.rule in ("diagnose_lem", "diagnose_ocn"))
    n_res = sum(1 for j in runs.planned if j.rule == "resolution_analysis")
    assert n_lsa == n_stripe == n_res == 1
    # params and steady state / network of each run, the diagnostics of each run but the
    # resolution runs (not diagnosed), the stability analyses, their merge, the resolution
    # analysis and the claims table
    assert len(files) == 2 * (n_lem + n_ocn) + n_diag + n_lsa + n_stripe + n_res + 2
    for rel in files:
        ds = io.read_dataset(runs.slurm / rel)
        assert "params_sha256" in ds.attrs, rel
        _assert_same_dataset(runs.slurm / rel, runs.local / rel)
    claims = "figures/claims.md"
    assert (runs.slurm / claims).read_text() == (runs.local / claims).read_text()


def test_failing_landvar_job_fails_the_run_with_slurms_verdict(
    slurm_profile: Path, job_env: dict[str, str], tmp_path: Path
) -> None:
    """A steady-state job whose parameter file is truncated (as a failed copy or a full disk
    leaves it) fails inside SLURM; the run fails, naming the SLURM job and its state."""
    case = "square_m0.5_ci1e3"
    params = f"results/params/lem/{case}.nc"
    target = f"results/lem/{case}.nc"
    work = make_workdir(tmp_path, cluster_config())
    snakemake(work, "--cores", "1", params, env=job_env)  # a local rule anyway
    data = (work / params).read_bytes()
    (work / params).write_bytes(data[: len(data) // 2])

    t0 = time.monotonic()
    out = snakemake(
        work, "--profile", str(slurm_profile), *FAST_POLLING, target, check=False, env=job_env
    )
    output = out.stdout + out.stderr
    assert out.returncode != 0, output[-4000:]
    submitted = submitted_ids(output)
    assert len(submitted) == 1, output[-4000:]
    [(job_id, slurm_log)] = submitted.items()
    state = wait_for_sacct([job_id])[job_id]
    print(f"\nfailing lem job: SLURM job {job_id} {state}, {time.monotonic() - t0:.0f} s")
    # SLURM's verdict (from sacct) is in snakemake's output and in its log file
    verdict = f"SLURM-job '{job_id}' failed, SLURM status is: 'FAILED'. Reason:"
    assert verdict in output, output[-4000:]
    # (the newest log: the first is the local run that made the parameter file)
    log = sorted((work / ".snakemake" / "log").glob("*.snakemake.log"))[-1]
    assert verdict in log.read_text()
    # the job that failed is the steady state of that case; it exited with status 1 (from the
    # job's snakemake, after landvar's)
    record = sacct_jobs(["Comment", "State", "ExitCode"], [job_id])[job_id]
    assert record == {
        "Comment": f"rule_lem_steady_state_wildcards_{case}",
        "State": "FAILED",
        "ExitCode": "1:0",
    }
    assert not (work / target).exists()
    # the rule's log holds landvar's one-line error naming the bad file, the SLURM log the
    # failed rule
    rule_log = (work / "logs" / "lem" / f"{case}.log").read_text()
    errors = [line for line in rule_log.splitlines() if "error:" in line]
    assert len(errors) == 1, rule_log
    assert f"{params}: cannot be read as netCDF (truncated or corrupt?" in errors[0]
    assert "delete it and rerun" in errors[0]
    assert "Traceback" not in rule_log
    assert "Error in rule lem_steady_state" in Path(work, slurm_log).read_text()
