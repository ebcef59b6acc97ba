"""Measures of the grid convergence study: does the paper's 1 m grid resolve a steady state?

One row per case of the study (``landvar resolution`` files, records of kind ``resolution``):
:func:`resolution_claims` expands the template :data:`GRID_RESOLUTION` into one claim per case,
``grid-resolution-<case>``, each measured by :func:`measure_grid_resolution`.

The verdict, fixed before any run was looked at:

- every statistic of :data:`landvar.resolution.JUDGED` (the lattice fraction is O(dx) by
  construction and is reported, not judged) must be in the asymptotic range on the three finest
  grids (:func:`landvar.resolution.richardson`): a Richardson limit is an estimate of the
  dx -> 0 value only there, and a landscape whose statistics are not all converging is not yet
  resolved by the finer grids either, so none of its limits is trusted; otherwise the row is
  inconclusive (with the observed orders and the reasons);
- every steady state of the case must have reached its residual tolerance; otherwise the row is
  inconclusive (an unconverged surface is not a steady state of the equation);
- no grid's steady state may be linearly unstable (``sigma_max > 0``); otherwise the row is
  inconclusive: a landscape would leave that state, so its statistics are not the ones the
  finer grid's landscape has (grids whose spectrum was not computed are named in the note);
- then the reference grid (the paper's dx = 1 m) resolves the steady state when the relative
  error of every judged statistic against its limit is at most :data:`RESOLVED_ERROR`, and does
  not (contradicted) when one exceeds it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from functools import partial

import numpy as np

from landvar.resolution import JUDGED
from landvar.variational.claims.model import Claim, Diagnostics, Measurement
from landvar.variational.claims.select import _arr, _g, _none, _num

#: Largest relative error of a judged statistic on the reference grid, against its dx -> 0
#: limit, for that grid to resolve the steady state. 5 %: the smallest differences the paper
#: reads off its steady states are of that size or larger (the exceedance exponent 0.43 against
#: 0.5, 14 %; the claims table's β tolerance 0.035, 8 % of 0.43; mean elevation and relief change
#: by tens of percent between neighbouring CI in Figs. 2 and 6), so an error below 5 % leaves
#: every such comparison intact, and one above it can change a comparison's outcome.
RESOLVED_ERROR = 0.05


def _records(diags: Diagnostics) -> list[Mapping[str, object]]:
    found = [d for d in diags if d.get("kind") == "resolution"]
    return sorted(found, key=lambda d: str(d.get("case")))


def _percent(value: float) -> str:
    return f"{100 * value:.3g} %" if math.isfinite(value) else "n/a"


def measure_grid_resolution(
    diags: Diagnostics, claim: Claim, case: str | None = None
) -> Measurement:
    """The reference grid's errors of one case against the dx -> 0 limits (module docstring)."""
    found = [d for d in _records(diags) if d.get("case") == case]
    if case is None or not found:
        return _none("no grid convergence study of this case (config block `resolution`)")
    d = found[0]
    dx = _arr(d, "dx")
    reference = _num(d, "reference_dx")
    converged = _arr(d, "converged")
    near = np.flatnonzero(np.isclose(dx, reference, rtol=1e-9, atol=0.0))
    finer = dx[dx < reference]
    parts, failing, pending = [], [], []
    errors = []
    for name in JUDGED:
        values = _arr(d, name)
        if int(_num(d, f"{name}_asymptotic")):
            error = _num(d, f"{name}_reference_error")
            errors.append(error)
            parts.append(
                f"{name} {_percent(error)} (p = {_g(_num(d, f'{name}_order'))}, limit "
                f"{_g(_num(d, f'{name}_limit'))})"
            )
            if not error <= claim.tolerance:
                failing.append(name)
        else:
            pending.append(name)
            step = ""
            if near.size and finer.size:
                # the change from the reference grid to the next finer one: what is known
                nxt = int(np.flatnonzero(dx == finer.max())[0])
                ref = float(values[near[0]])
                change = abs(float(values[nxt]) - ref) / abs(ref) if ref else math.inf
                step = (
                    f", {_g(reference)} → {_g(float(dx[nxt]))} m changes it by {_percent(change)}"
                )
            parts.append(f"{name} not asymptotic ({d.get(f'{name}_reason', '?')}{step})")
    unconverged = [f"{_g(float(h))} m" for h, ok in zip(dx, converged, strict=True) if not ok]
    lattice = _arr(d, "lattice_fraction")
    context = (
        f"grids dx = {', '.join(_g(float(h)) for h in dx)} m; lattice-scale fraction of the "
        f"area at {_g(reference)} m: " + (_percent(float(lattice[near[0]])) if near.size else "n/a")
    )
    note = context + (
        f". Not converged: {', '.join(unconverged)} (the analysis is not trusted)"
        if unconverged
        else ""
    )
    sigma = _arr(d, "sigma_max") if "sigma_max" in d else np.full(dx.size, math.nan)
    tr = _num(d, "relaxation_time") if "relaxation_time" in d else math.nan
    unstable = [
        f"{_g(float(h))} m (σ_max t_r = {_g(float(rate) * tr)})"
        for h, rate in zip(dx, sigma, strict=True)
        if rate > 0
    ]
    unknown = [
        f"{_g(float(h))} m"
        for h, rate, ok in zip(dx, sigma, converged, strict=True)
        if ok and not math.isfinite(float(rate))
    ]
    if unstable:
        note += f". Linearly unstable: {', '.join(unstable)}"
    if unknown:
        note += f". Stability not computed: {', '.join(unknown)}"
    conclusive = not pending and not unconverged and not unstable
    value = max(errors) if errors else math.nan
    summary = f"largest {_g(reference)} m error {_percent(value)}; " + "; ".join(parts)
    if unstable:
        summary = f"linearly unstable steady state at {', '.join(unstable)}; " + summary
    if unconverged:
        summary = f"not every grid converged ({', '.join(unconverged)}); " + summary
    return Measurement(
        value=value,
        spread=None,
        n_runs=int(dx.size),
        paper_holds=not failing,
        corrected_holds=None,
        summary=summary,
        note=note,
        conclusive=conclusive,
    )


