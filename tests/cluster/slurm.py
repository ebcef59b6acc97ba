"""Helpers of the cluster tests: the test cluster's script, sacct queries, the slurm profile.

The cluster itself is the ``slurm_cluster`` fixture (conftest.py), shared by every cluster test
of a session and stopped at its end whatever happened.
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

# Every cluster test module: marked, and opt-in.
MARKS = [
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

# The plugin polls sacct at intervals that fall back to this many seconds after a poll that saw
# a job finish (default 40 s); for jobs of seconds that default would dominate the tests' wall
# time. It changes only how often sacct is asked, so it is passed on the command line rather
# than edited into the profile under test.
FAST_POLLING = ["--slurm-init-seconds-before-status-checks", "2"]


def run_script(command: str, log: Path, timeout: float = 600) -> int:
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


def tail(path: Path, n: int = 40) -> str:
    return "\n".join(path.read_text(errors="replace").splitlines()[-n:])


def _sacct(*args: str) -> str:
    return subprocess.run(
        ["sacct", *args], capture_output=True, text=True, timeout=30, check=True
    ).stdout


def sacct_jobs(
    fields: list[str], job_ids: list[str] | None = None, name: str | None = None
) -> dict[str, dict[str, str]]:
    """``{job id: {field: value}}`` of the jobs (allocations only, not steps) sacct knows.

    Selected by id or by job name. Only jobs that ran since this module was imported (``-S``):
    should slurmctld's state ever be reset, job ids restart at 1 and an id would also match an
    old job in the database.
    """
    args = ["-X", "-n", "-P", "-S", SINCE, "-o", ",".join(["JobID", *fields])]
    if job_ids is not None:
        args += ["-j", ",".join(job_ids)]
    if name is not None:
        args += ["--name", name]
    jobs = {}
    for line in _sacct(*args).splitlines():
        job_id, *values = line.split("|")
        jobs[job_id] = dict(zip(fields, values, strict=True))
    return jobs


def sacct_states(job_ids: list[str]) -> dict[str, tuple[str, str]]:
    """``{job id: (state, exit code)}``; state without its detail ("CANCELLED by 0")."""
    jobs = sacct_jobs(["State", "ExitCode"], job_ids)
    return {j: (v["State"].split()[0], v["ExitCode"]) for j, v in jobs.items()}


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


def _sections(text: str, title: str) -> dict[str, str]:
    # sacct prints "<title> <id>...\n-----...\n<body>" for each job
    parts = re.split(rf"(?m)^{title} (\d+).*\n-+\n", text)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts), 2)}


def sacct_environments(job_ids: list[str]) -> dict[str, dict[str, str]]:
    """``{job id: {variable: value}}``: the environment each batch job was submitted with.

    Needs ``AccountingStoreFlags=job_env`` (slurm-local.sh sets it).
    """
    text = _sacct("-n", "-S", SINCE, "--env-vars", "-j", ",".join(job_ids))
    return {
        job_id: dict(line.split("=", 1) for line in body.splitlines() if "=" in line)
        for job_id, body in _sections(text, "Environment used for").items()
    }


def sacct_batch_scripts(job_ids: list[str]) -> dict[str, str]:
    """``{job id: batch script}`` (needs ``AccountingStoreFlags=job_script``)."""
    text = _sacct("-S", SINCE, "-B", "-j", ",".join(job_ids))
    return _sections(text, "Batch Script for")


def require_plugin() -> None:
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.fail(
            f"snakemake-executor-plugin-slurm is not installed for {sys.executable}: "
            'pip install -e ".[slurm]"'
        )


def profile_with_placeholders_set(dest: Path, account: str, partition: str) -> Path:
    """A copy of profiles/slurm with its two placeholder lines filled in, as the README says."""
    text = PROFILE.read_text()
    for key, value in (("slurm_account", account), ("slurm_partition", partition)):
        text, n = re.subn(rf"(?m)^(\s*)# {key}: .*$", rf'\g<1>{key}: "{value}"', text)
        assert n == 1, f"profiles/slurm/config.yaml has no '# {key}:' placeholder line"
    dest.mkdir()
    (dest / "config.yaml").write_text(text)
    return dest


def submitted_ids(output: str) -> dict[str, str]:
    """``{SLURM job id: its SLURM log file}`` from the plugin's submission messages."""
    pattern = r"submitted with SLURM jobid (\d+) \(log: (\S+)\)\."
    return dict(re.findall(pattern, output))


def run_uuid(output: str) -> str:
    """The plugin's id of one snakemake run: the SLURM job name of all its jobs."""
    found = re.findall(r"SLURM run ID: (\S+)", output)
    assert len(found) == 1, found
    return found[0]
