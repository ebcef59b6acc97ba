"""The one-node SLURM cluster of the cluster tests (tests/cluster/slurm-local.sh)."""

from __future__ import annotations

import os
import time

import pytest

from tests.cluster.slurm import ACCOUNT, PARTITION, run_script, tail


@pytest.fixture(scope="session")
def slurm_cluster(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """A running cluster for the session's cluster tests; stopped afterwards whatever happened."""
    if os.geteuid() != 0:
        pytest.fail("LANDVAR_CLUSTER_TESTS=1 but not root: slurm-local.sh must run as root")
    log = tmp_path_factory.mktemp("slurm-local") / "slurm-local.log"
    try:
        t0 = time.monotonic()
        rc = run_script("up", log)
        if rc != 0:
            pytest.fail(f"slurm-local.sh up failed (exit {rc}):\n{tail(log)}")
        print(f"\nslurm-local.sh up: {time.monotonic() - t0:.1f} s (log {log})")
        yield {"partition": PARTITION, "account": ACCOUNT, "log": str(log)}
    finally:
        rc_stop = run_script("stop", log)
        rc_status = run_script("status", log)
        # status exits 3 when no daemon runs
        assert rc_stop == 0 and rc_status == 3, (
            f"slurm-local.sh stop left the cluster running (stop exit {rc_stop}, status exit "
            f"{rc_status}):\n{tail(log)}"
        )
