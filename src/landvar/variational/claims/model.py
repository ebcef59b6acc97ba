"""What a claim is, what a measurement returns, and how a verdict follows from it."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

REPRODUCED = "reproduced"
CORRECTED = "corrected"
CONTRADICTED = "contradicted"
INCONCLUSIVE = "inconclusive"
NOT_MEASURED = "not measured"


Diagnostics = Sequence[Mapping[str, object]]


@dataclass(frozen=True)
class Measurement:
    """What a claim's measure found in the diagnostics."""

    value: float
    spread: float | None
    n_runs: int
    paper_holds: bool | None
    corrected_holds: bool | None
    summary: str
    note: str = ""
    conclusive: bool = True  # False: cannot be told from its null, seeds or discretisation


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and how landvar checks it."""

    id: str
    where: str
    statement: str
    paper_value: str
    method: str
    tolerance: float
    tolerance_text: str
    corrected_statement: str | None
    corrected_tolerance: float | None
    measure: Callable[[Diagnostics, Claim], Measurement]


@dataclass(frozen=True)
class Row:
    """A claim with its measurement and verdict."""

    claim: Claim
    measurement: Measurement

    @property
    def verdict(self) -> str:
        m = self.measurement
        return verdict(m.paper_holds, m.corrected_holds, m.conclusive)


def verdict(paper_holds: bool | None, corrected_holds: bool | None, conclusive: bool = True) -> str:
    """The verdict of a measurement (see the module docstring)."""
    if paper_holds is None:
        return NOT_MEASURED
    if not conclusive:
        return INCONCLUSIVE
    if paper_holds:
        return REPRODUCED
    if corrected_holds:
        return CORRECTED
    return CONTRADICTED
