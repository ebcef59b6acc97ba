"""D-infinity flow routing and catchment areas.

>>> import numpy as np
>>> from landvar.routing import specific_catchment_area
>>> x = np.arange(5.0)
>>> z = np.tile(-x, (5, 1))            # plane draining east, 1 m spacing
>>> specific_catchment_area(z, 1.0)[2, 1:4].tolist()
[1.0, 2.0, 3.0]
"""

from landvar.routing.dinf import (
    FlowRouting,
    accumulate,
    accumulate_graph,
    contributing_area,
    fill_depressions,
    route_dinf,
    specific_catchment_area,
    upstream_fraction,
)

__all__ = [
    "FlowRouting",
    "accumulate",
    "accumulate_graph",
    "contributing_area",
    "fill_depressions",
    "route_dinf",
    "specific_catchment_area",
    "upstream_fraction",
]
