"""Optimal channel networks (OCN): greedy or annealed extremisation of ``J = sum_i A_i**gamma``.

On an ``ny`` x ``nx`` node lattice whose perimeter nodes are outlets, every interior node drains
to one of its eight neighbours; ``A_i`` counts the nodes draining through ``i`` (itself
included). :func:`optimise` re-routes random nodes, rejecting moves that cross a diagonal link
or close a loop, and updates areas and ``J`` incrementally along the two affected paths
(science notes §4). ``sense="max"`` maximises, the paper's prescription for ``gamma < 0``.

>>> from landvar.ocn import OCNParams, optimise
>>> result = optimise(OCNParams(nx=12, ny=12, gamma=0.5, sense="min", seed=1))
>>> result.stop_reason, int(result.area[result.receivers < 0].sum())  # outlets collect all
('patience', 144)
"""

from landvar.ocn.optimise import Engine, OCNResult, optimise
from landvar.ocn.params import OCNParams
from landvar.ocn.stats import (
    ExceedanceFit,
    default_fit_range,
    distance_to_boundary,
    fit_exceedance_exponent,
    network_defects,
    path_length_ratio,
    path_lengths,
    sinuosity,
)

__all__ = [
    "Engine",
    "ExceedanceFit",
    "OCNParams",
    "OCNResult",
    "default_fit_range",
    "distance_to_boundary",
    "fit_exceedance_exponent",
    "network_defects",
    "optimise",
    "path_length_ratio",
    "sinuosity",
    "path_lengths",
]
