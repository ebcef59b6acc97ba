"""Claims rows grid-resolution-<case>: one per resolution case, verdict from the analysis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landvar.resolution import JUDGED, STATISTICS
from landvar.variational.claims import (
    CONTRADICTED,
    INCONCLUSIVE,
    NOT_MEASURED,
    REPRODUCED,
    RESOLVED_ERROR,
    evaluate,
)


def record(case="square_m0.5_ci1e3", errors=None, asymptotic=None, converged=(1, 1, 1), sigma=None):
    """A resolution record: every judged statistic asymptotic with 1 % error unless said."""
    errors = {name: 0.01 for name in STATISTICS} | dict(errors or {})
    asymptotic = {name: 1 for name in STATISTICS} | dict(asymptotic or {})
    rec = {
        "kind": "resolution",
        "case": case,
        "dx": np.array([2.0, 1.0, 0.5]),
        "reference_dx": np.array(1.0),
        "converged": np.array(converged),
        "all_converged": np.array(int(all(converged))),
        "sigma_max": np.array([-1e-3, -1e-3, -1e-3] if sigma is None else sigma),
        "relaxation_time": np.array(2000.0),
    }
    for name in STATISTICS:
        rec[name] = np.array([1.2, 1.1, 1.05])
        rec[f"{name}_order"] = np.array(1.0)
        rec[f"{name}_limit"] = np.array(1.0)
        rec[f"{name}_asymptotic"] = np.array(asymptotic[name])
        rec[f"{name}_reference_error"] = np.array(errors[name] if asymptotic[name] else math.nan)
        rec[f"{name}_reason"] = "asymptotic" if asymptotic[name] else "the differences change sign"
    return rec


def rows(*records):
    return {r.claim.id: r for r in evaluate(list(records)) if r.claim.id.startswith("grid-")}


def test_no_study_is_one_row_not_measured():
    found = rows()
    assert list(found) == ["grid-resolution"]
    assert found["grid-resolution"].verdict == NOT_MEASURED


def test_one_row_per_case():
    found = rows(record("square_m1_ci1e3"), record("square_m0.5_ci1e3"))
    assert list(found) == ["grid-resolution-square_m0.5_ci1e3", "grid-resolution-square_m1_ci1e3"]
    assert all(r.verdict == REPRODUCED for r in found.values())


def test_within_tolerance_reproduced_beyond_contradicted():
    (row,) = rows(record(errors={"relief": 0.99 * RESOLVED_ERROR})).values()
    assert row.verdict == REPRODUCED
    assert row.measurement.value == pytest.approx(0.99 * RESOLVED_ERROR)
    (row,) = rows(record(errors={"relief": 1.01 * RESOLVED_ERROR})).values()
    assert row.verdict == CONTRADICTED
    assert "relief 5.05 %" in row.measurement.summary


def test_lattice_fraction_is_reported_not_judged():
    assert "lattice_fraction" not in JUDGED
    (row,) = rows(record(errors={"lattice_fraction": 10.0})).values()
    assert row.verdict == REPRODUCED
    (row,) = rows(record(asymptotic={"lattice_fraction": 0})).values()
    assert row.verdict == REPRODUCED


def test_not_asymptotic_is_inconclusive_even_with_a_large_error_elsewhere():
    (row,) = rows(record(errors={"beta": 0.3}, asymptotic={"mean_elevation": 0})).values()
    assert row.verdict == INCONCLUSIVE
    assert "mean_elevation not asymptotic (the differences change sign" in row.measurement.summary
    assert "1 → 0.5 m changes it by" in row.measurement.summary


def test_unconverged_grid_is_inconclusive():
    (row,) = rows(record(converged=(1, 1, 0))).values()
    assert row.verdict == INCONCLUSIVE
    assert "not every grid converged (0.5 m)" in row.measurement.summary
    assert "not trusted" in row.measurement.note


def test_statement_names_the_reference_grid():
    (row,) = rows(record()).values()
    assert "The paper's 1 m grid resolves" in row.claim.statement
    other = record(case="small_m0.5_ci1e3")
    other["reference_dx"] = np.array(2.0)
    (row,) = rows(other).values()
    assert row.claim.statement.startswith("small_m0.5_ci1e3: The 2 m grid resolves")


def test_an_unstable_grid_is_inconclusive_and_a_missing_spectrum_is_named():
    # +5e-3 per yr at t_r = 2000 yr: sigma_max t_r = 10
    (row,) = rows(record(sigma=[-1e-3, -1e-3, 5e-3])).values()
    assert row.verdict == INCONCLUSIVE
    assert "linearly unstable steady state at 0.5 m (σ_max t_r = 10)" in row.measurement.summary
    (row,) = rows(record(sigma=[-1e-3, math.nan, -1e-3])).values()
    assert row.verdict == REPRODUCED
    assert "Stability not computed: 1 m" in row.measurement.note
    # an unconverged grid has no spectrum and is not listed as not computed (it is unconverged)
    (row,) = rows(record(converged=(1, 1, 0), sigma=[-1e-3, -1e-3, math.nan])).values()
    assert "Stability not computed" not in row.measurement.note
