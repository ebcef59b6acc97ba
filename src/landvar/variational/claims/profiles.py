"""Measures of the landscapes themselves: channelization and the Fig. 6 profiles."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence

import numpy as np

from landvar.variational.claims.model import (
    Claim,
    Diagnostics,
    Measurement,
)
from landvar.variational.claims.select import (
    _arr,
    _diffusive,
    _e,
    _finite,
    _g,
    _lem,
    _m_label,
    _none,
    _num,
)


def _groups(runs):
    out: dict[tuple[float, int, int], list] = {}
    for d in runs:
        key = (_num(d, "m"), int(_num(d, "ny")), int(_num(d, "nx")))
        out.setdefault(key, []).append(d)
    return out


def _max_a_over_length(d: Mapping[str, object]) -> float:
    """Largest interior specific catchment area over the domain's length l (a = A/dx)."""
    return float(_arr(d, "area_cells").max()) * _num(d, "dx") / _num(d, "length")


def measure_channelization(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = [
        d
        for d in _lem(diags)
        if _diffusive(d) and _arr(d, "area_cells").size and np.isfinite(_num(d, "length"))
    ]
    if not runs:
        return _none("no steady states with K > 0 and D > 0")
    parts, monotone, both = [], True, 0
    for (m, ny, nx), group in sorted(_groups(runs).items()):
        group = sorted(group, key=lambda d: _num(d, "ci"))
        chan = [_max_a_over_length(d) >= claim.tolerance for d in group]
        cis = [_num(d, "ci") for d in group]
        if any(chan) and not all(chan):
            both += 1
        first = chan.index(True) if any(chan) else len(chan)
        if any(not c for c in chan[first:]):
            monotone = False
        below = [c for c, ch in zip(cis, chan, strict=True) if not ch]
        above = [c for c, ch in zip(cis, chan, strict=True) if ch]
        parts.append(
            f"{_m_label(m)} {ny}×{nx}: unchannelled at CI {', '.join(_g(c) for c in below) or '—'}"
            f"; channelled at CI {', '.join(_g(c) for c in above) or '—'}"
        )
    holds: bool | None = monotone if (both or not monotone) else None
    ratios = ", ".join(f"{_g(_num(d, 'ci'))}: {_g(_max_a_over_length(d))}" for d in runs)
    defects = ", ".join(f"{_g(_num(d, 'ci'))}: {_e(_num(d, 'symmetry_defect'))}" for d in runs)
    return Measurement(
        float(both),
        None,
        len(runs),
        holds,
        None,
        "; ".join(parts),
        f"max a / l by CI: {ratios}; symmetry defect ‖h − P_sym h‖/‖h‖ by CI (secondary; "
        f"unchannelled states keep ~1e-4–3e-3 of D∞ tie-breaking along their divides): "
        f"{defects}"
        + ("" if both else "; no series contains both classes, so no threshold is bracketed"),
    )


def _relief(d: Mapping[str, object]) -> float:
    h = _finite(_arr(d, "profile_h"))
    return float(h.max()) if h.size else math.nan


def _long_groups(diags: Diagnostics, key: str) -> dict[tuple[float, int, int], list]:
    """Long-domain (aspect ≥ 3) steady states with K, D > 0 and a finite ``key``, by (m, grid),
    groups of at least two CI values."""
    runs = [
        d
        for d in _lem(diags)
        if _diffusive(d)
        and np.isfinite(_num(d, key))
        and max(_num(d, "nx"), _num(d, "ny")) >= 3 * min(_num(d, "nx"), _num(d, "ny"))
    ]
    groups = _groups(runs)
    return {k: v for k, v in groups.items() if len({_num(d, "ci") for d in v}) >= 2}


def _by_ci(group: Sequence[Mapping[str, object]], value) -> list[tuple[float, np.ndarray]]:
    """(CI, values over the seeds at that CI), CI ascending."""
    out: dict[float, list[float]] = {}
    for d in group:
        out.setdefault(_num(d, "ci"), []).append(value(d))
    return [(ci, np.array(v)) for ci, v in sorted(out.items())]


@functools.lru_cache(maxsize=64)
def unchannelled_profile(ci: float, m: float, points: int = 2001) -> tuple[float, float]:
    """Fullness mean(H)/max(H) and relief H(0) of the 1-D unchannelled stripe profile
    (``closed_forms.stripe_profile``, H in units of U l²/D): what the profile does with CI
    without channels. Trapezoid rule on ``points`` nodes of the half-width ξ ∈ [0, ½] (error
    O(points⁻²)). Cached: the relief and the shape claims ask for the same (CI, m)."""
    from landvar.variational.closed_forms import stripe_profile

    xi = np.linspace(0.0, 0.5, points)
    h = stripe_profile(xi, ci, m)[0]
    mean = float(np.trapezoid(h, xi)) / 0.5
    return mean / float(h[0]), float(h[0])


def unchannelled_fullness(ci: float, m: float, points: int = 2001) -> float:
    """mean(H)/max(H) of :func:`unchannelled_profile`."""
    return unchannelled_profile(ci, m, points)[0]


def measure_fig6_relief(diags: Diagnostics, claim: Claim) -> Measurement:
    groups = _long_groups(diags, "profile_fullness")
    groups = {k: [d for d in g if np.isfinite(_relief(d))] for k, g in groups.items()}
    if not any(len(g) >= 2 for g in groups.values()):
        return _none("fewer than 2 long-domain steady states of one m")
    parts, nulls, falling, n = [], [], True, 0
    for (m, ny, nx), group in sorted(groups.items()):
        series = _by_ci(group, _relief)
        means = np.array([v.mean() for _, v in series])
        if np.any(np.diff(means) >= -claim.tolerance):
            falling = False
        n += len(group)
        parts.append(
            f"{_m_label(m)} {ny}×{nx}: "
            + ", ".join(f"CI {_g(ci)} → {_g(v.mean())} m" for ci, v in series)
        )
        d = group[0]
        scale = _num(d, "U") * _num(d, "length") ** 2 / _num(d, "D")
        nulls.append(
            f"{_m_label(m)}: "
            + ", ".join(
                f"CI {_g(ci)} → {_g(scale * unchannelled_profile(ci, m)[1])} m" for ci, _ in series
            )
        )
    return Measurement(
        float(n),
        None,
        n,
        falling,
        None,
        "relief max(h̄) of the mean profile: " + "; ".join(parts),
        "null, the 1-D unchannelled profile's relief (U l²/D)·H(0) (no channels): "
        + "; ".join(nulls)
        + ": lower relief with CI is expected with or without channels",
    )


def measure_fig6(diags: Diagnostics, claim: Claim) -> Measurement:
    """The shape (fullness) of the mean profile against CI, judged against the seed spread.

    A trend counts only where consecutive CI means differ by more than twice the larger
    standard deviation over seeds; with fewer than two seeds at a CI the spread is unknown and
    the verdict inconclusive. The 1-D unchannelled profile's fullness at the same CI is the
    null (what the shape does without channels).
    """
    groups = _long_groups(diags, "profile_fullness")
    if not groups:
        return _none("fewer than 2 long-domain steady states of one m")
    parts, nulls, increasing, decreasing, conclusive, n = [], [], True, False, True, 0
    for (m, ny, nx), group in sorted(groups.items()):
        series = _by_ci(group, lambda d: _num(d, "profile_fullness"))
        n += len(group)
        if min(v.size for _, v in series) < 2:
            conclusive = False
        for (_, a), (_, b) in zip(series[:-1], series[1:], strict=True):
            # seed spread of the step's ends; unknown (NaN) with a single seed at either end
            sd = max(a.std(ddof=1), b.std(ddof=1)) if min(a.size, b.size) > 1 else math.nan
            step = b.mean() - a.mean()
            if not step > 2.0 * sd:  # NaN spread: not a resolved increase
                increasing = False
            if step < -2.0 * sd:
                decreasing = True
        parts.append(
            f"{_m_label(m)} {ny}×{nx}: "
            + ", ".join(
                f"CI {_g(ci)} → {v.mean():.3f}"
                + (f" ± {v.std(ddof=1):.3f}" if v.size > 1 else "")
                + f" ({v.size} seed{'s' if v.size > 1 else ''})"
                for ci, v in series
            )
        )
        nulls.append(
            f"{_m_label(m)}: "
            + ", ".join(f"CI {_g(ci)} → {unchannelled_fullness(ci, m):.3f}" for ci, _ in series)
        )
    if conclusive and not increasing and not decreasing:
        conclusive = False  # every step within the seed spread
    return Measurement(
        float(n),
        None,
        n,
        increasing,
        None,
        "profile fullness mean(h̄)/max(h̄): " + "; ".join(parts),
        (
            ""
            if conclusive
            else "fewer than two seeds at a CI, or every change within twice the "
            "seed spread: the trend is not separated from seed-to-seed variation. "
        )
        + "Null, the 1-D unchannelled profile (no channels): "
        + "; ".join(nulls),
        conclusive,
    )
