"""Suite-wide collection order.

``make test`` runs the suite on every core with pytest-xdist (``--dist loadfile``), which hands
out whole test files in collection order, the first few round-robin. The end-to-end workflow
files take minutes each (each runs Snakemake on the tiny config many times), the unit files
seconds, so the workflow files go first, ordered so that the slowest (by ``pytest
--durations``) alternate between two workers: started last, one of them would keep a worker
busy long after the other finished. The first two do not both wait for the shared finished run
of the tiny config (``tests/workflow/conftest.py``): one builds it, the other checks bad configs
meanwhile.
"""

from __future__ import annotations

import pytest

#: collection order: these files, then the other workflow files, then the unit tests; anything
#: else keeps its place after them
FIRST = (
    "tests/workflow/test_faults.py",
    "tests/workflow/test_config_validation.py",
    "tests/workflow/test_workflow.py",
    "tests/workflow/test_rerun_triggers.py",
    "tests/workflow/test_report.py",
    "tests/workflow/test_readme.py",
    "tests/workflow/",
    "tests/unit/",
)


def _rank(item: pytest.Item) -> int:
    for rank, prefix in enumerate(FIRST):
        if item.nodeid.startswith(prefix):
            return rank
    return len(FIRST)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    items.sort(key=_rank)  # stable: the order within each file or directory is pytest's own
