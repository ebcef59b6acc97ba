"""Measures from the linear stability: steady states, and CI_cr of the stripe."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from landvar.variational.claims.model import (
    Claim,
    Diagnostics,
    Measurement,
)
from landvar.variational.claims.select import (
    _arr,
    _diffusive,
    _g,
    _lem,
    _m_label,
    _none,
    _num,
)


def measure_stability(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = [d for d in _lem(diags) if _diffusive(d) and np.isfinite(_num(d, "sigma_max"))]
    if not runs:
        return _none("no steady states with K > 0 and D > 0 and a stability block")
    parts, unstable = [], []
    for shape in sorted({(int(_num(d, "ny")), int(_num(d, "nx"))) for d in runs}):
        group = [d for d in runs if (int(_num(d, "ny")), int(_num(d, "nx"))) == shape]
        rates = [_num(d, "sigma_max_relaxation") for d in group]
        stable = sum(r < claim.tolerance for r in rates)
        parts.append(
            f"{shape[0]}×{shape[1]}: {stable} of {len(group)} linearly stable "
            f"(σ_max·t_r {_g(min(rates))} to {_g(max(rates))})"
        )
        unstable += [
            f"{_m_label(_num(d, 'm'))}, CI {_g(_num(d, 'ci'))} on {shape[0]}×{shape[1]} "
            f"(σ_max·t_r = {_g(r)})"
            for d, r in zip(group, rates, strict=True)
            if r >= claim.tolerance
        ]
    reach = min(
        float(np.max(_arr(d, "stability_radius") * _num(d, "relaxation_time"))) for d in runs
    )
    shifts = sorted(
        {
            round(float(s), 6)
            for d in runs
            for s in _arr(d, "stability_shift") * _num(d, "relaxation_time")
        }
    )
    return Measurement(
        float(len(unstable)),
        None,
        len(runs),
        not unstable,
        None,
        "; ".join(parts),
        ("unstable: " + "; ".join(unstable) + ". " if unstable else "")
        + f"Eigenvalues nearest {', '.join(_g(s) for s in shifts)} per relaxation time t_r; "
        "every eigenvalue within "
        f"the listed radius of a shift is found, the largest disk of each run reaching at least "
        f"{_g(reach)}/t_r (an unstable eigenvalue outside every disk would be missed)",
    )


def _lsa(diags: Diagnostics) -> Mapping[str, object] | None:
    """The continuum stability analysis' record (``landvar stability-lsa``), if given."""
    found = [d for d in diags if d.get("kind") == "stability-lsa"]
    return found[0] if found else None


def _discrete(lsa: Mapping[str, object], m: float) -> list[tuple[float, float, float]]:
    """(dx, CI_cr, wavelength) of the discrete model at ``m``, coarsest first (none if the
    record holds no discrete thresholds)."""
    if "ci_critical_discrete" not in lsa:
        return []
    ms = _arr(lsa, "m")
    at = np.flatnonzero(ms == m)
    if not at.size:
        return []
    crit = np.atleast_2d(np.asarray(lsa["ci_critical_discrete"], dtype=float))[at[0]]
    wave = np.atleast_2d(np.asarray(lsa["wavelength_discrete"], dtype=float))[at[0]]
    dx = _arr(lsa, "dx")
    rows = [(float(d), float(c), float(w)) for d, c, w in zip(dx, crit, wave, strict=True)]
    return sorted((r for r in rows if np.isfinite(r[1])), key=lambda r: -r[0])


def _discrete_text(lsa: Mapping[str, object], m: float) -> str:
    found = _discrete(lsa, m)
    if not found:
        return "the discrete model's onset is not in this table's input (stability.discrete)"
    parts = [f"dx = {dx:.3g} m: {c:.4g} (wavelength {w:.3g} m)" for dx, c, w in found]
    return "discrete model (its own D∞ scheme, transients on a periodic stripe): " + "; ".join(
        parts
    )


