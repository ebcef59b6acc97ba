"""Measures of the exact identities: ∫h against the objective, the OCN energy, m = 1, K = 0."""

from __future__ import annotations

import numpy as np

from landvar.variational.claims.model import (
    Claim,
    Diagnostics,
    Measurement,
)
from landvar.variational.claims.select import (
    _d0,
    _diffusive,
    _e,
    _finite,
    _g,
    _lem,
    _max_abs,
    _none,
    _num,
)
from landvar.variational.invariance import invariance_statistics


def _identity(
    diags: Diagnostics, claim: Claim, select, grid_key: str, continuum_key: str, note: str
) -> Measurement:
    """An exact grid identity judged by its worst relative residual over the LEM runs that
    ``select`` keeps and that recorded ``grid_key``, with the continuum form's residual
    (``{cont}`` in ``note``) reported beside it."""
    runs = [d for d in _lem(diags) if select(d) and np.isfinite(_num(d, grid_key))]
    if not runs:
        what = "D = 0 steady states" if select is _d0 else "steady states with K > 0 and D > 0"
        return _none(f"no {what}")
    worst = _max_abs(runs, grid_key)
    cont = _max_abs(runs, continuum_key)
    return Measurement(
        worst,
        None,
        len(runs),
        worst <= claim.tolerance,
        None,
        f"max |rel. residual| {_e(worst)} over {len(runs)} run(s)",
        note.format(cont=_g(cont)),
    )


def measure_identity_d0(diags: Diagnostics, claim: Claim) -> Measurement:
    return _identity(
        diags, claim, _d0, "residual_d0_grid", "residual_d0",
        "continuum trapezoid form with the D∞ a and no link factor: |residual| up to {cont} "
        "(discretisation, not a failure of the identity)",
    )  # fmt: skip


