"""Benchmark: D-infinity route_dinf + accumulate throughput on fixed-seed pit-free surfaces.

Prints, per grid size and thread count, the best wall time of ``route_dinf`` and of
``accumulate`` over a few repeats and the combined throughput in Mcells/s. numba compile
time (first call on a tiny grid, empty cache) is measured once and printed separately.
The timed calls are the public API, everything a caller of ``contributing_area`` pays for
(input checks, facet pass with its pit check, topological order, accumulation, the
allocation of every output). ``FlowRouting.receivers`` is not among them: it is expanded from
the receiver mask when first read, which accumulate does not need; its cost is printed on a
separate line. The last lines repeat the single-thread figures (issue 2's bar: >= 20 Mcells/s
at 2048 x 2048 on this machine).

Usage: python benchmarks/bench_routing.py [--sizes 256 1024 2048 4096] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np


def surface(n: int, seed: int = 20261214) -> np.ndarray:
    """An outward cone (peak in the middle) plus uniform noise of 0.3 dx: rough but pit-free.

    The cone drops by at least ~0.9 dx towards its steepest neighbour, more than the noise
    can undo, so every interior node has a descending facet (checked by the caller).
    """
    rng = np.random.default_rng(seed)
    rows, cols = np.mgrid[0:n, 0:n].astype(float)
    c = (n - 1) / 2
    return (c - np.hypot(rows - c, cols - c)) + 0.3 * rng.random((n, n))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 1024, 2048, 4096])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    # A fresh cache so that the compile time printed is the real one.
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="landvar-bench-numba-")
    import numba

    from landvar.grid import RasterGrid
    from landvar.routing import accumulate, route_dinf

    t0 = time.perf_counter()
    tiny = RasterGrid(8, 8, 1.0)
    accumulate(route_dinf(surface(8), tiny), tiny.cell_area)
    print(f"numba compile (first call, empty cache): {time.perf_counter() - t0:.2f} s")
    print(f"numba {numba.__version__}, {os.cpu_count()} CPUs, best of {args.repeats} repeats")
    print()
    header = f"{'grid':>11} {'threads':>7} {'route [s]':>10} {'accum [s]':>10} {'Mcells/s':>9}"
    print(header)
    print("-" * len(header))
    single = {}
    expand = {}
    for n in args.sizes:
        z = surface(n)
        grid = RasterGrid(n, n, 1.0)
        pits = route_dinf(z, grid).n_pits
        if pits:
            print(f"{n}x{n}: surface has {pits} pits; timing includes the pit fill")
        for threads in args.threads:
            numba.set_num_threads(threads)
            best_route = best_acc = float("inf")
            for _ in range(args.repeats):
                t = time.perf_counter()
                routing = route_dinf(z, grid)
                t1 = time.perf_counter()
                accumulate(routing, grid.cell_area)
                t2 = time.perf_counter()
                best_route = min(best_route, t1 - t)
                best_acc = min(best_acc, t2 - t1)
                del routing
            rate = n * n / (best_route + best_acc) / 1e6
            print(f"{n:>5}x{n:<5} {threads:>7} {best_route:>10.3f} {best_acc:>10.3f} {rate:>9.1f}")
            if threads == 1:
                single[n] = rate
        numba.set_num_threads(min(args.threads))
        best_expand = float("inf")
        for _ in range(args.repeats):
            routing = route_dinf(z, grid)
            t = time.perf_counter()
            routing.receivers  # noqa: B018 (the first read expands the receiver mask)
            best_expand = min(best_expand, time.perf_counter() - t)
            del routing
        expand[n] = best_expand
    print()
    for n, t in expand.items():
        print(f"routing.receivers, first read (not in the times above), {n}x{n}: {t:.3f} s")
    print()
    for n, rate in single.items():
        print(f"single thread, route_dinf + accumulate, {n}x{n}: {rate:.1f} Mcells/s")


if __name__ == "__main__":
    main()
