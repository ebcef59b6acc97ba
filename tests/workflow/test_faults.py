"""Fault injection: a tiny-config run killed with SIGKILL at seven points, then finished.

Each stage runs snakemake (``--cores 2``) with one :mod:`landvar.failpoints` point armed: the
first landvar process to reach it freezes there, and the test kills the whole run (snakemake
and its jobs, one process group) with SIGKILL, as a lost node would. Then, before the next
stage: nothing that looks finished is incomplete (every netCDF output present reads, a killed
write left no target), and after ``snakemake --unlock`` the killed job is planned again. The
stages' targets are chosen so that each point is certainly reached (a later stage's jobs are
not targets of an earlier one). At the end a normal run completes the pipeline; then no
temporary file is left anywhere and every output is byte-identical to an uninterrupted run.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

from landvar import io
from landvar.failpoints import ENV_MARKER, ENV_POINT
from tests.workflow.helpers import (
    SNAKEMAKE,
    make_workdir,
    planned_jobs,
    snakemake,
    tiny_config,
)

pytestmark = pytest.mark.workflow


def _stage_targets() -> dict[str, list[str]]:
    """Targets of each stage: all LEM steady states, all OCNs, all diagnostics, the claims."""
    from landvar.naming import lem_case, lem_d0_case, lem_k0_case, ocn_case

    cfg = tiny_config()
    lem = []
    for sweep in cfg["lem"]["sweeps"].values():
        lem += [lem_case(sweep["domain"], m, ci) for m in sweep["m"] for ci in sweep["ci"]]
    d0 = cfg["lem"]["d0"]
    lem += [lem_d0_case(d0["domain"], m, s) for m in d0["m"] for s in d0["seeds"]]
    lem.append(lem_k0_case(cfg["lem"]["k0"]["domain"]))
    nets = [
        ocn_case(r["lattice"], r["gamma"], r["sense"], r.get("seed", 1)) for r in cfg["ocn"]["runs"]
    ]
    return {
        "lem": [f"results/lem/{c}.nc" for c in lem],
        "ocn": [f"results/ocn/{n}.nc" for n in nets],
        "diagnostics": [f"results/diagnostics/{c}.nc" for c in lem + nets],
        "claims": ["figures/claims.md"],
        "all": [],
    }


#: (failpoint, glob of the frozen process's target, stage whose targets the run asks for)
POINTS = [
    ("write", "results/params/lem/*.nc", "lem"),  # a parameter file written, not renamed
    ("step", "results/lem/*.nc", "lem"),  # a steady-state solver mid-run
    ("write", "results/lem/*.nc", "lem"),  # a steady state written, not renamed
    ("done", "results/ocn/*.nc", "ocn"),  # an OCN in place, its job not yet reported
    ("write", "results/diagnostics/*.nc", "diagnostics"),
    ("write", "results/claims.nc", "claims"),  # claims.nc and claims.md, neither renamed
    ("write", "figures/*.png", "all"),  # every format of a figure written, none renamed
]


def _temporaries(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob(".*.tmp*") if io.TEMPORARY_NAME.match(p.name))


def _outputs(root: Path) -> dict[str, bytes]:
    files = [p for d in ("results", "figures") for p in (root / d).rglob("*") if p.is_file()]
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in files}


def _kill_at(work: Path, point: str, pattern: str, targets: list[str], marker: Path) -> str:
    """Run snakemake until a process freezes at the failpoint, SIGKILL the run; the target."""
    env = dict(os.environ, **{ENV_POINT: f"{point}:{pattern}", ENV_MARKER: str(marker)})
    proc = subprocess.Popen(
        [*SNAKEMAKE, "-d", str(work), "--cores", "2", *targets],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        start_new_session=True,  # snakemake and its jobs form one process group
    )
    deadline = time.monotonic() + 600
    try:
        while not marker.exists() or not marker.read_text().endswith("\n"):
            assert proc.poll() is None, f"the run ended before failpoint {point}:{pattern}"
            assert time.monotonic() < deadline, f"failpoint {point}:{pattern} not reached"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # no chance to clean up: like a node dying
        proc.wait()
    pid, _, target = marker.read_text().split(maxsplit=2)
    try:
        os.kill(int(pid), signal.SIGKILL)  # in the group already; in case it was not
    except ProcessLookupError:
        pass
    return target.strip()


def test_killed_runs_leave_nothing_a_rerun_trusts(finished_run: Path, tmp_path: Path) -> None:
    work = make_workdir(tmp_path)
    stages = _stage_targets()
    reached = []
    for i, (point, pattern, stage) in enumerate(POINTS):
        target = _kill_at(work, point, pattern, stages[stage], tmp_path / f"marker{i}")
        reached.append((point, target))
        # nothing that looks finished is incomplete; temporaries (of the frozen job, or of a
        # job killed beside it mid-write) are not outputs, and the next run sweeps them
        for path in (work / "results").rglob("*.nc"):
            if not io.TEMPORARY_NAME.match(path.name):
                io.read_dataset(path)
        if point == "write":
            assert not (work / target).exists(), target
        elif point == "done":
            io.read_dataset(work / target)  # in place and complete, but not reported
        # a killed Snakemake leaves its lock; after --unlock the killed job is planned again
        snakemake(work, "--unlock")
        plan = planned_jobs(work, *stages[stage])
        assert plan, (point, target)
    assert len({p for p, _ in reached}) == 3 and len(reached) == 7
    snakemake(work, "--cores", "2")
    assert planned_jobs(work) == {}
    assert _temporaries(work) == []
    got, want = _outputs(work), _outputs(finished_run)
    assert sorted(got) == sorted(want)
    differ = [name for name in want if got[name] != want[name]]
    assert not differ, differ


def test_a_killed_forced_rerun_is_rebuilt_by_the_default_target(
    finished_run: Path, tmp_path: Path
) -> None:
    """``snakemake -f <steady state>`` killed mid-solve leaves the file missing (Snakemake
    deleted it to force the job); the default target plans it again, and the rebuilt file is
    the old one bit for bit, so nothing downstream is out of date."""
    work = tmp_path / "copy"
    shutil.copytree(finished_run, work, symlinks=True)
    rel = "results/lem/square_m0.5_ci1e3.nc"
    target = _kill_at(work, "step", rel, ["-f", rel], tmp_path / "marker")
    assert target == rel and not (work / rel).exists()
    snakemake(work, "--unlock")
    assert planned_jobs(work).get("lem_steady_state") == 1
    snakemake(work, "--cores", "1", rel)
    assert (work / rel).read_bytes() == (finished_run / rel).read_bytes()
    assert planned_jobs(work) == {}
    assert _temporaries(work) == []


def test_a_corrupt_intermediate_is_named_and_rebuilt_once_deleted(
    finished_run: Path, tmp_path: Path
) -> None:
    """A truncated steady state with a new mtime: the job that reads it fails in one line naming
    the file and what to do; deleting it, as the line says, rebuilds it bit for bit."""
    work = tmp_path / "copy"
    shutil.copytree(finished_run, work, symlinks=True)
    rel = "results/lem/square_m0.5_ci1e3.nc"
    reader = "results/diagnostics/square_m0.5_ci1e3.nc"
    data = (work / rel).read_bytes()
    (work / rel).write_bytes(data[: len(data) // 2])
    out = snakemake(work, "--cores", "1", reader, check=False)
    assert out.returncode != 0
    log = (work / "logs" / "diagnostics" / "square_m0.5_ci1e3.log").read_text()
    errors = [line for line in log.splitlines() if "error:" in line]
    assert len(errors) == 1 and "Traceback" not in log, log
    assert rel in errors[0] and "delete it" in errors[0], errors[0]
    (work / rel).unlink()
    assert planned_jobs(work).get("lem_steady_state") == 1  # the default target rebuilds it
    snakemake(work, "--cores", "1", rel)
    assert (work / rel).read_bytes() == data