def _dinf_text(lsa: Mapping[str, object], i: int) -> str:
    if "ci_critical_lsa_dinf" not in lsa:
        return ""
    ci = float(_arr(lsa, "ci_critical_lsa_dinf")[i])
    m = float(_arr(lsa, "m")[i])
    gaps = ", ".join(f"{(c - ci) / ci:+.1%} at dx = {dx:.3g} m" for dx, c, _ in _discrete(lsa, m))
    return f"; continuum theory with D∞'s small-angle turning of the area flux (4/π): {ci:.4g}" + (
        f" (discrete against it: {gaps})" if gaps else ""
    )


def measure_ci_critical_m1(diags: Diagnostics, claim: Claim) -> Measurement:
    lsa = _lsa(diags)
    if lsa is None:
        return _none("no stability-lsa analysis")
    ms = _arr(lsa, "m")
    at = np.flatnonzero(ms == 1.0)
    if not at.size:
        return _none("the stability-lsa analysis has no m = 1")
    i = int(at[0])
    ci = float(_arr(lsa, "ci_critical_lsa")[i])
    coarse = float(_arr(lsa, "ci_critical_lsa_coarse")[i])
    wave = float(_arr(lsa, "wavelength_lsa")[i])
    parity = str(np.atleast_1d(np.asarray(lsa["parity_lsa"]))[i])
    return Measurement(
        ci,
        None,
        1,
        abs(ci - 37.0) <= claim.tolerance,
        None,
        f"continuum linear theory: CI_cr = {ci:.4g} ({parity} about the divide, wavelength "
        f"{wave:.3g} m)",
        f"with half the collocation points {coarse:.6g} (change {abs(ci - coarse) / ci:.1e}). "
        "Onset in the model as discretised: " + _discrete_text(lsa, 1.0) + _dinf_text(lsa, i),
    )


def measure_ci_critical_trend(diags: Diagnostics, claim: Claim) -> Measurement:
    lsa = _lsa(diags)
    if lsa is None:
        return _none("no stability-lsa analysis")
    ms = _arr(lsa, "m")
    if ms.size < 2:
        return _none("the stability-lsa analysis has fewer than two m")
    order = np.argsort(ms)
    ms, ci = ms[order], _arr(lsa, "ci_critical_lsa")[order]
    continuum = "continuum CI_cr: " + ", ".join(
        f"{_g(m)}: {c:.4g}" for m, c in zip(ms, ci, strict=True)
    )
    # the paper's statement comes from its simulations: the discrete model is the measure
    # where it was run, on the resolution that has the most m (the finest of those); the
    # continuum theory otherwise
    by_dx: dict[float, dict[float, float]] = {}
    for m in ms:
        for dx, c, _ in _discrete(lsa, float(m)):
            by_dx.setdefault(dx, {})[float(m)] = c
    best = max(by_dx.items(), key=lambda kv: (len(kv[1]), -kv[0]), default=None)
    if best is not None and len(best[1]) >= 2:
        dx, found = best
        dm = np.array(sorted(found))
        dci = np.array([found[m] for m in dm])
        used = (dm, dci)
        what = f"discrete model at dx = {dx:.3g} m: " + ", ".join(
            f"{_g(m)}: {c:.4g}" for m, c in zip(dm, dci, strict=True)
        )
        note_tail = continuum
    else:
        used, what = (ms, ci), continuum
        note_tail = "the discrete model's onset is not in this table's input"
    rises = int(np.sum(np.diff(used[1]) >= -claim.tolerance))
    lowest = float(used[0][int(np.argmin(used[1]))])
    return Measurement(
        float(rises),
        None,
        len(used[0]),
        rises == 0,
        None,
        what,
        f"{rises} of {used[0].size - 1} steps in m do not lower CI_cr; lowest at m = "
        f"{_g(lowest)}. {note_tail}",
    )
