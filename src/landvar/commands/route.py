"""``landvar route``: D-infinity routing of an elevation field stored in netCDF."""

from __future__ import annotations

import argparse
import logging

log = logging.getLogger("landvar.route")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--elevation", required=True, help="netCDF file with an (y, x) field")
    parser.add_argument("--var", default="elevation", help="variable name (default: elevation)")
    parser.add_argument("--out", required=True, help="output netCDF (A, a, facet slope, angle)")


def run(args: argparse.Namespace) -> int:
    import numpy as np
    import xarray as xr

    from landvar import io
    from landvar.grid import RasterGrid
    from landvar.routing import accumulate, route_dinf

    with xr.open_dataset(args.elevation) as handle:
        if args.var not in handle:
            raise ValueError(f"{args.elevation} has no variable {args.var!r}")
        field = handle[args.var].load()
    if field.dims != ("y", "x"):
        raise ValueError(f"{args.var} must have dims ('y', 'x'), has {field.dims}")
    x = field["x"].values
    spacing = np.diff(x)
    if x.size < 3 or not np.allclose(spacing, spacing[0], rtol=1e-12):
        raise ValueError("x coordinates must be evenly spaced (at least 3 nodes)")
    grid = RasterGrid.like(field.values, float(spacing[0]))
    routing = route_dinf(field.values, grid)
    area = accumulate(routing, grid.cell_area)
    log.info("routed %d x %d nodes, %d pits resolved", grid.ny, grid.nx, routing.n_pits)
    shape = grid.shape
    ds = xr.Dataset(
        {
            "contributing_area": (("y", "x"), area),
            "specific_catchment_area": (("y", "x"), area / grid.dx),
            "facet_slope": (("y", "x"), routing.slope.reshape(shape)),
            "facet_angle": (("y", "x"), routing.angle.reshape(shape)),
        },
        coords={"x": grid.x, "y": grid.y},
    )
    ds = io.attach_parameters(
        ds, {"source": str(args.elevation), "variable": args.var, "dx": grid.dx}
    )
    ds.attrs["n_pits_resolved"] = routing.n_pits
    io.write_dataset(ds, args.out, kind="routing")
    return 0
