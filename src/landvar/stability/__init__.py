"""Linear stability of the unchannelled stripe: where channelization begins (CI_cr(m)).

:mod:`.continuum` linearises the continuum equations about the 1-D hillslope and finds the CI
where the fastest perturbation stops decaying. The stability of any discrete steady state is
:func:`landvar.lem.steady_state_spectrum`.
"""

from landvar.stability.continuum import (
    FastestMode,
    StripeOperator,
    critical_ci,
    fastest_mode,
    fastest_modes,
)

__all__ = ["FastestMode", "StripeOperator", "critical_ci", "fastest_mode", "fastest_modes"]
