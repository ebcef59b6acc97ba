"""The claims table as Markdown and as plain records (claims.md, claims.nc)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from landvar.variational.claims.model import (
    Row,
)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render_markdown(rows: Sequence[Row]) -> str:
    """The claims table (claim, paper value, measured, tolerance, verdict) and per-claim notes."""
    lines = [
        "| Claim | Paper | Measured | Tolerance | Verdict |",
        "| --- | --- | --- | --- | --- |",
    ]
    for row in rows:
        c, m = row.claim, row.measurement
        lines.append(
            "| "
            + " | ".join(
                _cell(x)
                for x in (
                    f"**{c.id}** — {c.statement}",
                    f"{c.paper_value} ({c.where})",
                    m.summary,
                    c.tolerance_text,
                    f"**{row.verdict}**",
                )
            )
            + " |"
        )
    lines += ["", "## How each claim is measured", ""]
    for row in rows:
        c, m = row.claim, row.measurement
        lines.append(f"- **{c.id}**: {c.method}.")
        if c.corrected_statement:
            lines.append(f"  Corrected statement: {c.corrected_statement}.")
        if m.note:
            lines.append(f"  {m.note}.")
    return "\n".join(lines) + "\n"


def rows_to_records(rows: Sequence[Row]) -> list[dict[str, object]]:
    """Plain records (one per claim) for a table file (e.g. claims.nc)."""
    out = []
    for row in rows:
        c, m = row.claim, row.measurement
        out.append(
            {
                "id": c.id,
                "where": c.where,
                "statement": c.statement,
                "paper_value": c.paper_value,
                "method": c.method,
                "tolerance": c.tolerance,
                "tolerance_text": c.tolerance_text,
                "corrected_statement": c.corrected_statement or "",
                "measured_value": m.value,
                "measured_spread": math.nan if m.spread is None else m.spread,
                "n_runs": m.n_runs,
                "measured": m.summary,
                "note": m.note,
                "verdict": row.verdict,
            }
        )
    return out