def measure_ocn_energy(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = [d for d in _lem(diags) if _d0(d) and np.isfinite(_num(d, "ocn_energy_ratio"))]
    if not runs:
        return _none("no D = 0 steady states")
    ratio = np.array([_num(d, "ocn_energy_ratio") for d in runs])
    dev = float(np.max(np.abs(ratio - 1.0)))
    grid = _max_abs(runs, "residual_d0_grid")
    return Measurement(
        float(ratio.mean()),
        float(ratio.std()),
        len(runs),
        dev <= claim.tolerance,
        bool(grid <= claim.corrected_tolerance),
        f"Σh / ((U/K) dx² Σ a^(1−m)) = {_g(ratio.mean())} ± {_g(ratio.std())} "
        f"(range {_g(ratio.min())}–{_g(ratio.max())}, {len(runs)} run(s))",
        f"with the link factor F the grid identity holds to {_e(grid)}",
    )


def measure_m1_invariance(diags: Diagnostics, claim: Claim) -> Measurement:
    """Judged on every run's value, not on the spread alone: "the same mean elevation U/K"
    needs K·mean(h)/U = 1 on each network (which bounds the spread too). Networks are compared
    within a group of runs on one grid with one U and K (:func:`invariance_statistics`)."""
    runs = [
        d
        for d in _lem(diags)
        if _d0(d) and _num(d, "m") == 1.0 and np.isfinite(_num(d, "mean_h_interior"))
    ]
    groups: dict[tuple[int, int, float, float], list] = {}
    for d in runs:
        key = (int(_num(d, "ny")), int(_num(d, "nx")), _num(d, "U"), _num(d, "K"))
        groups.setdefault(key, []).append(d)
    stats = [
        invariance_statistics(
            [_num(d, "mean_h_trapezoid") for d in group],
            [_num(d, "mean_h_interior") for d in group],
            [_num(d, "mean_F") for d in group],
            U,
            K,
        )
        for (_, _, U, K), group in groups.items()
        if len(group) >= 2
    ]
    if not stats:
        return _none("fewer than 2 m = 1, D = 0 steady states on one grid")
    vals = np.concatenate([st["ratio_interior"] for st in stats])
    trap = np.concatenate([st["ratio_trapezoid"] for st in stats])
    off = float(np.max(np.abs(vals - 1.0)))
    spread = max(st["ratio_interior_spread"] for st in stats)
    f_spread = max(st["mean_F_spread"] for st in stats)
    grid_dev = max(float(np.max(np.abs(st["ratio_grid"] - 1.0))) for st in stats)
    n = vals.size
    return Measurement(
        off,
        spread,
        n,
        off <= claim.tolerance,
        bool(grid_dev <= claim.corrected_tolerance),
        f"K·mean(h)/U = {_g(vals.mean())} ± {_g(vals.std())} ({n} runs): max |K·mean(h)/U − 1| "
        f"= {_e(off)}; spread (max−min)/mean over networks {_e(spread)}",
        f"interior-node means; trapezoid (continuum) means give {_g(trap.mean())}. "
        f"The spread of the link factor mean(F) over the same networks is {_e(f_spread)}; "
        f"K·mean(h)/(U·mean F) − 1 up to {_e(grid_dev)}",
    )


def measure_identity_dh(diags: Diagnostics, claim: Claim) -> Measurement:
    return _identity(
        diags, claim, _diffusive, "residual_grid", "residual_dh",
        "continuum trapezoid form with the D∞ a (no F): |residual| up to {cont}",
    )  # fmt: skip


def measure_identity_boundary(diags: Diagnostics, claim: Claim) -> Measurement:
    """The paper's eq. functional_G_C_2 as it is written: J_G = ∫h − (D/K)∫hΔa^(1−m) against
    (U/K)∫a^(1−m) + (D/K)∮a^(1−m)∂h/∂n, in the grid's exact form (``residual_functional_G_grid``,
    :func:`landvar.variational.identities.grid_identities`); the continuum form, the share of
    the weak term on divides, and whether the boundary flux alone replaces the diffusion term
    are reported beside it."""
    key = "residual_functional_G_grid"
    runs = [d for d in _lem(diags) if _diffusive(d) and np.isfinite(_num(d, key))]
    if not runs:
        return _none("no steady states with K > 0 and D > 0")
    res = np.array([abs(_num(d, key)) for d in runs])
    k = int(np.argmax(res))
    dh = _max_abs(runs, "residual_grid")
    jg = _max_abs(runs, "residual_functional_G")
    mis = _max_abs(runs, "boundary_mismatch")
    share = _finite([_num(d, "weak_divide_share") for d in runs])
    share_text = f"{_g(share.min())}–{_g(share.max())}" if share.size else "n/a"
    return Measurement(
        float(res[k]),
        None,
        len(runs),
        bool(res.max() <= claim.tolerance),
        bool(dh <= claim.corrected_tolerance),
        f"|J_G − (U/K)∫a^(1−m) − (D/K)∮a^(1−m)∂h/∂n| / ∫h up to {_e(float(res[k]))} (exact grid "
        f"form; {len(runs)} run(s))",
        f"continuum trapezoid form (no F, second-order boundary derivative): |residual| up to "
        f"{_g(jg)} (discretisation). The weak term ∫hΔa^(1−m) diverges pointwise at divides: "
        f"nodes with a < 2 dx carry {share_text} of Σ|hΔ₅(Fa^(1−m))|. The boundary flux alone "
        f"does not replace the diffusion term: |(D/K)∮a^(1−m)∂h/∂n − (D/K)∫a^(1−m)Δh| / "
        f"max(both) up to {_g(mis)}; the Δh form holds to {_e(dh)}",
    )


def measure_k0(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = [
        d for d in _lem(diags) if _num(d, "K") == 0.0 and np.isfinite(_num(d, "k0_argmin_paper"))
    ]
    if not runs:
        return _none("no K = 0 steady states")
    paper = _max_abs(runs, "k0_argmin_paper")
    corr = _max_abs(runs, "k0_argmin_corrected")
    rmin = _max_abs(runs, "k0_rel_min_corrected")
    p_min = float(np.min(np.abs([_num(d, "k0_argmin_paper") for d in runs])))
    return Measurement(
        p_min,
        None,
        len(runs),
        bool(paper <= claim.tolerance),
        bool(corr <= claim.corrected_tolerance and rmin <= claim.corrected_tolerance),
        f"line minimiser of ∫h + D/(2U)|∇h|² along h_ss + εg: |ε*| ≥ {_g(p_min)} "
        f"({len(runs)} run(s))",
        f"corrected ∫D/(2U)|∇h|² − h: |ε*| ≤ {_e(corr)}, minimum = −½∫h_ss to {_e(rmin)}",
    )
