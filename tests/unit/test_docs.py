"""The docs name files and functions that exist, so that a rename cannot leave them stale."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOCS = sorted((REPO / "docs").glob("*.md")) + [REPO / "config" / "README.md", REPO / "README.md"]
PATH = re.compile(r"`((?:src|tests|benchmarks|workflow|config|docs|profiles)/[\w./-]+)`")


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_path_named_exists(doc):
    text = doc.read_text(encoding="utf-8")
    missing = [p for p in PATH.findall(text) if "<" not in p and not (REPO / p).exists()]
    assert not missing, f"{doc.name} names paths that do not exist: {missing}"


@pytest.mark.parametrize(
    ("what", "path", "name"),
    [
        ("the D∞ facet slope", "src/landvar/routing/_kernels.py", "_facet_rows"),
        ("the LEM's facet slope", "src/landvar/lem/_kernels.py", "facet_slope"),
        ("the OCN move", "src/landvar/ocn/_kernels.py", "_evaluate"),
        ("the reference move", "src/landvar/graph.py", "reroute_deltas"),
        ("the PTC step", "src/landvar/lem/solver.py", "_step"),
        ("a claim's verdict", "src/landvar/variational/claims/model.py", "verdict"),
    ],
)
def test_architecture_says_where_things_live(what, path, name):
    text = (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")
    assert f"`{path}`" in text and name in text, f"docs/architecture.md: where is {what}?"
    source = (REPO / path).read_text(encoding="utf-8")
    assert re.search(rf"(?m)^\s*def {re.escape(name)}\(", source), f"{path} has no {name}()"
