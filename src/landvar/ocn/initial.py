"""Seeded initial networks for the OCN optimiser (science notes §4).

Both generators return flat D8 receivers on an ``ny`` x ``nx`` lattice whose perimeter nodes are
outlets (-1): a loop-free spanning forest without crossing diagonals, every interior node
draining to the perimeter.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from landvar.ocn import _kernels

# The pit fill is the one landvar.routing uses for D-infinity; it guarantees every interior node
# a strictly lower 8-neighbour on a path to the edge, which is exactly what D8 descent needs.
from landvar.routing import fill_depressions

#: Standard deviation of the pyramid's noise in ring steps. The authors' code uses a pyramid of
#: height 0.1 over 50 rings (step 0.002) with noise of standard deviation 0.001: half a step.
PYRAMID_NOISE = 0.5


def pyramid_surface(ny: int, nx: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """Noisy pyramid: D8 distance to the perimeter plus N(0, 0.5^2) noise; perimeter at 0."""
    rows = np.arange(ny)[:, None]
    cols = np.arange(nx)[None, :]
    ring = np.minimum(np.minimum(rows, ny - 1 - rows), np.minimum(cols, nx - 1 - cols))
    z = ring.astype(np.float64) + PYRAMID_NOISE * rng.standard_normal((ny, nx))
    z[ring == 0] = 0.0
    return z


def pyramid_network(ny: int, nx: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """D8 steepest descent on the pit-filled :func:`pyramid_surface`."""
    z = pyramid_surface(ny, nx, rng)
    filled = fill_depressions(z).ravel()
    receivers, pits, _ = _kernels.steepest_descent_d8(filled, ny, nx)
    if pits:  # cannot happen: the fill leaves every interior node a strictly lower neighbour
        raise RuntimeError(f"{pits} pits left after Priority-Flood; please report this")
    return receivers


def random_network(ny: int, nx: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Random spanning forest grown from the perimeter (see ``_kernels.random_forest``)."""
    return _kernels.random_forest(ny, nx, xoshiro_state(rng))


def xoshiro_state(rng: np.random.Generator) -> NDArray[np.uint64]:
    """Four uint64 words of xoshiro256** state drawn from ``rng`` (never all zero)."""
    while True:
        state = rng.integers(0, 2**64, size=4, dtype=np.uint64, endpoint=False)
        if state.any():
            return state


def initial_network(kind: str, ny: int, nx: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Receivers of the initial network ``kind`` ("pyramid" or "random")."""
    if kind == "pyramid":
        return pyramid_network(ny, nx, rng)
    if kind == "random":
        return random_network(ny, nx, rng)
    raise ValueError(f"initial must be 'pyramid' or 'random', got {kind!r}")
