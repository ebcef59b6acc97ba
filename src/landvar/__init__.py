"""landvar: reproducible pipeline for the paper *Variational Analysis of Landscape Elevation
and Drainage Networks*.

Subpackages (imported lazily so that ``import landvar`` stays cheap and compiles nothing):

- :mod:`landvar.grid` -- raster description (shape, spacing, outlet edges).
- :mod:`landvar.routing` -- D-infinity flow routing and catchment areas (numba).
- :mod:`landvar.io` -- the only module that touches files (netCDF via xarray).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("landvar")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
