"""Measures on drainage networks: the exponent β and the LEM–OCN similarity."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from landvar.exceedance import fit_exceedance_exponent
from landvar.variational.claims.model import (
    Claim,
    Diagnostics,
    Measurement,
)
from landvar.variational.claims.select import (
    FIT_RANGE_VARIANTS,
    MIN_FIT_DECADES,
    _arr,
    _finite,
    _g,
    _lem,
    _m_label,
    _none,
    _num,
    _ocn,
    negligible_diffusion,
)
from landvar.variational.similarity import ks_distance


def _fit_decades(d: Mapping[str, object]) -> float:
    """Decades spanned by the fixed-rule fit range of a run (NaN if not recorded)."""
    return math.log10(_num(d, "beta_x_max") / _num(d, "beta_x_min"))


def _power_law_runs(runs: Sequence[Mapping[str, object]]) -> list[Mapping[str, object]]:
    """The runs whose fit range spans at least :data:`MIN_FIT_DECADES`."""
    return [d for d in runs if _fit_decades(d) >= MIN_FIT_DECADES]


def _lattice(d: Mapping[str, object]) -> str:
    return f"{int(_num(d, 'ny'))}×{int(_num(d, 'nx'))}"


def fit_range_betas(runs: Sequence[Mapping[str, object]]) -> list[tuple[float, float, float]]:
    """Mean β over ``runs`` for each range of :data:`FIT_RANGE_VARIANTS`.

    Each run is refitted from its sorted areas (``area_cells``) with the fixed rule's procedure
    on ``[lo, fraction × beta_x_max]``. Returns ``(lo, hi, mean β)`` per range; a range is left
    out if any run cannot be fitted on it (fewer than 3 usable points).
    """
    out = []
    for lo, fraction in FIT_RANGE_VARIANTS:
        betas = []
        for d in runs:
            hi = fraction * _num(d, "beta_x_max")
            try:
                betas.append(fit_exceedance_exponent(_arr(d, "area_cells"), lo, hi).beta)
            except ValueError:
                break
        else:
            out.append((lo, fraction * _num(runs[0], "beta_x_max"), float(np.mean(betas))))
    return out


def _range_text(variants: Sequence[tuple[float, float, float]]) -> str:
    return ", ".join(f"[{_g(lo)}, {_g(hi)}]: {beta:.3f}" for lo, hi, beta in variants)


def measure_beta(diags: Diagnostics, claim: Claim) -> Measurement:
    candidates = [
        d
        for d in _ocn(diags)
        if _num(d, "m") == 0.5 and d.get("sense") == "min" and np.isfinite(_num(d, "beta"))
    ]
    runs = _power_law_runs(candidates)
    if not runs:
        return _none(
            f"no γ = 0.5 minimised OCN with a fit range of {MIN_FIT_DECADES:g} decades or more"
        )
    b = np.array([_num(d, "beta") for d in runs])
    left = [d for d in candidates if d not in runs]
    notes = [
        f"fit range [{_g(_num(runs[0], 'beta_x_min'))}, {_g(_num(runs[0], 'beta_x_max'))}] "
        f"cells on {', '.join(sorted({_lattice(d) for d in runs}))}"
    ]
    variants = fit_range_betas(runs)
    if variants:
        notes.append("mean β on other ranges " + _range_text(variants))
    if left:
        lb = np.array([_num(d, "beta") for d in left])
        notes.append(
            f"not judged (fit range < {MIN_FIT_DECADES:g} decades): "
            f"{', '.join(sorted({_lattice(d) for d in left}))}, β = {lb.mean():.3f}"
            + (f" ± {lb.std():.3f}" if lb.size > 1 else "")
        )
    lem = _finite(
        [_num(d, "beta") for d in _lem(diags) if _num(d, "m") == 0.5 and negligible_diffusion(d)]
    )
    if lem.size:
        notes.append(f"LEM m = 0.5: β = {lem.mean():.3f} ± {lem.std():.3f}")
    return Measurement(
        float(b.mean()),
        float(b.std()),
        len(runs),
        bool(abs(b.mean() - 0.43) <= claim.tolerance),
        None,
        f"β = {b.mean():.3f} ± {b.std():.3f} over {len(runs)} OCN(s)",
        "; ".join(notes),
    )


def measure_similarity(diags: Diagnostics, claim: Claim) -> Measurement:
    pairs = []
    for m in sorted({_num(d, "m") for d in _ocn(diags)}):
        sense = "min" if m < 1 else "max"
        o = _power_law_runs(
            [
                d
                for d in _ocn(diags)
                if _num(d, "m") == m and d.get("sense") == sense and np.isfinite(_num(d, "beta"))
            ]
        )
        lm = _power_law_runs(
            [
                d
                for d in _lem(diags)
                if _num(d, "m") == m and negligible_diffusion(d) and np.isfinite(_num(d, "beta"))
            ]
        )
        if o and lm:
            pairs.append((m, lm, o))
    if not pairs:
        return _none("no OCN and D → 0 LEM runs with the same m")
    parts, notes, worst = [], [], 0.0
    for m, lm, o in pairs:
        bl = np.array([_num(d, "beta") for d in lm])
        bo = np.array([_num(d, "beta") for d in o])
        delta = float(bl.mean() - bo.mean())
        worst = max(worst, abs(delta))
        parts.append(f"{_m_label(m)}: Δβ = {delta:+.3f} (LEM {bl.mean():.3f}, OCN {bo.mean():.3f})")
        a_l = np.concatenate([_arr(d, "area_cells") for d in lm])
        a_o = np.concatenate([_arr(d, "area_cells") for d in o])
        lo = max(_num(d, "beta_x_min") for d in lm + o)
        hi = min(_num(d, "beta_x_max") for d in lm + o)
        if a_l.size and a_o.size and hi > lo:
            notes.append(f"{_m_label(m)}: KS distance {_g(ks_distance(a_l, a_o, lo, hi))}")
    return Measurement(
        worst,
        None,
        sum(len(lm) + len(o) for _, lm, o in pairs),
        worst <= claim.tolerance,
        None,
        "; ".join(parts),
        ("two-sample KS distance of a on the common fit range: " + "; ".join(notes))
        if notes
        else "",
    )


#: Criteria of ocn-gamma-regimes, fixed before any OCN was measured: "shortest paths" means a
#: mean path at most 10 % above the D8 distance to the perimeter; "spirals" a sinuosity at least
#: 1.5 times the largest of the minimised trees (0 < γ < 1); "realistic" a sinuosity within 20 %
#: of the trees' mean and, on a lattice that has both, β within 0.05 of the trees'.
SHORTEST_RATIO = 1.1
SPIRAL_FACTOR = 1.5
REALISTIC_SINUOSITY = 0.2
REALISTIC_BETA = 0.05


def measure_gamma_regimes(diags: Diagnostics, claim: Claim) -> Measurement:
    """Fig. 3 / §3, §5: γ > 1 shortest paths, γ < 0 minimised spirals, γ < 0 maximised like the
    trees of 0 < γ < 1 (path_length_ratio, sinuosity and β of each OCN)."""
    runs = [d for d in _ocn(diags) if np.isfinite(_num(d, "sinuosity"))]

    def group(lo, hi, sense):
        return [d for d in runs if lo < _num(d, "gamma") < hi and d.get("sense") == sense]

    trees = group(0.0, 1.0, "min")
    short = group(1.0, math.inf, "min")
    spirals = group(-math.inf, 0.0, "min")
    maxed = group(-math.inf, 0.0, "max")
    if not trees or not (short or spirals or maxed):
        return _none("no minimised 0 < γ < 1 OCN beside a γ > 1 or γ < 0 one")
    sin_tree = np.array([_num(d, "sinuosity") for d in trees])
    checks, parts = [], [f"trees (0 < γ < 1, min): sinuosity {_g(sin_tree.mean())}"]
    if short:
        ratio = max(_num(d, "path_length_ratio") for d in short)
        checks.append(ratio <= SHORTEST_RATIO)
        parts.append(f"γ > 1 min: path length / shortest ≤ {_g(ratio)}")
    if spirals:
        low = min(_num(d, "sinuosity") for d in spirals)
        checks.append(low >= SPIRAL_FACTOR * sin_tree.max())
        parts.append(f"γ < 0 min: sinuosity ≥ {_g(low)}")
    if maxed:
        dev = max(abs(_num(d, "sinuosity") / sin_tree.mean() - 1.0) for d in maxed)
        ok = dev <= REALISTIC_SINUOSITY
        text = f"γ < 0 max: sinuosity off the trees' by ≤ {_g(100 * dev)} %"
        for d in maxed:
            same = [t for t in trees if _lattice(t) == _lattice(d) and np.isfinite(_num(t, "beta"))]
            if same and np.isfinite(_num(d, "beta")):
                dbeta = _num(d, "beta") - float(np.mean([_num(t, "beta") for t in same]))
                ok = ok and abs(dbeta) <= REALISTIC_BETA
                text += f", Δβ = {dbeta:+.3f} on {_lattice(d)}"
        checks.append(ok)
        parts.append(text)
    parts_missing = [
        name for name, g in (("γ > 1 min", short), ("γ < 0 min", spirals), ("γ < 0 max", maxed))
        if not g
    ]  # fmt: skip
    return Measurement(
        float(sin_tree.mean()),
        None,
        len(runs),
        all(checks),
        None,
        "; ".join(parts),
        "sinuosity: mean over interior nodes of path length / D8 distance to the node's own "
        "outlet (1: straight)"
        + (f"; not in the runs: {', '.join(parts_missing)}" if parts_missing else ""),
        len(checks) == 3,
    )
