"""The claims registry: every checked statement of the paper, how it is measured, and a verdict.

Each :class:`Claim` names the paper's section/equation, states the claim in the paper's terms,
gives the paper's value where there is one, says how it is measured and with which tolerance,
and holds a ``measure`` function that reads a list of diagnostics dicts (from
:func:`landvar.variational.diagnose.diagnose_steady_state` / ``diagnose_network``, or read
back from their netCDF files) and returns a :class:`Measurement`. No measured value is written
here: every number in a table comes from the diagnostics passed in.

Verdicts (:func:`verdict`):

- ``reproduced`` — the paper's statement holds within the tolerance;
- ``corrected`` — it fails, but the corrected statement (notes §6) holds;
- ``contradicted`` — it fails and no corrected form holds (or none is offered);
- ``inconclusive`` — the measurement cannot separate the claim from its null, from the spread
  over seeds or from discretisation (the measure says which);
- ``not measured`` — the diagnostics contain no run the claim applies to.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from landvar.exceedance import fit_exceedance_exponent
from landvar.variational.similarity import ks_distance

REPRODUCED = "reproduced"
CORRECTED = "corrected"
CONTRADICTED = "contradicted"
INCONCLUSIVE = "inconclusive"
NOT_MEASURED = "not measured"

#: Largest share of Σh that diffusion may support for a D > 0 steady state to count as one the
#: D = 0 theory applies to (second variation, dual test, OCN comparison). The share is measured
#: per run, not assumed from CI: it is the D = 0 grid identity's relative residual
#: (Σcell_area·h − uplift term)/Σh, i.e. the diffusion term of the exact grid identity
#: (``residual_d0_grid``). 5 %: the claims it selects for are signs and exponents, which a few
#: percent of diffusion-supported relief cannot flip (docs/claims.md).
NEGLIGIBLE_DIFFUSION_SHARE = 0.05

#: Fewest decades of a over which an exponent β counts as a power-law fit. The fixed rule's range
#: [2, side − 2] cells spans log10((side − 2) / 2): 1.15 decades on the 30 × 30 lattice of Fig. 3
#: (an illustration of network shapes) and 1.69 on the 100 × 100 lattice of Fig. 5, which the β
#: claims are about.
MIN_FIT_DECADES = 1.5

#: Alternative fit ranges reported beside the fixed rule (not used for a verdict):
#: (lower end in cells, upper end as a fraction of the fixed rule's upper end).
FIT_RANGE_VARIANTS = ((2.0, 1.0), (5.0, 1.0), (2.0, 0.5), (5.0, 0.5))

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


# --------------------------------------------------------------------------- selection helpers


def _num(d: Mapping[str, object], key: str) -> float:
    v = d.get(key)
    if v is None:
        return math.nan
    try:
        return float(np.asarray(v).item()) if np.ndim(v) == 0 else math.nan
    except (TypeError, ValueError):
        return math.nan


def _arr(d: Mapping[str, object], key: str) -> np.ndarray:
    v = d.get(key)
    if v is None:
        return np.empty(0)
    return np.atleast_1d(np.asarray(v, dtype=float))


def _lem(diags: Diagnostics) -> list[Mapping[str, object]]:
    return [d for d in diags if d.get("kind") == "lem"]


def _ocn(diags: Diagnostics) -> list[Mapping[str, object]]:
    return [d for d in diags if d.get("kind") == "ocn"]


def _erosion(d: Mapping[str, object]) -> bool:
    return _num(d, "K") > 0


def _d0(d: Mapping[str, object]) -> bool:
    return _erosion(d) and _num(d, "D") == 0.0


def _diffusive(d: Mapping[str, object]) -> bool:
    return _erosion(d) and _num(d, "D") > 0.0


def _negligible_diffusion(d: Mapping[str, object]) -> bool:
    if _d0(d):
        return True
    share = abs(_num(d, "residual_d0_grid"))  # NaN (not recorded) compares False
    return _diffusive(d) and share <= NEGLIGIBLE_DIFFUSION_SHARE


def negligible_diffusion(d: Mapping[str, object]) -> bool:
    """Whether a diagnostics dict is an eroding run the D = 0 theory applies to: D = 0, or
    D > 0 with diffusion supporting at most :data:`NEGLIGIBLE_DIFFUSION_SHARE` of Σh (the D = 0
    grid identity's residual). The runs of the second-variation, dual and OCN-comparison
    claims, and of the supplementary figures that show them."""
    return _negligible_diffusion(d)


def _finite(values: Sequence[float]) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return v[np.isfinite(v)]


def _none(reason: str) -> Measurement:
    return Measurement(math.nan, None, 0, None, None, f"no data: {reason}")


def _g(x: float) -> str:
    return f"{x:.3g}"


def _e(x: float) -> str:
    return f"{x:.1e}"


def _m_label(m: float) -> str:
    return f"m = {m:g}"


# --------------------------------------------------------------------------- measures


def _max_abs(runs, key) -> float:
    """Largest |value| of ``key`` over the runs; NaN if no run has it (compares as False)."""
    v = _finite([abs(_num(d, key)) for d in runs])
    return float(v.max()) if v.size else math.nan


def _identity(runs, claim: Claim, grid_key: str, continuum_key: str, note: str) -> Measurement:
    """An exact grid identity judged by its worst relative residual over ``runs``, with the
    continuum form's residual (``{cont}`` in ``note``) reported beside it."""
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
    runs = [d for d in _lem(diags) if _d0(d) and np.isfinite(_num(d, "residual_d0_grid"))]
    if not runs:
        return _none("no D = 0 steady states")
    return _identity(
        runs, claim, "residual_d0_grid", "residual_d0",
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
    needs K·mean(h)/U = 1 on each network (which bounds the spread too)."""
    runs = [
        d
        for d in _lem(diags)
        if _d0(d) and _num(d, "m") == 1.0 and np.isfinite(_num(d, "mean_h_interior"))
    ]
    groups: dict[tuple[int, int], list] = {}
    for d in runs:
        groups.setdefault((int(_num(d, "ny")), int(_num(d, "nx"))), []).append(d)
    groups = {k: v for k, v in groups.items() if len(v) >= 2}
    if not groups:
        return _none("fewer than 2 m = 1, D = 0 steady states on one grid")
    spreads, f_spreads, values, grid_dev = [], [], [], []
    for group in groups.values():
        r = np.array([_num(d, "K") * _num(d, "mean_h_interior") / _num(d, "U") for d in group])
        f = np.array([_num(d, "mean_F") for d in group])
        spreads.append(float((r.max() - r.min()) / r.mean()))
        f_spreads.append(float((f.max() - f.min()) / f.mean()))
        values.extend(r)
        grid_dev.append(float(np.max(np.abs(r / f - 1.0))))
    vals = np.array(values)
    off = float(np.max(np.abs(vals - 1.0)))
    spread = max(spreads)
    n = vals.size
    trap = np.array(
        [
            _num(d, "K") * _num(d, "mean_h_trapezoid") / _num(d, "U")
            for g in groups.values()
            for d in g
        ]
    )
    return Measurement(
        off,
        spread,
        n,
        off <= claim.tolerance,
        bool(max(grid_dev) <= claim.corrected_tolerance),
        f"K·mean(h)/U = {_g(vals.mean())} ± {_g(vals.std())} ({n} runs): max |K·mean(h)/U − 1| "
        f"= {_e(off)}; spread (max−min)/mean over networks {_e(spread)}",
        f"interior-node means; trapezoid (continuum) means give {_g(trap.mean())}. "
        f"The spread of the link factor mean(F) over the same networks is {_e(max(f_spreads))}; "
        f"K·mean(h)/(U·mean F) − 1 up to {_e(max(grid_dev))}",
    )


def measure_identity_dh(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = [d for d in _lem(diags) if _diffusive(d) and np.isfinite(_num(d, "residual_grid"))]
    if not runs:
        return _none("no steady states with K > 0 and D > 0")
    return _identity(
        runs, claim, "residual_grid", "residual_dh",
        "continuum trapezoid form with the D∞ a (no F): |residual| up to {cont}",
    )  # fmt: skip


def measure_identity_boundary(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = [d for d in _lem(diags) if _diffusive(d) and np.isfinite(_num(d, "boundary_mismatch"))]
    if not runs:
        return _none("no steady states with K > 0 and D > 0")
    mis = np.array([_num(d, "boundary_mismatch") for d in runs])
    k = int(np.argmax(mis))
    gap = _max_abs(runs, "residual_boundary_grid")
    dh = _max_abs(runs, "residual_grid")
    jg = _max_abs(runs, "residual_functional_G")
    return Measurement(
        float(mis[k]),
        float(mis.std()),
        len(runs),
        bool(mis.max() <= claim.tolerance),
        bool(dh <= claim.corrected_tolerance),
        f"|(D/K)∮a^(1−m)∂h/∂n − (D/K)∫a^(1−m)Δh| / max(both) up to {_g(float(mis[k]))} "
        f"(CI = {_g(_num(runs[k], 'ci'))}, m = {_g(_num(runs[k], 'm'))}; {len(runs)} run(s)); "
        f"so ∫h misses the boundary form by up to {_g(gap)} of ∫h",
        f"Δh form holds to {_e(dh)}; the boundary form equals J_G = ∫h − (D/K)∫hΔa^(1−m) with "
        f"∫hΔa^(1−m) summed by parts (|residual| ≤ {_g(jg)}, the continuum Δh form's "
        "discretisation error)",
    )


def _sv_runs(diags: Diagnostics) -> list[Mapping[str, object]]:
    return [
        d
        for d in _lem(diags)
        if _negligible_diffusion(d) and _num(d, "m") != 1.0 and _arr(d, "sv_along_fd").size
    ]


def _sign_counts(runs, key):
    good = total = 0
    for d in runs:
        v = _finite(_arr(d, key))
        s = np.sign(1.0 - _num(d, "m"))
        good += int(np.sum(np.sign(v) == s))
        total += v.size
    return good, total


def _fd_agreement(runs):
    worst = 0.0
    for d in runs:
        for tag in ("along", "random"):
            fd, full = _arr(d, f"sv_{tag}_fd"), _arr(d, f"sv_{tag}_full")
            if fd.size and full.size:
                worst = max(worst, float(np.max(np.abs(fd - full) / np.abs(full))))
    return worst


def measure_sv_along(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = _sv_runs(diags)
    if not runs:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET}")
    good, total = _sign_counts(runs, "sv_along_fd")
    frac = good / total if total else math.nan
    paper_dev = max(
        float(np.max(np.abs(_arr(d, "sv_along_paper") / _arr(d, "sv_along_full") - 1.0)))
        for d in runs
    )
    cross = np.concatenate([_arr(d, "sv_along_cross_fraction") for d in runs])
    cross_txt = f"{_g(cross.min())}–{_g(cross.max())}" if cross.size else "n/a"
    return Measurement(
        frac,
        None,
        len(runs),
        bool(frac >= 1.0 - claim.tolerance),
        None,
        f"{good}/{total} along-flow variations (g = φ(h)) have the sign of 1 − m "
        f"({len(runs)} run(s))",
        "an algebraic check, not evidence that steady states are extrema: along ∇h the "
        "curvature of |∇h|^p is p(p − 1)|∇h|^(p−2)(∂g/∂n)², with the sign of 1 − m on any "
        "surface, steady or not. "
        f"FD curvature vs full analytic formula: max rel. diff {_e(_fd_agreement(runs))}; "
        f"paper's eq. 2nd_var_D0 vs full, along-flow: max rel. diff {_e(paper_dev)} — on the "
        f"lattice φ(h) is along the flow only up to a cross-flow fraction {cross_txt} of its "
        "weighted gradient (cell gradients of a rough surface), which the paper's formula "
        "mis-weights",
    )


def measure_sv_general(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = _sv_runs(diags)
    if not runs:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET}")
    indefinite = 0
    ratios = []
    for d in runs:
        lam = _finite(_arr(d, "sv_eigenvalues"))
        s = np.sign(1.0 - _num(d, "m"))
        if lam.size and np.any(np.sign(lam) != s):
            indefinite += 1
        if lam.size:
            ratios.append(f"{_g(lam.min())}…{_g(lam.max())}")
    good, total = _sign_counts(runs, "sv_random_fd")
    along_good, along_total = _sign_counts(runs, "sv_along_fd")
    paper_dev = [
        float(np.median(np.abs(_arr(d, "sv_random_paper") / _arr(d, "sv_random_full") - 1.0)))
        for d in runs
        if _arr(d, "sv_random_full").size
    ]
    holds = indefinite == 0 and good == total
    wrong = 1.0 - good / total if total else math.nan
    return Measurement(
        wrong,
        None,
        len(runs),
        bool(holds) if claim.tolerance == 0.0 else bool(wrong <= claim.tolerance),
        bool(along_total and along_good == along_total),
        f"smooth-mode spectrum has both signs in {indefinite}/{len(runs)} run(s); "
        f"{total - good}/{total} random smooth modes have the sign of m − 1",
        f"spectra (λ min…max [m]): {', '.join(ratios)}; paper's formula vs full on random modes: "
        f"median rel. diff {_g(float(np.median(paper_dev))) if paper_dev else 'n/a'}",
    )


def measure_j2_critical(diags: Diagnostics, claim: Claim) -> Measurement:
    runs = _sv_runs(diags)
    linear, deviation = [], []
    for d in runs:
        for tag in ("along", "random"):
            first, fd = _arr(d, f"sv_{tag}_first"), _arr(d, f"sv_{tag}_fd")
            scale, d0 = _arr(d, f"sv_{tag}_step_scale"), _arr(d, f"sv_{tag}_first_d0")
            if not (first.size and first.size == fd.size == scale.size == d0.size):
                continue
            # linear over quadratic term of J2[h + εg] − J2[h] at the step scale ε_s
            linear.append(2.0 * np.abs(first) / (np.abs(fd) * scale))
            if tag == "along":  # g = φ(h): ∫g is far from 0, so p∫g is a usable reference
                deviation.append(np.abs(first - d0) / np.abs(d0))
    if not linear:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET} and first variations")
    ratio = _finite(np.concatenate(linear))
    dev = _finite(np.concatenate(deviation)) if deviation else np.empty(0)
    med_dev = float(np.median(dev)) if dev.size else math.nan
    return Measurement(
        float(np.median(ratio)),
        None,
        len(runs),
        bool(ratio.max() <= claim.tolerance),
        bool(dev.size and med_dev <= claim.corrected_tolerance),
        f"|linear / quadratic term| of J2[h + εg] − J2[h] at the step scale: median "
        f"{_g(float(np.median(ratio)))}, range {_g(ratio.min())}–{_g(ratio.max())} over "
        f"{ratio.size} variations ({len(runs)} run(s)): δJ2 ≠ 0",
        f"δJ2 against p∫g (p = (m−1)/m) for g = φ(h): median |δJ2 − p∫g|/|p∫g| = {_g(med_dev)} "
        "on the grid (J2 uses cell gradients, the steady state the D∞ facet slope, which "
        "differ on rough surfaces); on the closed-form disc a = r/2 δJ2 = p∫g holds to 5e-8 "
        "(tests/unit/test_variational_sv_lines.py)",
    )


def measure_dual(diags: Diagnostics, claim: Claim) -> Measurement:
    """Fraction of energy-increasing reroutes per m, against its target (1 for m < 1, 0 for
    m > 1) and against controls that are not steady states of that m: a random spanning forest
    and a noisy-pyramid network of the same grid (scored under m), and the steady networks of
    the paper's other m scored under this m (their ``dual_cross_*``). The measurement is
    conclusive at an m only if the steady networks' mean differs from every control's by more
    than the tolerance; the verdict is contradicted if a conclusive m misses its target,
    reproduced if every m hits it conclusively, else inconclusive."""
    runs = [
        d
        for d in _lem(diags)
        if _negligible_diffusion(d)
        and _num(d, "m") != 1.0
        and np.isfinite(_num(d, "dual_frac_increase_nonneutral"))
    ]
    if not runs:
        return _none(f"no m ≠ 1 steady states with {_NEGL_SET}")
    by_m: dict[float, list] = {}
    for d in runs:
        by_m.setdefault(_num(d, "m"), []).append(d)
    parts, controls_text, worst = [], [], 0.0
    hits, misses_resolved, unresolved = True, False, False
    for m, group in sorted(by_m.items()):
        fr = np.array([_num(d, "dual_frac_increase_nonneutral") for d in group])
        target = 1.0 if m < 1 else 0.0
        miss = float(np.max(np.abs(fr - target)))
        worst = max(worst, miss)
        controls = {
            "random forest": [_num(d, "dual_null_random_frac_increase_nonneutral") for d in group],
            "noisy pyramid": [_num(d, "dual_null_pyramid_frac_increase_nonneutral") for d in group],
            f"m = {_g(2.0 - m)} steady networks": [
                _num(d, "dual_cross_frac_increase_nonneutral") for d in by_m.get(2.0 - m, [])
            ],
        }
        controls = {k: _finite(v) for k, v in controls.items()}
        controls = {k: v for k, v in controls.items() if v.size}
        # the steady networks' mean must stand apart from every control's
        gap = min((abs(float(v.mean()) - float(fr.mean())) for v in controls.values()), default=0.0)
        separated = bool(controls) and gap > claim.tolerance
        hit = miss <= claim.tolerance
        hits &= hit
        misses_resolved |= separated and not hit
        unresolved |= not separated
        parts.append(f"{_m_label(m)}: {_g(fr.mean())} ± {_g(fr.std())} (n = {fr.size})")
        controls_text.append(
            f"{_m_label(m)}: "
            + ", ".join(f"{k} {_g(float(v.mean()))}" for k, v in controls.items())
            + f" ({'separated' if separated else 'not separated'} from the steady networks)"
        )
    conclusive = misses_resolved or (hits and not unresolved)
    ocn = [
        f"{_m_label(_num(d, 'm'))} {d.get('sense')}: {_g(_num(d, 'dual_frac_increase_nonneutral'))}"
        for d in _ocn(diags)
        if np.isfinite(_num(d, "dual_frac_increase_nonneutral"))
    ]
    return Measurement(
        worst,
        None,
        len(runs),
        hits,
        None,
        "fraction of reroutes increasing Σa^(1−m): " + "; ".join(parts),
        "controls (same test, networks that are not steady states of that m): "
        + "; ".join(controls_text)
        + ("; OCN networks: " + "; ".join(ocn) if ocn else ""),
        conclusive,
    )


def measure_m1_saddle(diags: Diagnostics, claim: Claim) -> Measurement:
    """m = 1: are the steady states saddles (reroutes of both signs) or degenerate (none)?"""
    runs = [
        d
        for d in _lem(diags)
        if _negligible_diffusion(d)
        and _num(d, "m") == 1.0
        and _num(d, "dual_n_valid") > 0
        and np.isfinite(_num(d, "dual_frac_increase"))
    ]
    if not runs:
        return _none(f"no m = 1 steady states with {_NEGL_SET} and a dual test")
    up = np.array([_num(d, "dual_frac_increase") for d in runs])
    down = np.array([_num(d, "dual_frac_decrease") for d in runs])
    moves = int(sum(_num(d, "dual_n_valid") for d in runs))
    neutral = 1.0 - float(np.mean(up + down))
    both_signs = bool(np.all(up > claim.tolerance) and np.all(down > claim.tolerance))
    degenerate = bool(np.all(up == 0.0) and np.all(down == 0.0))
    return Measurement(
        neutral,
        None,
        len(runs),
        both_signs,
        degenerate,
        f"{_g(100.0 * neutral)} % of {moves} single-link reroutes leave Σa^(1−m) = Σa⁰ unchanged "
        f"({len(runs)} run(s)); increasing up to {_g(float(up.max()))}, decreasing up to "
        f"{_g(float(down.max()))}",
        "p = (m − 1)/m = 0, so J2 = (U/K)·area and δ²J2 ≡ 0 for every g: no direction of "
        "either curvature. On the D∞ grid Σh = (U/K)dx²ΣF still differs between networks "
        "through the link factor F (row m1-invariance), which a reroute of Σa⁰ does not see",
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
        [_num(d, "beta") for d in _lem(diags) if _num(d, "m") == 0.5 and _negligible_diffusion(d)]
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
                if _num(d, "m") == m and _negligible_diffusion(d) and np.isfinite(_num(d, "beta"))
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


# --------------------------------------------------------------------------- the registry

_D0_ONLY = "D = 0 steady states"
_NEGL_SET = (
    f"D = 0, or D > 0 with diffusion supporting ≤ {NEGLIGIBLE_DIFFUSION_SHARE:.0%} of Σh (the "
    "D = 0 grid identity's residual)"
)
_NEGL = f"steady states with {_NEGL_SET}, m ≠ 1"

REGISTRY: tuple[Claim, ...] = (
    Claim(
        id="identity-d0",
        where="§4.3 and App. A (eqs. functional_D0_C_a, int_flov_3, OCN_D0)",
        statement="At a D = 0 steady state ∫h = (U/K)∫a^(1−m).",
        paper_value="equality",
        method=f"{_D0_ONLY}: exact D∞ grid form Σcell_area·h = (U/K)dx²Σa^(1−m)F (notes §3), "
        "relative residual; the continuum trapezoid form is reported alongside",
        tolerance=1e-5,
        tolerance_text="|residual| ≤ 1e-5 (the grid form's residual is −(dx²/K)ΣFa^(1−m)R/Σh, "
        "i.e. of the order of the LEM's steady-state tolerance max|R|/U ≤ 1e-6)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_identity_d0,
    ),
    Claim(
        id="ocn-energy-elevation",
        where="§3 (eq. OCN_obj and the sentence after it)",
        statement="The OCN energy Σ A_i^γ (γ = 1 − m) is proportional to the mean elevation of "
        "the discretised domain.",
        paper_value="Σh ∝ ΣA^γ",
        method=f"{_D0_ONLY}: ratio Σcell_area·h / ((U/K)dx²Σa^(1−m)) (no link factor)",
        tolerance=1e-3,
        tolerance_text="|ratio − 1| ≤ 1e-3 (100× the grid identity's tolerance; link-length "
        "effects are O(0.1))",
        corrected_statement="Σcell_area·h = (U/K)dx²Σa^(1−m)F with the link factor "
        "F = cos r + (4r/π) sin r ∈ [1, √2] (notes §3–4)",
        corrected_tolerance=1e-5,
        measure=measure_ocn_energy,
    ),
    Claim(
        id="m1-invariance",
        where="§4.3 (after eq. min_condition_D0)",
        statement="For m = 1 (D = 0) all steady states have the same mean elevation U/K, "
        "whatever their network.",
        paper_value="K·mean(h)/U = 1 for every network",
        method="m = 1, D = 0 steady states on one grid with different seeds: K·mean(h)/U of "
        "each (interior-node means), judged by its largest distance from 1; the spread "
        "(max−min)/mean over networks is reported beside it",
        tolerance=1e-3,
        tolerance_text="|K·mean(h)/U − 1| ≤ 1e-3 for every run (1000× the solver tolerance; "
        "the link factor alone moves it by O(0.1))",
        corrected_statement="on the D∞ grid K·mean(h)/U = mean(F) exactly, which depends on the "
        "network through the flow directions (notes §5)",
        corrected_tolerance=1e-5,
        measure=measure_m1_invariance,
    ),
    Claim(
        id="identity-general-dh",
        where="§6 and App. B (eqs. functional_G_C_1 with int_flov_3)",
        statement="At a steady state with D > 0, ∫h = (U/K)∫a^(1−m) + (D/K)∫a^(1−m)Δh.",
        paper_value="equality",
        method="steady states with K > 0, D > 0: exact D∞ grid form "
        "Σcell_area·h = (dx²/K)ΣFa^(1−m)(U + DΔ₅h), relative residual",
        tolerance=1e-5,
        tolerance_text="|residual| ≤ 1e-5 (of the order of the steady-state tolerance)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_identity_dh,
    ),
    Claim(
        id="identity-general-boundary",
        where="§6 (eqs. functional_G, functional_G_C_2)",
        statement="At a steady state the objective is (U/K)∫a^(1−m) + (D/K)∮a^(1−m)∂h/∂n: the "
        "D = 0 objective plus a boundary flux in place of the interior diffusion term.",
        paper_value="(D/K)∮a^(1−m)∂h/∂n = (D/K)∫a^(1−m)Δh",
        method="steady states with K > 0, D > 0: mismatch |B − D_F| / max(|B|, |D_F|) of the "
        "boundary flux B (edge-node a, second-order one-sided derivative) and the exact grid "
        "diffusion term D_F = (D dx²/K)ΣFa^(1−m)Δ₅h",
        tolerance=0.1,
        tolerance_text="mismatch ≤ 0.1 (covers the O(dx) error of the edge-node a and the "
        "boundary derivative, ≤ 1 % on 100-node stripes; the stripe's analytic mismatch is "
        "0.6–1.8 for m = 0.5 and 1.5, CI = 10…1e4)",
        corrected_statement="∫h = (U/K)∫a^(1−m) + (D/K)∫a^(1−m)Δh (notes §5); the boundary "
        "form equals J_G = ∫h − (D/K)∫hΔa^(1−m) only with ∫hΔa^(1−m) summed by parts — "
        "pointwise it diverges at divides (notes §6.3)",
        corrected_tolerance=1e-5,
        measure=measure_identity_boundary,
    ),
    Claim(
        id="second-variation-along",
        where="§4.3 (eqs. 2nd_var_D0, min_condition_D0)",
        statement="δ²J2 has the sign of (1 − m): minima for 0 < m < 1, maxima for m > 1 — "
        "checked for variations along the flow (∇g ∥ ∇h), where the paper's formula is exact.",
        paper_value="sign(δ²J2) = sign(1 − m)",
        method=f"{_NEGL}: FD curvature d²J2[h + εg]/dε² (Richardson) for g = φ_j(h), j = 1…4 "
        "(algebraic: the sign along ∇h holds on any surface, so it does not show that steady "
        "states are extrema)",
        tolerance=0.0,
        tolerance_text="every variation (a sign claim has no slack)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_sv_along,
    ),
    Claim(
        id="j2-critical-point",
        where="§4.3 (eqs. functional_D0_C_DZ, 2nd_var_D0: 'the second variation at the "
        "critical points')",
        statement="Steady states are critical points of J2[h] = (U/K)^(1/m)∫|∇h|^((m−1)/m), so "
        "the sign of δ²J2 classifies them as minima or maxima.",
        paper_value="δJ2 = 0 at steady states",
        method=f"{_NEGL}: exact first variation δJ2[g] of the discrete J2 for the along-flow and "
        "random variations, against the quadratic term: 2|δJ2| / (|δ²J2| ε_s) with ε_s the step "
        "at which a cell gradient of h + εg can first vanish",
        tolerance=0.01,
        tolerance_text="≤ 0.01 for every variation (the curvature decides the extremum over a "
        "step only if the linear term is negligible there; at a critical point it is of the "
        "order of the steady-state residual, ~1e-6)",
        corrected_statement="At a D = 0 steady state δJ2[g] = p∫g, p = (m−1)/m (from "
        "∇·(a ŝ) = 1): steady states are critical points of J2 − p∫h, whose second variation is "
        "δ²J2 — the paper's curvature analysis applies to that functional",
        corrected_tolerance=0.1,
        measure=measure_j2_critical,
    ),
    Claim(
        id="second-variation-general",
        where="§4.3 (eq. min_condition_D0: 'positive definite for any non-zero variation g')",
        statement="δ²J2 = ((1−m)/m²)(U/K)^(1/m)∫|∇g|²|∇h|^(−(m+1)/m) has the sign of (1 − m) for "
        "every variation g.",
        paper_value="definite, sign(1 − m)",
        method=f"{_NEGL}: spectrum of the full second variation on the smoothest sine modes "
        "(Rayleigh–Ritz) and the FD curvature of seeded random smooth modes",
        tolerance=0.0,
        tolerance_text="no eigenvalue and no random mode of the wrong sign",
        corrected_statement="δ²J2 = (U/K)^(1/m)∫|∇h|^(p−2)[p(p−1)(∇g·n̂)² + p|∇g_⊥|²], "
        "p = (m−1)/m: the sign of (1 − m) holds along the flow only; cross-flow variations have "
        "the opposite sign, so in 2-D the critical points are saddles (notes §6.1)",
        corrected_tolerance=0.0,
        measure=measure_sv_general,
    ),
    Claim(
        id="dual-extremum",
        where="§4.2, §5 (eq. OCN_D0 with the second variation)",
        statement="Steady-state networks are local minima of ∫a^(1−m) for m < 1 and local "
        "maxima for m > 1.",
        paper_value="fraction of increasing reroutes ≈ 1 (m < 1), ≈ 0 (m > 1)",
        method=f"{_NEGL}: D8 steepest-descent network of the steady state; 2000 seeded "
        "single-link reroutes (loop-free, no crossing diagonals); fraction of the non-neutral "
        "ones that increase ΣA^(1−m) (areas recomputed); the same for controls: a random "
        "spanning forest, a noisy-pyramid network and the other m's steady networks",
        tolerance=0.05,
        tolerance_text="|fraction − target| ≤ 0.05 ('≈'); conclusive only where the steady "
        "networks differ from every control by more than 0.05",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_dual,
    ),
    Claim(
        id="m1-saddle",
        where="Abstract, §4.3 (after eq. min_condition_D0), §7",
        statement="At m = 1 the critical surfaces are saddle points of the D = 0 objective "
        "(between the minima of m < 1 and the maxima of m > 1).",
        paper_value="saddle",
        method="m = 1 steady states with D = 0 or negligible diffusion: the dual test's seeded "
        "single-link reroutes of the steepest-descent network; a saddle needs reroutes that "
        "raise and reroutes that lower Σa^(1−m)",
        tolerance=0.0,
        tolerance_text="a saddle: some reroutes of each sign in every run",
        corrected_statement="degenerate, not a saddle: Σa⁰ is the node count and J2 the "
        "constant (U/K)·area, so every reroute and every variation is neutral",
        corrected_tolerance=0.0,
        measure=measure_m1_saddle,
    ),
    Claim(
        id="k0-functional",
        where="§6 and App. C (eqs. functional_K0, 1st_var_1_K0)",
        statement="The K = 0 steady state D Δh + U = 0 is the minimiser of ∫h + D/(2U)|∇h|².",
        paper_value="minimum at h_ss",
        method="K = 0 steady states: line minimiser ε* of each functional along h_ss + εg "
        "(g a seeded smooth mode, max|g| = max h_ss; both functionals exactly quadratic in ε)",
        tolerance=1e-5,
        tolerance_text="|ε*| ≤ 1e-5 (the corrected functional's ε* is bounded by the "
        "steady-state residual, ~1e-6)",
        corrected_statement="h_ss minimises ∫D/(2U)|∇h|² − h, minimum −½∫h_ss; the paper's "
        "functional is minimised by −h_ss (sign slip in its integration by parts, notes §6.2)",
        corrected_tolerance=1e-5,
        measure=measure_k0,
    ),
    Claim(
        id="beta-ocn",
        where="§5 (Fig. 5a)",
        statement="Greedy (feasible) OCNs with γ = 0.5 have P(a ≥ x) ~ x^(−β) with β ≈ 0.43.",
        paper_value="β ≈ 0.43",
        method="γ = 0.5 minimised OCNs on lattices whose fit range spans at least "
        f"{MIN_FIT_DECADES:g} decades (Fig. 5's, not Fig. 3's 30 × 30): β by the fixed fit rule "
        "of landvar.exceedance (interior nodes, range [2, min(nx, ny) − 2] cells, OLS on 20 "
        "log-spaced points); mean ± std over seeds; the mean on other ranges beside it",
        tolerance=0.035,
        tolerance_text="|β − 0.43| ≤ 0.035 (half the gap to the near-global-optimum 0.5, so the "
        "two regimes stay distinguishable)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_beta,
    ),
    Claim(
        id="ocn-lem-similarity",
        where="§5 (Fig. 5)",
        statement="OCNs (minimised for m = 0.5, maximised for m = 1.5) and LEM steady states have "
        "very similar power-law distributions of a at small a.",
        paper_value="similar exponents",
        method="per m: Δβ = mean β_LEM − mean β_OCN (same fit rule, runs whose fit range spans "
        f"at least {MIN_FIT_DECADES:g} decades; LEM runs with {_NEGL_SET}); two-sample KS "
        "distance on the common fit range as a secondary statistic",
        tolerance=0.035,
        tolerance_text="|Δβ| ≤ 0.035 (the resolution the paper needs to tell 0.43 from 0.5)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_similarity,
    ),
    Claim(
        id="channelization-threshold",
        where="§2 (Fig. 2)",
        statement="Steady states are smooth and unchannelled at low CI and channelled above a "
        "critical CI.",
        paper_value="one transition per series (qualitative; the value, CI_cr ≈ 37 at m = 1, is "
        "row ci-critical-m1)",
        method="steady states with K, D > 0 grouped by m and grid: the largest specific "
        "catchment area a over the distance l between the h = 0 edges, against CI",
        tolerance=1.0,
        tolerance_text="channelled if max a ≥ l: without converging flow a is at most the flow "
        "path length, ≤ l/2 from a smooth divide to the nearest edge, so a ≥ l needs flow "
        "concentrated at least 2-fold (a channel); one transition per series",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_channelization,
    ),
    Claim(
        id="steady-states-stable",
        where="§2, §6 (the steady states of Figs. 1, 2, 4–6)",
        statement="The steady states shown are ones a landscape evolving by the model would "
        "reach, i.e. linearly stable.",
        paper_value="implied",
        method="steady states with K, D > 0: eigenvalues of the Jacobian of the steady-state "
        "residual including the dependence of the D∞ areas on h (facets frozen; "
        "shift-invert Arnoldi), grouped by grid; σ_max = largest real part",
        tolerance=0.0,
        tolerance_text="σ_max < 0 for every steady state (no perturbation grows)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_stability,
    ),
    Claim(
        id="ci-critical-m1",
        where="§2 (from Bonetti et al. 2020)",
        statement="On the infinite stripe the channelization threshold, from the linearisation "
        "around the unchannelled solution, is CI_cr ≈ 37 for m = 1.",
        paper_value="≈ 37",
        method="continuum linear stability of the unchannelled stripe (landvar stability-lsa): "
        "the CI where the growth rate of the fastest perturbation e^{ikx+σt} (max over k and "
        "the two parities about the divide) crosses 0; Chebyshev collocation, checked with half "
        "the points",
        tolerance=0.5,
        tolerance_text="|CI_cr − 37| ≤ 0.5 (the paper gives two significant figures)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_ci_critical_m1,
    ),
    Claim(
        id="ci-critical-trend",
        where="§2",
        statement="Higher m values correspond to smaller CI_cr.",
        paper_value="CI_cr decreasing in m",
        method="CI_cr(m) of the discrete model (landvar stability-discrete: the LEM's D∞ scheme "
        "on a stripe periodic in x, the CI where transients of small perturbations of the "
        "unchannelled state start to grow) on the resolution run for the most m; the continuum "
        "theory's CI_cr(m) when no discrete thresholds were run",
        tolerance=0.0,
        tolerance_text="CI_cr strictly decreasing from each m to the next",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_ci_critical_trend,
    ),
    Claim(
        id="fig6-relief",
        where="§6 (Fig. 6a)",
        statement="On the long domain, higher CI gives a flatter mean elevation profile h̄: "
        "lower relief.",
        paper_value="relief falls with CI",
        method="long-domain steady states: relief max(h̄) of the profile averaged over "
        "100 < x < 600 m (mean over seeds), against CI",
        tolerance=0.0,
        tolerance_text="strictly decreasing with CI",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_fig6_relief,
    ),
    Claim(
        id="fig6-flatter-profile",
        where="§6 (Fig. 6a)",
        statement="On the long domain, higher CI gives a more uniform (fuller) mean elevation "
        "profile h̄.",
        paper_value="fullness increases with CI",
        method="long-domain steady states: fullness mean(h̄)/max(h̄) of the profile averaged "
        "over 100 < x < 600 m, mean ± std over seeds, against CI; null: the 1-D unchannelled "
        "profile's fullness at the same CI",
        tolerance=0.0,
        tolerance_text="each CI step raises the mean by more than twice the seed spread "
        "(inconclusive with fewer than two seeds per CI)",
        corrected_statement=None,
        corrected_tolerance=None,
        measure=measure_fig6,
    ),
)


def evaluate(
    diagnostics: Diagnostics,
    registry: Sequence[Claim] = REGISTRY,
    tolerances: Mapping[str, float] | None = None,
) -> list[Row]:
    """Measure every claim of ``registry`` on ``diagnostics``.

    Parameters
    ----------
    diagnostics : sequence of dicts
        Diagnostics of LEM steady states and OCNs (each with ``kind``).
    registry : sequence of Claim
        Claims to evaluate (default :data:`REGISTRY`).
    tolerances : mapping, optional
        Tolerance overrides by claim id (e.g. from the pipeline config).
    """
    tolerances = dict(tolerances or {})
    known = {c.id for c in registry}
    unknown = set(tolerances) - known
    if unknown:
        raise ValueError(f"tolerances for unknown claims: {sorted(unknown)}")
    rows = []
    for claim in registry:
        if claim.id in tolerances:
            claim = dataclasses.replace(claim, tolerance=float(tolerances[claim.id]))
        rows.append(Row(claim, claim.measure(diagnostics, claim)))
    return rows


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