GRID_RESOLUTION = Claim(
    id="grid-resolution",
    where="§2, Figs. 1, 2, 4–6 (every steady state on a dx = 1 m grid)",
    statement="The paper's 1 m grid resolves this steady state: its statistics are those of "
    "the continuum steady state.",
    paper_value="implied (dx = 1 m throughout)",
    method="the case at every dx of the resolution block (same domain, D, U, K, seed; each "
    "finer run started from the next coarser steady state): mean elevation (trapezoid), "
    "relief, hypsometric integral, drainage density (a ≥ threshold in m, D∞ path length per "
    "channel node), valley count on the ring l/10 in from the edges, max a/l and β of "
    "P(a ≥ x) over a fixed range in m (landvar.resolution.statistics); per statistic the "
    "observed order and Richardson limit from the three finest grids (asymptotic when the "
    "differences keep their sign and 0.5 ≤ p ≤ 3) and the relative error of the 1 m grid "
    "against it",
    tolerance=RESOLVED_ERROR,
    tolerance_text=f"every statistic within {RESOLVED_ERROR:.0%} of its dx → 0 limit (the "
    "smallest differences the paper reads off its steady states, e.g. β 0.43 against 0.5, "
    "are larger); inconclusive unless every statistic is in the asymptotic range and every "
    "grid's steady state converged and is linearly stable",
    corrected_statement=None,
    corrected_tolerance=None,
    measure=measure_grid_resolution,
)


def resolution_claims(diags: Diagnostics, template: Claim = GRID_RESOLUTION) -> list[Claim]:
    """One claim per resolution case in ``diags`` (id ``<template id>-<case>``); none without
    a study."""
    claims = []
    for d in _records(diags):
        case = str(d.get("case"))
        reference = _num(d, "reference_dx")
        grid = "The paper's 1 m grid" if reference == 1.0 else f"The {_g(reference)} m grid"
        claims.append(
            dataclasses.replace(
                template,
                id=f"{template.id}-{case}",
                statement=f"{case}: {grid} resolves this steady state: its statistics are "
                "those of the continuum steady state.",
                measure=partial(measure_grid_resolution, case=case),
            )
        )
    return claims
