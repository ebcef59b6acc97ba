"""Which runs a claim reads, and the small helpers every measure uses."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from landvar.variational.claims.model import (
    Diagnostics,
    Measurement,
)

#: Largest share of Σh that diffusion may support for a D > 0 steady state to count as one the
#: D = 0 theory applies to (second variation, dual test, OCN comparison). The share is measured
#: per run, not assumed from CI: the diffusion term of the exact grid identity taken without
#: cancellation, (D dx²/K) Σ F a^(1−m) |Δ₅h| / Σh (``diffusion_share_abs``). The signed term
#: (the D = 0 identity's residual ``residual_d0_grid``) can cancel between ridges and valleys
#: (docs/claims.md gives a measured case). 5 %: the claims it selects for are signs and
#: exponents, which a few percent of diffusion-supported relief cannot flip (docs/claims.md).
NEGLIGIBLE_DIFFUSION_SHARE = 0.05

#: Fewest decades of a over which an exponent β counts as a power-law fit. The fixed rule's range
#: [2, side − 2] cells spans log10((side − 2) / 2): 1.15 decades on the 30 × 30 lattice of Fig. 3
#: (an illustration of network shapes) and 1.69 on the 100 × 100 lattice of Fig. 5, which the β
#: claims are about.
MIN_FIT_DECADES = 1.5

#: Alternative fit ranges reported beside the fixed rule (not used for a verdict):
#: (lower end in cells, upper end as a fraction of the fixed rule's upper end).
FIT_RANGE_VARIANTS = ((2.0, 1.0), (5.0, 1.0), (2.0, 0.5), (5.0, 0.5))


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


def negligible_diffusion(d: Mapping[str, object]) -> bool:
    """Whether a diagnostics dict is an eroding run the D = 0 theory applies to: D = 0, or
    D > 0 with diffusion supporting at most :data:`NEGLIGIBLE_DIFFUSION_SHARE` of Σh (the grid
    identity's diffusion term without cancellation). The runs of the second-variation, dual
    and OCN-comparison claims, and of the supplementary figures that show them."""
    if _d0(d):
        return True
    share = _num(d, "diffusion_share_abs")  # NaN (not recorded) compares False
    return _diffusive(d) and share <= NEGLIGIBLE_DIFFUSION_SHARE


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


def _max_abs(runs, key) -> float:
    """Largest |value| of ``key`` over the runs; NaN if no run has it (compares as False)."""
    v = _finite([abs(_num(d, key)) for d in runs])
    return float(v.max()) if v.size else math.nan


#: how the claims name their run selections in the table
_D0_ONLY = "D = 0 steady states"
_NEGL_SET = (
    f"D = 0, or D > 0 with diffusion supporting ≤ {NEGLIGIBLE_DIFFUSION_SHARE:.0%} of Σh (the "
    "grid identity's diffusion term without cancellation, Σ|·|)"
)
_NEGL = f"steady states with {_NEGL_SET}, m ≠ 1"
