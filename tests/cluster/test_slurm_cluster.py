"""Jobs on a real one-node SLURM cluster: sbatch states in sacct, Snakemake's SLURM executor on a
toy workflow, the cluster script's idempotence (the landvar pipeline: test_slurm_pipeline.py).

Opt-in (``LANDVAR_CLUSTER_TESTS=1``): the session's ``slurm_cluster`` fixture (conftest.py) runs
``tests/cluster/slurm-local.sh up`` as root, which installs Debian's SLURM packages when they
are missing and starts the daemons, and always runs ``stop`` at the end of the session, also
when a test fails. The Snakemake tests need ``snakemake-executor-plugin-slurm`` in the
interpreter running pytest (``pip install -e ".[slurm]"``); when the tests are opted in, its
absence is a failure, not a skip, so that CI cannot pass without having run them.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.cluster.slurm import (
    FAST_POLLING,
    MARKS,
    SCRIPT,
    profile_with_placeholders_set,
    require_plugin,
    run_script,
    submitted_ids,
    tail,
    wait_for_sacct,
)

pytestmark = MARKS


def sbatch(workdir: Path, name: str, script: str) -> str:
    """Submit ``script`` as a batch job running in ``workdir``; return its job id."""
    out = subprocess.run(
        ["sbatch", "--parsable", f"--job-name={name}", "--time=2", "--mem=64"]
        + [f"--chdir={workdir}", f"--output={workdir / name}.out", f"--wrap={script}"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    return out.strip().split(";")[0]


def test_sbatch_job_states_in_sacct(slurm_cluster: dict[str, str], tmp_path: Path) -> None:
    ok = sbatch(tmp_path, "ok", "echo hello from $SLURM_JOB_ID")
    bad = sbatch(tmp_path, "bad", "echo failing; exit 3")
    states = wait_for_sacct([ok, bad])
    print(f"\nsbatch jobs in sacct: {states}")
    assert states[ok] == ("COMPLETED", "0:0")
    # ExitCode is "<exit status>:<signal>"
    assert states[bad] == ("FAILED", "3:0")
    assert (tmp_path / "ok.out").read_text().strip() == f"hello from {ok}"


# Two rules run as SLURM jobs (`part`, twice); `gather` and `all` are local rules. `part` writes
# the SLURM_JOB_ID it sees, `gather` the one it sees (none: it runs in snakemake's own process).
# `boom` fails inside its SLURM job.
SNAKEFILE = r"""
localrules: all, gather

wildcard_constraints:
    i=r"\d+",

rule all:
    input: "summary.txt"

rule part:
    output: "parts/{i}.txt"
    resources: mem_mb=100, runtime=5
    shell: "echo ${{SLURM_JOB_ID:-none}} > {output}"

rule gather:
    input: expand("parts/{i}.txt", i=[1, 2])
    output: "summary.txt"
    shell: "cat {input} > {output}; echo local ${{SLURM_JOB_ID:-none}} >> {output}"

rule boom:
    output: "boom.txt"
    resources: mem_mb=100, runtime=5
    shell: "echo boom is failing; exit 7"
"""


def run_snakemake(workdir: Path, profile: Path, *targets: str) -> tuple[int, str]:
    """Run snakemake on ``workdir``/Snakefile with the profile; return (exit code, its output)."""
    cmd = [sys.executable, "-m", "snakemake", "--profile", str(profile), *FAST_POLLING, *targets]
    log = workdir / "snakemake.out"
    with log.open("w") as fh:
        proc = subprocess.run(
            cmd,
            cwd=workdir,
            stdin=subprocess.DEVNULL,
            stdout=fh,
            stderr=subprocess.STDOUT,
            timeout=300,
        )
    return proc.returncode, log.read_text()


@pytest.fixture()
def workflow_dir(slurm_cluster: dict[str, str], tmp_path: Path) -> Path:
    require_plugin()
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    profile_with_placeholders_set(
        tmp_path / "profile", slurm_cluster["account"], slurm_cluster["partition"]
    )
    return tmp_path


def test_snakemake_slurm_executor_runs_nonlocal_rules_as_jobs(workflow_dir: Path) -> None:
    rc, output = run_snakemake(workflow_dir, workflow_dir / "profile")
    assert rc == 0, output[-4000:]

    submitted = submitted_ids(output)
    part_ids = [(workflow_dir / f"parts/{i}.txt").read_text().strip() for i in (1, 2)]
    # each `part` job ran inside a SLURM job of its own, and exactly those were submitted:
    # the local rules were not
    assert all(j.isdigit() for j in part_ids), part_ids
    assert sorted(submitted) == sorted(set(part_ids)) and len(set(part_ids)) == 2
    summary = (workflow_dir / "summary.txt").read_text().split("\n")
    assert summary[:3] == [*part_ids, "local none"]

    states = wait_for_sacct(part_ids)
    print(f"\nsnakemake rule `part` ran as SLURM jobs: {states}")
    assert states == {j: ("COMPLETED", "0:0") for j in part_ids}
    # the profile's slurm-logdir and slurm-keep-successful-logs are in effect
    for job_id, slurm_log in submitted.items():
        path = Path(slurm_log).resolve()
        assert path.parent.parent == (workflow_dir / "logs/slurm/rule_part").resolve(), path
        assert path.name == f"{job_id}.log" and path.is_file()


def test_snakemake_slurm_failed_job_fails_the_run(workflow_dir: Path) -> None:
    rc, output = run_snakemake(workflow_dir, workflow_dir / "profile", "boom.txt")
    assert rc != 0
    submitted = submitted_ids(output)
    assert len(submitted) == 1, output[-4000:]
    [(job_id, slurm_log)] = submitted.items()
    # the plugin reports SLURM's verdict, taken from sacct
    assert f"SLURM-job '{job_id}' failed, SLURM status is: 'FAILED'" in output, output[-4000:]
    state = wait_for_sacct([job_id])[job_id]
    print(f"\nsnakemake rule `boom` ran as SLURM job {job_id}: {state}")
    assert state[0] == "FAILED"
    assert not (workflow_dir / "boom.txt").exists()
    # the failed job's SLURM log, which snakemake names, holds the rule's own error
    assert f"log: {slurm_log}" in output
    job_log = Path(slurm_log).read_text()
    assert "boom is failing" in job_log and "returned non-zero exit status 7" in job_log


def test_script_is_idempotent(slurm_cluster: dict[str, str], tmp_path: Path) -> None:
    """A second ``up`` on the running cluster restarts nothing and verifies again."""
    pids = subprocess.run(
        ["bash", str(SCRIPT), "status"], capture_output=True, text=True, timeout=60
    )
    assert pids.returncode == 0, pids.stdout
    log = tmp_path / "up-again.log"
    assert run_script("up", log) == 0, tail(log)
    again = subprocess.run(
        ["bash", str(SCRIPT), "status"], capture_output=True, text=True, timeout=60
    )
    assert again.stdout == pids.stdout
    assert "verify: OK" in log.read_text()
