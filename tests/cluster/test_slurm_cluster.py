"""Jobs on a real one-node SLURM cluster: sbatch states in sacct, and Snakemake's SLURM executor.

Opt-in (``LANDVAR_CLUSTER_TESTS=1``): the module's fixture runs ``tests/cluster/slurm-local.sh up``
as root, which installs Debian's SLURM packages when they are missing and starts the daemons, and
always runs ``stop`` afterwards, also when a test fails. The Snakemake tests need
``snakemake-executor-plugin-slurm`` in the interpreter running pytest (``pip install -e
".[slurm]"``); when the tests are opted in, its absence is a failure, not a skip, so that CI
cannot pass without having run them.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import time
from datetime import datetime, timedelta
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SCRIPT = HERE / "slurm-local.sh"
PROFILE = HERE.parents[1] / "profiles" / "slurm" / "config.yaml"

# what slurm-local.sh configures (its defaults; the fixture clears the overriding variables)
PARTITION = "local"
# sacctmgr creates account "root" with user "root" when slurm-local.sh registers the cluster
ACCOUNT = "root"

pytestmark = [
    pytest.mark.cluster,
    pytest.mark.skipif(
        os.environ.get("LANDVAR_CLUSTER_TESTS") != "1",
        reason="real-SLURM tests are opt-in: LANDVAR_CLUSTER_TESTS=1 (root; installs packages)",
    ),
]

# sacct -S for this session's jobs: those that ran after this module was imported
SINCE = (datetime.now() - timedelta(seconds=1)).strftime("%Y-%m-%dT%H:%M:%S")

# sacct states after which a job never runs again
TERMINAL = {
    "BOOT_FAIL",
    "CANCELLED",
    "COMPLETED",
    "DEADLINE",
    "FAILED",
    "NODE_FAIL",
    "OUT_OF_MEMORY",
    "PREEMPTED",
    "TIMEOUT",
}


def _run_script(command: str, log: Path, timeout: float = 600) -> int:
    """Run ``slurm-local.sh COMMAND``, appending its output to ``log``; return its exit code.

    Output goes to a file, not a pipe: the daemons it starts must not hold our pipe open.
    """
    env = {k: v for k, v in os.environ.items() if not k.startswith("LANDVAR_SLURM_")}
    with log.open("a") as fh:
        fh.write(f"\n$ slurm-local.sh {command}\n")
        fh.flush()
        proc = subprocess.run(
            ["bash", str(SCRIPT), command],
            stdin=subprocess.DEVNULL,
            stdout=fh,
            stderr=subprocess.STDOUT,
            env=env,
            timeout=timeout,
        )
    return proc.returncode


def _tail(path: Path, n: int = 40) -> str:
    return "\n".join(path.read_text(errors="replace").splitlines()[-n:])


@pytest.fixture(scope="module")
def slurm_cluster(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """A running cluster for the module's tests; stopped afterwards whatever happened."""
    if os.geteuid() != 0:
        pytest.fail("LANDVAR_CLUSTER_TESTS=1 but not root: slurm-local.sh must run as root")
    log = tmp_path_factory.mktemp("slurm-local") / "slurm-local.log"
    try:
        t0 = time.monotonic()
        rc = _run_script("up", log)
        if rc != 0:
            pytest.fail(f"slurm-local.sh up failed (exit {rc}):\n{_tail(log)}")
        print(f"\nslurm-local.sh up: {time.monotonic() - t0:.1f} s (log {log})")
        yield {"partition": PARTITION, "account": ACCOUNT, "log": str(log)}
    finally:
        rc_stop = _run_script("stop", log)
        rc_status = _run_script("status", log)
        # status exits 3 when no daemon runs
        assert rc_stop == 0 and rc_status == 3, (
            f"slurm-local.sh stop left the cluster running (stop exit {rc_stop}, status exit "
            f"{rc_status}):\n{_tail(log)}"
        )


def sacct_states(job_ids: list[str]) -> dict[str, tuple[str, str]]:
    """``{job id: (state, exit code)}`` for the jobs (allocations only, not steps) sacct knows.

    Only jobs that ran since this module was imported (``-S``): should slurmctld's state ever
    be reset, job ids restart at 1 and an id would also match an old job in the database.
    """
    cmd = ["sacct", "-X", "-n", "-P", "-S", SINCE, "-j", ",".join(job_ids)]
    out = subprocess.run(
        cmd + ["-o", "JobID,State,ExitCode"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    states = {}
    for line in out.splitlines():
        job_id, state, exit_code = line.split("|")
        # "CANCELLED by 0" -> "CANCELLED"
        states[job_id] = (state.split()[0], exit_code)
    return states


def wait_for_sacct(job_ids: list[str], timeout: float = 120) -> dict[str, tuple[str, str]]:
    """Poll sacct until every job has a terminal state; fail after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while True:
        states = sacct_states(job_ids)
        if all(states.get(j, ("",))[0] in TERMINAL for j in job_ids):
            return states
        if time.monotonic() > deadline:
            pytest.fail(f"jobs {job_ids} not finished after {timeout} s: {states}")
        time.sleep(0.5)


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


def _require_plugin() -> None:
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.fail(
            f"snakemake-executor-plugin-slurm is not installed for {sys.executable}: "
            'pip install -e ".[slurm]"'
        )


def _profile_with_placeholders_set(dest: Path, account: str, partition: str) -> Path:
    """A copy of profiles/slurm with its two placeholder lines filled in, as the README says."""
    text = PROFILE.read_text()
    for key, value in (("slurm_account", account), ("slurm_partition", partition)):
        text, n = re.subn(rf"(?m)^(\s*)# {key}: .*$", rf'\g<1>{key}: "{value}"', text)
        assert n == 1, f"profiles/slurm/config.yaml has no '# {key}:' placeholder line"
    dest.mkdir()
    (dest / "config.yaml").write_text(text)
    return dest


def run_snakemake(workdir: Path, profile: Path, *targets: str) -> tuple[int, str]:
    """Run snakemake on ``workdir``/Snakefile with the profile; return (exit code, its output)."""
    cmd = [sys.executable, "-m", "snakemake", "--profile", str(profile)]
    # A trivial workflow's jobs end within seconds; the plugin's default poll interval (40 s
    # after a poll that saw a job finish) would dominate the test's wall time. This only changes
    # how often sacct is asked.
    cmd += ["--slurm-init-seconds-before-status-checks", "2", *targets]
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


def submitted_ids(output: str) -> dict[str, str]:
    """``{SLURM job id: its SLURM log file}`` from the plugin's submission messages."""
    pattern = r"submitted with SLURM jobid (\d+) \(log: (\S+)\)\."
    return dict(re.findall(pattern, output))


@pytest.fixture()
def workflow_dir(slurm_cluster: dict[str, str], tmp_path: Path) -> Path:
    _require_plugin()
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    _profile_with_placeholders_set(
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
    assert _run_script("up", log) == 0, _tail(log)
    again = subprocess.run(
        ["bash", str(SCRIPT), "status"], capture_output=True, text=True, timeout=60
    )
    assert again.stdout == pids.stdout
    assert "verify: OK" in log.read_text()
