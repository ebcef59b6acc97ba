"""Fixtures shared by the workflow tests: one finished run of the tiny config per session."""

from __future__ import annotations

import fcntl
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.workflow.helpers import make_workdir, snakemake

#: a ``sitecustomize`` that makes every Python process report, when it exits, the landvar
#: modules it imported (``sys.modules``: also those imported with importlib, which
#: ``-X importtime`` does not see); a job's report lands in its log
REPORT_IMPORTS = """\
import atexit
import sys


def _report_landvar_modules():
    names = sorted(n for n in sys.modules if n == "landvar" or n.startswith("landvar."))
    print("landvar modules imported:", " ".join(names), file=sys.stderr)


atexit.register(_report_landvar_modules)
"""

#: the prefix of that report's line
IMPORT_REPORT = "landvar modules imported:"


@pytest.fixture(scope="session", autouse=True)
def shared_numba_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One numba cache for every snakemake run of the session (unless the caller set one):
    each workflow test compiling the kernels afresh cost ~40 s of the suite's time.
    Under pytest-xdist the workers share it (their base temporary directories have one
    parent): the pipeline's own parallel jobs share a cache the same way.
    A test that needs a cold cache passes its own NUMBA_CACHE_DIR."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        cache = Path(os.environ["NUMBA_CACHE_DIR"])
    elif os.environ.get("PYTEST_XDIST_WORKER"):
        cache = tmp_path_factory.getbasetemp().parent / "numba-cache"
        cache.mkdir(exist_ok=True)
    else:
        cache = tmp_path_factory.mktemp("numba-cache")
    previous = os.environ.get("NUMBA_CACHE_DIR")
    os.environ["NUMBA_CACHE_DIR"] = str(cache)
    yield cache
    if previous is None:
        del os.environ["NUMBA_CACHE_DIR"]


#: stands in for ``scontrol`` in the workflow tests: fails at once, as on a machine with no
#: SLURM client
NO_SCONTROL = "#!/bin/sh\necho 'scontrol: not available to the local-executor tests' >&2\nexit 1\n"


@pytest.fixture(scope="session", autouse=True)
def no_slurm_controller_probe(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Keep the local-executor tests independent of a SLURM client on the machine.

    When ``sinfo`` is on PATH, the slurm executor plugin runs ``scontrol show config`` while
    snakemake builds its command line, i.e. at every snakemake start; with no controller
    answering (a machine where the cluster tests installed SLURM and stopped it again) that
    call blocks ~9 s, and the workflow tests start snakemake a few hundred times. These tests
    use the local executor only, so ``scontrol`` is shadowed by one that fails at once, as
    the plugin sees on a machine without SLURM. The cluster tests (tests/cluster) use the
    real one.
    """
    if shutil.which("sinfo") is None:
        yield
        return
    shim = tmp_path_factory.mktemp("no-scontrol")
    (shim / "scontrol").write_text(NO_SCONTROL)
    (shim / "scontrol").chmod(0o755)
    previous = os.environ["PATH"]
    os.environ["PATH"] = os.pathsep.join((str(shim), previous))
    yield
    os.environ["PATH"] = previous


@pytest.fixture(scope="session")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One full run of the tiny config, shared by the tests that only read (or copy) it.

    Every job reports the landvar modules it imported in its log (:data:`REPORT_IMPORTS`):
    the rerun-trigger tests compare them with the static import closure the rules' triggers
    hash. Tests must not modify this directory; copy it first. Under pytest-xdist the workers
    share one run: the first to need it builds it under a lock in their common temporary
    directory, and the others wait for it rather than build their own on the same cores.
    """
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return _run_tiny_config(tmp_path_factory.mktemp("finished-run"))
    shared = tmp_path_factory.getbasetemp().parent
    done = shared / "finished-run.done"
    with open(shared / "finished-run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if not done.exists():  # a worker whose build failed wrote nothing: build again
            root = Path(tempfile.mkdtemp(prefix="finished-run-", dir=shared))
            done.write_text(str(_run_tiny_config(root)))
        return Path(done.read_text())


def _run_tiny_config(root: Path) -> Path:
    """The tiny config run to the end in ``root``/work (``root`` new and empty)."""
    site = root / "report-imports"
    site.mkdir()
    (site / "sitecustomize.py").write_text(REPORT_IMPORTS)
    work = make_workdir(root)
    path = os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH", "")) if p)
    snakemake(work, "--cores", "2", env={"PYTHONPATH": path})
    return work
