"""Grid convergence of LEM steady states: physical-unit statistics and their dx -> 0 limit.

Arrays in, numbers out; nothing here reads or writes files. Modules, one job each:

- :mod:`.statistics` -- statistics of one steady state in physical units (mean elevation,
  relief, hypsometric integral, drainage density, valley count, max a/l, beta of P(a >= x),
  the fraction of the area at the lattice scale), so that grids of different dx compare;
- :mod:`.richardson` -- the observed order and the Richardson estimate of the dx -> 0 limit
  of a sequence of values on three or more grids, and the error of one grid against it.
"""

from landvar.resolution.richardson import Convergence, analyse, reference_error, richardson
from landvar.resolution.statistics import (
    JUDGED,
    STATISTICS,
    StatisticsSettings,
    steady_state_statistics,
)

__all__ = [
    "JUDGED",
    "STATISTICS",
    "Convergence",
    "StatisticsSettings",
    "analyse",
    "reference_error",
    "richardson",
    "steady_state_statistics",
]
