"""Measures of the channel networks: first-order channels at onset, branching with CI and m.

Counted on each steady state's D8 network (:mod:`landvar.variational.channels`: channel nodes
have a > l/2, Strahler orders, heads, bifurcation angles over five links). The paper's §2
statements are about the model, not the lattice, so they are judged on **resolved** runs only:
a run resolves its valleys when its diffusive length ℓ_D = (D/K)^(1/(m+1)) spans at least
``RESOLVED_CELLS`` cells (science notes §7: below that the smallest valleys are one or two cells
wide). The other runs are listed in the note. Every (m, CI) has one seed here.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from landvar.variational.claims.model import Claim, Diagnostics, Measurement
from landvar.variational.claims.profiles import _groups
from landvar.variational.claims.select import _arr, _diffusive, _g, _lem, _m_label, _none, _num

#: ℓ_D / dx at or above which a run counts as resolved (fixed before any run was counted)
RESOLVED_CELLS = 2.0

#: "just above" the threshold: CI_cr < CI ≤ ONSET_FACTOR · CI_cr
ONSET_FACTOR = 2.0


def _measured(d: Mapping[str, object]) -> bool:
    return _diffusive(d) and np.isfinite(_num(d, "channel_heads"))


def _resolved(d: Mapping[str, object]) -> bool:
    return _num(d, "diffusive_length_cells") >= RESOLVED_CELLS


def _channelled(d: Mapping[str, object]) -> bool:
    return _num(d, "channel_nodes") > 0


def _run_text(d: Mapping[str, object]) -> str:
    return (
        f"CI {_g(_num(d, 'ci'))}: {int(_num(d, 'channel_heads'))} heads, order "
        f"{int(_num(d, 'strahler_max'))}, angle {_g(_num(d, 'bifurcation_angle_mean'))}°"
        + ("" if _resolved(d) else " (unresolved)")
    )


def _ci_critical(diags: Diagnostics) -> dict[float, float]:
    """m -> the continuum CI_cr of the stability-lsa record (empty without one)."""
    found = [d for d in diags if d.get("kind") == "stability-lsa"]
    if not found:
        return {}
    ms, cis = _arr(found[0], "m"), _arr(found[0], "ci_critical_lsa")
    return {float(m): float(c) for m, c in zip(ms, cis, strict=True) if np.isfinite(c)}


def measure_onset(diags: Diagnostics, claim: Claim) -> Measurement:
    """Just above CI_cr (CI_cr < CI ≤ 2 CI_cr, the continuum CI_cr of the run's m): only
    first-order channels, i.e. Strahler order 1 and no confluence, on resolved runs."""
    crit = _ci_critical(diags)
    if not crit:
        return _none("no stability-lsa analysis (CI_cr) to place the runs against")
    runs = [d for d in _lem(diags) if _measured(d) and _num(d, "m") in crit]
    window = [
        d for d in runs if crit[_num(d, "m")] < _num(d, "ci") <= ONSET_FACTOR * crit[_num(d, "m")]
    ]
    judged = [d for d in window if _resolved(d) and _channelled(d)]
    window_text = "; ".join(
        f"{_m_label(_num(d, 'm'))} (CI_cr {_g(crit[_num(d, 'm')])}) "
        + (_run_text(d) if _channelled(d) else f"CI {_g(_num(d, 'ci'))}: no channel")
        for d in sorted(window, key=lambda d: (_num(d, "m"), _num(d, "ci")))
    )
    if not judged:
        return _none(
            f"no resolved channelled steady state with CI_cr < CI ≤ {_g(ONSET_FACTOR)} CI_cr"
            + (f" ({window_text})" if window_text else "")
        )
    orders = np.array([_num(d, "strahler_max") for d in judged])
    first = int(np.sum((orders == 1) & np.array([_num(d, "confluences") == 0 for d in judged])))
    return Measurement(
        float(orders.max()),
        None,
        len(judged),
        bool(first == len(judged)),
        None,
        f"{first} of {len(judged)} resolved channelled run(s) with CI_cr < CI ≤ "
        f"{_g(ONSET_FACTOR)} CI_cr have only first-order channels: {window_text}",
        "CI_cr from the continuum linear stability of the stripe (row ci-critical-m1); "
        f"channels: D8 specific area above l/2; resolved: ℓ_D ≥ {_g(RESOLVED_CELLS)} cells",
    )


def _series(diags: Diagnostics):
    runs = [d for d in _lem(diags) if _measured(d)]
    return {k: sorted(v, key=lambda d: _num(d, "ci")) for k, v in sorted(_groups(runs).items())}


def _mean_by(runs, key: str, value: str) -> list[tuple[float, float]]:
    """(key, mean of ``value`` over the runs, i.e. the seeds, with that key), key ascending;
    NaN values (no confluence, no angle) are left out of the mean."""
    out: dict[float, list[float]] = {}
    for d in runs:
        out.setdefault(_num(d, key), []).append(_num(d, value))
    means = []
    for k, v in sorted(out.items()):
        finite = [x for x in v if np.isfinite(x)]
        means.append((k, float(np.mean(finite)) if finite else float("nan")))
    return means


def _rising(values: list[float], strict: bool = True) -> bool:
    pairs = zip(values, values[1:], strict=False)
    return all((b > a) if strict else (b >= a) for a, b in pairs)


def measure_branching_ci(diags: Diagnostics, claim: Claim) -> Measurement:
    """Branching grows with CI: along each (m, grid) series of resolved channelled runs the
    channel-head count (mean over seeds) rises strictly and the largest Strahler order does
    not fall."""
    series = _series(diags)
    if not series and not _study_groups(diags, by="ci"):
        return _none("no steady states with K > 0, D > 0 and channel statistics")
    parts, judged, holds = [], 0, True
    for (m, ny, nx), group in series.items():
        good = [d for d in group if _resolved(d) and _channelled(d)]
        heads = [v for _, v in _mean_by(good, "ci", "channel_heads")]
        orders = [v for _, v in _mean_by(good, "ci", "strahler_max")]
        if len(heads) >= 2:
            judged += 1
            holds &= _rising(heads) and _rising(orders, strict=False)
        parts.append(
            f"{_m_label(m)} {ny}×{nx}: " + ", ".join(_run_text(d) for d in group if _channelled(d))
        )
    study = _study_groups(diags, by="ci")
    for (m, dx), group in study.items():
        judged += 1
        heads = [stats["channel_heads"] for _, stats in group]
        orders = [stats["strahler_max"] for _, stats in group]
        holds &= _rising(heads) and _rising(orders, strict=False)
        parts.append(
            f"grid-convergence study {_m_label(m)} dx {_g(dx)} m: "
            + ", ".join(
                f"CI {_g(ci)}: {_g(stats['channel_heads'])} heads, order "
                f"{_g(stats['strahler_max'])}"
                for ci, stats in group
            )
        )
    return Measurement(
        float(judged),
        None,
        sum(len(g) for g in series.values()) + sum(len(g) for g in study.values()),
        bool(holds),
        None,
        "; ".join(parts),
        f"judged on the series with two or more resolved channelled CIs ({judged}; resolved: "
        f"ℓ_D ≥ {_g(RESOLVED_CELLS)} cells) and on the grid-convergence study's resolved, "
        "converged, not unstable grids where two or more CIs share m and dx; seeds of one CI "
        "are averaged",
        conclusive=judged > 0,
    )


#: the network statistics of a grid-convergence record that the branching claims read
NETWORK_KEYS = ("channel_heads", "strahler_max", "bifurcation_angle_mean", "valley_width")


def _study_grids(diags: Diagnostics) -> list[tuple[float, float, float, dict[str, float]]]:
    """(m, CI, dx, network statistics) of every grid of the grid-convergence study that resolves
    its valleys (ℓ_D = l CI^(−1/(m+1)) ≥ ``RESOLVED_CELLS`` cells, as for the default runs) and
    whose steady state converged and is not linearly unstable (a grid without a spectrum is
    kept)."""
    found = []
    for d in (d for d in diags if d.get("kind") == "resolution"):
        m, ci, length = _num(d, "m"), _num(d, "ci"), _num(d, "length")
        dx, converged = _arr(d, "dx"), _arr(d, "converged")
        sigma = _arr(d, "sigma_max") if "sigma_max" in d else np.full(dx.size, np.nan)
        if not (np.isfinite(m) and np.isfinite(ci)) or f"network_{NETWORK_KEYS[0]}" not in d:
            continue
        diffusive = length * ci ** (-1.0 / (m + 1.0))
        for i, step in enumerate(dx):
            resolved = diffusive / step >= RESOLVED_CELLS
            if resolved and converged[i] == 1 and not sigma[i] > 0.0:
                stats = {key: float(_arr(d, f"network_{key}")[i]) for key in NETWORK_KEYS}
                found.append((m, ci, float(step), stats))
    return found


def _study_groups(diags: Diagnostics, by: str) -> dict[tuple[float, float], list]:
    """The study's grids grouped by (CI, dx) with m varying (``by="m"``) or by (m, dx) with CI
    varying (``by="ci"``): {key: [(the varying value, statistics)]} ascending, for the groups
    with two or more values."""
    groups: dict[tuple[float, float], list[tuple[float, dict[str, float]]]] = {}
    for m, ci, dx, stats in _study_grids(diags):
        key, value = ((ci, dx), m) if by == "m" else ((m, dx), ci)
        groups.setdefault(key, []).append((value, stats))
    return {
        key: sorted(group, key=lambda item: item[0])
        for key, group in sorted(groups.items())
        if len({value for value, _ in group}) >= 2
    }


def _trends(heads, widths, angles) -> tuple[bool, bool, bool]:
    """Whether heads, valley widths and (finite) angles each rise strictly with m."""
    return (
        _rising(heads),
        _rising(widths),
        _rising([a for a in angles if np.isfinite(a)]),  # over the m that have a confluence
    )


def measure_branching_m(diags: Diagnostics, claim: Claim) -> Measurement:
    """Higher m, at equal CI and grid: more branching (channel heads), wider valleys (valley
    width) and higher bifurcation angles. Judged on resolved channelled runs of one grid, and
    on every grid of the grid-convergence study where two or more m share a CI; the corrected
    statement keeps the angles only."""
    runs = [d for d in _lem(diags) if _measured(d) and _resolved(d) and _channelled(d)]
    by_ci: dict[tuple[float, int, int], list] = {}
    for d in runs:
        key = (_num(d, "ci"), int(_num(d, "ny")), int(_num(d, "nx")))
        by_ci.setdefault(key, []).append(d)
    parts, study_parts = [], []
    holds = {"heads": True, "widths": True, "angles": True}
    judged = 0

    def judge(heads, widths, angles):
        for key, ok in zip(holds, _trends(heads, widths, angles), strict=True):
            holds[key] &= ok

    def entry(m, heads, angle, width):
        return f"{_m_label(m)} {_g(heads)} heads, {_g(angle)}°, {_g(width)} m"

    for (ci, ny, nx), group in sorted(by_ci.items()):
        heads = _mean_by(group, "m", "channel_heads")
        if len(heads) < 2:  # one m (perhaps several seeds): nothing to compare
            continue
        judged += 1
        angles = [v for _, v in _mean_by(group, "m", "bifurcation_angle_mean")]
        widths = [v for _, v in _mean_by(group, "m", "valley_width")]
        judge([v for _, v in heads], widths, angles)
        parts.append(
            f"CI {_g(ci)} {ny}×{nx}: "
            + ", ".join(
                entry(m, h, a, w) for (m, h), a, w in zip(heads, angles, widths, strict=True)
            )
        )
    study = _study_groups(diags, by="m")
    for (ci, dx), group in study.items():
        judged += 1
        heads = [s["channel_heads"] for _, s in group]
        widths = [s["valley_width"] for _, s in group]
        angles = [s["bifurcation_angle_mean"] for _, s in group]
        judge(heads, widths, angles)
        study_parts.append(
            f"CI {_g(ci)} dx {_g(dx)} m: "
            + ", ".join(
                entry(m, s["channel_heads"], s["bifurcation_angle_mean"], s["valley_width"])
                for m, s in group
            )
        )
    if not judged:
        return _none("no CI with two or more resolved channelled m on one grid")
    summary = "; ".join(parts)
    if study_parts:
        summary += ("; " if summary else "") + "grid-convergence study: " + "; ".join(study_parts)
    return Measurement(
        float(judged),
        None,
        len(runs) + sum(len(group) for group in study.values()),
        all(holds.values()),
        holds["angles"],
        summary,
        f"rise strictly with m: channel heads {holds['heads']}, valley width {holds['widths']}, "
        f"bifurcation angle {holds['angles']}. Resolved runs (ℓ_D ≥ {_g(RESOLVED_CELLS)} "
        "cells; one seed per (m, CI)) and the grid-convergence study's resolved, converged, not "
        "unstable grids (there the angles are taken over the reference grid's five links at "
        "every dx)"
        + ("" if study_parts else "; the study has no CI with two or more m in this config"),
    )
