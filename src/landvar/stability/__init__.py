"""Linear stability of the unchannelled stripe: where channelization begins (CI_cr(m)).

:mod:`.continuum` linearises the continuum equations about the 1-D hillslope and finds the CI
where the fastest perturbation stops decaying (with ``turning = DINF_TURNING``: the same with
D-infinity's small-angle turning of the area flux). :mod:`.discrete` finds the same threshold in
the model as discretised, by transients on a stripe periodic in x. The stability of any discrete
steady state is :func:`landvar.lem.steady_state_spectrum`. (:mod:`.discrete` is imported by
name, not here: it needs the LEM, which the continuum analysis does not.)
"""

from landvar.stability.continuum import (
    DINF_TURNING,
    FastestMode,
    StripeOperator,
    critical_ci,
    fastest_mode,
    fastest_modes,
)

__all__ = [
    "DINF_TURNING",
    "FastestMode",
    "StripeOperator",
    "critical_ci",
    "fastest_mode",
    "fastest_modes",
]
