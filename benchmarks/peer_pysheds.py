"""Peer benchmark: pysheds' D-infinity flow direction + accumulation on bench_routing's surface.

Run it in its own environment (pysheds is a peer to be measured, never a landvar dependency),
right before or after ``bench_routing.py``, so that both see the same state of the machine:

    python3 -m venv /tmp/peer-pysheds && /tmp/peer-pysheds/bin/pip install pysheds
    NUMBA_NUM_THREADS=1 /tmp/peer-pysheds/bin/python benchmarks/peer_pysheds.py --size 2048

It prints the best wall time of ``flowdir(routing="dinf")`` + ``accumulation(routing="dinf")``
over a few repeats (numba compilation excluded by a first call on a small grid) and the
throughput in Mcells/s; issue 2's bar is 12x this figure's 1.6 Mcells/s measured then.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from affine import Affine
from pysheds.grid import Grid
from pysheds.sview import Raster, ViewFinder

from bench_routing import surface  # plain numpy: the same fixed-seed pit-free surface


def _raster(dem: np.ndarray) -> tuple[Grid, Raster]:
    ny, nx = dem.shape
    view = ViewFinder(shape=dem.shape, affine=Affine(1.0, 0, 0, 0, -1.0, float(ny)), nodata=-9999.0)
    raster = Raster(dem, viewfinder=view)
    return Grid.from_raster(raster), raster


def _route(grid: Grid, dem: Raster):
    direction = grid.flowdir(dem, routing="dinf", nodata_out=np.float64(np.nan))
    return grid.accumulation(direction, routing="dinf")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    _route(*_raster(surface(64)))  # compile pysheds' numba kernels
    grid, dem = _raster(surface(args.size))
    best = np.inf
    for _ in range(args.repeats):
        start = time.perf_counter()
        _route(grid, dem)
        best = min(best, time.perf_counter() - start)
    cells = args.size**2
    print(f"pysheds dinf flowdir + accumulation, {args.size}x{args.size}: {best:.2f} s, "
          f"{cells / best / 1e6:.2f} Mcells/s")  # fmt: skip


if __name__ == "__main__":
    main()
